# hw: the accelerator model. Depends on tlm/ and, for shared math and the device ABI, on sw/.

# The default FPGA cost table is an editable JSON file; it is compiled in so the program needs
# no data files at run time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/resources/default_cost_table.json RHEOSIM_COST_TABLE)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/default_cost_table.cpp CONTENT
  "namespace rheosim::hw {\nextern const char* const kDefaultCostTable;\nconst char* const kDefaultCostTable = R\"json(@RHEOSIM_COST_TABLE@)json\";\n}\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS resources/default_cost_table.json)
# The operator library (the fixed-point operators' latencies), likewise.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/timing/default_operator_library.json RHEOSIM_OPERATOR_LIBRARY)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/default_operator_library.cpp CONTENT
  "namespace rheosim::hw {\nextern const char* const kDefaultOperatorLibrary;\nconst char* const kDefaultOperatorLibrary = R\"json(@RHEOSIM_OPERATOR_LIBRARY@)json\";\n}\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS timing/default_operator_library.json)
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
  structural/rtl_element_circuit.cpp
  structural/issue_stage.cpp
  structural/node_update_unit.cpp
  structural/spatial_fabric.cpp
  resources/resource_model.cpp
  numerics/fixed_point.cpp
  numerics/fixed_kernels.cpp
  numerics/fixed_circuit.cpp
  numerics/operator_graph.cpp
  timing/format_timing.cpp
  timing/operator_library.cpp
  timing/circuit_schedule.cpp
  rtl/verilog_emitter.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_cost_table.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_operator_library.cpp
)
target_include_directories(rheosim_hw PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rheosim_hw PUBLIC rheosim_tlm rheosim_sw)
# The fixed-point element batch is chosen at run time (FixedDatapath), so the library still
# runs on any x86-64; only this file may use AVX-512 instructions.
set_source_files_properties(datapath/fixed_element_batch_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq")
set_source_files_properties(datapath/fixed_element_batch_ifma.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512ifma")

# The element circuit compiled by Verilator, the datapath of the structural model's element
# units with accelerator.element_circuit = "verilated" (hw/verilated). Its RTL depends on the
# formats, so the default fixed-point configuration's is emitted at build time by a generator
# of this library's emitter, verilated into SystemC (C++17, like libsystemc) and compiled in;
# without Verilator the option is refused at run time.
find_program(RHEOSIM_VERILATOR verilator)
if(RHEOSIM_VERILATOR)
  execute_process(COMMAND ${RHEOSIM_VERILATOR} --getenv VERILATOR_ROOT
                  OUTPUT_VARIABLE RHEOSIM_VERILATOR_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
  message(STATUS "Verilator: ${RHEOSIM_VERILATOR} (${RHEOSIM_VERILATOR_ROOT})")
  add_executable(rheosim_emit_element_circuit verilated/emit_element_circuit.cpp
                                              verilated/built_configuration.cpp)
  # rheosim_hw can pull in libsystemc, whose library then asks for sc_main.
  target_link_libraries(rheosim_emit_element_circuit PRIVATE rheosim_hw rheosim_sc_main_stub)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/verilated)
  # The generator rewrites its files only when their text changes, so a rebuild of the hardware
  # library that leaves the circuit alone does not verilate it again.
  add_custom_command(
    OUTPUT ${gen}/rheosim_element_circuit.v ${gen}/verilated_circuit_build.cpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND rheosim_emit_element_circuit ${gen}/rheosim_element_circuit.v
            ${gen}/verilated_circuit_build.cpp
    DEPENDS rheosim_emit_element_circuit
    COMMENT "Emitting the default element circuit's Verilog")
  add_custom_command(
    OUTPUT ${gen}/obj/rheosim_element_circuit_all.cpp ${gen}/obj/Vrheosim_element_circuit.h
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${gen}/obj
    COMMAND ${RHEOSIM_VERILATOR} --sc --Mdir ${gen}/obj --prefix Vrheosim_element_circuit
            ${gen}/rheosim_element_circuit.v
    COMMAND ${CMAKE_COMMAND} -DDIR=${gen}/obj -DOUT=${gen}/obj/rheosim_element_circuit_all.cpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/verilated/unity.cmake
    DEPENDS ${gen}/rheosim_element_circuit.v verilated/unity.cmake
    COMMENT "Verilating the default element circuit (SystemC)")
  set(verilator_runtime ${RHEOSIM_VERILATOR_ROOT}/include/verilated.cpp
                        ${RHEOSIM_VERILATOR_ROOT}/include/verilated_threads.cpp)
  add_library(rheosim_verilated STATIC
    verilated/verilated_element_circuit.cpp
    verilated/built_configuration.cpp
    ${gen}/verilated_circuit_build.cpp
    ${gen}/obj/rheosim_element_circuit_all.cpp
    ${verilator_runtime})
  # Generated and third-party code: none of our warnings, and neither the sanitizers nor debug
  # information (they would make the sanitizer build's compilation of the large generated
  # unit far slower; our code around it keeps them).
  set_source_files_properties(${gen}/obj/rheosim_element_circuit_all.cpp ${verilator_runtime}
                              PROPERTIES COMPILE_OPTIONS "-w;-g0;-fno-sanitize=all")
  target_include_directories(rheosim_verilated SYSTEM PRIVATE
    ${gen}/obj ${RHEOSIM_VERILATOR_ROOT}/include ${RHEOSIM_VERILATOR_ROOT}/include/vltstd)
  target_link_libraries(rheosim_verilated PUBLIC rheosim_hw PkgConfig::SYSTEMC Threads::Threads)
else()
  message(STATUS "Verilator not found: accelerator.element_circuit = \"verilated\" is refused")
  add_library(rheosim_verilated STATIC verilated/verilated_unavailable.cpp
                                       verilated/built_configuration.cpp)
  target_link_libraries(rheosim_verilated PUBLIC rheosim_hw)
endif()
