rheosim_add_test_suite(test_sw
  element_kernel_test.cpp
  creep_recovery_test.cpp
  conservation_test.cpp
  convergence_test.cpp
  integration_order_test.cpp
  energy_stability_test.cpp
  force_engine_test.cpp
  lattice_test.cpp
  scenario_semantics_test.cpp
  scenario_errors_test.cpp
  run_errors_test.cpp
  outputs_test.cpp
  text_output_test.cpp
  output_rules_test.cpp
  parallel_step_test.cpp
  thread_pool_test.cpp
  device_records_test.cpp
  fit_test.cpp
  huge_page_allocation_test.cpp
)
target_link_libraries(test_sw PRIVATE rheosim_sw rheosim_huge_page_allocation)
target_compile_definitions(test_sw PRIVATE RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

rheosim_add_test_suite(test_sw_mesh gmsh_reader_test.cpp mesh_object_test.cpp)
target_link_libraries(test_sw_mesh PRIVATE rheosim_sw)
target_compile_definitions(test_sw_mesh PRIVATE RHEOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
