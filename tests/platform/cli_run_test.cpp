// The `rheosim run` command as a user meets it: report keys, trace, messages, exit codes.

#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "tests/platform/cosim_scenarios.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/vcd_reader.hpp"

namespace rheosim::testing {
namespace {

const std::string kScenarios = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios";

TEST(CliRun, ReportHoldsEveryKeyTheIssueNames) {
  const CliRun r = run_rheosim("run", random_lattice(1, 4, 4, 4, 0.004), "keys");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const char* keys[] = {"lattice.nodes",
                        "lattice.elements",
                        "steps",
                        "hw.cycles_per_step",
                        "hw.cycles_by_phase.dma_in",
                        "hw.cycles_by_phase.elements",
                        "hw.cycles_by_phase.accumulate",
                        "hw.cycles_by_phase.node_update",
                        "hw.cycles_by_phase.dma_out",
                        "hw.cycles_by_phase.host",
                        "hw.element_unit_utilization",
                        "hw.stall_cycles.raw_hazard",
                        "hw.stall_cycles.bank_conflict",
                        "hw.stall_cycles.memory_port",
                        "hw.stall_cycles.bus",
                        "bus.bytes_per_step",
                        "bus.utilization",
                        "timing.step_latency_s",
                        "timing.steps_per_s",
                        "timing.max_haptic_rate_hz",
                        "timing.meets_1khz",
                        "timing.speedup_vs_golden_cpu",
                        "numerics.bit_exact",
                        "numerics.max_abs_position_error_m",
                        "numerics.max_rel_force_error",
                        "wall.seconds",
                        "wall.steps_per_s",
                        "wall.golden_seconds"};
  for (const char* key : keys) {
    const nlohmann::json::json_pointer pointer(
        "/" + std::regex_replace(std::string(key), std::regex("\\."), "/"));
    EXPECT_TRUE(r.report.contains(pointer)) << key;
  }
  // The phases add up to the whole, and the whole is the modelled time per step.
  const auto& hw = r.report["hw"];
  double sum = 0.0;
  for (const auto& [phase, cycles] : hw["cycles_by_phase"].items())
    sum += cycles.get<double>();
  EXPECT_NEAR(sum, hw["cycles_per_step"].get<double>(), 1e-6 * sum);
  EXPECT_NEAR(r.report["timing"]["step_latency_s"].get<double>(),
              hw["cycles_per_step"].get<double>() / 200e6, 1e-12);
  EXPECT_DOUBLE_EQ(r.report["timing"]["steps_per_s"].get<double>(),
                   1.0 / r.report["timing"]["step_latency_s"].get<double>());
}

TEST(CliRun, HapticVerdictFollowsTheModelledTimes) {
  // A slow accelerator clock makes the same run miss real time.
  const CliRun fast = run_rheosim("run", random_lattice(1, 4, 4, 4, 0.004), "fast");
  const CliRun slow =
      run_rheosim("run", random_lattice(1, 4, 4, 4, 0.004), "slow", {"accelerator.clock_hz=1e6"});
  ASSERT_EQ(fast.exit_code, 0) << fast.output;
  ASSERT_EQ(slow.exit_code, 0) << slow.output;
  const auto& tf = fast.report["timing"];
  const auto& ts = slow.report["timing"];
  EXPECT_TRUE(tf["meets_1khz"].get<bool>());
  EXPECT_GE(tf["max_haptic_rate_hz"].get<double>(), 1000.0);
  EXPECT_FALSE(ts["meets_1khz"].get<bool>());
  EXPECT_LT(ts["max_haptic_rate_hz"].get<double>(), 1000.0);
  EXPECT_GT(ts["step_latency_s"].get<double>(), 50.0 * tf["step_latency_s"].get<double>());
}

TEST(CliRun, ReadableReportAndWaveformTrace) {
  const std::string dir = test_temp_dir();
  const std::string file = dir + "/trace.json";
  std::ofstream(file) << random_lattice(2, 4, 4, 4, 0.004).dump();
  const std::string vcd = dir + "/trace.vcd";
  const CommandResult r = run_argv({RHEOSIM_EXE, "run", file, "--vcd", vcd});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("element units: utilisation"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 kHz met"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bit-exact"), std::string::npos) << r.output;
  const std::string text = read_text(vcd);
  EXPECT_NE(text.find("$timescale 1ps $end"), std::string::npos);
  // The structural trace's names for the same signals (nested scopes, as GTKWave shows them).
  const VcdSignals signals = read_vcd(vcd);
  for (const char* signal : {"soc.accelerator.busy", "soc.accelerator.phase",
                             "soc.accelerator.units_issuing", "soc.accelerator.stall_cause",
                             "soc.irq", "soc.host_traffic.transfer", "soc.dma_traffic.transfer"})
    EXPECT_TRUE(signals.count(signal)) << signal << "\n" << text.substr(0, 2000);
  EXPECT_NE(text.find("$enddefinitions $end"), std::string::npos);
  // Value changes follow, with increasing times.
  std::istringstream lines(text.substr(text.find("$enddefinitions")));
  std::uint64_t last = 0;
  int stamps = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '#') continue;
    const std::uint64_t t = std::stoull(line.substr(1));
    EXPECT_GE(t, last);
    last = t;
    ++stamps;
  }
  EXPECT_GT(stamps, 100);
}

