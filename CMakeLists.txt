cmake_minimum_required(VERSION 3.20)
project(rheosim VERSION 0.1.0 LANGUAGES CXX)

# Debian's SystemC 2.3.4 is built as C++17 and encodes that in a link-time API symbol, so the
# whole project must use exactly C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RHEOSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RHEOSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RHEOSIM_BUILD_BENCH "Build the Google Benchmark programs" ON)

# -ffp-contract=off: the golden model and the accelerator model share the element kernel, and
# their double-precision results are compared bit for bit. Fused multiply-add contraction
# would otherwise differ between inlined copies of the same expression.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                    -ffp-contract=off)

if(RHEOSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMC REQUIRED IMPORTED_TARGET systemc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# SystemC's headers are third-party: include them as system headers so our warning flags
# apply to our code only.
set_target_properties(PkgConfig::SYSTEMC PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
                      "${SYSTEMC_INCLUDE_DIRS}")

add_subdirectory(sw)
add_subdirectory(tlm)
add_subdirectory(hw)
add_subdirectory(platform)

if(RHEOSIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(RHEOSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
