#include "platform/cosim.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "platform/lockstep_checker.hpp"
#include "platform/numerics_limits.hpp"
#include "platform/numerics_ranges.hpp"
#include "platform/resource_report.hpp"
#include "platform/soc.hpp"
#include "platform/vcd_writer.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/util/progress.hpp"

namespace rheosim::platform {

namespace {

using sc_core::sc_time;

double seconds(const sc_time& t) {
  return t.to_seconds();
}

// The highest haptic rate f at which each period's steps, n(f) = 1 / (f dt) of them at t_step
// each, plus the host's exchange t_exchange fit in the period 1 / f; and at least one step per
// period (f <= 1 / dt). 0 when the steps alone are slower than real time.
double max_haptic_rate(double dt, double t_step, double t_exchange) {
  if (!(t_step < dt)) return 0.0;
  const double limit = 1.0 / dt;
  if (t_exchange <= 0.0) return limit;
  return std::min(limit, (1.0 - t_step / dt) / t_exchange);
}

// A rate above max_haptic_rate()'s 1 / dt is never met: a period shorter than one step would
// get no new state (rounding its steps up to one would call a 200 kHz loop met at dt = 20 us).
bool meets_rate(double rate_hz, double dt, double t_step, double t_exchange) {
  if (rate_hz * dt > 1.0 + 1e-12) return false;
  const double steps = std::max(1.0, std::round(1.0 / (rate_hz * dt)));
  return steps * t_step + t_exchange <= 1.0 / rate_hz;
}

void write_vcd(const std::string& path, const Soc& soc) {
  VcdWriter vcd;
  const int busy = vcd.add_signal("accelerator", "busy", 1);
  const int phase = vcd.add_signal("accelerator", "phase", 3);
  const int issuing = vcd.add_signal("accelerator", "units_issuing", 16);
  const int stalled = vcd.add_signal("accelerator", "stall_cause", 2);
  const int irq = vcd.add_signal("accelerator", "irq", 1);
  const int host_bus = vcd.add_signal("bus", "host_transfer", 1);
  const int dma_bus = vcd.add_signal("bus", "dma_transfer", 1);
  auto ps = [](const sc_time& t) {
    return static_cast<std::uint64_t>(t.to_seconds() * 1e12 + 0.5);
  };
  bool issue_traced = false;
  for (const hw::PhaseSpan& span : soc.accelerator.phases()) {
    if (span.phase == hw::PhaseSpan::command) {
      vcd.change(ps(span.start), busy, 1);
      vcd.change(ps(span.end), busy, 0);
      continue;
    }
    // phase codes: 1 dma_in, 2 elements, 3 accumulate, 4 node_update, 5 dma_out
    vcd.change(ps(span.start), phase, static_cast<std::uint64_t>(span.phase) + 1);
    vcd.change(ps(span.end), phase, 0);
    // The issue stream, cycle by cycle, for the first force pass in the trace.
    if (span.phase == hw::PhaseSpan::elements && !issue_traced) {
      issue_traced = true;
      const double period_ps = soc.accelerator.clock_period().to_seconds() * 1e12;
      for (const hw::IssueTraceEvent& e : soc.accelerator.issue_trace()) {
        const std::uint64_t t =
            ps(span.start) + static_cast<std::uint64_t>(static_cast<double>(e.cycle) * period_ps);
        if (t > ps(span.end)) break;
        vcd.change(t, issuing, e.issued);
        vcd.change(t, stalled, e.stall);
      }
    }
  }
  for (const auto& [t, level] : soc.irq_changes())
    vcd.change(ps(t), irq, level ? 1 : 0);
  for (const auto& s : soc.host_traffic.spans()) {
    vcd.change(ps(s.start), host_bus, 1);
    vcd.change(ps(s.end), host_bus, 0);
  }
  for (const auto& s : soc.dma_traffic.spans()) {
    vcd.change(ps(s.start), dma_bus, 1);
    vcd.change(ps(s.end), dma_bus, 0);
  }
  vcd.write(path);
}

// What the accelerator did between two snapshots of its counters.
hw::AcceleratorStats since(const hw::AcceleratorStats& now, const hw::AcceleratorStats& then) {
  hw::AcceleratorStats d = now;
  d.commands -= then.commands;
  d.steps -= then.steps;
  d.force_passes -= then.force_passes;
  d.busy -= then.busy;
  d.dma_in -= then.dma_in;
  d.dma_out -= then.dma_out;
  d.dma_bytes_in -= then.dma_bytes_in;
  d.dma_bytes_out -= then.dma_bytes_out;
  d.elements_cycles -= then.elements_cycles;
  d.accumulate_cycles -= then.accumulate_cycles;
  d.node_update_cycles -= then.node_update_cycles;
  d.stalls.memory_port -= then.stalls.memory_port;
  d.stalls.raw_hazard -= then.stalls.raw_hazard;
  d.stalls.bank_conflict -= then.stalls.bank_conflict;
  d.stalls.operand_wait -= then.stalls.operand_wait;
  d.stalls.backpressure -= then.stalls.backpressure;
  return d;
}

// The counters at a moment of the run.
struct Snapshot {
  bool taken = false;
  double t_s = 0.0;
  hw::AcceleratorStats accelerator;
  tlmlib::InterconnectStats bus;
};

nlohmann::json accelerator_settings(const PlatformConfig& c) {
  const hw::AcceleratorConfig& a = c.accelerator;
  return {{"model", hw::to_string(a.model)},
          {"overlap", hw::to_string(a.overlap)},
          {"fabric", hw::to_string(a.fabric)},
          {"order", c.order == ElementOrder::colored ? "colored" : "input"},
          {"adder_tree", hw::to_string(a.adder_tree)},
          {"element_units", a.element_units},
          {"pipeline_depth_cycles", a.pipeline_depth_cycles},
          {"initiation_interval", a.initiation_interval},
          {"adder_latency_cycles", a.adder_latency_cycles},
          {"banks", a.banks},
          {"result_fifo_depth", a.result_fifo_depth},
          {"node_update_lanes", a.node_update_lanes},
          {"clock_hz", a.clock_hz},
          {"number_format", hw::to_string(a.number_format)}};
}

// The number format as the numerics section states it: a name, or for fixed point the format
// of every signal class with the rounding and overflow modes.
nlohmann::json number_format_summary(const hw::AcceleratorConfig& a) {
  if (a.number_format != hw::NumberFormat::fixed) return hw::to_string(a.number_format);
  nlohmann::json formats = nlohmann::json::object();
  for (int s = 0; s < hw::kFixedSignalCount; ++s)
    formats[device::to_string(static_cast<hw::FixedSignal>(s))] =
        a.fixed_point.formats[s].to_string();
  return {{"number_format", "fixed"},
          {"formats", formats},
          {"rounding", hw::to_string(a.fixed_point.mode.rounding)},
          {"overflow", hw::to_string(a.fixed_point.mode.overflow)},
          {"total_bits", a.fixed_point.total_bits()}};
}

// Saturated fixed-point results by signal class (none can happen in a float format, whose
// overflow is a non-finite value and stops the run).
nlohmann::json overflow_summary(const hw::AcceleratorConfig& a,
                                const hw::FixedOverflowCounts& counts) {
  nlohmann::json out = {{"total", counts.total()}};
  if (a.number_format != hw::NumberFormat::fixed) return out;
  nlohmann::json by_signal = nlohmann::json::object();
  for (int s = 0; s < hw::kFixedSignalCount; ++s)
    by_signal[device::to_string(static_cast<hw::FixedSignal>(s))] = counts.by_signal[s];
  out["by_signal"] = by_signal;
  return out;
}

}  // namespace

nlohmann::json run_cosim(const Scenario& scenario, const PlatformConfig& config,
                         const CosimOptions& options, const nlohmann::json& scenario_document) {
  const auto wall_start = std::chrono::steady_clock::now();
  const std::int64_t steps = scenario.time.steps();
  const double dt = scenario.time.dt_s;
  const std::int64_t period = steps_per_haptic_period(scenario, config.host.haptic_rate_hz);

  PlatformConfig simulated = config;
  simulated.accelerator.simulation_threads = std::max(1u, options.threads);
  Soc soc("soc", simulated);
  AcceleratorDriver driver(soc.host,
                           DeviceMap{kAcceleratorBase, kDramBase, config.dram.size_bytes});
  RunRecorder recorder(options.out_dir);
  std::optional<LockstepChecker> checker;
  if (config.check.every_steps > 0)
    checker.emplace(scenario, config.check.every_steps, options.threads,
                    numerics_limits(scenario, config));
  std::optional<RangeTracker> ranges;
  if (options.ranges) ranges.emplace(scenario);
  ProgressMeter progress("co-sim", steps, options.progress);
  if (options.vcd_path) {
    const double window = config.trace.window_s > 0
                              ? config.trace.window_s
                              : 10.0 * static_cast<double>(period) * dt + 2e-3;
    // The structural model's modules trace their own signals as they run; the analytic
    // model's trace is drawn afterwards from what it charged.
    if (config.accelerator.model == hw::TimingModel::structural)
      soc.trace_to(*options.vcd_path, sc_time(window, sc_core::SC_SEC));
    else
      soc.record_until(sc_time(window, sc_core::SC_SEC));
  }

  // VTK frames, as the golden model writes them: the initial state, every M steps, the end.
  // They are read from the state the host or the device holds, outside modelled time.
  const std::int64_t frames_every = scenario.output.frames_every_steps;
  const std::vector<ElementRecord> topology = frames_every > 0
                                                  ? make_element_table(scenario.object).elements
                                                  : std::vector<ElementRecord>{};
  if (frames_every > 0) {
    const MotionState initial = StepRules(scenario).initial_state();
    recorder.frame(0.0, topology, initial.x, initial.v, initial.damper_length);
  }
  MotionState frame_state;
  auto device_frame = [&](std::int64_t steps_done, const hw::DatapathView& view) {
    const std::size_t n = scenario.object.node_count();
    frame_state.x.resize(n), frame_state.v.resize(n),
        frame_state.damper_length.resize(view.damper_length->size());
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        frame_state.x[i][c] = (*view.x)[3 * i + c];
        frame_state.v[i][c] = (*view.v)[3 * i + c];
      }
    const std::vector<std::uint32_t>& order = driver.element_order();
    for (std::size_t pos = 0; pos < order.size(); ++pos)
      frame_state.damper_length[order[pos]] = (*view.damper_length)[pos];
    recorder.frame(scenario.time.time_of_step(steps_done), topology, frame_state.x, frame_state.v,
                   frame_state.damper_length);
  };

