#include "platform/cosim.hpp"

#include <fnmatch.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

#include "hw/structural/issue_stage.hpp"
#include "platform/explore/process_pool.hpp"
#include "platform/lockstep_checker.hpp"
#include "platform/numerics_limits.hpp"
#include "platform/numerics_ranges.hpp"
#include "platform/raw_state_files.hpp"
#include "platform/resource_report.hpp"
#include "platform/soc.hpp"
#include "platform/transaction_trace.hpp"
#include "platform/vcd_writer.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/io/output_file.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/io/text_output.hpp"
#include "sw/util/interrupt.hpp"
#include "sw/util/progress.hpp"
#include "sw/util/version.hpp"
#include "tlm/log.hpp"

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
  d.stream_in -= then.stream_in;
  d.stream_out -= then.stream_out;
  d.stream_bytes_in -= then.stream_bytes_in;
  d.stream_bytes_out -= then.stream_bytes_out;
  d.elements_cycles -= then.elements_cycles;
  d.accumulate_cycles -= then.accumulate_cycles;
  d.node_update_cycles -= then.node_update_cycles;
  d.stalls -= then.stalls;
  d.stream_tail_cycles -= then.stream_tail_cycles;
  d.predicted_compute_cycles -= then.predicted_compute_cycles;
  d.predicted_stream_cycles -= then.predicted_stream_cycles;
  return d;
}

// The counters at a moment of the run.
struct Snapshot {
  bool taken = false;
  double t_s = 0.0;
  hw::AcceleratorStats accelerator;
  tlmlib::InterconnectStats bus;
  // Wall clock, and the lock-step golden model's share of it so far.
  std::chrono::steady_clock::time_point wall{};
  double golden_s = 0.0;
};

