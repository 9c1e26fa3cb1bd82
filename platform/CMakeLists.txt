# platform: assembly and the application, the `rheosim` executable.
add_library(rheosim_platform STATIC
  platform_config.cpp
  host_cpu.cpp
  traffic_recorder.cpp
  transaction_trace.cpp
  soc.cpp
  lockstep_checker.cpp
  difference_scan.cpp
  numerics_limits.cpp
  numerics_ranges.cpp
  vcd_writer.cpp
  cosim.cpp
  raw_state_files.cpp
  resource_report.cpp
  rtl_export.cpp
  yosys_synth.cpp
  explore/sweep_spec.cpp
  explore/sweep_runner.cpp
  explore/plots.cpp
  explore/process_pool.cpp
  explore/feasibility.cpp
  explore/evaluation_cache.cpp
  explore/wordlength.cpp
  explore/regression_suite.cpp
  explore/baseline.cpp
  explore/report_columns.cpp
)
target_include_directories(rheosim_platform PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rheosim_platform PUBLIC rheosim_verilated rheosim_hw rheosim_tlm rheosim_sw)

add_executable(rheosim app/main.cpp app/golden_command.cpp app/run_command.cpp app/sweep_command.cpp
                       app/feasibility_command.cpp app/resources_command.cpp app/regress_command.cpp
                       app/scenario_inputs.cpp app/sc_main.cpp
                       app/wordlength_command.cpp app/fit_command.cpp app/rtl_command.cpp
                       app/synth_command.cpp)
target_include_directories(rheosim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(rheosim PRIVATE rheosim_platform CLI11::CLI11 rheosim_huge_page_allocation)