  soc.accelerator.set_step_observer([&](std::uint64_t counter, const hw::DatapathView& view) {
    const auto steps_done = static_cast<std::int64_t>(counter);
    if (checker) checker->after_device_step(steps_done, view, driver.element_order());
    if (ranges) ranges->after_device_step(steps_done, view, driver.element_order());
    if (frames_every > 0 && steps_done % frames_every == 0) device_frame(steps_done, view);
    progress.update(steps_done);
  });
  const HostStepObserver host_observer = [&](std::int64_t n, const MotionState& s, const Rates& r) {
    if (checker) checker->after_host_step(n, s, r);
    if (ranges) ranges->after_host_step(n, s);
    if (frames_every > 0 && n % frames_every == 0)
      recorder.frame(scenario.time.time_of_step(n), topology, s.x, s.v, s.damper_length);
    progress.update(n);
  };
  const HostProgramConfig host_config{config.partition, config.order, config.host.haptic_rate_hz};
  // The figures per step cover the stepping only: set-up (tables to DRAM, LOAD) before the
  // "steps" mark and read-back after "finish" are reported apart.
  Snapshot at_steps, at_finish;
  soc.host.set_phase_observer([&](const std::string& phase) {
    Snapshot s{true, sc_core::sc_time_stamp().to_seconds(), soc.accelerator.stats(),
               soc.bus.stats()};
    if (phase == "steps") at_steps = s;
    if (phase == "finish") at_finish = s;
  });
  HostRunResult result;
  soc.host.set_program([&](DeviceBus& bus) {
    result = run_host_program(scenario, driver, bus, host_config, recorder, host_observer);
  });

