# GTest suite names start with "tlm_" so that `ctest -R tlm` selects exactly this layer.
function(rheosim_tlm_suite name)
  rheosim_add_test_suite(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rheosim_tlm rheosim_tlm_testing rheosim_sc_main_stub)
endfunction()

rheosim_tlm_suite(tlm_address_map_test address_map_test.cpp)
rheosim_tlm_suite(tlm_interconnect_test interconnect_test.cpp interconnect_timing_test.cpp
                  interconnect_dmi_test.cpp)
rheosim_tlm_suite(tlm_log_test log_test.cpp)
rheosim_tlm_suite(tlm_memory_test memory_test.cpp)
rheosim_tlm_suite(tlm_register_bank_test register_bank_test.cpp)
rheosim_tlm_suite(tlm_initiator_test initiator_test.cpp)
rheosim_tlm_suite(tlm_testkit_test protocol_checker_test.cpp fault_target_test.cpp
                  report_guard_test.cpp)
