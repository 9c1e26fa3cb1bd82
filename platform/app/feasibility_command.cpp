#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "platform/app/commands.hpp"
#include "platform/app/executable_path.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/explore/feasibility.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"

namespace rheosim::app {

namespace {

struct FeasibilityArgs {
  std::string file;
  std::string out_dir;
  int jobs = 1;
  bool quiet = false;
  std::uint64_t max_points = 10000;
};

std::string describe(const nlohmann::json& configuration) {
  std::string s;
  for (auto it = configuration.begin(); it != configuration.end(); ++it) {
    const std::string key = it.key().substr(it.key().rfind('.') + 1);
    s += (s.empty() ? "" : ", ") + key + "=" +
         (it.value().is_string() ? it.value().get<std::string>() : it.value().dump());
  }
  return s.empty() ? "(base)" : summarize_text(s);
}

int run(const FeasibilityArgs& args) {
  explore::FeasibilitySpec spec;
  try {
    spec = explore::read_feasibility(args.file);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim feasibility: " << args.file << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  if (!prepare_output_dir("feasibility", args.out_dir)) return kExitBadInput;
  explore::FeasibilityOptions options;
  options.out_dir = args.out_dir;
  options.jobs = args.jobs;
  options.executable = executable_path();
  options.max_points = args.max_points;
  set_memory_budget(make_memory_budget(kCosimMemoryCost, std::nullopt));
  options.validate_point = [](const nlohmann::json& document) {
    check_run_inputs(check_scenario_document(document));
  };
  nlohmann::json result;
  try {
    result = explore::run_feasibility(spec, options);
  } catch (const ConfigError& e) {
    std::cerr << "rheosim feasibility: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "rheosim feasibility: " << error_text(e) << "\n";
    return kExitRunFailed;
  }
  // Runs that all failed are no verdict on any deadline.
  const std::size_t evaluations = result["evaluations"].get<std::size_t>();
  const std::size_t failed = result["failed_evaluations"].get<std::size_t>();
  const bool all_failed = evaluations > 0 && failed == evaluations;
  if (all_failed)
    std::cerr << "rheosim feasibility: every one of the " << evaluations
              << " runs failed, so no deadline was judged; see the notes in " << args.out_dir
              << "/feasibility.csv and the logs in " << args.out_dir << "/evaluations\n";
  if (args.quiet) return all_failed ? kExitRunFailed : kExitOk;
  std::printf("rheosim feasibility: %zu co-simulation runs (runs already in %s reused)\n",
              result["runs"].get<std::size_t>(), args.out_dir.c_str());
  const bool mesh = result.value("object", "lattice") == "mesh";
  if (!mesh)
    std::printf("  largest cubic lattice n x n x n whose haptic period meets the deadline:\n");
  for (const auto& row : result["largest"]) {
    const std::string n =
        row["largest_n"].is_null() ? "none" : std::to_string(row["largest_n"].get<int>());
    std::printf("    %7.0f Hz  %-60s n = %-4s", row["deadline_hz"].get<double>(),
                describe(row["configuration"]).c_str(), n.c_str());
    if (!row["largest_n"].is_null())
      std::printf(" (%d elements; n = %d misses)", row["largest_elements"].get<int>(),
                  row.value("next_n", -1));
    if (row.contains("note")) std::printf("  [%s]", row["note"].get<std::string>().c_str());
    std::printf("\n");
  }
  if (mesh)
    std::printf("  cheapest configuration (%s) for the base's mesh (its size is fixed):\n",
                result["cost"].get<std::string>().c_str());
  else
    std::printf("  cheapest configuration (%s) for n = %d:\n",
                result["cost"].get<std::string>().c_str(), result["cheapest_at_n"].get<int>());
  for (double f : result["deadlines_hz"]) {
    const nlohmann::json* best = nullptr;
    for (const auto& row : result["cheapest"])
      if (row["deadline_hz"].get<double>() == f && row["rank"] == 1) best = &row;
    if (best && (*best)["meets"].get<bool>() && (*best)["fits"].get<bool>())
      std::printf("    %7.0f Hz  %s (cost %.4g)\n", f, describe((*best)["configuration"]).c_str(),
                  (*best)["cost"].get<double>());
    else
      std::printf("    %7.0f Hz  no configuration meets it and fits the device\n", f);
  }
  std::printf("  tables in %s/feasibility.csv and %s/cheapest.csv\n", args.out_dir.c_str(),
              args.out_dir.c_str());
  return all_failed ? kExitRunFailed : kExitOk;
}

}  // namespace

void add_feasibility_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FeasibilityArgs>();
  CLI::App* cmd = app.add_subcommand("feasibility",
                                     "Largest lattice per configuration that meets a haptic "
                                     "deadline, and the cheapest configuration");
  cmd->add_option("file", args->file, "Feasibility file (JSON)")->required();
  cmd->add_option("--out", args->out_dir, "Directory for the runs and the tables")->required();
  cmd->add_option("-j,--jobs", args->jobs, "Runs at once")->check(CLI::Range(1, 1024));
  cmd->add_option("--max-points", args->max_points,
                  "Refuse searches of more configurations than this (default 10000)")
      ->check(positive_number());
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
