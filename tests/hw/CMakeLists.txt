rheosim_add_test_suite(test_hw_timing step_timing_test.cpp element_schedule_test.cpp issue_rules_test.cpp
                       circuit_schedule_test.cpp)
target_link_libraries(test_hw_timing PRIVATE rheosim_hw rheosim_sc_main_stub)

rheosim_add_test_suite(test_hw_accelerator accelerator_test.cpp)
target_link_libraries(test_hw_accelerator PRIVATE rheosim_platform rheosim_tlm_testing rheosim_sc_main_stub)

rheosim_add_test_suite(test_hw_structural structural_model_test.cpp structural_trace_test.cpp)
target_link_libraries(test_hw_structural PRIVATE rheosim_hw rheosim_sc_main_stub)

rheosim_add_test_suite(test_hw_operator_counts operator_count_test.cpp operator_graph_test.cpp)
target_link_libraries(test_hw_operator_counts PRIVATE rheosim_hw rheosim_sc_main_stub)

# SystemC's fixed-point types (SC_INCLUDE_FX) and GMP are the oracles of our own type.
find_library(GMPXX_LIBRARY gmpxx REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)
rheosim_add_test_suite(test_hw_fixed_point fixed_point_test.cpp)
target_link_libraries(test_hw_fixed_point PRIVATE rheosim_hw rheosim_sc_main_stub ${GMPXX_LIBRARY}
                      ${GMP_LIBRARY})

rheosim_add_test_suite(test_hw_word_length word_length_test.cpp)
target_link_libraries(test_hw_word_length PRIVATE rheosim_hw rheosim_sc_main_stub)

rheosim_add_test_suite(test_hw_fixed_datapath fixed_datapath_test.cpp fixed_element_batch_test.cpp)
target_link_libraries(test_hw_fixed_datapath PRIVATE rheosim_hw rheosim_sc_main_stub)

# The element circuit compiled by Verilator against the C++ datapath (skipped without Verilator).
rheosim_add_test_suite(test_hw_verilated verilated_circuit_test.cpp)
target_link_libraries(test_hw_verilated PRIVATE rheosim_verilated rheosim_sc_main_stub)
