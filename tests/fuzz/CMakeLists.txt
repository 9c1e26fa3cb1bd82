# libFuzzer harnesses over the readers of what users give: scenario, override, sweep, CSV and
# baseline text (fuzz_readers), and Gmsh meshes (fuzz_mesh). A project of its own, built
# with clang (libFuzzer is clang's), so the normal gcc build is unaffected:
#
#   CXX=clang++-14 cmake -S tests/fuzz -B build-fuzz -G Ninja && cmake --build build-fuzz
#   tests/fuzz/run.sh 60            # or: build-fuzz/fuzz_readers CORPUS_DIR -max_total_time=60
#
# -DRHEOSIM_FUZZ_JSON_DEPTH=0 builds the readers without their nesting limit, to show that the
# limit is what stops the crash (tests/fuzz/README.md).
cmake_minimum_required(VERSION 3.20)
project(rheosim_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz harness needs clang (libFuzzer): CXX=clang++-14 cmake ...")
endif()

set(RHEOSIM_FUZZ_JSON_DEPTH 64 CACHE STRING "JSON nesting limit of the readers (0: none)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(Threads REQUIRED)

get_filename_component(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
# What every harness shares: libFuzzer with ASan and UBSan (a UB report stops the run), the
# project's include root and no floating-point contraction, as the project is built.
function(rheosim_fuzz_target target)
  target_include_directories(${target} PRIVATE ${ROOT})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer -ffp-contract=off)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE Eigen3::Eigen)
endfunction()
# The timing defaults of a fixed-point format read the built-in cost table's DSP shape, compiled
# in as hw/CMakeLists.txt does.
file(READ ${ROOT}/hw/resources/default_cost_table.json RHEOSIM_COST_TABLE)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/default_cost_table.cpp CONTENT
  "namespace rheosim::hw {\nextern const char* const kDefaultCostTable;\nconst char* const kDefaultCostTable = R\"json(@RHEOSIM_COST_TABLE@)json\";\n}\n" @ONLY)
# The operator library's latencies (the schedule behind a fixed-point D), likewise.
file(READ ${ROOT}/hw/timing/default_operator_library.json RHEOSIM_OPERATOR_LIBRARY)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/default_operator_library.cpp CONTENT
  "namespace rheosim::hw {\nextern const char* const kDefaultOperatorLibrary;\nconst char* const kDefaultOperatorLibrary = R\"json(@RHEOSIM_OPERATOR_LIBRARY@)json\";\n}\n" @ONLY)
add_executable(fuzz_readers
  fuzz_readers.cpp
  ${ROOT}/sw/scenario/config_object.cpp
  ${ROOT}/sw/scenario/overrides.cpp
  ${ROOT}/sw/scenario/scenario.cpp
  ${ROOT}/sw/scenario/scenario_file.cpp
  ${ROOT}/sw/scenario/memory_budget.cpp
  ${ROOT}/sw/model/object.cpp
  ${ROOT}/sw/model/point_set.cpp
  ${ROOT}/sw/model/lattice.cpp
  ${ROOT}/sw/model/stability.cpp
  ${ROOT}/sw/mesh/gmsh_reader.cpp
  ${ROOT}/sw/mesh/mesh_object.cpp
  ${ROOT}/hw/accelerator_config.cpp
  ${ROOT}/hw/numerics/fixed_point.cpp
  ${ROOT}/hw/numerics/fixed_circuit.cpp
  ${ROOT}/hw/timing/format_timing.cpp
  ${ROOT}/hw/numerics/operator_graph.cpp
  ${ROOT}/hw/numerics/fixed_kernels.cpp
  ${ROOT}/hw/timing/operator_library.cpp
  ${ROOT}/hw/timing/circuit_schedule.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_operator_library.cpp
  ${ROOT}/hw/resources/resource_model.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_cost_table.cpp
  ${ROOT}/sw/device/device_abi.cpp
  ${ROOT}/platform/platform_config.cpp
  ${ROOT}/hw/verilated/verilated_unavailable.cpp  # the readers only: element_circuit refused
  ${ROOT}/platform/explore/sweep_spec.cpp
  ${ROOT}/sw/io/csv_reader.cpp
  ${ROOT}/sw/io/input_file.cpp
  ${ROOT}/sw/io/output_file.cpp
  ${ROOT}/sw/io/text_output.cpp
  ${ROOT}/sw/util/thread_pool.cpp  # text_output's write_rows formats on a pool's threads
  ${ROOT}/sw/fit/measured_curve.cpp
  ${ROOT}/platform/explore/baseline.cpp
)
rheosim_fuzz_target(fuzz_readers)
target_compile_definitions(fuzz_readers PRIVATE RHEOSIM_MAX_JSON_DEPTH=${RHEOSIM_FUZZ_JSON_DEPTH})
target_link_libraries(fuzz_readers PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

# The Gmsh .msh reader and the mesh object builder (tests/fuzz/README.md).
add_executable(fuzz_mesh
  fuzz_mesh.cpp
  ${ROOT}/sw/io/input_file.cpp
  ${ROOT}/sw/mesh/gmsh_reader.cpp
  ${ROOT}/sw/mesh/mesh_object.cpp
  ${ROOT}/sw/model/object.cpp
  ${ROOT}/sw/model/point_set.cpp
)
rheosim_fuzz_target(fuzz_mesh)
