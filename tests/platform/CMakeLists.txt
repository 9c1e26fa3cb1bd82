rheosim_add_test_suite(test_cli cli_golden_test.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli rheosim)
target_compile_definitions(test_cli PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                            RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_cosim cosim_numerics_test.cpp cosim_performance_test.cpp cli_run_test.cpp
                      timing_models_test.cpp cosim_fixed_point_test.cpp)
target_link_libraries(test_cosim PRIVATE rheosim_sw rheosim_hw rheosim_sc_main_stub)
add_dependencies(test_cosim rheosim)
target_compile_definitions(test_cosim PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                             RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_explore explore_test.cpp)
target_link_libraries(test_explore PRIVATE rheosim_platform rheosim_sc_main_stub)
add_dependencies(test_explore rheosim)
target_compile_definitions(test_explore PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                               RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(LibXml2 REQUIRED)  # a real XML parser reads the JUnit files back
rheosim_add_test_suite(test_regress regress_test.cpp)
target_link_libraries(test_regress PRIVATE rheosim_platform rheosim_sc_main_stub LibXml2::LibXml2)
add_dependencies(test_regress rheosim)
target_compile_definitions(test_regress PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                               RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rheosim_add_test_suite(test_difference_scan difference_scan_test.cpp)
target_link_libraries(test_difference_scan PRIVATE rheosim_platform rheosim_sc_main_stub)
rheosim_add_test_suite(test_hostile hostile_input_test.cpp hostile_outputs_test.cpp)
target_link_libraries(test_hostile PRIVATE rheosim_platform rheosim_sc_main_stub)
add_dependencies(test_hostile rheosim)
target_compile_definitions(test_hostile PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                               RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_format_timing format_timing_test.cpp)
target_link_libraries(test_format_timing PRIVATE rheosim_platform rheosim_sc_main_stub)
add_dependencies(test_format_timing rheosim)
target_compile_definitions(test_format_timing PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                                     RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_wordlength wordlength_test.cpp)
target_link_libraries(test_wordlength PRIVATE rheosim_platform rheosim_sc_main_stub)
add_dependencies(test_wordlength rheosim)
target_compile_definitions(test_wordlength PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>")

rheosim_add_test_suite(test_fit_cli fit_command_test.cpp)
target_link_libraries(test_fit_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_fit_cli rheosim)
target_compile_definitions(test_fit_cli PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                                RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_rtl rtl_test.cpp synth_test.cpp resources_synth_test.cpp)
target_link_libraries(test_rtl PRIVATE rheosim_platform rheosim_sc_main_stub)
add_dependencies(test_rtl rheosim)
target_compile_definitions(test_rtl PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                           RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_tool cli_long_runs_test.cpp cli_tool_test.cpp cli_traces_test.cpp)
target_link_libraries(test_tool PRIVATE rheosim_sw)
add_dependencies(test_tool rheosim)
target_compile_definitions(test_tool PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                            RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_verilated_run verilated_run_test.cpp)
target_link_libraries(test_verilated_run PRIVATE rheosim_verilated rheosim_sc_main_stub)
add_dependencies(test_verilated_run rheosim)
target_compile_definitions(test_verilated_run PRIVATE RHEOSIM_EXE="$<TARGET_FILE:rheosim>"
                                                     RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