  std::string failure;
  try {
    sc_core::sc_start();
  } catch (const std::exception& e) {
    failure = std::string("simulation stopped: ") + e.what();
  }
  if (failure.empty() && !soc.host.finished())
    failure = "the host program did not finish: it waits for an interrupt that never came";
  if (failure.empty() && !result.ok) failure = result.error;
  progress.finish(result.steps_done);
  const double cosim_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // --- timing from the modelled run, over the stepping window
  const Snapshot at_end{true, sc_core::sc_time_stamp().to_seconds(), soc.accelerator.stats(),
                        soc.bus.stats()};
  if (!at_finish.taken) at_finish = at_end;  // the run stopped early
  const Snapshot at_start = at_steps.taken ? at_steps : Snapshot{true, 0.0, {}, {}};
  const hw::AcceleratorStats st = since(at_finish.accelerator, at_start.accelerator);
  const hw::StepTiming& timing = soc.accelerator.step_timing();
  const double clock = config.accelerator.clock_hz;
  const double done_steps = static_cast<double>(std::max<std::int64_t>(1, result.steps_done));
  const double total_s = at_finish.t_s - at_start.t_s;
  const double busy_s = seconds(st.busy);
  const double host_s = std::max(0.0, total_s - busy_s);
  auto per_step_cycles = [&](double s) { return s * clock / done_steps; };
  const tlmlib::InterconnectStats bus =
      at_steps.taken ? at_finish.bus.since(at_start.bus) : at_finish.bus;
  const tlmlib::PortCounters& dma_port = bus.initiators.at(kDmaPort);
  const double phases[6] = {per_step_cycles(seconds(st.dma_in)),
                            static_cast<double>(st.elements_cycles) / done_steps,
                            static_cast<double>(st.accumulate_cycles) / done_steps,
                            static_cast<double>(st.node_update_cycles) / done_steps,
                            per_step_cycles(seconds(st.dma_out)),
                            per_step_cycles(host_s)};
  double cycles_per_step = 0.0;
  for (double p : phases)
    cycles_per_step += p;
  // The host's per-period exchange only exists when the accelerator integrates.
  const double step_latency = cycles_per_step / clock;
  const double exchanges = static_cast<double>(std::max<std::int64_t>(1, result.haptic_periods));
  const bool hw_integrate = config.partition == Partition::hw_integrate;
  const double t_step = hw_integrate ? (busy_s / done_steps) : step_latency;
  const double t_exchange = hw_integrate ? host_s / exchanges : 0.0;
  const double passes_per_step = static_cast<double>(st.force_passes) / done_steps;
  // Compute (element circuits, fabric, node update) against data movement (DMA and host).
  const double compute_cycles = phases[1] + phases[2] + phases[3];
  const double movement_cycles = phases[0] + phases[4] + phases[5];
  double bytes = 0.0;
  for (const auto& p : bus.initiators)
    bytes += static_cast<double>(p.bytes_read + p.bytes_written);