TEST(CliRun, BadInputNamesTheKey) {
  const nlohmann::json doc = random_lattice(1, 3, 3, 3, 0.001);
  CliRun r = run_rheosim("run", doc, "typo", {"accelerator.element_unit=8"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("accelerator.element_unit: unknown key (did you mean 'element_units'?)"),
            std::string::npos)
      << r.output;
  r = run_rheosim("run", doc, "fabric", {"accelerator.fabric=systolic"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("accelerator.fabric: 'systolic' is not one of"), std::string::npos)
      << r.output;
  r = run_rheosim("run", doc, "ii", {"accelerator.initiation_interval=100"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("accelerator.initiation_interval: must not exceed pipeline_depth_cycles"),
            std::string::npos)
      << r.output;
  r = run_rheosim("run", doc, "rk4", {"time.integrator=rk4"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("use partition sw-integrate"), std::string::npos) << r.output;
  r = run_rheosim("run", doc, "partition", {"partition=both"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("partition: 'both'"), std::string::npos) << r.output;
  // The golden command checks these sections too.
  r = run_rheosim("golden", doc, "golden_typo", {"bus.widht_bytes=8"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("bus.widht_bytes: unknown key"), std::string::npos) << r.output;
}

TEST(CliRun, CollapseOnTheAcceleratorIsReportedInTheScenariosNumbering) {
  const nlohmann::json head_on = testing::head_on();
  for (const char* partition : {"hw-integrate", "sw-integrate"}) {
    const CliRun r = run_rheosim("run", head_on, std::string("collapse_") + partition,
                                 {std::string("partition=") + partition});
    EXPECT_EQ(r.exit_code, 1) << partition;
    EXPECT_NE(r.output.find("element collapsed: element 0"), std::string::npos) << r.output;
    EXPECT_EQ(r.report["status"], "error") << partition;
    // What the run produced before stopping is on disk.
    EXPECT_TRUE(std::filesystem::exists(r.out_dir + "/probe.csv"));
  }
}

TEST(CliRun, CollapseIsNamedByScenarioElementWhenTheTableIsReordered) {
  // Elements 0 and 1 share point 1, so the colouring puts element 2 (the collapsing pair,
  // points 3 and 4) second in the table: position 1 must be reported as element 2.
  nlohmann::json doc = testing::head_on();
  doc["object"]["nodes"] = {{{"x", {0, 1, 0}}, {"mass", 1.0}},
                            {{"x", {0.1, 1, 0}}, {"mass", 1.0}},
                            {{"x", {0.2, 1, 0}}, {"mass", 1.0}},
                            {{"x", {0, 0, 0}}, {"v", {1, 0, 0}}, {"mass", 1.0}},
                            {{"x", {0.1, 0, 0}}, {"v", {-1, 0, 0}}, {"mass", 1.0}}};
  const nlohmann::json weak = doc["object"]["elements"][0];
  doc["object"]["elements"] = {weak, weak, weak};
  doc["object"]["elements"][0]["nodes"] = {0, 1};
  doc["object"]["elements"][1]["nodes"] = {1, 2};
  doc["object"]["elements"][2]["nodes"] = {3, 4};
  const CliRun r = run_rheosim("run", doc, "reordered", {"accelerator.order=colored"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("element collapsed: element 2 (table position 1)"), std::string::npos)
      << r.output;
  // The report keeps what was done before the failure.
  // The collapse (half the initial length, closing at 2 m/s) comes at t ~ 0.025 s.
  EXPECT_NEAR(r.report["steps_done"].get<double>(), 250.0, 2.0);
}

TEST(CliRun, EveryShippedScenarioRunsOnTheAccelerator) {
  const std::vector<std::string> scenarios = shipped_scenarios(kScenarios);
  for (const std::string& file : scenarios) {
    const CommandResult r =
        run_argv({RHEOSIM_EXE, "run", file, "-q", "--set", "time.duration_s=0.002"});
    EXPECT_EQ(r.exit_code, 0) << file << "\n" << r.output;
  }
  EXPECT_GE(scenarios.size(), 3u);
}

}  // namespace
}  // namespace rheosim::testing

namespace rheosim::testing {
namespace {

// name -> kind, from --print-hierarchy's lines.
// Lines that start with spaces are a module's parameters, not objects.
std::vector<std::pair<std::string, std::string>> hierarchy_lines(const std::string& output) {
  std::vector<std::pair<std::string, std::string>> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == ' ') continue;
    std::istringstream words(line);
    std::string name, kind;
    if (words >> name >> kind) lines.emplace_back(name, kind);
  }
  return lines;
}

std::size_t count_kind(const std::vector<std::pair<std::string, std::string>>& lines,
                       const std::string& kind) {
  return static_cast<std::size_t>(std::count_if(
      lines.begin(), lines.end(), [&](const auto& line) { return line.second == kind; }));
}

TEST(CliRun, ThreadCountChangesNoBitOfTheCoSimulation) {
  // 16^3 points (at least 4096: the node update splits over threads) and more than the
  // engine's 16384 elements, in the golden model's order: bit-exact with the golden model, and
  // the same bits with one thread or two.
  std::string outputs[2];
  for (unsigned threads : {1u, 2u}) {
    const std::string out = test_temp_dir() + "/cosim_threads_" + std::to_string(threads);
    const CommandResult r =
        run_argv({RHEOSIM_EXE, "run", kScenarios + "/press_platen.json", "-q", "--set",
                  "object.lattice.nx=16", "--set", "object.lattice.ny=16", "--set",
                  "object.lattice.nz=16", "--set", "time.duration_s=0.0006", "--set",
                  "accelerator.order=input", "--threads", std::to_string(threads), "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json report = read_json_file(out + "/report.json");
    ASSERT_GE(report["lattice"]["elements"].get<double>(), 16384.0);
    ASSERT_GE(report["lattice"]["nodes"].get<double>(), 4096.0);
    EXPECT_EQ(report["wall"]["threads"], threads);
    EXPECT_EQ(report["numerics"]["bit_exact"], true) << threads << " threads";
    outputs[threads - 1] = read_text(out + "/nodes_final.csv") +
                           read_text(out + "/elements_final.csv") + read_text(out + "/probe.csv");
  }
  EXPECT_GT(outputs[0].size(), 100000u);
  EXPECT_TRUE(outputs[0] == outputs[1]) << "the outputs differ between 1 and 2 threads";
}

TEST(CliRun, PrintHierarchyShowsTheStructuralModulesAndDoesNotSimulate) {
  const std::string out = test_temp_dir() + "/hierarchy_out";
  const CommandResult r =
      run_argv({RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "--print-hierarchy", "--out",
                out, "--set", "accelerator.model=structural", "--set",
                "accelerator.element_units=7", "--set", "accelerator.banks=9"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lines = hierarchy_lines(r.output);
  EXPECT_EQ(count_kind(lines, "ElementUnit"), 7u) << r.output;
  EXPECT_EQ(count_kind(lines, "ResultFifo"), 7u) << r.output;
  EXPECT_EQ(count_kind(lines, "AccumulatorBank"), 9u) << r.output;
  for (const char* kind : {"Crossbar", "IssueStage", "PointMemory", "ElementMemory", "DmaStreamer",
                           "NodeUpdateUnit", "AcceleratorClock", "HostCpu", "Interconnect",
                           "RegisterBlock", "DmaEngine", "Accelerator", "Controller"})
    EXPECT_EQ(count_kind(lines, kind), 1u) << kind << "\n" << r.output;
  // Hierarchical names: the units are inside the accelerator's compute engine, the bus and
  // the host at the SoC's top.
  const auto has = [&](const std::string& name, const std::string& kind) {
    return std::find(lines.begin(), lines.end(), std::pair{name, kind}) != lines.end();
  };
  EXPECT_TRUE(has("soc.accelerator.compute.unit_6", "ElementUnit")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.bank_8", "AccumulatorBank")) << r.output;
  // Each block with its own process and its ports: a unit takes elements through its export,
  // writes its FIFO and the element state through ports; the crossbar reads every FIFO and
  // offers to every bank through its ports.
  EXPECT_TRUE(has("soc.accelerator.compute.unit_6.advance_method", "sc_method_process"))
      << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.unit_6.in", "sc_export")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.unit_6.out", "sc_port")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.unit_6.state", "sc_port")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.bank_8.write_method", "sc_method_process")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.crossbar.bank_8", "sc_port")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.crossbar.fifo_6", "sc_port")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.issue.unit_6", "sc_port")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.compute.streamer.stream_thread", "sc_thread_process"))
      << r.output;
  EXPECT_TRUE(has("soc.bus", "Interconnect")) << r.output;
  EXPECT_TRUE(has("soc.host", "HostCpu")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.controller", "Controller")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.dma", "DmaEngine")) << r.output;
  EXPECT_TRUE(has("soc.accelerator.registers", "RegisterBlock")) << r.output;
  // Nothing ran: no report, no outputs.
  EXPECT_FALSE(std::filesystem::exists(out + "/report.json"));
}

TEST(CliRun, TheAnalyticModelHasNoComputeModules) {
  const CommandResult r =
      run_argv({RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "--print-hierarchy"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lines = hierarchy_lines(r.output);
  EXPECT_EQ(count_kind(lines, "ElementUnit"), 0u);
  EXPECT_EQ(count_kind(lines, "Accelerator"), 1u);
  EXPECT_EQ(count_kind(lines, "HostCpu"), 1u);
}

TEST(CliRun, StructuralModelRefusesMoreModulesThanItBuilds) {
  const CommandResult r =
      run_argv({RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "-q", "--set",
                "accelerator.model=structural", "--set", "accelerator.banks=100000"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("accelerator.banks: must be <= 4096 with accelerator.model = structural"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace rheosim::testing
