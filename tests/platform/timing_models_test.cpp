// The two timing models of one accelerator held equal on whole co-simulations: every shipped
// run scenario, and the default one in other fabrics, orders and partitions, run once with
// each model. The modelled time (cycles per step, every phase, every stall cause, bus
// figures) and the numbers (lock-step comparison with the golden model) must be identical:
// the models share the datapath and the issue rules, and differ in how time is kept.

#include <fstream>

#include <gtest/gtest.h>

#include "tests/support/rheosim_cli.hpp"

namespace rheosim::testing {
namespace {

const std::string kScenarios = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios";

nlohmann::json run_report(const std::string& file, const std::string& name,
                          const std::vector<std::string>& sets) {
  const std::string out = test_temp_dir() + "/" + name;
  std::string cmd = std::string(RHEOSIM_EXE) + " run " + file + " -q --out " + out;
  for (const std::string& s : sets)
    cmd += " --set " + s;  // the tests' own fixed strings, no quoting needed
  const CommandResult r = run_command(cmd);
  EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
  std::ifstream in(out + "/report.json");
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

// Runs `file` with both models and compares everything the accelerator's time decides.
void expect_models_equal(const std::string& file, const std::string& name,
                         std::vector<std::string> sets) {
  sets.insert(sets.begin(), "time.duration_s=0.002");  // a case may shorten it
  std::vector<std::string> analytic = sets, structural = sets;
  analytic.push_back("accelerator.model=analytic");
  structural.push_back("accelerator.model=structural");
  const nlohmann::json a = run_report(file, name + "_analytic", analytic);
  const nlohmann::json s = run_report(file, name + "_structural", structural);
  ASSERT_TRUE(a.is_object() && s.is_object()) << name;
  EXPECT_EQ(a["accelerator"]["model"], "analytic") << name;
  EXPECT_EQ(s["accelerator"]["model"], "structural") << name;
  EXPECT_EQ(a["steps_done"], s["steps_done"]) << name;
  EXPECT_GT(a["steps_done"].get<double>(), 0.0) << name;
  // Every figure of the hw section: cycles per step, each phase, each stall cause, the
  // force-pass timing, utilisation.
  EXPECT_EQ(a["hw"], s["hw"]) << name << "\nanalytic " << a["hw"].dump() << "\nstructural "
                              << s["hw"].dump();
  EXPECT_EQ(a["bus"], s["bus"]) << name;
  for (const char* key : {"step_latency_s", "max_haptic_rate_hz", "simulated_s", "stepping_s",
                          "accelerator_seconds_per_step", "meets_1khz"})
    EXPECT_EQ(a["timing"][key], s["timing"][key]) << name << " timing." << key;
  EXPECT_EQ(a["numerics"], s["numerics"]) << name;
}

TEST(TimingModels, StructuralEqualsAnalyticOnEveryShippedScenario) {
  const std::vector<std::string> scenarios = shipped_scenarios(kScenarios);
  ASSERT_GE(scenarios.size(), 4u);
  for (const std::string& file : scenarios) {
    const std::string name = std::filesystem::path(file).stem().string();
    expect_models_equal(file, name, {});
  }
}

TEST(TimingModels, StructuralEqualsAnalyticInOtherFabricsOrdersAndPartitions) {
  const std::string file = kScenarios + "/push_release.json";
  expect_models_equal(file, "spatial_chain",
                      {"accelerator.fabric=spatial", "accelerator.adder_tree=chain"});
  expect_models_equal(file, "sw_integrate", {"partition=sw-integrate"});
  expect_models_equal(file, "streaming", {"accelerator.overlap=streaming"});
  expect_models_equal(file, "streaming_input",
                      {"accelerator.overlap=streaming", "accelerator.order=input",
                       "accelerator.banks=7", "time.duration_s=0.0004"});
  // Every stall cause at once: input order (RAW), few banks, odd read ports, II = 2.
  expect_models_equal(
      file, "stalls",
      {"accelerator.order=input", "accelerator.banks=5", "accelerator.node_read_ports=5",
       "accelerator.initiation_interval=2", "time.duration_s=0.0004"});
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(TimingModels, StreamingOverlapShortensTheDefaultStepAndStaysBitExact) {
  const std::string file = kScenarios + "/push_release.json";
  const std::vector<std::string> shorter = {"time.duration_s=0.004"};
  auto with = [&](std::vector<std::string> sets) {
    sets.insert(sets.begin(), shorter.begin(), shorter.end());
    return sets;
  };
  // The default configuration: overlap hides part of the node update and of the next step's
  // issue under each other.
  const nlohmann::json none = run_report(file, "overlap_none", with({}));
  const nlohmann::json streaming =
      run_report(file, "overlap_streaming", with({"accelerator.overlap=streaming"}));
  ASSERT_TRUE(none.is_object() && streaming.is_object());
  const double none_cycles = none["hw"]["cycles_per_step"].get<double>();
  const double streaming_cycles = streaming["hw"]["cycles_per_step"].get<double>();
  EXPECT_LT(streaming_cycles, 0.95 * none_cycles);
  // Still no faster than the element units can issue: K / P cycles a step.
  EXPECT_GE(streaming["hw"]["cycles_by_phase"]["elements"].get<double>() +
                streaming["hw"]["cycles_by_phase"]["accumulate"].get<double>() +
                streaming["hw"]["cycles_by_phase"]["node_update"].get<double>(),
            streaming["lattice"]["elements"].get<double>() / 16.0);
  EXPECT_GT(streaming["hw"]["stall_cycles"]["operand_wait"].get<double>(), 0.0);
  EXPECT_EQ(none["hw"]["stall_cycles"]["operand_wait"].get<double>(), 0.0);
  EXPECT_EQ(streaming["accelerator"]["overlap"], "streaming");

  // In the golden model's order the numbers stay bit for bit the golden model's, and the
  // same as without overlap, down to the output files.
  const nlohmann::json exact_none =
      run_report(file, "exact_none", with({"accelerator.order=input"}));
  const nlohmann::json exact_streaming = run_report(
      file, "exact_streaming", with({"accelerator.order=input", "accelerator.overlap=streaming"}));
  EXPECT_EQ(exact_none["numerics"]["bit_exact"], true);
  EXPECT_EQ(exact_streaming["numerics"]["bit_exact"], true);
  EXPECT_LT(exact_streaming["hw"]["cycles_per_step"].get<double>(),
            exact_none["hw"]["cycles_per_step"].get<double>());
  const std::string dir = test_temp_dir();
  for (const char* output : {"nodes_final.csv", "elements_final.csv", "probe.csv"}) {
    const std::string a = file_bytes(dir + "/exact_none/" + output);
    EXPECT_FALSE(a.empty()) << output;
    EXPECT_EQ(a, file_bytes(dir + "/exact_streaming/" + output)) << output;
  }
}

TEST(TimingModels, StreamingOnTheSpatialFabricIsRefused) {
  const CommandResult r = run_command(std::string(RHEOSIM_EXE) + " run " + kScenarios +
                                      "/push_release.json -q --set accelerator.overlap=streaming"
                                      " --set accelerator.fabric=spatial");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("accelerator.overlap: streaming is modelled for the banked fabric"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace rheosim::testing
