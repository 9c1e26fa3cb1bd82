#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "platform/app/commands.hpp"
#include "platform/app/executable_path.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/explore/wordlength.hpp"
#include "sw/device/device_abi.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/util/format.hpp"
#include "sw/util/progress.hpp"

namespace rheosim::app {

namespace {

struct WordLengthArgs {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string out_dir;
  double budget_m = 0;
  double integer_margin = 2.0;
  int start_fraction_bits = 56;
  int jobs = 1;
  bool quiet = false;
  bool per_operator = false;
};

// The settings the search itself chooses cannot also come from the command line.
std::string searched_key(const std::string& override_text) {
  const std::string key = override_text.substr(0, override_text.find('='));
  if (key == "accelerator.number_format" || key == "accelerator.fixed_point.overflow") return key;
  for (int c = 0; c < device::kFixedSignalCount; ++c)
    if (key == std::string("accelerator.fixed_point.") +
                   device::to_string(static_cast<device::FixedSignal>(c)))
      return key;
  return "";
}

int run(const WordLengthArgs& args) {
  if (!(args.integer_margin >= 1) || !std::isfinite(args.integer_margin)) {
    std::cerr << "rheosim wordlength: --integer-margin: must be a finite factor >= 1, got "
              << format_double(args.integer_margin) << "\n";
    return kExitBadInput;
  }
  for (const std::string& o : args.overrides)
    if (const std::string key = searched_key(o); !key.empty()) {
      std::cerr << "rheosim wordlength: --set " << summarize_text(o) << ": " << key
                << " is chosen by the search (float64 for the range run, fixed with saturate "
                   "and the searched formats for the others); leave it out\n";
      return kExitBadInput;
    }
  set_memory_budget(make_memory_budget(kCosimMemoryCost, std::nullopt));
  const std::optional<ScenarioInputs> in =
      read_scenario_inputs("wordlength", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  if (args.per_operator && !in->config.accelerator.fixed_point.operators.empty()) {
    std::cerr << "rheosim wordlength: " << args.scenario << ": accelerator.fixed_point.operators."
              << in->config.accelerator.fixed_point.operators.begin()->first
              << ": --per-operator chooses the operators' formats; leave them out of the "
                 "scenario and --set\n";
    return kExitBadInput;
  }
  explore::WordLengthSpec spec;
  spec.source = args.scenario;
  spec.base = in->document;
  spec.budget_m = args.budget_m;
  spec.integer_margin = args.integer_margin;
  spec.start_fraction_bits = args.start_fraction_bits;
  spec.per_operator = args.per_operator;
  explore::WordLengthOptions options;
  options.out_dir = args.out_dir;
  options.jobs = args.jobs;
  options.progress = !args.quiet && ProgressMeter::stderr_is_terminal();
  options.executable = executable_path();
  options.validate_point = [](const nlohmann::json& document) {
    const ScenarioInputs checked = check_scenario_document(document);
    check_run_inputs(checked);
    if (checked.config.check.every_steps == 0)
      throw ConfigError(
          "check.every_steps: is 0, but the search measures the position error against the "
          "golden model run in lock step; give a number of steps >= 1");
  };
  if (!prepare_output_dir("wordlength", args.out_dir)) return kExitBadInput;
  nlohmann::json result;
  try {
    result = explore::run_wordlength(spec, options);
  } catch (const ConfigError& e) {
    // An option (--budget-m, --out) is named as it is; a scenario key after its file.
    const std::string why = e.what();
    std::cerr << "rheosim wordlength: " << (why.rfind("--", 0) == 0 ? "" : args.scenario + ": ")
              << why << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "rheosim wordlength: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  if (!args.quiet) {
    std::printf("rheosim wordlength: %s, budget %g m: %d bits in all\n", args.scenario.c_str(),
                args.budget_m, result["total_bits"].get<int>());
    for (auto it = result["formats"].begin(); it != result["formats"].end(); ++it)
      std::printf("  %-14s %s\n", it.key().c_str(), it.value().get<std::string>().c_str());
    std::printf(
        "  largest position error %.3g m; %zu evaluations (%zu run now, %zu reused, %zu stopped "
        "early at a miss)\n",
        result["max_abs_position_error_m"].get<double>(), result["evaluations"].get<std::size_t>(),
        result["runs"].get<std::size_t>(), result["reused"].get<std::size_t>(),
        result["stopped_early"].get<std::size_t>());
    std::string products;
    for (const auto& m : result["element_multipliers"])
      products += (products.empty() ? "" : ", ") + m["operation"].get<std::string>() + " " +
                  m["bits"].get<std::string>() + " (" +
                  std::to_string(m["dsp48e2_each"].get<int>()) + " DSP)";
    std::printf("  element-circuit products: %s\n", products.c_str());
    if (result.contains("per_operator")) {
      const auto& po = result["per_operator"];
      std::string refined;
      for (auto it = result["operators"].begin(); it != result["operators"].end(); ++it)
        refined += (refined.empty() ? "" : ", ") + it.key() + " " + it.value().get<std::string>();
      std::printf("  per operator: %s\n", refined.empty() ? "(none kept)" : refined.c_str());
      std::printf("  element-circuit DSP48E2: %llu with the class formats, %llu per operator\n",
                  po["element_multiplier_dsp48e2_class_formats"].get<unsigned long long>(),
                  result["element_multiplier_dsp48e2"].get<unsigned long long>());
    }
    std::printf("  results in %s/wordlength.json and %s/results.csv\n", args.out_dir.c_str(),
                args.out_dir.c_str());
    for (const auto& p : result["plots"]) {
      const std::string file = p.get<std::string>();
      if (file.size() > 4 && file.compare(file.size() - 4, 4, ".png") == 0)
        std::printf("  plot %s (and .svg)\n", file.c_str());
    }
  }
  return kExitOk;
}

}  // namespace

void add_wordlength_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<WordLengthArgs>();
  CLI::App* cmd = app.add_subcommand(
      "wordlength", "Find the fewest fixed-point bits per signal class within a position budget");
  cmd->add_option("scenario", args->scenario, "Scenario file (JSON)")->required();
  cmd->add_option("--budget-m", args->budget_m,
                  "Largest position error against the golden model allowed [m]")
      ->required();
  cmd->add_option("--set", args->overrides, "Override a scenario value: dotted.key=value")
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", args->out_dir,
                  "Directory for evaluations, wordlength.json, results.csv and plots")
      ->required();
  cmd->add_option("-j,--jobs", args->jobs, "Evaluations run at once")->check(CLI::Range(1, 1024));
  cmd->add_option("--integer-margin", args->integer_margin,
                  "Integer bits hold the float64 run's largest magnitude times this (default 2: "
                  "one bit to spare)");
  cmd->add_option("--start-fraction-bits", args->start_fraction_bits,
                  "Fraction bits every class starts from, fewer where its integer bits leave "
                  "less of 64 (default 56)")
      ->check(CLI::Range(0, 63));
  cmd->add_flag("--per-operator", args->per_operator,
                "After the class search, narrow the element circuit's operations one by one "
                "(accelerator.fixed_point.operators) where that takes products onto fewer DSP "
                "blocks within the budget; every candidate a co-simulation");
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
