#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/cosim.hpp"
#include "platform/numerics_limits.hpp"
#include "platform/resource_report.hpp"
#include "platform/soc.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/io/output_file.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/util/format.hpp"
#include "sw/util/interrupt.hpp"
#include "sw/util/progress.hpp"
#include "sw/util/thread_pool.hpp"
#include "tlm/log.hpp"

namespace rheosim::app {

namespace {

struct RunArgs {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string out_dir;
  std::string vcd;
  std::string fst;
  std::string tlm_trace;
  std::vector<std::string> log;
  bool dump_config = false;
  std::string dump_config_file;
  double progress_interval_s = 5.0;
  bool quiet = false;
  bool print_hierarchy = false;
  bool ranges = false;
  unsigned threads = 0;  // 0: all hardware threads
  std::optional<double> max_memory_mb;
  std::optional<double> stop_beyond_position_m;
  bool stop_at_saturation = false;
};

bool program_on_path(const char* program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t begin = 0; begin <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', begin), dirs.size());
    const std::string dir = dirs.substr(begin, end - begin);
    if (!dir.empty() && ::access((dir + "/" + program).c_str(), X_OK) == 0) return true;
    begin = end + 1;
  }
  return false;
}

// Whole numbers for `values` whose sum is their rounded sum, each within one of its value
// (largest remainders): a printed sum that adds up.
std::vector<long long> rounded_parts(const std::vector<double>& values) {
  double total = 0.0;
  std::vector<long long> parts;
  std::vector<std::pair<double, std::size_t>> remainders;
  for (std::size_t i = 0; i < values.size(); ++i) {
    total += values[i];
    parts.push_back(static_cast<long long>(std::floor(values[i])));
    remainders.emplace_back(values[i] - std::floor(values[i]), i);
  }
  long long short_by = std::llround(total);
  for (long long p : parts)
    short_by -= p;
  std::sort(remainders.begin(), remainders.end(), std::greater<>());
  for (std::size_t k = 0; k < remainders.size() && short_by > 0; ++k, --short_by)
    ++parts[remainders[k].second];
  return parts;
}

// The object's kind and point degrees (degree: points), and a mesh's cells.
void print_object(const nlohmann::json& o) {
  if (!o.is_object()) return;
  std::printf("  object: %s; point degrees %s\n", o.value("kind", "?").c_str(),
              degree_histogram_text(o["degree_histogram"]).c_str());
  if (o.contains("mesh")) {
    const auto& m = o["mesh"];
    std::printf("  mesh: %s, %llu tetrahedra, %llu hexahedra, %.4g m^3, %.4g kg\n",
                m["file"].get<std::string>().c_str(), m["tetrahedra"].get<unsigned long long>(),
                m["hexahedra"].get<unsigned long long>(), m["volume_m3"].get<double>(),
                m["mass_kg"].get<double>());
  }
}

void print_report(const platform::CosimResult& r, const platform::PlatformConfig& config,
                  const std::string& out_dir, const std::string& vcd) {
  const hw::AcceleratorConfig& acc = config.accelerator;
  std::printf("rheosim run: %s (%zu points, %zu elements), %s, %lld of %lld steps\n",
              r.scenario.c_str(), r.points, r.elements, to_string(config.partition),
              static_cast<long long>(r.steps_done), static_cast<long long>(r.steps));
  print_object(r.report["object"]);
  std::printf(
      "  accelerator: %s fabric, %s order, %u units, D=%u II=%u A=%u, %u banks, %s, %.0f MHz\n",
      hw::to_string(acc.fabric), config.order == ElementOrder::colored ? "colored" : "input",
      acc.element_units, acc.pipeline_depth_cycles, acc.initiation_interval,
      acc.adder_latency_cycles, acc.banks, hw::to_string(acc.number_format), acc.clock_hz / 1e6);
  const platform::PhaseCycles& ph = r.hw.cycles;
  const bool elastic =
      acc.fabric == hw::Fabric::banked && acc.hazard_control == hw::HazardControl::elastic;
  // Whole cycles that add up to the rounded total (the phases are means over the steps).
  const std::vector<long long> parts =
      rounded_parts({ph.dma_in, ph.elements, ph.accumulate, ph.node_update, ph.dma_out, ph.host});
  std::printf(
      "  cycles per step %lld = dma_in %lld + elements %lld + accumulate %lld + node_update %lld"
      " + dma_out %lld + host %lld (%s model%s, %s control, overlap %s)\n",
      parts[0] + parts[1] + parts[2] + parts[3] + parts[4] + parts[5], parts[0], parts[1], parts[2],
      parts[3], parts[4], parts[5], hw::to_string(acc.model),
      r.timing.exact ? "" : ", a prediction", hw::to_string(acc.hazard_control),
      hw::to_string(acc.overlap));
  if (acc.model == hw::TimingModel::structural)
    std::printf("  the analytic model predicts %.0f cycles per step (%+.1f %%)\n",
                r.timing.predicted_cycles_per_step, 100.0 * r.timing.prediction_error);
  const platform::StallCycles& stalls = r.hw.stalls;
  std::printf("  element units: utilisation %.3f; stalls per step: ",
              r.hw.element_unit_utilization);
  if (elastic) {
    std::printf(
        "issue waited %.0f cycles (units stalled %.0f, port %.0f, operands %.0f); units frozen "
        "%.0f unit-cycles (FIFO full); banks refused %.0f updates (RAW) and %.0f (port); bus %.0f",
        stalls.unit_stalled + stalls.memory_port + stalls.operand_wait, stalls.unit_stalled,
        stalls.memory_port, stalls.operand_wait, stalls.fifo_full, stalls.bank_raw,
        stalls.bank_port, stalls.bus);
  } else {
    std::printf("RAW %.0f, bank %.0f, port %.0f, bus %.0f", stalls.raw_hazard, stalls.bank_conflict,
                stalls.memory_port, stalls.bus);
    if (stalls.operand_wait > 0) std::printf(", operands %.0f", stalls.operand_wait);
    // Only a finite result FIFO (structural model) holds the units back.
    if (stalls.backpressure > 0) std::printf(", backpressure %.0f", stalls.backpressure);
  }
  std::printf("\n");
  std::printf("  bus: %.0f bytes per step, utilisation %.3f\n", r.bus.bytes_per_step,
              r.bus.utilization);
  const platform::ElementStreamFigures& es = r.hw.element_stream;
  if (es.streamed)
    std::printf(
        "  element table streamed from DRAM (%zu elements, local memory %llu): %.0f bytes in"
        " + %.0f out per step, %.0f + %.0f cycles of the DMA phases\n",
        r.elements, static_cast<unsigned long long>(es.local_capacity_elements),
        es.bytes_in_per_step, es.bytes_out_per_step, es.cycles_in_per_step, es.cycles_out_per_step);
  const platform::TimingFigures& t = r.timing;
  std::printf(
      "  step latency %.3g s (%.0f steps/s, %.2fx real time); max haptic rate %.0f Hz; 1 kHz %s;"
      " %.1fx the golden model on this CPU\n",
      t.step_latency_s, t.steps_per_s(), t.realtime_factor(r.dt_s), t.max_haptic_rate_hz,
      t.meets_1khz ? "met" : "NOT met", t.speedup_vs_golden_cpu);
  if (r.numerics && r.numerics->checks > 0) {
    const platform::NumericsSummary& n = *r.numerics;
    const char* verdict = n.bit_exact ? "bit-exact"
                          : r.expect_bit_exact
                              ? "NOT bit-exact although the golden summation order is used"
                              : "not bit-exact, as expected (another summation order or format)";
    std::printf(
        "  numerics: %lld checks against the golden model, %s; max position error %.3g m, max"
        " relative force error %.3g\n",
        static_cast<long long>(n.checks), verdict, n.max_abs_position_error_m,
        n.max_rel_force_error);
    std::printf("  tolerance: %s: %s\n", n.limits.basis.c_str(),
                n.within_tolerance ? "within" : "OUT OF TOLERANCE");
  } else {
    std::printf("  numerics: lock-step check off\n");
  }
  if (r.indenter)
    std::printf("  indenter: max displacement %.4g mm, return %.4g mm, residual %.4g mm\n",
                1e3 * r.indenter->max_displacement_m, 1e3 * r.indenter->return_displacement_m,
                1e3 * r.indenter->residual_displacement_m);
  const hw::Resources& res = r.resources.estimate.total;
  const hw::DeviceFit& fit = r.resources.fit;
  std::printf(
      "  resources: %.0f DSP, %.0fk LUT, %.0fk FF, %.1f Mb block RAM; on %s: %s (%s at %.0f%%)\n",
      res.dsp, res.lut / 1e3, res.ff / 1e3, res.block_ram_bits / 1e6, fit.device.c_str(),
      fit.fits ? "fits" : "does NOT fit", fit.limiting.c_str(), 100.0 * fit.worst);
  std::printf("  wall %.2f s (%.0f steps/s); co-simulation %.2fx the golden model per step\n",
              r.wall.seconds, r.wall.steps_per_s, r.wall.cosim_to_golden_ratio);
  if (r.stopped_by)
    std::printf(
        "  interrupted by %s after %lld of %lld steps: the outputs are those of that step\n",
        signal_name(r.stopped_by), static_cast<long long>(r.steps_done),
        static_cast<long long>(r.steps));
  if (!out_dir.empty()) std::printf("  outputs in %s\n", out_dir.c_str());
  if (!vcd.empty()) std::printf("  trace in %s\n", vcd.c_str());
}

int run(const RunArgs& args) {
  set_memory_budget(make_memory_budget(kCosimMemoryCost, args.max_memory_mb));
  std::optional<ScenarioInputs> in = read_scenario_inputs("run", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  // Every output is checked before anything runs: the trace is written at the end of the run
  // (analytic model) or as it goes (structural).
  const Scenario& scenario = in->scenario;
  const platform::PlatformConfig& config = in->config;
  const nlohmann::json& document = in->document;
  try {
    check_run_inputs(*in);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim run: " << args.scenario << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  // The tolerances the lock-step check will hold the run to, where the scenario leaves them to
  // the number format.
  ConfigRecord effective = in->effective;
  const platform::NumericsLimits limits = platform::numerics_limits(scenario, config);
  effective.set_derived("check.tolerance_m", limits.position_m);
  effective.set_derived("check.force_rel_tolerance", limits.force_rel);
  if (args.dump_config && args.dump_config_file.empty()) {
    std::fputs(effective_config_text(effective).c_str(), stdout);
    return kExitOk;
  }
  // Every output is checked before anything runs: the trace is written at the end of the run
  // (analytic model) or as it goes (structural).
  if (!args.out_dir.empty() &&
      !prepare_output_dir("run", args.out_dir, RunRecorder::output_files()))
    return kExitBadInput;
  if (!check_output_files(
          "run", {{"--vcd", args.vcd}, {"--fst", args.fst}, {"--tlm-trace", args.tlm_trace}}))
    return kExitBadInput;
  if (!check_dump_config("run", args.dump_config_file, args.scenario)) return kExitBadInput;
  if (!check_distinct_outputs("run",
                              {{"--vcd", args.vcd},
                               {"--fst", args.fst},
                               {"--tlm-trace", args.tlm_trace},
                               {"--dump-config", args.dump_config_file}},
                              args.scenario))
    return kExitBadInput;
  if (!args.fst.empty() && !program_on_path("vcd2fst")) {
    std::cerr << "rheosim run: --fst '" << summarize_text(args.fst, 4096)
              << "': vcd2fst, which converts the trace, is not installed (Debian package "
                 "gtkwave; scripts/setup.sh installs it)\n";
    return kExitBadInput;
  }
  tlmlib::LogSettings log;
  try {
    log = tlmlib::parse_log_settings(args.log);
  } catch (const std::invalid_argument& e) {
    std::cerr << "rheosim run: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (args.quiet && args.log.empty()) log.level = tlmlib::LogLevel::error;
  tlmlib::install_log_handler(log);
  if (args.print_hierarchy) {
    try {
      std::fputs(platform::object_hierarchy(config, &effective).c_str(), stdout);
    } catch (const std::exception& e) {
      std::cerr << "rheosim run: " << args.scenario << ": " << error_text(e) << "\n";
      return kExitBadInput;
    }
    return kExitOk;
  }
  platform::CosimOptions options;
  if (!args.out_dir.empty()) options.out_dir = args.out_dir;
  if (!args.vcd.empty()) options.vcd_path = args.vcd;
  if (!args.fst.empty()) options.fst_path = args.fst;
  if (!args.tlm_trace.empty()) options.tlm_trace_path = args.tlm_trace;
  options.progress = ProgressMeter::mode_for(args.quiet, args.progress_interval_s);
  options.progress_interval_s = args.progress_interval_s;
  options.threads = args.threads ? args.threads : ThreadPool::hardware_threads();
  options.ranges = args.ranges;
  options.config = effective.to_json();
  options.stop_signal = stop_signal;
  if (args.stop_beyond_position_m) {
    const double limit = *args.stop_beyond_position_m;
    if (!(limit > 0) || !std::isfinite(limit)) {
      std::cerr << "rheosim run: --stop-beyond-position-m: must be a finite length > 0 m, got "
                << format_double(limit) << "\n";
      return kExitBadInput;
    }
    if (config.check.every_steps == 0) {
      std::cerr << "rheosim run: --stop-beyond-position-m needs the lock-step check, but "
                   "check.every_steps is 0\n";
      return kExitBadInput;
    }
    options.stop_beyond_position_m = limit;
  }
  options.stop_at_saturation = args.stop_at_saturation;
  platform::CosimResult result;
  try {
    if (!args.dump_config_file.empty())
      write_file_atomically(args.dump_config_file, options.config.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "rheosim run: --dump-config: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  install_stop_handlers();
  try {
    result = platform::run_cosim(scenario, config, options, document);
  } catch (const ConfigError& e) {  // found at elaboration: a trace.signals pattern
    std::cerr << "rheosim run: " << args.scenario << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "rheosim run: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  if (!args.quiet) print_report(result, config, args.out_dir, args.vcd);
  if (result.stopped_early) {
    // Asked for: the numbers left the given limit (the word-length search's candidates).
    std::cerr << "rheosim run: " << result.error << "\n";
    return kExitOutOfTolerance;
  }
  if (!result.error.empty()) {
    std::cerr << "rheosim run: run stopped: " << result.error << "\n";
    return kExitRunFailed;
  }
  if (result.numerics && !result.numerics->within_tolerance) {
    std::cerr << "rheosim run: numerics out of tolerance: " << result.numerics->tolerance_failure
              << "\n";
    // The user asked the run to stop: the signal's exit code says so, the message the rest.
    if (result.stopped_by) return interrupted_exit_code(result.stopped_by);
    return kExitOutOfTolerance;
  }
  if (result.stopped_by) return interrupted_exit_code(result.stopped_by);
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Co-simulate the accelerator, host and bus against the golden model");
  cmd->add_option("scenario", args->scenario, "Scenario file (JSON)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario value: dotted.key=value")
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", args->out_dir, "Directory for CSV, VTK and report.json outputs");
  cmd->add_option("--vcd", args->vcd,
                  "Write a waveform trace (GTKWave VCD) of the trace window (trace.start_s, "
                  "trace.window_s; default the first ten haptic periods)");
  cmd->add_option("--fst", args->fst,
                  "Write the same waveform trace as FST (GTKWave's compressed format, "
                  "converted with vcd2fst)");
  cmd->add_option("--tlm-trace", args->tlm_trace,
                  "Write the bus's transactions in the trace window: CSV, or Chrome/Perfetto "
                  "trace-event JSON (with the accelerator's phases) for a FILE ending in .json");
  cmd->add_option("--log", args->log,
                  "Log level (error, warning, info, verbose, debug; default warning), or "
                  "MODULE=LEVEL for a module and those inside it (soc.accelerator.dma=debug); "
                  "repeat or separate by commas")
      ->type_name("LEVEL|MODULE=LEVEL")
      ->delimiter(',');
  add_memory_option(cmd, args->max_memory_mb);
  cmd->add_flag("--quiet,-q", args->quiet,
                "Print nothing but errors (without --out a quiet run leaves only its exit status)");
  add_dump_config_option(cmd, args->dump_config, args->dump_config_file);
  add_progress_option(cmd, args->progress_interval_s);
  cmd->add_flag("--print-hierarchy", args->print_hierarchy,
                "Print the SystemC object tree (name, then kind; under a module its parameters "
                "by module path) and exit without simulating");
  cmd->add_flag("--ranges", args->ranges,
                "Record the largest magnitude per fixed-point signal class in report.json "
                "(numerics.ranges; re-evaluates every element after every step)");
  cmd->add_option("--stop-beyond-position-m", args->stop_beyond_position_m,
                  "Stop after the first lock-step check whose largest position error is beyond "
                  "this [m] (report status \"stopped\", exit code 3)");
  cmd->add_flag("--stop-at-saturation", args->stop_at_saturation,
                "Stop after the first step in which a fixed-point result saturated (report "
                "status \"stopped\", exit code 3)");
  cmd->add_option("--threads", args->threads,
                  "Threads of the golden model and the datapath (default: all hardware threads)")
      ->check(CLI::Range(1u, 1024u));
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