nlohmann::json accelerator_settings(const PlatformConfig& c) {
  const hw::AcceleratorConfig& a = c.accelerator;
  return {{"model", hw::to_string(a.model)},
          {"hazard_control", hw::to_string(a.hazard_control)},
          {"overlap", hw::to_string(a.overlap)},
          {"element_circuit", hw::to_string(a.element_circuit)},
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

// The SoC and everything that watches it run: the driver, the outputs, the lock-step
// checker, the range tracker, progress, VTK frames and the phase snapshots.
// The run's own folder in the temporary directory, made by mkdtemp() when first needed (so no
// one can predict or plant its files' names) and removed with its files when the run ends,
// however it ends.
class TemporaryFolder {
 public:
  TemporaryFolder() = default;
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  ~TemporaryFolder() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) {
    if (path_.empty()) {
      std::string pattern = (std::filesystem::temp_directory_path() / "rheosim-XXXXXX").string();
      if (!::mkdtemp(pattern.data()))
        throw std::runtime_error(pattern +
                                 ": cannot make a temporary folder: " + std::strerror(errno));
      path_ = pattern;
    }
    return path_ + "/" + name;
  }

 private:
  std::string path_;
};

class CosimHarness {
 public:
  CosimHarness(const Scenario& scenario, const PlatformConfig& config, const CosimOptions& options)
      : scenario_(scenario),
        config_(config),
        options_(options),
        soc_(kSocName, simulated(config, options)),
        driver_(soc_.host, DeviceMap{kAcceleratorBase, kDramBase, config.dram.size_bytes}),
        recorder_(options.out_dir, scenario),
        progress_("co-sim", scenario.time.steps(), scenario.time.dt_s, options.progress,
                  options.progress_interval_s),
        frames_every_(scenario.output.frames_every_steps) {
    check_log_modules();
    if (config.check.every_steps > 0)
      checker_.emplace(scenario, config.check.every_steps, options.threads,
                       numerics_limits(scenario, config));
    if (options.ranges) ranges_.emplace(scenario);
    // probe.csv grows in the staging folder; a haptic loop's rows are flushed as they come.
    recorder_.set_probe_flush_every(1.0 / config.host.haptic_rate_hz);
    if (options.out_dir) {
      // Written once the table is loaded (an object without elements has no order to give).
      if (!scenario.object.elements.empty()) recorder_.expect("element_order.csv");
      if (scenario.output.raw_fixed) {
        recorder_.expect("nodes_final_raw.csv");
        recorder_.expect("elements_final_raw.csv");
      }
    }
    start_trace();
    // VTK frames, as the golden model writes them: the initial state, every M steps, the end.
    // They are read from the state the host or the device holds, outside modelled time.
    if (frames_every_ > 0) {
      topology_ = make_element_table(scenario.object).elements;
      const MotionState initial = StepRules(scenario).initial_state();
      recorder_.frame(0.0, topology_, initial.x, initial.v, initial.damper_length);
    }
    observe();
  }

  // Runs the host program to its end (or the first failure): the wall time it took, and why
  // it stopped early (empty when it did not).
  std::string run() {
    std::string failure;
    try {
      sc_core::sc_start();
    } catch (const std::exception& e) {
      failure = std::string("simulation stopped: ") + e.what();
    }
    if (stop_.stopped) {
      // The host program did not return: what it did is what the device stepped.
      failure = stop_.message;
      result_.steps_done = std::max(result_.steps_done, last_step_);
    }
    if (failure.empty() && !soc_.host.finished())
      failure = "the host program did not finish: it waits for an interrupt that never came";
    if (failure.empty() && !result_.ok) failure = result_.error;
    progress_.finish(result_.steps_done);
    wall_end_ = std::chrono::steady_clock::now();
    wall_s_ = std::chrono::duration<double>(wall_end_ - wall_start_).count();
    return failure;
  }

  CosimResult report(const std::string& failure, const nlohmann::json& scenario_document);

 private:
  // output.raw_fixed: the datapath's final words beside the float64 outputs, and their
  // formats in the report.
  void write_raw_state(nlohmann::json& report) {
    const std::optional<hw::FixedRawState>& raw = raw_at_finish_;
    if (!raw) throw std::logic_error("output.raw_fixed: no fixed-point state at the run's end");
    recorder_.extra_file("nodes_final_raw.csv",
                         [&](const std::string& path) { write_nodes_raw_csv(path, *raw); });
    recorder_.extra_file("elements_final_raw.csv", [&](const std::string& path) {
      write_elements_raw_csv(path, *raw, driver_.element_order());
    });
    report["numerics"]["raw_fixed"] = {{"files", {"nodes_final_raw.csv", "elements_final_raw.csv"}},
                                       {"formats", raw_state_formats(*raw)}};
  }

  static PlatformConfig simulated(const PlatformConfig& config, const CosimOptions& options) {
    PlatformConfig c = config;
    c.accelerator.simulation_threads = std::max(1u, options.threads);
    return c;
  }

  bool waveform_wanted() const { return options_.vcd_path || options_.fst_path; }

  // A file of ours in the run's temporary folder, for a trace on its way to a device, a FIFO
  // or FST.
  std::string temporary_file(const char* extension) const {
    return temp_.file("trace-" + std::to_string(temp_serial_++) + extension);
  }

  // The trace window [trace.start_s, + trace.window_s), default ten haptic periods plus 2 ms.
  std::pair<sc_time, sc_time> trace_window() const {
    const std::int64_t period = steps_per_haptic_period(scenario_, config_.host.haptic_rate_hz);
    const double window = config_.trace.window_s > 0
                              ? config_.trace.window_s
                              : 10.0 * static_cast<double>(period) * scenario_.time.dt_s + 2e-3;
    const sc_time from(config_.trace.start_s, sc_core::SC_SEC);
    return {from, from + sc_time(window, sc_core::SC_SEC)};
  }

  // --log MODULE=LEVEL: a module the platform does not have (misspelt) would silently log
  // nothing; refused naming it, with the modules there are.
  static void check_log_modules() {
    const std::vector<std::string> unknown = tlmlib::unknown_log_modules();
    if (unknown.empty()) return;
    std::string modules;
    for (const sc_core::sc_object* top : sc_core::sc_get_top_level_objects())
      for (const sc_core::sc_object* child : top->get_child_objects())
        if (dynamic_cast<const sc_core::sc_module*>(child))
          modules += (modules.empty() ? "" : ", ") + std::string(child->name());
    throw ConfigError("--log '" + summarize_text(unknown.front()) +
                      "': no module of that name or inside it (the modules: " + modules +
                      ", and those inside them; rheosim run --print-hierarchy lists all)");
  }

  // trace.signals: a pattern that keeps no signal is a mistake the user wants to hear of.
  void check_signal_patterns(const std::vector<std::string>& declared) const {
    const std::vector<std::string>& patterns = config_.trace.signals;
    for (std::size_t i = 0; i < patterns.size(); ++i) {
      const bool matched = std::any_of(declared.begin(), declared.end(), [&](const std::string& n) {
        return ::fnmatch(patterns[i].c_str(), n.c_str(), 0) == 0;
      });
      if (matched) continue;
      std::string names;
      for (std::size_t k = 0; k < declared.size() && k < 8; ++k)
        names += (k ? ", " : "") + declared[k];
      if (declared.size() > 8) names += ", ... (" + std::to_string(declared.size()) + " signals)";
      throw ConfigError("trace.signals[" + std::to_string(i) + "]: '" +
                        summarize_text(patterns[i]) + "' matches no signal of the trace (" +
                        hw::to_string(config_.accelerator.model) + " model): " + names);
    }
  }

  void start_trace() {
    const auto [from, until] = trace_window();
    if (options_.tlm_trace_path) {
      transactions_.emplace(
          *options_.tlm_trace_path, from, until,
          std::vector<TransactionTrace::Region>{{kAcceleratorBase, kAcceleratorSize, "accelerator"},
                                                {kDramBase, config_.dram.size_bytes, "dram"}});
      soc_.host_traffic.trace_transactions(*transactions_, "host");
      soc_.dma_traffic.trace_transactions(*transactions_, "dma");
      soc_.accelerator.record_phases(from, until);
    }
    if (!waveform_wanted()) return;
    // The structural model's modules trace their own signals as they run; the analytic
    // model's trace is drawn afterwards from what it charged.
    if (config_.accelerator.model != hw::TimingModel::structural) {
      soc_.record_window(from, until);
      VcdWriter names;
      analytic_signals(names);
      check_signal_patterns(names.declared());
      return;
    }
    // SystemC writes the file itself, under a name of its choosing that TraceSchedule renames:
    // by the output rule that is the file a link names, and for a device, a FIFO or a trace
    // wanted only as FST a file of our own that is copied (or converted) at the end.
    std::string written;
    if (options_.vcd_path) {
      const OutputTarget target = resolve_output_target(*options_.vcd_path);
      if (target.mode == OutputTarget::Mode::replace) written = target.target;
    }
    if (written.empty()) written = vcd_temp_ = temporary_file(".vcd");
    soc_.trace_to(written, from, until, config_.trace.signals);
    check_signal_patterns(soc_.traced_signals());
  }

  // The analytic model's signals, declared on `vcd` by the filter of trace.signals: their
  // handles, in the order write_vcd() draws them.
  std::array<int, 7> analytic_signals(VcdWriter& vcd) const {
    vcd.keep_only(config_.trace.signals);
    return {vcd.add_signal("soc.accelerator", "busy", 1),
            vcd.add_signal("soc.accelerator", "phase", 3),
            vcd.add_signal("soc.accelerator", "units_issuing", 16),
            vcd.add_signal("soc.accelerator", "stall_cause", 2),
            vcd.add_signal("soc", "irq", 1),
            vcd.add_signal("soc.host_traffic", "transfer", 1),
            vcd.add_signal("soc.dma_traffic", "transfer", 1)};
  }

  // GTKWave's translate filter files, beside each waveform file written to a file: the names of
  // the enumerated signals' codes (the issue stage's stall cause; the analytic trace's phase;
  // the streamer's state).
  void write_translate_files(const std::string& trace) const {
    if (resolve_output_target(trace).mode != OutputTarget::Mode::replace) return;
    std::string causes;
    for (int c = 0; c <= 6; ++c)
      causes += std::to_string(c) + " " +
                hw::structural::to_string(static_cast<hw::structural::StallCause>(c)) + "\n";
    write_file_atomically(trace + ".stall_cause.txt", causes);
    if (config_.accelerator.model != hw::TimingModel::structural)
      write_file_atomically(trace + ".phase.txt",
                            "0 idle\n1 dma_in\n2 elements\n3 accumulate\n4 node_update\n"
                            "5 dma_out\n");
    else
      write_file_atomically(trace + ".streamer_state.txt", "0 idle\n1 fetching\n2 writing_back\n");
  }

  // vcd2fst (Debian's gtkwave) converts the complete VCD `vcd` into --fst's file.
  void convert_to_fst(const std::string& vcd) const {
    const std::string fst = temporary_file(".fst"), log = temporary_file(".log");
    struct Remove {
      std::vector<std::string> files;
      ~Remove() {
        for (const std::string& f : files)
          std::remove(f.c_str());
      }
    } remove{{fst, log}};
    const int code = explore::run_process({"vcd2fst", "-v", vcd, "-f", fst}, ".", log);
    if (code != 0)
      throw std::runtime_error("--fst: vcd2fst failed (exit code " + std::to_string(code) +
                               "): " + explore::log_tail(log));
    copy_to_output(fst, *options_.fst_path);
  }

  void finish_trace() {
    if (transactions_) {
      for (const hw::PhaseSpan& span : soc_.accelerator.phases()) {
        static const char* const names[] = {"dma_in",      "elements", "accumulate",
                                            "node_update", "dma_out",  "command"};
        transactions_->span(
            span.phase == hw::PhaseSpan::command ? "accelerator: commands" : "accelerator: phases",
            names[span.phase], span.start, span.end);
      }
      transactions_->finish();
    }
    if (!waveform_wanted()) return;
    if (config_.accelerator.model != hw::TimingModel::structural) {
      const std::uint64_t from_ps = static_cast<std::uint64_t>(config_.trace.start_s * 1e12 + 0.5);
      // A trace wanted as FST is drawn to a file of ours first, which vcd2fst reads.
      if (options_.fst_path) vcd_temp_ = temporary_file(".vcd");
      write_vcd(vcd_temp_.empty() ? *options_.vcd_path : vcd_temp_, from_ps);
    } else {
      soc_.finish_trace();
    }
    struct Remove {
      std::string& file;
      ~Remove() {
        if (!file.empty()) std::remove(file.c_str());
        file.clear();
      }
    } remove{vcd_temp_};
    if (options_.vcd_path) {
      if (!vcd_temp_.empty()) copy_to_output(vcd_temp_, *options_.vcd_path);
      write_translate_files(*options_.vcd_path);
    }
    if (options_.fst_path) {
      convert_to_fst(vcd_temp_.empty() ? *options_.vcd_path : vcd_temp_);
      write_translate_files(*options_.fst_path);
    }
  }

  // The analytic model's trace, drawn from what it charged: changes before the window's start
  // `from_ps` are given at it (the state the window opens with).
  void write_vcd(const std::string& path, std::uint64_t from_ps) const {
    VcdWriter vcd;
    const auto [busy, phase, issuing, stalled, irq, host_bus, dma_bus] = analytic_signals(vcd);
    const Soc& soc = soc_;
    auto ps = [from_ps](const sc_time& t) {
      return std::max(from_ps, static_cast<std::uint64_t>(t.to_seconds() * 1e12 + 0.5));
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
          const std::uint64_t t = std::max(
              from_ps, static_cast<std::uint64_t>(span.start.to_seconds() * 1e12 + 0.5) +
                           static_cast<std::uint64_t>(static_cast<double>(e.cycle) * period_ps));
          if (t > ps(span.end)) break;
          vcd.change(t, issuing, e.issued);
          vcd.change(t, stalled, e.stall);
        }
      }
    }
    for (const auto& [t, level] : soc.irq_changes())
      vcd.change(ps(t), irq, level ? 1 : 0);
    for (const auto& sp : soc.host_traffic.spans()) {
      vcd.change(ps(sp.start), host_bus, 1);
      vcd.change(ps(sp.end), host_bus, 0);
    }
    for (const auto& sp : soc.dma_traffic.spans()) {
      vcd.change(ps(sp.start), dma_bus, 1);
      vcd.change(ps(sp.end), dma_bus, 0);
    }
    vcd.write(path);
  }

  // After the lock-step check of step `steps_done`: the first early stop asked for that
  // applies ends the simulation (sc_stop: the device finishes its RUN command first).
  void check_early_stop(std::int64_t steps_done) {
    last_step_ = std::max(last_step_, steps_done);
    if (stop_.stopped) return;
    const double time_s = scenario_.time.time_of_step(steps_done);
    auto text = [](double v) {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%.6g", v);
      return std::string(buffer);
    };
    const std::string at = "stopped early at step " + std::to_string(steps_done) + " of " +
                           std::to_string(scenario_.time.steps()) + " (t = " + text(time_s) +
                           " s): ";
    if (options_.stop_beyond_position_m && checker_ &&
        !(checker_->summary().max_abs_position_error_m <= *options_.stop_beyond_position_m)) {
      stop_.reason = "position_error";
      stop_.error_m = checker_->summary().max_abs_position_error_m;
      stop_.message = at + "the largest position error against the golden model, " +
                      text(stop_.error_m) + " m, is beyond " +
                      text(*options_.stop_beyond_position_m) + " m (--stop-beyond-position-m)";
    } else if (options_.stop_at_saturation && soc_.accelerator.fixed_overflows().total() > 0) {
      stop_.reason = "saturation";
      stop_.saturations = soc_.accelerator.fixed_overflows().total();
      stop_.message = at + std::to_string(stop_.saturations) +
                      " fixed-point results saturated (--stop-at-saturation)";
    } else {
      return;
    }
    stop_.stopped = true;
    stop_.step = steps_done;
    stop_.time_s = time_s;
    // Asked for, and reported as such: not SystemC's notice on the terminal.
    sc_core::sc_report_handler::set_actions("/OSCI/SystemC", sc_core::SC_INFO,
                                            sc_core::SC_DO_NOTHING);
    sc_core::sc_stop();
  }

  void device_frame(std::int64_t steps_done, const hw::DatapathView& view) {
    const std::size_t n = scenario_.object.node_count();
    frame_state_.x.resize(n), frame_state_.v.resize(n),
        frame_state_.damper_length.resize(view.damper_length->size());
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        frame_state_.x[i][c] = (*view.x)[3 * i + c];
        frame_state_.v[i][c] = (*view.v)[3 * i + c];
      }
    const std::vector<std::uint32_t>& order = driver_.element_order();
    for (std::size_t j = 0; j < order.size(); ++j)
      frame_state_.damper_length[order[view.table_index(j)]] = (*view.damper_length)[j];
    recorder_.frame(scenario_.time.time_of_step(steps_done), topology_, frame_state_.x,
                    frame_state_.v, frame_state_.damper_length);
  }

  // The observers on the device's steps, the host's steps and the host program's phases,
  // and the host program itself.
  void observe() {
    soc_.accelerator.set_step_observer([this](std::uint64_t counter, const hw::DatapathView& view) {
      const auto steps_done = static_cast<std::int64_t>(counter);
      if (checker_) checker_->after_device_step(steps_done, view, driver_.element_order());
      check_early_stop(steps_done);
      if (ranges_) ranges_->after_device_step(steps_done, view, driver_.element_order());
      if (frames_every_ > 0 && steps_done % frames_every_ == 0) device_frame(steps_done, view);
      progress_.update(steps_done);
    });
    host_observer_ = [this](std::int64_t n, const MotionState& s, const Rates& r) {
      if (checker_) checker_->after_host_step(n, s, r);
      check_early_stop(n);
      if (ranges_) ranges_->after_host_step(n, s);
      if (frames_every_ > 0 && n % frames_every_ == 0)
        recorder_.frame(scenario_.time.time_of_step(n), topology_, s.x, s.v, s.damper_length);
      progress_.update(n);
    };
    // The figures per step cover the stepping only: set-up (tables to DRAM, LOAD) before the
    // "steps" mark and read-back after "finish" are reported apart.
    soc_.host.set_phase_observer([this](const std::string& phase) {
      Snapshot s{true,
                 sc_core::sc_time_stamp().to_seconds(),
                 soc_.accelerator.stats(),
                 soc_.bus.stats(),
                 std::chrono::steady_clock::now(),
                 checker_ ? checker_->golden_seconds() : 0.0};
      if (phase == "steps") at_steps_ = s;
      if (phase == "finish") at_finish_ = s;
      // The device's words after its last step, before the host reads them back (and, driving
      // at the end, evaluates the read-back state for the last probe, which rewrites them).
      if (phase == "finish" && scenario_.output.raw_fixed)
        raw_at_finish_ = soc_.accelerator.fixed_raw_state();
    });
    soc_.host.set_program([this](DeviceBus& bus) {
      const HostProgramConfig host{config_.partition, config_.order, config_.host.haptic_rate_hz,
                                   options_.stop_signal};
      result_ = run_host_program(scenario_, driver_, bus, host, recorder_, host_observer_);
    });
  }

  HardwareFigures hardware_figures(const hw::AcceleratorStats& st, double done_steps, double host_s,
                                   double bus_wait_s) const;

  // First: the wall time counts elaboration too.
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  const Scenario& scenario_;
  const PlatformConfig& config_;
  const CosimOptions& options_;
  // Before soc_: the trace's partial file inside it is discarded before the folder goes.
  mutable TemporaryFolder temp_;
  mutable int temp_serial_ = 0;
  Soc soc_;
  AcceleratorDriver driver_;
  RunRecorder recorder_;
  std::optional<hw::FixedRawState> raw_at_finish_;  // output.raw_fixed
  // The VCD on its way to a device, a FIFO or FST, in temp_; removed at the end.
  std::string vcd_temp_;
  std::optional<TransactionTrace> transactions_;  // --tlm-trace
  std::optional<LockstepChecker> checker_;
  std::optional<RangeTracker> ranges_;
  ProgressMeter progress_;
  std::int64_t frames_every_;
  std::vector<ElementRecord> topology_;
  MotionState frame_state_;
  HostStepObserver host_observer_;
  Snapshot at_steps_, at_finish_;
  HostRunResult result_;
  struct EarlyStop {
    bool stopped = false;
    std::string reason, message;  // reason: "position_error" or "saturation"
    std::int64_t step = -1;
    double time_s = 0, error_m = 0;
    std::uint64_t saturations = 0;
  } stop_;
  std::int64_t last_step_ = 0;  // the last step the device or the host reported
  std::chrono::steady_clock::time_point wall_end_;
  double wall_s_ = 0.0;
};

