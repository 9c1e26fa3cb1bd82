#include "platform/explore/report_columns.hpp"

#include <algorithm>

namespace rheosim::explore {

namespace {

// Both commands' reports: the program, the run, the object, the indenter. (The inputs, config
// and scenario_document, are not columns: flatten_report leaves them out.)
const char* const kCommon[] = {
    "version",
    "source_commit",
    "scenario",
    "status",
    "error",
    "error_step",
    "interrupted_by",
    "steps",
    "steps_done",
    "lattice.nodes",
    "lattice.elements",
    "lattice.max_degree",
    "lattice.fixed_nodes",
    "object.kind",
    "object.degree_histogram.*",
    "object.mesh.*",
    "indenter.max_displacement_m",
    "indenter.return_displacement_m",
    "indenter.residual_displacement_m",
    "indenter.max_reaction_force_N",
};

// sw/golden/golden_run.cpp
const char* const kGolden[] = {
    "error_time_s",
    "time.dt_s",
    "time.duration_s",
    "time.integrator",
    "wall.seconds",
    "wall.threads",
    "wall.simd",
    "wall.steps_per_s",
    "wall.element_evaluations_per_s",
    "wall.threads_requested",
};

// platform/cosim.cpp and the sections it takes from the checker and the resource model.
const char* const kRun[] = {
    "partition",
    "accelerator.model",
    "accelerator.hazard_control",
    "accelerator.overlap",
    "accelerator.element_circuit",
    "accelerator.fabric",
    "accelerator.order",
    "accelerator.adder_tree",
    "accelerator.element_units",
    "accelerator.pipeline_depth_cycles",
    "accelerator.initiation_interval",
    "accelerator.adder_latency_cycles",
    "accelerator.banks",
    "accelerator.result_fifo_depth",
    "accelerator.node_update_lanes",
    "accelerator.clock_hz",
    "accelerator.number_format",
    "hw.cycles_per_step",
    "hw.compute_cycles_per_step",
    "hw.data_movement_cycles_per_step",
    "hw.bound",
    "hw.cycles_by_phase.dma_in",
    "hw.cycles_by_phase.elements",
    "hw.cycles_by_phase.accumulate",
    "hw.cycles_by_phase.node_update",
    "hw.cycles_by_phase.dma_out",
    "hw.cycles_by_phase.host",
    "hw.element_stream.streamed",
    "hw.element_stream.local_capacity_elements",
    "hw.element_stream.bytes_in_per_step",
    "hw.element_stream.bytes_out_per_step",
    "hw.element_stream.cycles_in_per_step",
    "hw.element_stream.cycles_out_per_step",
    "hw.force_passes_per_step",
    "hw.element_unit_utilization",
    "hw.element_unit_busy_fraction",
    "hw.stall_cycles.*",
    "hw.force_pass_timing.elements_cycles",
    "hw.force_pass_timing.accumulate_cycles",
    "hw.force_pass_timing.node_update_cycles",
    "hw.force_pass_timing.issue_span_cycles",
    "hw.force_pass_timing.stall_cycles",
    "bus.bytes_per_step",
    "bus.utilization",
    "bus.setup_bytes",
    "bus.transfers",
    "bus.host_bytes",
    "bus.dma_bytes",
    "bus.width_bytes",
    "bus.clock_hz",
    "timing.model",
    "timing.exact",
    "timing.analytic_prediction",  // null with the analytic model
    "timing.analytic_prediction.model",
    "timing.analytic_prediction.cycles_per_step",
    "timing.analytic_prediction.error",
    "timing.step_latency_s",
    "timing.steps_per_s",
    "timing.realtime_factor",
    "timing.accelerator_seconds_per_step",
    "timing.host_seconds_per_exchange",
    "timing.max_haptic_rate_hz",
    "timing.haptic_rate_hz",
    "timing.meets_haptic_rate",
    "timing.meets_1khz",
    "timing.meets_2_5khz",
    "timing.speedup_vs_golden_cpu",
    "timing.simulated_s",
    "timing.stepping_s",
    "timing.setup_s",
    "timing.finish_s",
    "numerics.checks",
    "numerics.bit_exact",
    "numerics.first_difference_step",
    "numerics.force_scale_N",
    "numerics.max_abs_position_error_m",
    "numerics.max_abs_velocity_error_m_per_s",
    "numerics.max_abs_force_error_N",
    "numerics.max_rel_force_error",
    "numerics.max_abs_damper_length_error_m",
    "numerics.within_tolerance",
    "numerics.residual_error_m",
    "numerics.golden_order",
    "numerics.summation_order",
    "numerics.expect_bit_exact",
    "numerics.format",  // the format's name, or for fixed point the section below
    "numerics.format.*",
    "numerics.overflows.*",
    "numerics.ranges.*",
    "numerics.tolerance.*",
    "wall.seconds",
    "wall.threads",
    "wall.steps_per_s",
    "wall.cosim_seconds_per_step",
    "wall.setup_seconds",
    "wall.golden_seconds",
    "wall.golden_seconds_per_step",
    "wall.cosim_to_golden_ratio",
    "wall.total_to_golden_ratio",
    "wall.golden_in_lockstep",
    "wall.simulated_cycles_per_s",
    "resources.dsp",
    "resources.lut",
    "resources.ff",
    "resources.block_ram_bits",
    "resources.memory_blocks",
    "resources.element_circuits",
    "resources.breakdown.*",
    "resources.fit.*",
    "resources.fixed_point.*",
};

std::vector<std::string> columns_of(const std::string& command) {
  std::vector<std::string> columns(std::begin(kCommon), std::end(kCommon));
  if (command == "golden")
    columns.insert(columns.end(), std::begin(kGolden), std::end(kGolden));
  else
    columns.insert(columns.end(), std::begin(kRun), std::end(kRun));
  return columns;
}

}  // namespace

const std::vector<std::string>& report_columns(const std::string& command) {
  static const std::vector<std::string> golden = columns_of("golden"), run = columns_of("run");
  return command == "golden" ? golden : run;
}

bool is_report_column(const std::string& command, const std::string& column) {
  for (const std::string& c : report_columns(command)) {
    if (c == column) return true;
    if (c.size() > 2 && c.compare(c.size() - 2, 2, ".*") == 0 &&
        column.compare(0, c.size() - 1, c, 0, c.size() - 1) == 0 && column.size() >= c.size())
      return true;
  }
  return false;
}

}  // namespace rheosim::explore
