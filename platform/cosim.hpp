#pragma once

#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "hw/timing/step_timing.hpp"
#include "platform/lockstep_checker.hpp"
#include "platform/platform_config.hpp"
#include "platform/resource_report.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/util/progress.hpp"

namespace rheosim::platform {

struct CosimOptions {
  std::optional<std::string> out_dir;   // golden-model style outputs plus report.json
  std::optional<std::string> vcd_path;  // GTKWave trace
  std::optional<std::string> fst_path;  // the same trace as FST (converted by vcd2fst)
  // The bus's transactions in the trace window: CSV, or Chrome trace-event JSON for a name
  // ending in .json (tlm_trace.hpp).
  std::optional<std::string> tlm_trace_path;
  ProgressMeter::Mode progress = ProgressMeter::Mode::off;
  double progress_interval_s = 5.0;
  // Asked between the host's commands: a signal number stops the run there (report.json then
  // says "status": "interrupted"); 0: go on.
  std::function<int()> stop_signal;
  nlohmann::json config = nlohmann::json::object();  // the effective configuration
  unsigned threads = 1;  // threads of the golden model and the datapath's force pass
  // numerics.ranges: the largest magnitude per fixed-point signal class (RangeTracker), for
  // `rheosim wordlength`. Off by default: it re-evaluates every element after every step.
  bool ranges = false;
  // Early stops for `rheosim wordlength`, whose candidates need only know that they miss: the
  // run ends after the RUN command (or host step) in which a lock-step check first finds the
  // largest position error beyond stop_beyond_position_m, or (stop_at_saturation) a fixed-point
  // result first saturated. Its report then says "status": "stopped" and, under "stop", at
  // which step and why; the figures cover the steps done.
  std::optional<double> stop_beyond_position_m;
  bool stop_at_saturation = false;
};

// Accelerator cycles of one step, by phase, over the stepping window (set-up and read-back
// excluded).
struct PhaseCycles {
  double dma_in = 0, elements = 0, accumulate = 0, node_update = 0, dma_out = 0, host = 0;
  double total() const { return dma_in + elements + accumulate + node_update + dma_out + host; }
  double compute() const { return elements + accumulate + node_update; }
  double movement() const { return dma_in + dma_out + host; }
};

// Stalls per step by cause, where they happen (docs/microarchitecture.md, "What is counted
// where"): the issue stage's in cycles; an elastic design's units' in unit-cycles, its banks'
// in refused updates.
struct StallCycles {
  double raw_hazard = 0, bank_conflict = 0, memory_port = 0, operand_wait = 0, backpressure = 0;
  double unit_stalled = 0;
  double fifo_full = 0, bank_raw = 0, bank_port = 0;
  double bus = 0;  // the DMA waiting for the bus
};

// An element table beyond local memory, streamed from DRAM each force pass: what that
// costs per step (its share of the DMA phases above).
struct ElementStreamFigures {
  bool streamed = false;
  std::uint64_t local_capacity_elements = 0;
  double bytes_in_per_step = 0, bytes_out_per_step = 0;
  double cycles_in_per_step = 0, cycles_out_per_step = 0;
};

struct HardwareFigures {
  PhaseCycles cycles;
  ElementStreamFigures element_stream;
  StallCycles stalls;
  double force_passes_per_step = 0;
  double element_unit_utilization = 0;  // the timing model's issue-slot figure
  double element_unit_busy_fraction = 0;
  hw::StepTiming force_pass;  // one force pass as the timing model sees it
};

struct BusFigures {
  double bytes_per_step = 0, utilization = 0, setup_bytes = 0;
  std::uint64_t transfers = 0, host_bytes = 0, dma_bytes = 0;
};

struct TimingFigures {
  // Which model the figures are from, and whether they are exact for the configured design:
  // the analytic model's are a prediction for an elastic design or a table streamed in chunks.
  std::string model;
  bool exact = true;
  // A structural run: the analytic model's prediction of its cycles per step, and its error
  // (prediction - structural) / structural.
  double predicted_cycles_per_step = 0, prediction_error = 0;
  double step_latency_s = 0;
  double accelerator_seconds_per_step = 0, host_seconds_per_exchange = 0;
  double max_haptic_rate_hz = 0;
  bool meets_haptic_rate = false, meets_1khz = false, meets_2_5khz = false;
  double speedup_vs_golden_cpu = 0;
  double simulated_s = 0, stepping_s = 0, setup_s = 0, finish_s = 0;
  double steps_per_s() const { return step_latency_s > 0 ? 1.0 / step_latency_s : 0.0; }
  // Seconds of the object's time per second of the modelled accelerator's.
  double realtime_factor(double dt_s) const {
    return step_latency_s > 0 ? dt_s / step_latency_s : 0.0;
  }
};

struct WallFigures {
  double seconds = 0;
  unsigned threads = 1;
  double steps_per_s = 0, cosim_seconds_per_step = 0;
  double setup_seconds = 0;  // outside the stepping window: elaboration, set-up, read-back
  double golden_seconds = 0, golden_seconds_per_step = 0;
  double cosim_to_golden_ratio = 0, total_to_golden_ratio = 0;
  bool golden_in_lockstep = false;
  double simulated_cycles_per_s = 0;
};

// What a co-simulation found, as figures; `report` is the same as report.json (with the
// resource estimate and the scenario document besides).
struct CosimResult {
  std::string scenario;
  std::size_t points = 0, elements = 0;
  std::int64_t steps = 0, steps_done = 0;
  double dt_s = 0;
  std::string error;  // empty when the run finished
  std::int64_t error_step = -1;
  int stopped_by = 0;  // the signal that stopped the run early (status "interrupted"), 0 for none
  bool stopped_early = false;  // by an early stop of CosimOptions (`error` says which)
  HardwareFigures hw;
  BusFigures bus;
  TimingFigures timing;
  WallFigures wall;
  std::optional<NumericsSummary> numerics;  // with the lock-step check on
  bool expect_bit_exact = false;
  std::optional<IndenterSummary> indenter;
  ResourceFigures resources;
  nlohmann::json report;
};

// Elaborates the SoC, runs the scenario's host program on it with the golden model in lock
// step, and returns its figures and report (the report also written to out_dir). SystemC
// elaborates once per process: call this once. A run that fails part way reports "status":
// "error" and keeps the outputs produced so far.
CosimResult run_cosim(const Scenario& scenario, const PlatformConfig& config,
                      const CosimOptions& options, const nlohmann::json& scenario_document);

}  // namespace rheosim::platform