HardwareFigures CosimHarness::hardware_figures(const hw::AcceleratorStats& st, double done_steps,
                                               double host_s, double bus_wait_s) const {
  const double clock = config_.accelerator.clock_hz;
  auto per_step_cycles = [&](double s) { return s * clock / done_steps; };
  HardwareFigures f;
  // The structural model streams a table beyond local memory during the pass: its transfers
  // overlap the element phase (the waits for a chunk are the issue stage's operand_wait), and
  // only the write-back after the node update is a phase of its own.
  const bool overlapped_stream = config_.accelerator.model == hw::TimingModel::structural;
  const double stream_in_s = overlapped_stream ? seconds(st.stream_in) : 0.0;
  const double stream_out_s = overlapped_stream ? seconds(st.stream_out) : 0.0;
  f.cycles = {per_step_cycles(seconds(st.dma_in) - stream_in_s),
              static_cast<double>(st.elements_cycles) / done_steps,
              static_cast<double>(st.accumulate_cycles) / done_steps,
              static_cast<double>(st.node_update_cycles) / done_steps,
              per_step_cycles(seconds(st.dma_out) - stream_out_s) +
                  static_cast<double>(st.stream_tail_cycles) / done_steps,
              per_step_cycles(host_s)};
  auto per_step = [&](std::uint64_t n) { return static_cast<double>(n) / done_steps; };
  f.stalls.raw_hazard = per_step(st.stalls.raw_hazard);
  f.stalls.bank_conflict = per_step(st.stalls.bank_conflict);
  f.stalls.memory_port = per_step(st.stalls.memory_port);
  f.stalls.operand_wait = per_step(st.stalls.operand_wait);
  f.stalls.backpressure = per_step(st.stalls.backpressure);
  f.stalls.unit_stalled = per_step(st.stalls.unit_stalled);
  f.stalls.fifo_full = per_step(st.stalls.fifo_full);
  f.stalls.bank_raw = per_step(st.stalls.bank_raw);
  f.stalls.bank_port = per_step(st.stalls.bank_port);
  f.stalls.bus = per_step_cycles(bus_wait_s);
  f.element_stream.streamed = soc_.accelerator.element_table_streamed();
  f.element_stream.local_capacity_elements = config_.accelerator.element_capacity;
  f.element_stream.bytes_in_per_step = static_cast<double>(st.stream_bytes_in) / done_steps;
  f.element_stream.bytes_out_per_step = static_cast<double>(st.stream_bytes_out) / done_steps;
  f.element_stream.cycles_in_per_step = per_step_cycles(seconds(st.stream_in));
  f.element_stream.cycles_out_per_step = per_step_cycles(seconds(st.stream_out));
  f.force_passes_per_step = static_cast<double>(st.force_passes) / done_steps;
  f.force_pass = soc_.accelerator.step_timing();
  f.element_unit_utilization = f.force_pass.unit_utilization;
  const double cycles_per_step = f.cycles.total();
  const hw::AcceleratorConfig& a = config_.accelerator;
  const double units = static_cast<double>(
      a.fabric == hw::Fabric::spatial ? std::max<std::size_t>(1, scenario_.object.element_count())
                                      : a.element_units);
  f.element_unit_busy_fraction = cycles_per_step > 0
                                     ? f.force_passes_per_step *
                                           static_cast<double>(scenario_.object.element_count()) *
                                           a.initiation_interval / (units * cycles_per_step)
                                     : 0.0;
  return f;
}

