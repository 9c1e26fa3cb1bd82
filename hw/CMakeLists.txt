# hw: the accelerator model. Depends on tlm/ and, for shared math and the device ABI, on sw/.

# The default FPGA cost table is an editable JSON file; it is compiled in so the program needs
# no data files at run time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/resources/default_cost_table.json RHEOSIM_COST_TABLE)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/default_cost_table.cpp CONTENT
  "namespace rheosim::hw {\nextern const char* const kDefaultCostTable;\nconst char* const kDefaultCostTable = R\"json(@RHEOSIM_COST_TABLE@)json\";\n}\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS resources/default_cost_table.json)
add_library(rheosim_hw STATIC
  accelerator_config.cpp
  timing/step_timing.cpp
  timing/streaming_timing.cpp
  datapath/datapath.cpp
  datapath/fixed_datapath.cpp
  datapath/fixed_element_batch_avx512.cpp
  datapath/fixed_element_batch_ifma.cpp
  datapath/fixed_element_batch_avx2.cpp
  accelerator.cpp
  control/register_block.cpp
  structural/accumulator_bank.cpp
  structural/clock.cpp
  structural/compute_engine.cpp
  structural/crossbar.cpp
  structural/dma_streamer.cpp
  structural/element_memory.cpp
  structural/element_unit.cpp
  structural/issue_stage.cpp
  structural/node_update_unit.cpp
  structural/spatial_fabric.cpp
  resources/resource_model.cpp
  numerics/fixed_point.cpp
  numerics/fixed_kernels.cpp
  numerics/fixed_circuit.cpp
  timing/format_timing.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_cost_table.cpp
)
target_include_directories(rheosim_hw PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rheosim_hw PUBLIC rheosim_tlm rheosim_sw)
# The fixed-point element batch is chosen at run time (FixedDatapath), so the library still
# runs on any x86-64; only this file may use AVX-512 instructions.
set_source_files_properties(datapath/fixed_element_batch_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq")
set_source_files_properties(datapath/fixed_element_batch_ifma.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512ifma")
