// rheosim rtl SCENARIO [--set KEY=VALUE ...] --out DIR: the scenario's fixed-point circuits as
// Verilog-2005 with self-checking testbenches and their vectors (platform/rtl_export.hpp,
// docs/rtl.md).

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/rtl_export.hpp"

namespace rheosim::app {

namespace {

struct RtlArgs {
  std::string scenario, out_dir;
  std::vector<std::string> overrides;
  int steps = 3;
};

int run(const RtlArgs& args) {
  std::optional<ScenarioInputs> in = read_scenario_inputs("rtl", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  if (!prepare_output_dir("rtl", args.out_dir)) return kExitBadInput;
  try {
    platform::RtlExportOptions options;
    options.steps = args.steps;
    const nlohmann::json m = platform::export_rtl(in->scenario, in->config, args.out_dir, options);
    for (const auto& c : m["circuits"])
      std::printf("rheosim rtl: %s: %u cycles, %zu vectors -> %s/%s.v\n",
                  c["circuit"].get<std::string>().c_str(), c["depth_cycles"].get<unsigned>(),
                  c["vectors"].get<std::size_t>(), args.out_dir.c_str(),
                  c["module"].get<std::string>().c_str());
  } catch (const std::exception& e) {
    std::cerr << "rheosim rtl: " << args.scenario << ": " << error_text(e) << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace

void add_rtl_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RtlArgs>();
  CLI::App* cmd = app.add_subcommand(
      "rtl", "Emit the fixed-point circuits as Verilog with self-checking testbenches");
  cmd->add_option("scenario", args->scenario, "Scenario file (JSON)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario value: dotted.key=value")
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", args->out_dir, "Output directory")->required();
  cmd->add_option("--steps", args->steps, "The scenario's first steps that give vectors")
      ->check(CLI::Range(1, 1000));
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