nlohmann::json to_json(const HardwareFigures& f) {
  const PhaseCycles& c = f.cycles;
  const StallCycles& s = f.stalls;
  return {{"cycles_per_step", c.total()},
          {"compute_cycles_per_step", c.compute()},
          {"data_movement_cycles_per_step", c.movement()},
          {"bound", c.compute() >= c.movement() ? "compute" : "data movement"},
          {"cycles_by_phase",
           {{"dma_in", c.dma_in},
            {"elements", c.elements},
            {"accumulate", c.accumulate},
            {"node_update", c.node_update},
            {"dma_out", c.dma_out},
            {"host", c.host}}},
          {"element_stream",
           {{"streamed", f.element_stream.streamed},
            {"local_capacity_elements", f.element_stream.local_capacity_elements},
            {"bytes_in_per_step", f.element_stream.bytes_in_per_step},
            {"bytes_out_per_step", f.element_stream.bytes_out_per_step},
            {"cycles_in_per_step", f.element_stream.cycles_in_per_step},
            {"cycles_out_per_step", f.element_stream.cycles_out_per_step}}},
          {"force_passes_per_step", f.force_passes_per_step},
          {"element_unit_utilization", f.element_unit_utilization},
          {"element_unit_busy_fraction", f.element_unit_busy_fraction},
          {"stall_cycles",
           {{"raw_hazard", s.raw_hazard},
            {"bank_conflict", s.bank_conflict},
            {"memory_port", s.memory_port},
            {"operand_wait", s.operand_wait},
            {"backpressure", s.backpressure},
            {"unit_stalled", s.unit_stalled},
            {"fifo_full", s.fifo_full},
            {"bank_raw", s.bank_raw},
            {"bank_port", s.bank_port},
            {"bus", s.bus}}},
          {"force_pass_timing",
           {{"elements_cycles", f.force_pass.elements_cycles},
            {"accumulate_cycles", f.force_pass.accumulate_cycles},
            {"node_update_cycles", f.force_pass.node_update_cycles},
            {"issue_span_cycles", f.force_pass.issue_span_cycles},
            {"stall_cycles", f.force_pass.stalls.total()}}}};
}

