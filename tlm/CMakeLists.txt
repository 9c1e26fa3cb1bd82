# tlm layer: reusable loosely-timed TLM-2.0 parts. Knows nothing about sw/, hw/ or platform/.
add_library(rheosim_tlm STATIC
  address_map.cpp
  interconnect.cpp
  interconnect_stats.cpp
  memory.cpp
  payload_text.cpp
  register_bank.cpp
  trace_schedule.cpp
  initiator.cpp
  log.cpp)
target_include_directories(rheosim_tlm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rheosim_tlm PUBLIC PkgConfig::SYSTEMC)

# Test-only parts: protocol checker, fault injection, report guard (header-only).
add_library(rheosim_tlm_testing STATIC
  testing/protocol_checker.cpp
  testing/fault_target.cpp)
target_link_libraries(rheosim_tlm_testing PUBLIC rheosim_tlm)

# libsystemc.so defines main() and needs sc_main; executables with their own main() (GoogleTest,
# Google Benchmark) link this object library to satisfy that reference. Object files are only
# linked into targets that name this library directly.
add_library(rheosim_sc_main_stub OBJECT testing/sc_main_stub.cpp)
target_link_libraries(rheosim_sc_main_stub PUBLIC PkgConfig::SYSTEMC)
