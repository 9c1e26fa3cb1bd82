add_executable(bench_structural bench_structural.cpp)
target_link_libraries(bench_structural PRIVATE rheosim_verilated rheosim_sc_main_stub
                      benchmark::benchmark)
target_compile_definitions(bench_structural PRIVATE RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_fixed_kernels bench_fixed_kernels.cpp)
target_link_libraries(bench_fixed_kernels PRIVATE rheosim_hw benchmark::benchmark)
# Times whole `rheosim run` processes, fixed point against float64 (SystemC elaborates once per
# process).
add_executable(bench_fixed_formats bench_fixed_formats.cpp)
target_link_libraries(bench_fixed_formats PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(bench_fixed_formats PRIVATE ${PROJECT_SOURCE_DIR})  # bench/bench_args.hpp
target_compile_definitions(bench_fixed_formats PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                           RHEOSIM_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(bench_fixed_formats rheosim)