nlohmann::json to_json(const BusFigures& b, const PlatformConfig& config) {
  return {{"bytes_per_step", b.bytes_per_step},
          {"utilization", b.utilization},
          {"setup_bytes", b.setup_bytes},
          {"transfers", b.transfers},
          {"host_bytes", b.host_bytes},
          {"dma_bytes", b.dma_bytes},
          {"width_bytes", config.bus.width_bytes},
          {"clock_hz", config.bus.clock_hz}};
}

nlohmann::json to_json(const TimingFigures& t, double dt, double haptic_rate_hz) {
  nlohmann::json prediction = nullptr;
  if (t.model == "structural")
    prediction = {{"model", "analytic"},
                  {"cycles_per_step", t.predicted_cycles_per_step},
                  {"error", t.prediction_error}};
  return {{"model", t.model},
          {"exact", t.exact},
          {"analytic_prediction", prediction},
          {"step_latency_s", t.step_latency_s},
          {"steps_per_s", t.steps_per_s()},
          {"realtime_factor", t.realtime_factor(dt)},
          {"accelerator_seconds_per_step", t.accelerator_seconds_per_step},
          {"host_seconds_per_exchange", t.host_seconds_per_exchange},
          {"max_haptic_rate_hz", t.max_haptic_rate_hz},
          {"haptic_rate_hz", haptic_rate_hz},
          {"meets_haptic_rate", t.meets_haptic_rate},
          {"meets_1khz", t.meets_1khz},
          {"meets_2_5khz", t.meets_2_5khz},
          {"speedup_vs_golden_cpu", t.speedup_vs_golden_cpu},
          {"simulated_s", t.simulated_s},
          {"stepping_s", t.stepping_s},
          {"setup_s", t.setup_s},
          {"finish_s", t.finish_s}};
}

