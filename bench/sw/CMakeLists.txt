add_executable(bench_golden bench_golden.cpp)
target_link_libraries(bench_golden PRIVATE rheosim_sw rheosim_huge_page_allocation
                      benchmark::benchmark)

# The textbook baseline is compiled as its author would: for this CPU, FMA allowed.
add_library(rheosim_textbook_force_pass STATIC textbook_force_pass.cpp)
target_include_directories(rheosim_textbook_force_pass PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(rheosim_textbook_force_pass PRIVATE -O3 -march=native -ffp-contract=fast)

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE rheosim_sw rheosim_textbook_force_pass
                      rheosim_huge_page_allocation benchmark::benchmark)

add_executable(bench_golden_run bench_golden_run.cpp)
target_link_libraries(bench_golden_run PRIVATE rheosim_sw rheosim_textbook_force_pass
                      rheosim_huge_page_allocation)
target_compile_definitions(bench_golden_run PRIVATE
                           RHEOSIM_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
