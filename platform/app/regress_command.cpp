#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "platform/app/commands.hpp"
#include "platform/app/executable_path.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/explore/regression_suite.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/util/progress.hpp"

namespace rheosim::app {

namespace {

struct RegressArgs {
  std::string suite;
  std::string out_dir;
  std::string baseline_dir;
  bool update_baseline = false;
  std::string junit;
  int jobs = 1;
  bool quiet = false;
};

void print_table(const explore::RegressSummary& s) {
  std::size_t width = 4;
  for (const explore::CaseResult& r : s.cases)
    width = std::max(width, r.regression_case->name.size());
  std::printf("  %-*s  %-6s  %8s  %12s  %s\n", static_cast<int>(width), "case", "result",
              "wall [s]", "cycles/step", "why");
  for (const explore::CaseResult& r : s.cases) {
    const std::string cycles =
        r.figures.contains("hw.cycles_per_step")
            ? std::to_string(std::llround(r.figures["hw.cycles_per_step"].get<double>()))
            : "-";
    std::printf("  %-*s  %-6s  %8.2f  %12s  %s%s\n", static_cast<int>(width),
                r.regression_case->name.c_str(), r.passed ? "passed" : "FAILED", r.seconds,
                cycles.c_str(), r.reused ? "(earlier run) " : "", r.message.c_str());
  }
}

int run(const RegressArgs& args) {
  explore::RegressionSuite suite;
  try {
    suite = explore::read_regression_suite(args.suite);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim regress: " << args.suite << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  if (!prepare_output_dir("regress", args.out_dir)) return kExitBadInput;
  if (!check_output_files("regress", {{"--junit", args.junit}})) return kExitBadInput;
  explore::RegressOptions options;
  options.out_dir = args.out_dir;
  if (!args.baseline_dir.empty()) options.baseline_dir = args.baseline_dir;
  options.update_baseline = args.update_baseline;
  options.jobs = args.jobs;
  options.progress = !args.quiet && ProgressMeter::stderr_is_terminal();
  options.executable = executable_path();
  explore::RegressSummary summary;
  try {
    summary = explore::run_regression(suite, options);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim regress: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "rheosim regress: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  if (!args.junit.empty()) {
    try {
      write_file_atomically(args.junit, explore::junit_xml(suite, summary));
    } catch (const std::exception& e) {  // checked before the run: a full disk, a device
      std::cerr << "rheosim regress: --junit: " << error_text(e) << "\n";
      return kExitRunFailed;
    }
  }
  if (!args.quiet) {
    std::printf("rheosim regress: %s: %zu cases: %zu passed, %zu failed", suite.name.c_str(),
                summary.cases.size(), summary.passed, summary.failed);
    if (summary.reused > 0) std::printf(" (%zu from an earlier run)", summary.reused);
    std::printf(", %.1f s\n", summary.seconds);
    print_table(summary);
    std::printf("  summary in %s/summary.csv\n", args.out_dir.c_str());
    if (!args.junit.empty()) std::printf("  JUnit XML in %s\n", args.junit.c_str());
    if (args.update_baseline)
      std::printf("  baseline of %zu cases written to %s\n", summary.baselines_written.size(),
                  args.baseline_dir.c_str());
  }
  if (summary.failed > 0) {
    std::cerr << "rheosim regress: " << summary.failed << " of " << summary.cases.size()
              << " case(s) failed";
    for (const explore::CaseResult& r : summary.cases)
      if (!r.passed) {
        std::cerr << "\n  " << r.regression_case->name << ": " << r.message;
      }
    std::cerr << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

void add_regress_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RegressArgs>();
  CLI::App* cmd = app.add_subcommand(
      "regress",
      "Run a regression suite: numerics against the golden model, timing against a "
      "baseline; exit 0 all passed, 1 some failed, 2 bad suite or input");
  cmd->add_option("suite", args->suite, "Suite file (JSON)")->required();
  cmd->add_option("--out", args->out_dir, "Directory for the cases' outputs and summary.csv")
      ->required();
  cmd->add_option("--baseline", args->baseline_dir,
                  "Directory of baseline figures, one JSON per case, to compare with");
  cmd->add_flag("--update-baseline", args->update_baseline,
                "Write the baseline (into --baseline) from this run instead of comparing");
  cmd->add_option("--junit", args->junit, "Write JUnit XML for CI to this file");
  cmd->add_option("-j,--jobs", args->jobs, "Cases run at once")->check(CLI::Range(1, 1024));
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
