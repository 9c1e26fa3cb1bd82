#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/cosim.hpp"
#include "platform/resource_report.hpp"
#include "platform/soc.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/util/progress.hpp"
#include "sw/util/thread_pool.hpp"

namespace rheosim::app {

namespace {

struct RunArgs {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string out_dir;
  std::string vcd;
  bool quiet = false;
  bool print_hierarchy = false;
  bool ranges = false;
  unsigned threads = 0;  // 0: all hardware threads
  std::optional<double> max_memory_mb;
};

double num(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : 0.0;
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

void print_report(const nlohmann::json& r, const std::string& out_dir, const std::string& vcd) {
  const auto& lat = r["lattice"];
  const auto& acc = r["accelerator"];
  const auto& hw = r["hw"];
  const auto& ph = hw["cycles_by_phase"];
  const auto& t = r["timing"];
  const auto& bus = r["bus"];
  const auto& n = r["numerics"];
  const auto& w = r["wall"];
  std::printf("rheosim run: %s (%d points, %d elements), %s, %lld of %lld steps\n",
              r["scenario"].get<std::string>().c_str(), lat["nodes"].get<int>(),
              lat["elements"].get<int>(), r["partition"].get<std::string>().c_str(),
              r["steps_done"].get<long long>(), r["steps"].get<long long>());
  print_object(r["object"]);
  std::printf(
      "  accelerator: %s fabric, %s order, %u units, D=%u II=%u A=%u, %u banks, %s, %.0f MHz\n",
      acc["fabric"].get<std::string>().c_str(), acc["order"].get<std::string>().c_str(),
      acc["element_units"].get<unsigned>(), acc["pipeline_depth_cycles"].get<unsigned>(),
      acc["initiation_interval"].get<unsigned>(), acc["adder_latency_cycles"].get<unsigned>(),
      acc["banks"].get<unsigned>(), acc["number_format"].get<std::string>().c_str(),
      num(acc["clock_hz"]) / 1e6);
  std::printf(
      "  cycles per step %.0f = dma_in %.0f + elements %.0f + accumulate %.0f + node_update %.0f"
      " + dma_out %.0f + host %.0f\n",
      num(hw["cycles_per_step"]), num(ph["dma_in"]), num(ph["elements"]), num(ph["accumulate"]),
      num(ph["node_update"]), num(ph["dma_out"]), num(ph["host"]));
  const auto& stalls = hw["stall_cycles"];
  std::printf(
      "  element units: utilisation %.3f; stall cycles per step: RAW %.0f, bank %.0f, port %.0f, "
      "bus %.0f",
      num(hw["element_unit_utilization"]), num(stalls["raw_hazard"]), num(stalls["bank_conflict"]),
      num(stalls["memory_port"]), num(stalls["bus"]));
  // Only a finite result FIFO (structural model) holds the units back.
  if (num(stalls["backpressure"]) > 0)
    std::printf(", backpressure %.0f", num(stalls["backpressure"]));
  std::printf("\n");
  std::printf("  bus: %.0f bytes per step, utilisation %.3f\n", num(bus["bytes_per_step"]),
              num(bus["utilization"]));
  std::printf(
      "  step latency %.3g s (%.0f steps/s, %.2fx real time); max haptic rate %.0f Hz; 1 kHz %s;"
      " %.1fx the golden model on this CPU\n",
      num(t["step_latency_s"]), num(t["steps_per_s"]), num(t["realtime_factor"]),
      num(t["max_haptic_rate_hz"]), t["meets_1khz"].get<bool>() ? "met" : "NOT met",
      num(t["speedup_vs_golden_cpu"]));
  if (n["checks"].get<long long>() > 0) {
    const bool exact = n["bit_exact"].get<bool>(), expected = n["expect_bit_exact"].get<bool>();
    const char* verdict = exact ? "bit-exact"
                          : expected
                              ? "NOT bit-exact although the golden summation order is used"
                              : "not bit-exact, as expected (another summation order or format)";
    std::printf(
        "  numerics: %lld checks against the golden model, %s; max position error %.3g m, max"
        " relative force error %.3g\n",
        n["checks"].get<long long>(), verdict, num(n["max_abs_position_error_m"]),
        num(n["max_rel_force_error"]));
    if (n.contains("tolerance"))
      std::printf("  tolerance: %s: %s\n", n["tolerance"].value("basis", "").c_str(),
                  n["within_tolerance"] == false ? "OUT OF TOLERANCE" : "within");
  } else {
    std::printf("  numerics: lock-step check off\n");
  }
  if (r.contains("indenter")) {
    const auto& ind = r["indenter"];
    std::printf("  indenter: max displacement %.4g mm, return %.4g mm, residual %.4g mm\n",
                1e3 * num(ind["max_displacement_m"]), 1e3 * num(ind["return_displacement_m"]),
                1e3 * num(ind["residual_displacement_m"]));
  }
  const auto& res = r["resources"];
  const auto& fit = res["fit"];
  std::printf(
      "  resources: %.0f DSP, %.0fk LUT, %.0fk FF, %.1f Mb block RAM; on %s: %s (%s at %.0f%%)\n",
      num(res["dsp"]), num(res["lut"]) / 1e3, num(res["ff"]) / 1e3,
      num(res["block_ram_bits"]) / 1e6, fit["device"].get<std::string>().c_str(),
      fit["fits"].get<bool>() ? "fits" : "does NOT fit", fit["limiting"].get<std::string>().c_str(),
      100.0 * num(fit["worst_utilization"]));
  std::printf("  wall %.2f s (%.0f steps/s); co-simulation %.2fx the golden model per step\n",
              num(w["seconds"]), num(w["steps_per_s"]), num(w["cosim_to_golden_ratio"]));
  if (!out_dir.empty()) std::printf("  outputs in %s\n", out_dir.c_str());
  if (!vcd.empty()) std::printf("  trace in %s\n", vcd.c_str());
}

// The trace is written at the end of the run (analytic model) or as it goes (structural):
// a file that cannot be created is refused before anything runs, as an --out.
bool trace_file_writable(const std::string& path) {
  const std::string probe = path + ".write-check-" + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    std::cerr << "rheosim run: --vcd '" << summarize_text(path, 4096)
              << "': cannot create a file there: " << std::strerror(errno) << "\n";
    return false;
  }
  ::close(fd);
  ::unlink(probe.c_str());
  return true;
}

int run(const RunArgs& args) {
  set_memory_budget(make_memory_budget(kCosimMemoryCost, args.max_memory_mb));
  std::optional<ScenarioInputs> in = read_scenario_inputs("run", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  if (!args.out_dir.empty() && !prepare_output_dir("run", args.out_dir)) return kExitBadInput;
  if (!args.vcd.empty() && !trace_file_writable(args.vcd)) return kExitBadInput;
  const Scenario& scenario = in->scenario;
  const platform::PlatformConfig& config = in->config;
  const nlohmann::json& document = in->document;
  try {
    check_run_inputs(*in);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim run: " << args.scenario << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  if (args.print_hierarchy) {
    try {
      std::fputs(platform::object_hierarchy(config).c_str(), stdout);
    } catch (const std::exception& e) {
      std::cerr << "rheosim run: " << args.scenario << ": " << e.what() << "\n";
      return kExitBadInput;
    }
    return kExitOk;
  }
  platform::CosimOptions options;
  if (!args.out_dir.empty()) options.out_dir = args.out_dir;
  if (!args.vcd.empty()) options.vcd_path = args.vcd;
  options.progress = !args.quiet && ProgressMeter::stderr_is_terminal();
  options.threads = args.threads ? args.threads : ThreadPool::hardware_threads();
  options.ranges = args.ranges;
  nlohmann::json report;
  try {
    report = platform::run_cosim(scenario, config, options, document);
  } catch (const std::exception& e) {
    std::cerr << "rheosim run: " << e.what() << "\n";
    return kExitRunFailed;
  }
  if (!args.quiet) print_report(report, args.out_dir, args.vcd);
  if (report["status"] != "ok") {
    std::cerr << "rheosim run: run stopped: " << report["error"].get<std::string>() << "\n";
    return kExitRunFailed;
  }
  if (report["numerics"]["within_tolerance"] == false) {
    std::cerr << "rheosim run: numerics out of tolerance: "
              << report["numerics"].value("tolerance_failure", std::string()) << "\n";
    return kExitOutOfTolerance;
  }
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
                  "Write a waveform trace (GTKWave) of the first haptic periods");
  add_memory_option(cmd, args->max_memory_mb);
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->add_flag("--print-hierarchy", args->print_hierarchy,
                "Print the SystemC object tree (name, then kind) and exit without simulating");
  cmd->add_flag("--ranges", args->ranges,
                "Record the largest magnitude per fixed-point signal class in report.json "
                "(numerics.ranges; re-evaluates every element after every step)");
  cmd->add_option("--threads", args->threads,
                  "Threads of the golden model and the datapath (default: all hardware threads)")
      ->check(CLI::Range(1u, 1024u));
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
