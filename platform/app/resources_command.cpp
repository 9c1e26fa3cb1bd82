#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/resource_report.hpp"
#include "platform/rtl_export.hpp"
#include "platform/yosys_synth.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::app {

namespace {

struct ResourcesArgs {
  std::string scenario;
  std::vector<std::string> overrides;
  bool json = false;
  bool synth = false;
  std::string synth_cache;
};

// --synth: one of each circuit synthesized by Yosys, or its counts from the cache. What was
// reused and what ran goes to standard error, so that --json stays one document.
std::optional<platform::SynthesizedCircuits> synthesize(const ScenarioInputs& in,
                                                        const ResourcesArgs& args) {
  const std::string yosys = platform::find_on_path("yosys");
  if (yosys.empty()) {
    std::cerr << "rheosim resources: --synth: yosys is not installed (scripts/setup.sh "
                 "installs it)\n";
    return std::nullopt;
  }
  if (in.config.accelerator.number_format != hw::NumberFormat::fixed) {
    std::cerr << "rheosim resources: --synth synthesizes the fixed-point circuits: set "
                 "accelerator.number_format = \"fixed\" (got "
              << hw::to_string(in.config.accelerator.number_format) << ")\n";
    return std::nullopt;
  }
  platform::SynthesizedCircuits out;
  out.details = nlohmann::json::object();
  const std::string cache =
      args.synth_cache.empty() ? platform::default_synth_cache_dir() : args.synth_cache;
  for (const platform::EmittedCircuit& c : platform::emit_circuits(in.config)) {
    const auto start = std::chrono::steady_clock::now();
    const platform::CachedSynthesis s =
        platform::synthesize_cached(yosys, cache, c.module, c.verilog);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (s.reused) {
      std::cerr << "rheosim resources: " << c.circuit << ": reused the synthesis in " << s.dir
                << "\n";
    } else {
      char took[32];
      std::snprintf(took, sizeof took, "%.1f", seconds);
      std::cerr << "rheosim resources: " << c.circuit << ": synthesized by yosys in " << took
                << " s into " << s.dir << "\n";
    }
    const hw::Resources r = platform::synthesized_resources(s.counts);
    (c.circuit == "element_circuit" ? out.element_circuit
     : c.circuit == "bank_adder"    ? out.bank_adder
                                    : out.node_update_lane) = r;
    nlohmann::json d = s.counts.to_json();
    d["cache_entry"] = s.dir;
    d["reused"] = s.reused;
    out.details[c.circuit] = d;
  }
  return out;
}

int run(const ResourcesArgs& args) {
  std::optional<ScenarioInputs> in =
      read_scenario_inputs("resources", args.scenario, args.overrides);
  if (!in) return kExitBadInput;
  nlohmann::json report;
  try {
    std::optional<platform::SynthesizedCircuits> synthesized;
    if (args.synth) {
      synthesized = synthesize(*in, args);
      if (!synthesized) return kExitBadInput;
    }
    report =
        platform::resource_figures(in->scenario, in->config, synthesized ? &*synthesized : nullptr)
            .to_json();
  } catch (const std::exception& e) {
    std::cerr << "rheosim resources: " << args.scenario << ": " << error_text(e) << "\n";
    return kExitBadInput;
  }
  if (args.json) {
    std::printf("%s\n", report.dump(2).c_str());
    return kExitOk;
  }
  const auto& fit = report["fit"];
  std::printf("rheosim resources: %.0f DSP, %.0f LUT, %.0f FF, %.0f block-RAM bits (%llu blocks)\n",
              report["dsp"].get<double>(), report["lut"].get<double>(), report["ff"].get<double>(),
              report["block_ram_bits"].get<double>(),
              report["memory_blocks"].get<unsigned long long>());
  const bool synthesized = report.value("basis", "") == "synthesized";
  if (synthesized)
    std::printf(
        "  (element circuits, accumulation and node update from Yosys's counts, each "
        "beside the cost table's figure; Yosys gives no timing)\n");
  for (const auto& [part, r] : report["breakdown"].items()) {
    const bool both = synthesized && (part == "element_circuits" || part == "accumulation" ||
                                      part == "node_update");
    std::printf("  %-17s %9.0f DSP %11.0f LUT %11.0f FF %13.0f bits%s\n", part.c_str(),
                r["dsp"].get<double>(), r["lut"].get<double>(), r["ff"].get<double>(),
                r["block_ram_bits"].get<double>(), both ? "  synthesized" : "");
    if (both) {
      const auto& t = r["cost_table"];
      std::printf("  %-17s %9.0f DSP %11.0f LUT %11.0f FF %13.0f bits  cost table\n", "",
                  t["dsp"].get<double>(), t["lut"].get<double>(), t["ff"].get<double>(),
                  t["block_ram_bits"].get<double>());
    }
  }
  if (report.contains("fixed_point")) {
    // The word lengths behind the figures: the formats, then each kind of operator with its
    // widths, how many there are, the cost and latency of one.
    const auto& fp = report["fixed_point"];
    std::string formats;
    for (const auto& [signal, format] : fp["formats"].items())
      formats += (formats.empty() ? "" : ", ") + signal + " " + format.get<std::string>();
    std::printf("  fixed point (%d bits in all): %s\n", fp["total_bits"].get<int>(),
                formats.c_str());
    std::printf("  its default timing: element circuit D = %u cycles, accumulator adder A = %u\n",
                fp["default_pipeline_depth_cycles"].get<unsigned>(),
                fp["default_adder_latency_cycles"].get<unsigned>());
    for (const auto& op : fp["operators"])
      std::printf(
          "    %-15s %-10s %-45s %6s bits: %6llu x (%3.0f DSP %5.0f LUT %5.0f FF), %3u cycles\n",
          op["part"].get<std::string>().c_str(), op["kind"].get<std::string>().c_str(),
          (op["operands"].get<std::string>() + " -> " + op["result"].get<std::string>()).c_str(),
          op["bits"].get<std::string>().c_str(), op["count"].get<unsigned long long>(),
          op["each"]["dsp"].get<double>(), op["each"]["lut"].get<double>(),
          op["each"]["ff"].get<double>(), op["latency_cycles"].get<unsigned>());
  }
  if (report.contains("fixed_point") && report["fixed_point"].contains("schedule")) {
    // The element circuit's schedule: each operation's stages, the critical path, the delay
    // lines that carry values to their last use (charged above, in element_circuits).
    const auto& s = report["fixed_point"]["schedule"];
    std::string path;
    for (const auto& name : s["critical_path"])
      path += (path.empty() ? "" : " -> ") + name.get<std::string>();
    std::printf("  element circuit schedule at %.4g Hz: %u cycles built, critical path %u: %s\n",
                s["clock_hz"].get<double>(), s["depth_cycles"].get<unsigned>(),
                s["critical_path_cycles"].get<unsigned>(), path.c_str());
    for (const auto& op : s["operations"])
      std::printf("    %-22s %-11s stages %3u..%3u (%u cycles)\n",
                  op["operation"].get<std::string>().c_str(), op["kind"].get<std::string>().c_str(),
                  op["start_cycle"].get<unsigned>(), op["ready_cycle"].get<unsigned>(),
                  op["latency_cycles"].get<unsigned>());
    std::printf("  delay lines: %llu bits per element circuit in %zu lines\n",
                s["delay_line_bits"].get<unsigned long long>(), s["delay_lines"].size());
  }
  const auto& u = fit["utilization"];
  std::printf("  on %s: %s; DSP %.1f%%, LUT %.1f%%, FF %.1f%%, block RAM %.1f%% (limiting: %s)\n",
              fit["device"].get<std::string>().c_str(),
              fit["fits"].get<bool>() ? "fits" : "does NOT fit", 100 * u["dsp"].get<double>(),
              100 * u["lut"].get<double>(), 100 * u["ff"].get<double>(),
              100 * u["block_ram"].get<double>(), fit["limiting"].get<std::string>().c_str());
  if (synthesized) {
    const auto& t = report["cost_table"];
    std::printf("  the cost table alone: %.0f DSP, %.0f LUT, %.0f FF; on %s: %s (limiting: %s)\n",
                t["dsp"].get<double>(), t["lut"].get<double>(), t["ff"].get<double>(),
                t["fit"]["device"].get<std::string>().c_str(),
                t["fit"]["fits"].get<bool>() ? "fits" : "does NOT fit",
                t["fit"]["limiting"].get<std::string>().c_str());
  }
  return kExitOk;
}

}  // namespace

void add_resources_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ResourcesArgs>();
  CLI::App* cmd =
      app.add_subcommand("resources", "Estimate the accelerator's FPGA resources for a scenario");
  cmd->add_option("scenario", args->scenario, "Scenario file (JSON)")->required();
  cmd->add_option("--set", args->overrides, "Override a scenario value: dotted.key=value")
      ->type_name("KEY=VALUE");
  cmd->add_flag("--json", args->json, "Print the estimate as JSON");
  cmd->add_flag("--synth", args->synth,
                "Fixed point: synthesize one of each circuit with Yosys (or reuse the cached "
                "counts of the same design) and count the element circuits, accumulation "
                "adders and node-update lanes from it");
  cmd->add_option("--synth-cache", args->synth_cache,
                  "Folder of the synthesis cache (default $XDG_CACHE_HOME/rheosim/synth, else "
                  "~/.cache/rheosim/synth)")
      ->type_name("DIR");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
