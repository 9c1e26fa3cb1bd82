// rheosim synth SCENARIO [--set KEY=VALUE ...] --out DIR: the emitted RTL (rheosim rtl)
// synthesized by Yosys for UltraScale+ (platform/yosys_synth.hpp), counted per circuit beside
// the DSP blocks the operator graph predicts, and for the design's P element circuits.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "hw/resources/resource_model.hpp"
#include "hw/rtl/verilog_emitter.hpp"
#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/rtl_export.hpp"
#include "platform/yosys_synth.hpp"

namespace rheosim::app {

namespace {

struct SynthArgs {
  std::string scenario, out_dir;
  std::vector<std::string> overrides;
  std::vector<std::string> circuits = {"element_circuit", "bank_adder", "node_update_lane"};
};

int run(const SynthArgs& args) {
  std::optional<ScenarioInputs> in = read_scenario_inputs("synth", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  const std::string yosys = platform::find_on_path("yosys");
  if (yosys.empty()) {
    std::cerr << "rheosim synth: yosys is not installed (scripts/setup.sh installs it)\n";
    return kExitBadInput;
  }
  if (!prepare_output_dir("synth", args.out_dir)) return kExitBadInput;
  try {
    platform::RtlExportOptions options;
    options.steps = 1;
    const nlohmann::json m = platform::export_rtl(in->scenario, in->config, args.out_dir, options);
    const hw::AcceleratorConfig& a = in->config.accelerator;
    const hw::DspShape shape = hw::CostTable::builtin().fixed_point.dsp_shape;
    nlohmann::json out = {{"family", "xcup"}, {"circuits", nlohmann::json::object()}};
    for (const auto& c : m["circuits"]) {
      const std::string name = c["circuit"], module = c["module"];
      bool wanted = false;
      for (const std::string& w : args.circuits)
        wanted |= w == name;
      if (!wanted) continue;
      const platform::SynthCounts s = platform::synthesize_module(yosys, args.out_dir, module);
      const hw::OperatorGraph& g = name == "element_circuit" ? hw::element_circuit_graph()
                                   : name == "bank_adder"    ? hw::bank_adder_graph()
                                                             : hw::node_update_lane_graph();
      const std::uint64_t tiles = hw::graph_dsp_tiles(g, a.fixed_point, shape);
      nlohmann::json j = s.to_json();
      j["predicted_dsp"] = tiles;
      out["circuits"][name] = j;
      std::printf(
          "rheosim synth: %-16s %6llu LUT %6llu SRL %6llu FF %6llu carry %4llu DSP48E2 "
          "(graph: %llu) %3llu BRAM\n",
          name.c_str(), static_cast<unsigned long long>(s.lut),
          static_cast<unsigned long long>(s.srl), static_cast<unsigned long long>(s.ff),
          static_cast<unsigned long long>(s.carry), static_cast<unsigned long long>(s.dsp),
          static_cast<unsigned long long>(tiles), static_cast<unsigned long long>(s.bram));
    }
    if (out["circuits"].contains("element_circuit")) {
      const auto& e = out["circuits"]["element_circuit"];
      std::printf("  for P = %u element circuits: %llu LUT, %llu FF, %llu DSP48E2\n",
                  a.element_units,
                  static_cast<unsigned long long>(e["lut"].get<std::uint64_t>() * a.element_units),
                  static_cast<unsigned long long>(e["ff"].get<std::uint64_t>() * a.element_units),
                  static_cast<unsigned long long>(e["dsp"].get<std::uint64_t>() * a.element_units));
    }
    std::ofstream(args.out_dir + "/synth.json") << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "rheosim synth: " << args.scenario << ": " << error_text(e) << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace

void add_synth_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Synthesize the emitted fixed-point circuits with Yosys and count their cells");
  cmd->add_option("scenario", args->scenario, "Scenario file (JSON)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario value: dotted.key=value")
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", args->out_dir, "Output directory")->required();
  cmd->add_option("--circuits", args->circuits,
                  "Which circuits: element_circuit, bank_adder, node_update_lane")
      ->check(CLI::IsMember({"element_circuit", "bank_adder", "node_update_lane"}));
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
