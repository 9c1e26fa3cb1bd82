#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/io/output_file.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/model/force_engine.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/util/interrupt.hpp"
#include "sw/util/progress.hpp"
#include "sw/util/thread_pool.hpp"

namespace rheosim::app {

namespace {

struct GoldenArgs {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string out_dir;
  bool quiet = false;
  unsigned threads = 0;  // 0: all hardware threads
  std::optional<double> max_memory_mb;
  bool dump_config = false;
  std::string dump_config_file;
  double progress_interval_s = 5.0;
};

// The sections the golden model reads; the co-simulation's (accelerator, bus, ...) are checked
// but do nothing here, so its effective configuration leaves them out.
const std::vector<std::string>& golden_sections() {
  static const std::vector<std::string> sections = {
      "name", "description", "object.", "time.", "output.", "limits.", "loads", "fixed_nodes"};
  return sections;
}

void print_summary(const nlohmann::json& r, const std::string& out_dir) {
  const auto& lat = r["lattice"];
  std::printf("rheosim golden: %s (%d nodes, %d elements, max degree %d)\n",
              r["scenario"].get<std::string>().c_str(), lat["nodes"].get<int>(),
              lat["elements"].get<int>(), lat["max_degree"].get<int>());
  std::printf("  object: %s; point degrees %s\n", r["object"]["kind"].get<std::string>().c_str(),
              degree_histogram_text(r["object"]["degree_histogram"]).c_str());
  std::printf("  %lld of %lld steps of %g s (%s)\n", r["steps_done"].get<long long>(),
              r["steps"].get<long long>(), r["time"]["dt_s"].get<double>(),
              r["time"]["integrator"].get<std::string>().c_str());
  const auto& wall = r["wall"];
  const unsigned used = wall["threads"].get<unsigned>();
  const unsigned asked = wall["threads_requested"].get<unsigned>();
  std::string threads = std::to_string(used) + (used == 1 ? " thread" : " threads");
  if (asked != used)
    threads += " of " + std::to_string(asked) + " asked: the force pass splits over threads from " +
               std::to_string(ForceEngineOptions{}.min_parallel_elements) + " elements";
  std::printf("  wall %.3f s: %.0f steps/s, %.1f M element evaluations/s (%s, %s)\n",
              wall["seconds"].get<double>(), wall["steps_per_s"].get<double>(),
              wall["element_evaluations_per_s"].get<double>() / 1e6, threads.c_str(),
              wall["simd"].get<std::string>().c_str());
  if (r.contains("indenter")) {
    const auto& ind = r["indenter"];
    std::printf(
        "  indenter: max displacement %.4g mm, return %.4g mm, residual %.4g mm, peak reaction "
        "%.4g N\n",
        1e3 * ind["max_displacement_m"].get<double>(),
        1e3 * ind["return_displacement_m"].get<double>(),
        1e3 * ind["residual_displacement_m"].get<double>(),
        ind["max_reaction_force_N"].get<double>());
  }
  if (r["status"] == "interrupted")
    std::printf(
        "  interrupted by %s after %lld of %lld steps: the outputs are those of that step\n",
        r["interrupted_by"].get<std::string>().c_str(), r["steps_done"].get<long long>(),
        r["steps"].get<long long>());
  if (!out_dir.empty()) std::printf("  outputs in %s\n", out_dir.c_str());
}

int run(const GoldenArgs& args) {
  set_memory_budget(make_memory_budget(kGoldenMemoryCost, args.max_memory_mb));
  std::optional<ScenarioInputs> in = read_scenario_inputs("golden", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  if (in->scenario.output.raw_fixed) {
    std::cerr << "rheosim golden: " << args.scenario
              << ": output.raw_fixed: the golden model computes in float64 and has no "
                 "fixed-point state to write; use rheosim run with accelerator.number_format = "
                 "fixed\n";
    return kExitBadInput;
  }
  const ConfigRecord effective = in->effective.only(golden_sections());
  if (args.dump_config && args.dump_config_file.empty()) {
    std::fputs(effective_config_text(effective).c_str(), stdout);
    return kExitOk;
  }
  if (!args.out_dir.empty() &&
      !prepare_output_dir("golden", args.out_dir, RunRecorder::output_files()))
    return kExitBadInput;
  if (!check_dump_config("golden", args.dump_config_file, args.scenario)) return kExitBadInput;
  const Scenario& scenario = in->scenario;
  const nlohmann::json& document = in->document;
  GoldenRunOptions options;
  if (!args.out_dir.empty()) options.out_dir = args.out_dir;
  options.progress = ProgressMeter::mode_for(args.quiet, args.progress_interval_s);
  options.progress_interval_s = args.progress_interval_s;
  options.threads = args.threads ? args.threads : ThreadPool::hardware_threads();
  options.config = effective.to_json();
  options.stop_signal = stop_signal;
  nlohmann::json report;
  try {
    if (!args.dump_config_file.empty())
      write_file_atomically(args.dump_config_file, options.config.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "rheosim golden: --dump-config: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  install_stop_handlers();
  try {
    report = run_golden(scenario, options, document);
  } catch (const std::exception& e) {  // output files that cannot be written
    std::cerr << "rheosim golden: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  if (!args.quiet) print_summary(report, args.out_dir);
  if (report["status"] == "interrupted") return interrupted_exit_code(stop_signal());
  if (report["status"] != "ok") {
    std::cerr << "rheosim golden: run stopped: " << report["error"].get<std::string>() << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

void add_golden_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GoldenArgs>();
  CLI::App* cmd = app.add_subcommand("golden", "Run the double-precision reference simulator");
  cmd->add_option("scenario", args->scenario, "Scenario file (JSON)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario value: dotted.key=value")
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", args->out_dir, "Directory for CSV, VTK and report.json outputs");
  add_memory_option(cmd, args->max_memory_mb);
  cmd->add_flag("--quiet,-q", args->quiet,
                "Print nothing but errors (without --out a quiet run leaves only its exit status)");
  cmd->add_option("--threads", args->threads,
                  "Force-pass threads (default: all hardware threads); results are identical")
      ->check(CLI::Range(1u, 1024u));
  add_dump_config_option(cmd, args->dump_config, args->dump_config_file);
  add_progress_option(cmd, args->progress_interval_s);
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