  // --- golden model speed on this machine, in this run
  double golden_seconds = checker ? checker->golden_seconds() : 0.0;
  double golden_per_step = checker && checker->golden_steps() > 0
                               ? golden_seconds / static_cast<double>(checker->golden_steps())
                               : 0.0;
  if (!checker) {
    const auto g0 = std::chrono::steady_clock::now();
    golden_per_step = measure_golden_seconds_per_step(scenario, std::min<std::int64_t>(steps, 2000),
                                                      options.threads);
    golden_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
  }
  const double cosim_only = cosim_wall - (checker ? golden_seconds : 0.0);

  nlohmann::json report = {
      {"tool", "rheosim run"},
      {"scenario", scenario.name},
      {"status", failure.empty() ? "ok" : "error"},
      {"lattice", lattice_summary(scenario)},
      {"object", object_summary(scenario)},
      {"steps", steps},
      {"steps_done", result.steps_done},
      {"partition", to_string(config.partition)},
      {"accelerator", accelerator_settings(config)},
      {"hw",
       {{"cycles_per_step", cycles_per_step},
        {"compute_cycles_per_step", compute_cycles},
        {"data_movement_cycles_per_step", movement_cycles},
        {"bound", compute_cycles >= movement_cycles ? "compute" : "data movement"},
        {"cycles_by_phase",
         {{"dma_in", phases[0]},
          {"elements", phases[1]},
          {"accumulate", phases[2]},
          {"node_update", phases[3]},
          {"dma_out", phases[4]},
          {"host", phases[5]}}},
        {"force_passes_per_step", passes_per_step},
        {"element_unit_utilization", timing.unit_utilization},
        {"element_unit_busy_fraction",
         cycles_per_step > 0
             ? passes_per_step * static_cast<double>(scenario.object.element_count()) *
                   config.accelerator.initiation_interval /
                   (static_cast<double>(
                        config.accelerator.fabric == hw::Fabric::spatial
                            ? std::max<std::size_t>(1, scenario.object.element_count())
                            : config.accelerator.element_units) *
                    cycles_per_step)
             : 0.0},
        {"stall_cycles",
         {{"raw_hazard", static_cast<double>(st.stalls.raw_hazard) / done_steps},
          {"bank_conflict", static_cast<double>(st.stalls.bank_conflict) / done_steps},
          {"memory_port", static_cast<double>(st.stalls.memory_port) / done_steps},
          {"operand_wait", static_cast<double>(st.stalls.operand_wait) / done_steps},
          {"backpressure", static_cast<double>(st.stalls.backpressure) / done_steps},
          {"bus", per_step_cycles(seconds(dma_port.waiting))}}},
        {"force_pass_timing",
         {{"elements_cycles", timing.elements_cycles},
          {"accumulate_cycles", timing.accumulate_cycles},
          {"node_update_cycles", timing.node_update_cycles},
          {"issue_span_cycles", timing.issue_span_cycles},
          {"stall_cycles", timing.stalls.total()}}}}},
      {"bus",
       {{"bytes_per_step", bytes / done_steps},
        {"utilization", bus.utilisation()},
        {"setup_bytes",
         [&] {
           double b = 0;
           for (const auto& port : at_start.bus.initiators)
             b += static_cast<double>(port.bytes_read + port.bytes_written);
           return b;
         }()},
        {"transfers", bus.transfers},
        {"host_bytes",
         bus.initiators.at(kHostPort).bytes_read + bus.initiators.at(kHostPort).bytes_written},
        {"dma_bytes", dma_port.bytes_read + dma_port.bytes_written},
        {"width_bytes", config.bus.width_bytes},
        {"clock_hz", config.bus.clock_hz}}},
      {"timing",
       {{"step_latency_s", step_latency},
        {"steps_per_s", step_latency > 0 ? 1.0 / step_latency : 0.0},
        {"realtime_factor", step_latency > 0 ? dt / step_latency : 0.0},
        {"accelerator_seconds_per_step", busy_s / done_steps},
        {"host_seconds_per_exchange", t_exchange},
        {"max_haptic_rate_hz", max_haptic_rate(dt, t_step, t_exchange)},
        {"haptic_rate_hz", config.host.haptic_rate_hz},
        {"meets_haptic_rate", meets_rate(config.host.haptic_rate_hz, dt, t_step, t_exchange)},
        {"meets_1khz", meets_rate(1000.0, dt, t_step, t_exchange)},
        {"meets_2_5khz", meets_rate(2500.0, dt, t_step, t_exchange)},
        {"speedup_vs_golden_cpu", step_latency > 0 ? golden_per_step / step_latency : 0.0},
        {"simulated_s", at_end.t_s},
        {"stepping_s", total_s},
        {"setup_s", at_start.t_s},
        {"finish_s", at_end.t_s - at_finish.t_s}}},
      {"numerics", checker ? checker->summary().to_json()
                           : nlohmann::json{{"checks", 0}, {"bit_exact", false}}},
      {"wall",
       {{"seconds", cosim_wall},
        {"threads", options.threads},
        {"steps_per_s", cosim_wall > 0 ? done_steps / cosim_wall : 0.0},
        {"cosim_seconds_per_step", cosim_only / done_steps},
        {"golden_seconds", golden_seconds},
        {"golden_seconds_per_step", golden_per_step},
        {"cosim_to_golden_ratio",
         golden_per_step > 0 ? cosim_only / done_steps / golden_per_step : 0.0},
        {"total_to_golden_ratio",
         golden_per_step > 0 ? cosim_wall / done_steps / golden_per_step : 0.0},
        {"golden_in_lockstep", checker.has_value()},
        // Accelerator clock cycles of simulated time (the whole run, idle cycles included:
        // the structural model skips them) per wall second of co-simulation, lock-step
        // golden model excluded.
        {"simulated_cycles_per_s", cosim_only > 0 ? at_end.t_s * clock / cosim_only : 0.0}}},
  };
  if (!checker) {
    report["numerics"]["max_abs_position_error_m"] = nullptr;
    report["numerics"]["max_rel_force_error"] = nullptr;
    report["numerics"]["within_tolerance"] = nullptr;  // nothing compared
  }
  report["numerics"]["format"] = number_format_summary(config.accelerator);
  report["numerics"]["overflows"] =
      overflow_summary(config.accelerator, soc.accelerator.fixed_overflows());
  // The indenter's residual dent against the golden model's, where both reached the run's end.
  report["numerics"]["residual_error_m"] = nullptr;
  if (checker && scenario.indenter && checker->golden_steps() == result.steps_done)
    report["numerics"]["residual_error_m"] =
        std::abs(recorder.indenter_summary()["residual_displacement_m"].get<double>() -
                 checker->golden_indenter_displacement_m());
  // Bit-exactness is expected exactly when the accelerator sums in the golden model's order
  // in double precision; anything else then is a regression.
  if (ranges) report["numerics"]["ranges"] = ranges->to_json();
  report["numerics"]["golden_order"] = golden_summation_order(config);
  report["numerics"]["expect_bit_exact"] = expects_bit_exact(config);
  if (!failure.empty()) {
    report["error"] = failure;
    report["error_step"] = result.error_step;
  }
  if (scenario.indenter) report["indenter"] = recorder.indenter_summary();
  report["resources"] = resource_report(scenario, config);
  report["scenario_document"] = scenario_document;
  if (failure.empty()) {
    const std::vector<ElementRecord> elements = make_element_table(scenario.object).elements;
    if (frames_every > 0 && result.steps_done % frames_every != 0)
      recorder.frame(scenario.time.time_of_step(result.steps_done), elements, result.final_state.x,
                     result.final_state.v, result.final_state.damper_length);
    recorder.final_state(elements, result.final_state.x, result.final_state.v,
                         result.final_state.damper_length);
  }
  recorder.report(report);
  if (options.vcd_path) {
    if (config.accelerator.model == hw::TimingModel::structural)
      soc.finish_trace();
    else
      write_vcd(*options.vcd_path, soc);
  }
  return report;
}

}  // namespace rheosim::platform
