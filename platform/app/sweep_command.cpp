#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <unistd.h>

#include "platform/app/commands.hpp"
#include "platform/app/executable_path.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/explore/sweep_runner.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/util/progress.hpp"

namespace rheosim::app {

std::string executable_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "rheosim";
  buf[n] = '\0';
  return buf;
}

namespace {

struct SweepArgs {
  std::string sweep;
  std::string out_dir;
  int jobs = 1;
  std::string emit_jobs;
  bool retry_failed = false;
  bool quiet = false;
  std::uint64_t max_points = explore::SweepOptions::kDefaultMaxPoints;
};

int run(const SweepArgs& args) {
  explore::SweepSpec spec;
  try {
    spec = explore::read_sweep(args.sweep);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim sweep: " << args.sweep << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  if (!prepare_output_dir("sweep", args.out_dir)) return kExitBadInput;
  if (!check_output_files("sweep", {{"--emit-jobs", args.emit_jobs}})) return kExitBadInput;
  explore::SweepOptions options;
  options.max_points = args.max_points;
  // Each point is checked as its own process will check it, with its memory estimate.
  const bool run_points = spec.command == "run";
  set_memory_budget(
      make_memory_budget(run_points ? kCosimMemoryCost : kGoldenMemoryCost, std::nullopt));
  options.validate_point = [run_points](const nlohmann::json& document) {
    const ScenarioInputs in = check_scenario_document(document);
    if (run_points) check_run_inputs(in);
  };
  options.out_dir = args.out_dir;
  options.jobs = args.jobs;
  options.retry_failed = args.retry_failed;
  options.progress = !args.quiet && ProgressMeter::stderr_is_terminal();
  options.executable = executable_path();
  if (!args.emit_jobs.empty()) options.emit_jobs = args.emit_jobs;
  explore::SweepSummary summary;
  try {
    summary = explore::run_sweep(spec, options);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim sweep: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "rheosim sweep: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  const std::size_t pending = summary.points - summary.already_done;
  if (options.emit_jobs) {
    if (!args.quiet)
      std::printf(
          "rheosim sweep: %zu points, %zu already done; %zu commands in %s\n"
          "  run them (e.g. parallel < %s), then run this sweep again to collect results.csv and "
          "the plots\n",
          summary.points, summary.already_done, pending, args.emit_jobs.c_str(),
          args.emit_jobs.c_str());
    return kExitOk;
  }
  if (!args.quiet) {
    std::printf("rheosim sweep: %zu points: %zu already done, %zu run, %zu failed\n",
                summary.points, summary.already_done, summary.ran, summary.failed);
    std::printf("  results in %s/results.csv\n", args.out_dir.c_str());
    for (const std::string& p : summary.plots)
      if (p.size() > 4 && p.compare(p.size() - 4, 4, ".png") == 0)
        std::printf("  plot %s (and .svg)\n", p.c_str());
  }
  for (const std::string& failure : summary.plot_failures)
    std::cerr << "rheosim sweep: " << failure << "\n";
  if (summary.failed > 0) {
    std::cerr << "rheosim sweep: " << summary.failed
              << " point(s) failed; their errors are in results.csv (run again with --retry-failed "
                 "to retry)\n";
    return kExitRunFailed;
  }
  return summary.plot_failures.empty() ? kExitOk : kExitRunFailed;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a design-space sweep, one process per point");
  cmd->add_option("sweep", args->sweep, "Sweep file (JSON)")->required();
  cmd->add_option("--out", args->out_dir, "Directory for points, results.csv and plots")
      ->required();
  cmd->add_option("-j,--jobs", args->jobs, "Points run at once")->check(CLI::Range(1, 1024));
  cmd->add_option("--emit-jobs", args->emit_jobs,
                  "Write one command per pending point to this file instead of running them");
  cmd->add_flag("--retry-failed", args->retry_failed,
                "Run points that failed or stopped before again");
  cmd->add_option("--max-points", args->max_points,
                  "Refuse sweeps of more points than this (default 10000)")
      ->check(positive_number());
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