nlohmann::json to_json(const WallFigures& w) {
  return {{"seconds", w.seconds},
          {"threads", w.threads},
          {"steps_per_s", w.steps_per_s},
          {"cosim_seconds_per_step", w.cosim_seconds_per_step},
          {"setup_seconds", w.setup_seconds},
          {"golden_seconds", w.golden_seconds},
          {"golden_seconds_per_step", w.golden_seconds_per_step},
          {"cosim_to_golden_ratio", w.cosim_to_golden_ratio},
          {"total_to_golden_ratio", w.total_to_golden_ratio},
          {"golden_in_lockstep", w.golden_in_lockstep},
          // Accelerator clock cycles of simulated time (the whole run, idle cycles included:
          // the structural model skips them) per wall second of co-simulation, lock-step
          // golden model excluded.
          {"simulated_cycles_per_s", w.simulated_cycles_per_s}};
}

CosimResult CosimHarness::report(const std::string& failure,
                                 const nlohmann::json& scenario_document) {
  const Scenario& scenario = scenario_;
  const PlatformConfig& config = config_;
  const double dt = scenario.time.dt_s;
  CosimResult out;
  out.scenario = scenario.name;
  out.points = scenario.object.node_count();
  out.elements = scenario.object.element_count();
  out.steps = scenario.time.steps();
  out.steps_done = result_.steps_done;
  out.dt_s = dt;
  out.error = failure;
  out.error_step = stop_.stopped ? stop_.step : result_.error_step;
  out.stopped_by = failure.empty() ? result_.stopped_by : 0;
  out.stopped_early = stop_.stopped;

  // --- timing from the modelled run, over the stepping window
  const Snapshot at_end{true,
                        sc_core::sc_time_stamp().to_seconds(),
                        soc_.accelerator.stats(),
                        soc_.bus.stats(),
                        wall_end_,
                        checker_ ? checker_->golden_seconds() : 0.0};
  const Snapshot at_finish = at_finish_.taken ? at_finish_ : at_end;  // stopped early
  const Snapshot at_start =
      at_steps_.taken ? at_steps_ : Snapshot{true, 0.0, {}, {}, wall_start_, 0.0};
  const hw::AcceleratorStats st = since(at_finish.accelerator, at_start.accelerator);
  const double clock = config.accelerator.clock_hz;
  const double done_steps = static_cast<double>(std::max<std::int64_t>(1, result_.steps_done));
  const double total_s = at_finish.t_s - at_start.t_s;
  const double busy_s = seconds(st.busy);
  const double host_s = std::max(0.0, total_s - busy_s);
  const tlmlib::InterconnectStats bus =
      at_steps_.taken ? at_finish.bus.since(at_start.bus) : at_finish.bus;
  const tlmlib::PortCounters& dma_port = bus.initiators.at(kDmaPort);
  out.hw = hardware_figures(st, done_steps, host_s, seconds(dma_port.waiting));

  // The host's per-period exchange only exists when the accelerator integrates.
  TimingFigures& t = out.timing;
  t.model = hw::to_string(config.accelerator.model);
  t.exact = config.accelerator.model == hw::TimingModel::structural ||
            (config.accelerator.hazard_control == hw::HazardControl::scoreboard &&
             !soc_.accelerator.element_table_streamed());
  if (config.accelerator.model == hw::TimingModel::structural) {
    // The analytic model's figure for the same run: its compute cycles in place of the
    // modules', and a streamed table's transfers one after the other.
    const double measured_compute =
        out.hw.cycles.elements + out.hw.cycles.accumulate + out.hw.cycles.node_update;
    const double tail = static_cast<double>(st.stream_tail_cycles) / done_steps;
    t.predicted_cycles_per_step =
        out.hw.cycles.total() - measured_compute - tail +
        static_cast<double>(st.predicted_compute_cycles + st.predicted_stream_cycles) / done_steps;
    const double measured = out.hw.cycles.total();
    t.prediction_error = measured > 0 ? (t.predicted_cycles_per_step - measured) / measured : 0.0;
  }
  t.step_latency_s = out.hw.cycles.total() / clock;
  const double exchanges = static_cast<double>(std::max<std::int64_t>(1, result_.haptic_periods));
  const bool hw_integrate = config.partition == Partition::hw_integrate;
  const double t_step = hw_integrate ? (busy_s / done_steps) : t.step_latency_s;
  t.accelerator_seconds_per_step = busy_s / done_steps;
  t.host_seconds_per_exchange = hw_integrate ? host_s / exchanges : 0.0;
  const double t_exchange = t.host_seconds_per_exchange;
  t.max_haptic_rate_hz = max_haptic_rate(dt, t_step, t_exchange);
  t.meets_haptic_rate = meets_rate(config.host.haptic_rate_hz, dt, t_step, t_exchange);
  t.meets_1khz = meets_rate(1000.0, dt, t_step, t_exchange);
  t.meets_2_5khz = meets_rate(2500.0, dt, t_step, t_exchange);
  t.simulated_s = at_end.t_s;
  t.stepping_s = total_s;
  t.setup_s = at_start.t_s;
  t.finish_s = at_end.t_s - at_finish.t_s;

  BusFigures& b = out.bus;
  double bytes = 0.0;
  for (const auto& port : bus.initiators)
    bytes += static_cast<double>(port.bytes_read + port.bytes_written);
  b.bytes_per_step = bytes / done_steps;
  b.utilization = bus.utilisation();
  for (const auto& port : at_start.bus.initiators)
    b.setup_bytes += static_cast<double>(port.bytes_read + port.bytes_written);
  b.transfers = bus.transfers;
  b.host_bytes =
      bus.initiators.at(kHostPort).bytes_read + bus.initiators.at(kHostPort).bytes_written;
  b.dma_bytes = dma_port.bytes_read + dma_port.bytes_written;

  // --- golden model speed on this machine, in this run
  WallFigures& w = out.wall;
  w.seconds = wall_s_;
  w.threads = options_.threads;
  w.golden_in_lockstep = checker_.has_value();
  w.golden_seconds = checker_ ? checker_->golden_seconds() : 0.0;
  w.golden_seconds_per_step = checker_ && checker_->golden_steps() > 0
                                  ? w.golden_seconds / static_cast<double>(checker_->golden_steps())
                                  : 0.0;
  if (!checker_) {
    const auto g0 = std::chrono::steady_clock::now();
    w.golden_seconds_per_step = measure_golden_seconds_per_step(
        scenario, std::min<std::int64_t>(out.steps, 2000), options_.threads);
    w.golden_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
  }
  const double cosim_only = wall_s_ - (checker_ ? w.golden_seconds : 0.0);
  w.steps_per_s = wall_s_ > 0 ? done_steps / wall_s_ : 0.0;
  // Per step, over the stepping window alone, as the golden model's figure is: set-up
  // (elaboration, the host's schedule, the tables, LOAD) and read-back are a fixed cost apart.
  const double stepping_wall_s =
      std::chrono::duration<double>(at_finish.wall - at_start.wall).count();
  const double stepping_golden_s = at_finish.golden_s - at_start.golden_s;
  w.setup_seconds = std::max(0.0, wall_s_ - stepping_wall_s);
  w.cosim_seconds_per_step = std::max(0.0, stepping_wall_s - stepping_golden_s) / done_steps;
  w.cosim_to_golden_ratio =
      w.golden_seconds_per_step > 0 ? w.cosim_seconds_per_step / w.golden_seconds_per_step : 0.0;
  w.total_to_golden_ratio = w.golden_seconds_per_step > 0
                                ? stepping_wall_s / done_steps / w.golden_seconds_per_step
                                : 0.0;
  w.simulated_cycles_per_s = cosim_only > 0 ? at_end.t_s * clock / cosim_only : 0.0;
  t.speedup_vs_golden_cpu =
      t.step_latency_s > 0 ? w.golden_seconds_per_step / t.step_latency_s : 0.0;

  if (checker_) out.numerics = checker_->summary();
  out.expect_bit_exact = expects_bit_exact(config);
  if (scenario.indenter) out.indenter = recorder_.indenter();

  nlohmann::json report = {
      {"tool", "rheosim run"},
      {"version", version()},
      {"source_commit", source_commit()},
      {"scenario", scenario.name},
      {"status", stop_.stopped      ? "stopped"
                 : !failure.empty() ? "error"
                 : out.stopped_by   ? "interrupted"
                                    : "ok"},
      {"lattice", lattice_summary(scenario)},
      {"object", object_summary(scenario)},
      {"steps", out.steps},
      {"steps_done", out.steps_done},
      {"partition", to_string(config.partition)},
      {"accelerator", accelerator_settings(config)},
      {"hw", to_json(out.hw)},
      {"bus", to_json(out.bus, config)},
      {"timing", to_json(out.timing, dt, config.host.haptic_rate_hz)},
      {"numerics", out.numerics ? out.numerics->to_json()
                                : nlohmann::json{{"checks", 0}, {"bit_exact", false}}},
      {"wall", to_json(out.wall)},
  };
  nlohmann::json& numerics = report["numerics"];
  if (!out.numerics) {
    numerics["max_abs_position_error_m"] = nullptr;
    numerics["max_rel_force_error"] = nullptr;
    numerics["within_tolerance"] = nullptr;  // nothing compared
  }
  numerics["format"] = number_format_summary(config.accelerator);
  numerics["overflows"] = overflow_summary(config.accelerator, soc_.accelerator.fixed_overflows());
  // The indenter's residual dent against the golden model's, where both reached the run's end.
  numerics["residual_error_m"] = nullptr;
  if (checker_ && out.indenter && checker_->golden_steps() == result_.steps_done)
    numerics["residual_error_m"] = std::abs(out.indenter->residual_displacement_m -
                                            checker_->golden_indenter_displacement_m());
  if (ranges_) numerics["ranges"] = ranges_->to_json();
  // Bit-exactness is expected exactly when the accelerator sums in the golden model's order
  // in double precision; anything else then is a regression.
  numerics["golden_order"] = golden_summation_order(config);
  numerics["summation_order"] = summation_order(config);
  numerics["expect_bit_exact"] = out.expect_bit_exact;
  if (!failure.empty()) {
    report["error"] = failure;
    report["error_step"] = out.error_step;
  }
  if (stop_.stopped) {
    report["stop"] = {{"reason", stop_.reason},
                      {"step", stop_.step},
                      {"time_s", stop_.time_s},
                      {"message", stop_.message}};
    if (stop_.reason == "position_error") {
      report["stop"]["limit_m"] = *options_.stop_beyond_position_m;
      report["stop"]["max_abs_position_error_m"] = stop_.error_m;
    } else {
      report["stop"]["saturations"] = stop_.saturations;
    }
  }
  if (out.stopped_by) report["interrupted_by"] = signal_name(out.stopped_by);
  if (out.indenter) report["indenter"] = out.indenter->to_json();
  out.resources = resource_figures(scenario, config);
  report["resources"] = out.resources.to_json();
  report["config"] = options_.config;
  report["scenario_document"] = scenario_document;
  if (failure.empty()) {
    const std::vector<ElementRecord> elements = make_element_table(scenario.object).elements;
    const MotionState& final_state = result_.final_state;
    try {
      if (frames_every_ > 0 && result_.steps_done % frames_every_ != 0)
        recorder_.frame(scenario.time.time_of_step(result_.steps_done), elements, final_state.x,
                        final_state.v, final_state.damper_length);
      recorder_.final_state(elements, final_state.x, final_state.v, final_state.damper_length);
      if (scenario.output.raw_fixed) write_raw_state(report);
    } catch (const OutputError& e) {  // a full disk: the report says which file
      out.error = e.what();
      report["status"] = "error";
      report["error"] = out.error;
    }
  }
  // The device's element order, also after a failure: its messages name table positions.
  if (!driver_.element_order().empty()) {
    try {
      recorder_.extra_file("element_order.csv", [&](const std::string& path) {
        write_element_order_csv(path, driver_.element_order());
      });
    } catch (const OutputError& e) {
      if (out.error.empty()) out.error = e.what();
      report["status"] = "error";
      report["error"] = out.error;
    }
  }
  // The traces are finished before the report is written, so a trace that could not be
  // written (vcd2fst failed, a full disk) makes the report say so.
  try {
    finish_trace();
  } catch (const std::exception& e) {
    if (out.error.empty()) out.error = e.what();
    report["status"] = "error";
    report["error"] = out.error;
  }
  recorder_.report(report);
  if (out.error.empty() && !recorder_.output_error().empty()) {  // probe.csv's last commit
    out.error = recorder_.output_error();
    report["status"] = "error";
    report["error"] = out.error;
  }
  out.report = std::move(report);
  return out;
}

}  // namespace

CosimResult run_cosim(const Scenario& scenario, const PlatformConfig& config,
                      const CosimOptions& options, const nlohmann::json& scenario_document) {
  CosimHarness harness(scenario, config, options);
  const std::string failure = harness.run();
  return harness.report(failure, scenario_document);
}

}  // namespace rheosim::platform
