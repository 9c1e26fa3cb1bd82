# The device ABI: the accelerator's register map and table records, the one contract between
# the host software (driver) and the hardware model (hw/), which share nothing else.
add_library(rheosim_device_abi STATIC device/device_abi.cpp)
target_include_directories(rheosim_device_abi PUBLIC ${PROJECT_SOURCE_DIR})

# sw: plain C++17, no SystemC. The golden model, scenarios and their loaders, output writers,
# and (later) the host software.
add_library(rheosim_sw STATIC
  model/object.cpp
  model/point_set.cpp
  model/lattice.cpp
  model/stability.cpp
  model/point_order.cpp
  mesh/gmsh_reader.cpp
  mesh/mesh_object.cpp
  scenario/config_object.cpp
  scenario/overrides.cpp
  scenario/scenario.cpp
  scenario/scenario_file.cpp
  scenario/memory_budget.cpp
  golden/element_table.cpp
  golden/force_pass.cpp
  model/force_engine.cpp
  model/force_engine_avx2.cpp
  golden/external_forces.cpp
  golden/step_rules.cpp
  model/point_update_avx2.cpp
  golden/golden_model.cpp
  golden/golden_run.cpp
  io/input_file.cpp
  io/output_file.cpp
  io/output_set.cpp
  io/text_output.cpp
  io/state_files.cpp
  io/run_recorder.cpp
  io/csv_reader.cpp
  fit/measured_curve.cpp
  fit/three_element.cpp
  fit/least_squares.cpp
  fit/three_element_fit.cpp
  fit/indentation_fit.cpp
  util/progress.cpp
  util/interrupt.cpp
  util/thread_pool.cpp
  util/version.cpp
  driver/element_schedule.cpp
  driver/accelerator_driver.cpp
  driver/host_program.cpp
)
target_include_directories(rheosim_sw PUBLIC ${PROJECT_SOURCE_DIR})
# The version and source commit, regenerated at every build (rewritten only when they change).
set(RHEOSIM_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/rheosim_source_version.hpp)
add_custom_target(rheosim_source_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${RHEOSIM_VERSION_HEADER}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/source_version.cmake
  BYPRODUCTS ${RHEOSIM_VERSION_HEADER}
  COMMENT "Source version")
add_dependencies(rheosim_sw rheosim_source_version)
set_source_files_properties(util/version.cpp PROPERTIES OBJECT_DEPENDS ${RHEOSIM_VERSION_HEADER})
target_include_directories(rheosim_sw PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rheosim_sw PUBLIC rheosim_device_abi Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)

# The programs' allocation policy (large blocks on huge pages): it replaces the global operator
# new, so the executables link it and the library never does.
add_library(rheosim_huge_page_allocation OBJECT util/huge_page_allocation.cpp)
target_include_directories(rheosim_huge_page_allocation PRIVATE ${PROJECT_SOURCE_DIR})
