#STRUCT add_executable(bench_structural bench_structural.cpp)
#STRUCT target_link_libraries(bench_structural PRIVATE rheosim_hw rheosim_sc_main_stub benchmark::benchmark)
#STRUCT target_compile_definitions(bench_structural PRIVATE RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
