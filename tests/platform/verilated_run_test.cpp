// Whole co-simulations with the structural model's element units computing through the
// emitted element circuit compiled by Verilator (accelerator.element_circuit = "verilated"),
// held bit for bit against the same runs with the datapath's C++ circuit: every step's state,
// forces and D, the overflow counts, every cycle and stall cause. Under elastic control with a
// one-entry FIFO the units freeze, which checks that a frozen unit gates its circuit's clock.

#include <fstream>

#include <gtest/gtest.h>

#include "hw/verilated/verilated_element_circuit.hpp"
#include "tests/support/rheosim_cli.hpp"

namespace rheosim::testing {
namespace {

const std::string kDefault = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json";

struct Run {
  nlohmann::json report;
  std::string dir;
};

Run run(const std::string& name, const std::vector<std::string>& sets) {
  Run r;
  r.dir = test_temp_dir() + "/" + name;
  std::vector<std::string> args = {RHEOSIM_EXE, "run", kDefault, "-q", "--out", r.dir};
  for (const std::string& s : sets)
    args.insert(args.end(), {"--set", s});
  const CommandResult c = run_argv(args);
  EXPECT_EQ(c.exit_code, 0) << name << "\n" << c.output;
  std::ifstream in(r.dir + "/report.json");
  if (in) r.report = nlohmann::json::parse(in, nullptr, false);
  return r;
}

// Runs the scenario with each element circuit and compares what the accelerator computed and
// when; returns the model's report.
nlohmann::json expect_circuits_equal(const std::string& name, std::vector<std::string> sets) {
  sets.insert(sets.end(), {"time.duration_s=0.0004", "accelerator.model=structural",
                           "accelerator.number_format=fixed"});
  std::vector<std::string> model = sets, verilated = sets;
  model.push_back("accelerator.element_circuit=model");
  verilated.push_back("accelerator.element_circuit=verilated");
  const Run m = run(name + "_model", model), v = run(name + "_verilated", verilated);
  if (!m.report.is_object() || !v.report.is_object()) {
    ADD_FAILURE() << name << ": no report";
    return {};
  }
  EXPECT_EQ(v.report["accelerator"]["element_circuit"], "verilated") << name;
  EXPECT_GT(m.report["steps_done"].get<double>(), 10) << name;
  for (const char* key : {"hw", "numerics", "steps", "steps_done", "status"})
    EXPECT_EQ(m.report[key], v.report[key])
        << name << ": " << key << "\nmodel     " << m.report[key].dump() << "\nverilated "
        << v.report[key].dump();
  // The final state (positions, velocities, forces, D) and the probes of every step, as
  // written: the same bytes.
  for (const char* file : {"nodes_final.csv", "elements_final.csv", "probe.csv"}) {
    const std::string a = read_text(m.dir + "/" + file), b = read_text(v.dir + "/" + file);
    EXPECT_FALSE(a.empty()) << name << ": " << file;
    EXPECT_TRUE(a == b) << name << ": " << file << " differs";
  }
  return m.report;
}

// The modules a configuration elaborates (`--print-hierarchy`), one name a line.
std::string hierarchy(const std::string& circuit) {
  const CommandResult c =
      run_argv({RHEOSIM_EXE, "run", kDefault, "-q", "--set", "accelerator.model=structural",
                "--set", "accelerator.number_format=fixed", "--set",
                "accelerator.element_circuit=" + circuit, "--print-hierarchy"});
  EXPECT_EQ(c.exit_code, 0) << c.output;
  return c.output;
}

// The runs below are only worth comparing if the verilated one computes through the RTL:
// every unit holds a Verilator model as its child, the C++ circuit's units hold none.
TEST(VerilatedRun, EveryUnitHoldsTheVerilatedCircuitAndOnlyThen) {
  if (!hw::verilated::available()) GTEST_SKIP() << "rheosim was built without Verilator";
  const std::string verilated = hierarchy("verilated"), model = hierarchy("model");
  for (int u = 0; u < 16; ++u) {
    const std::string child =
        "soc.accelerator.compute.unit_" + std::to_string(u) + ".rtl_circuit.circuit ";
    EXPECT_NE(verilated.find(child), std::string::npos) << child;
  }
  EXPECT_EQ(model.find("rtl_circuit"), std::string::npos);
}

TEST(VerilatedRun, IsBitExactWithTheModelUnderScoreboardControl) {
  if (!hw::verilated::available()) GTEST_SKIP() << "rheosim was built without Verilator";
  const nlohmann::json r = expect_circuits_equal("scoreboard", {});
  ASSERT_TRUE(r.is_object());
  EXPECT_GT(r["hw"]["cycles_per_step"].get<double>(), 195);  // D at least
}

TEST(VerilatedRun, IsBitExactWithTheModelWhenUnitsFreeze) {
  if (!hw::verilated::available()) GTEST_SKIP() << "rheosim was built without Verilator";
  // Four banks refuse most updates, the one-entry FIFOs fill, the units freeze.
  const nlohmann::json r =
      expect_circuits_equal("elastic", {"accelerator.hazard_control=elastic",
                                        "accelerator.result_fifo_depth=1", "accelerator.banks=4"});
  ASSERT_TRUE(r.is_object());
  EXPECT_GT(r["hw"]["stall_cycles"]["fifo_full"].get<double>(), 1000);
}

TEST(VerilatedRun, IsBitExactWithTheModelWithStepsOverlapping) {
  if (!hw::verilated::available()) GTEST_SKIP() << "rheosim was built without Verilator";
  expect_circuits_equal("streaming", {"accelerator.overlap=streaming"});
}

TEST(VerilatedRun, IsBitExactWithTheModelOnEvaluatePasses) {
  if (!hw::verilated::available()) GTEST_SKIP() << "rheosim was built without Verilator";
  // The host integrates: the accelerator's passes are EVALUATEs (forces and Ddot; the host
  // forms D + dt Ddot and integrates).
  expect_circuits_equal("evaluate", {"partition=sw-integrate"});
}

TEST(VerilatedRun, RefusesWhatItCannotRun) {
  const std::vector<std::string> base = {RHEOSIM_EXE, "run",
                                         kDefault,    "-q",
                                         "--set",     "time.duration_s=0.0004",
                                         "--set",     "accelerator.element_circuit=verilated",
                                         "--out",     test_temp_dir() + "/refused"};
  const std::vector<std::string> fixed = {"--set", "accelerator.model=structural", "--set",
                                          "accelerator.number_format=fixed"};
  const auto with_fixed = [&](std::vector<std::string> more) {
    more.insert(more.begin(), fixed.begin(), fixed.end());
    return more;
  };
  struct Case {
    std::vector<std::string> sets;
    std::string message;
  };
  std::vector<Case> cases = {
      {{"--set", "accelerator.number_format=fixed"}, "model = \"analytic\""},
      {{"--set", "accelerator.model=structural"}, "number_format = \"float64\""},
      {with_fixed({"--set", "accelerator.fabric=spatial"}), "fabric = \"spatial\""},
  };
  if (hw::verilated::available()) {
    // Another configuration's circuit is not the one compiled in: the refusal names the
    // formats it was built with.
    cases.push_back({with_fixed({"--set", "accelerator.fixed_point.position=Q8.40"}),
                     "position = Q8.52, velocity = Q8.52"});
    cases.push_back({with_fixed({"--set", "accelerator.pipeline_depth_cycles=200"}),
                     "pipeline_depth_cycles 195"});
    cases.push_back({with_fixed({"--set", "accelerator.fixed_point.rounding=truncate"}),
                     "emits a different circuit"});
  } else {
    cases.push_back({fixed, "built without"});
  }
  for (const Case& c : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), c.sets.begin(), c.sets.end());
    const CommandResult r = run_argv(args);
    const std::string sets = command_text(c.sets);
    EXPECT_NE(r.exit_code, 0) << sets;
    EXPECT_NE(r.output.find("accelerator.element_circuit"), std::string::npos) << sets << "\n"
                                                                               << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << sets << "\n" << r.output;
  }
}

}  // namespace
}  // namespace rheosim::testing
