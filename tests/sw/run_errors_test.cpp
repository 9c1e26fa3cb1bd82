// Runs that go wrong part way stop with the culprit named and keep what they produced.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sw/golden/golden_model.hpp"
#include "sw/golden/golden_run.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim {
namespace {

std::size_t count_lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);)
    ++n;
  return n;
}

TEST(RunErrors, CollapsingElementStopsTheRunNamingElementStepAndTime) {
  // head_on() collapses at half the initial length, long before either part runs out of
  // length (each shrinks at about half the closing speed).
  const Scenario s = testing::scenario_from_json(testing::head_on());
  GoldenModel m(s);
  try {
    for (int n = 0; n < 10000; ++n)
      m.step();
    FAIL() << "the collapse went unnoticed";
  } catch (const SimulationError& e) {
    // The length falls below 50 % of 0.1 m when 2 t (1 m/s) > 0.05 m: t ~ 0.025 s, step ~250
    // (the weak element barely slows them).
    EXPECT_NEAR(static_cast<double>(e.step), 250.0, 2.0);
    EXPECT_DOUBLE_EQ(e.t_s, static_cast<double>(e.step) * 1e-4);
    const std::string what = e.what();
    EXPECT_NE(what.find("element 0"), std::string::npos) << what;
    EXPECT_NE(what.find("collapsed"), std::string::npos) << what;
    EXPECT_NE(what.find("step " + std::to_string(e.step)), std::string::npos) << what;
    EXPECT_NE(what.find("t = "), std::string::npos) << what;
    // The state is the one the check saw: finite, not yet integrated past the collapse.
    EXPECT_TRUE(std::isfinite(m.positions()[0].x()));
    EXPECT_EQ(m.step_index(), e.step);
  }
}

// The head-on pair with a series damper c2: closing at ldot = -2 m/s against a negligible
// spring, the damper shortens at Ddot = c1 ldot / (c1 + c2) and the Voigt part at
// ldot - Ddot, from 0.05 m each.
SimulationError head_on_error(double c2) {
  nlohmann::json doc = testing::head_on();
  doc["object"]["elements"][0]["c2"] = c2;
  doc["limits"]["min_length_ratio"] = 0.01;  // the parts run out first
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  try {
    for (int n = 0; n < 10000; ++n)
      m.step();
  } catch (const SimulationError& e) {
    return e;
  }
  ADD_FAILURE() << "c2 = " << c2 << ": the run did not stop";
  return SimulationError("", 0, 0.0);
}

TEST(RunErrors, DamperLengthLeavingItsRangeStopsTheRun) {
  // c2 = 1e-5: Ddot = -2 / 1.01 m/s, so D = 0 at t = 0.05 * 1.01 / 2 = 0.02525 s, step ~253.
  const SimulationError weak = head_on_error(1e-5);
  EXPECT_NEAR(static_cast<double>(weak.step), 253.0, 2.0);
  const std::string what = weak.what();
  EXPECT_NE(what.find("element 0 (points 0 -> 1)"), std::string::npos) << what;
  EXPECT_NE(what.find("damper length D = -"), std::string::npos) << what;
  EXPECT_NE(what.find("the damper has no length left"), std::string::npos) << what;
  EXPECT_NE(what.find("at step " + std::to_string(weak.step)), std::string::npos) << what;
  // c2 = 0.1: the damper barely moves and the Voigt part, shortening at 2 * 100 / 101 m/s,
  // runs out at the same time.
  const SimulationError stiff = head_on_error(0.1);
  EXPECT_NEAR(static_cast<double>(stiff.step), 253.0, 2.0);
  EXPECT_NE(std::string(stiff.what()).find("the Voigt part has no length left"), std::string::npos)
      << stiff.what();
}

TEST(RunErrors, FailedRunKeepsItsProbeRowsAndReportsTheError) {
  const Scenario s = testing::scenario_from_json(testing::head_on());
  const std::string dir = testing::test_temp_dir() + "/out";
  GoldenRunOptions options;
  options.out_dir = dir;
  const nlohmann::json report = run_golden(s, options, testing::head_on());
  EXPECT_EQ(report["status"], "error");
  EXPECT_NE(report["error"].get<std::string>().find("element 0"), std::string::npos);
  // Probe rows every 10 steps up to the failing step, all on disk.
  const std::int64_t failed = report["error_step"].get<std::int64_t>();
  EXPECT_EQ(count_lines(dir + "/probe.csv"), 1 + static_cast<std::size_t>((failed + 9) / 10));
  std::ifstream in(dir + "/report.json");
  const nlohmann::json on_disk = nlohmann::json::parse(in);
  EXPECT_EQ(on_disk["status"], "error");
  EXPECT_EQ(on_disk["steps_done"], failed);
  EXPECT_FALSE(std::filesystem::exists(dir + "/nodes_final.csv"))
      << "no final state for a failed run";
}

TEST(RunErrors, ForcedUnstableStepIsCaughtBeforeNaNFlowsOn) {
  nlohmann::json doc = testing::cube(4, 0.01, 1e-3, 100.0, 0.5, 5.0);
  doc["fixed_nodes"] = {{"face", "z-"}};
  doc["object"]["lattice"]["randomize"] = {{"seed", 3}, {"position_jitter", 0.05}};
  doc["loads"] = {{{"type", "gravity"}}};  // something to set it moving
  doc["time"] = {{"dt_s", 3e-3}, {"duration_s", 10.0}, {"allow_unstable_dt", true}};
  const Scenario s = testing::scenario_from_json(doc);
  const nlohmann::json report = run_golden(s, {}, doc);
  ASSERT_EQ(report["status"], "error");
  const std::string what = report["error"];
  EXPECT_TRUE(what.find("collapsed") != std::string::npos ||
              what.find("non-finite") != std::string::npos ||
              what.find("left (0, l)") != std::string::npos)
      << what;
  EXPECT_NE(what.find("at step"), std::string::npos) << what;
  EXPECT_LT(report["steps_done"].get<std::int64_t>(), s.time.steps());
}

TEST(RunErrors, OverflowingStateIsNamedAsNonFinite) {
  // No element to collapse; a free point accelerated past the largest double.
  nlohmann::json doc = {{"object",
                         {{"nodes", {{{"x", {0, 0, 0}}, {"v", {1e307, 0, 0}}, {"mass", 1e-300}}}},
                          {"elements", nlohmann::json::array()}}},
                        {"loads", {{{"type", "force"}, {"nodes", {0}}, {"force", {1e300, 0, 0}}}}},
                        {"time", {{"dt_s", 1.0}, {"duration_s", 5.0}}}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  try {
    for (int n = 0; n < 5; ++n)
      m.step();
    FAIL() << "infinity went unnoticed";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("point 0 has a non-finite velocity"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.step, 0);
  }
}

}  // namespace

// Five points on a line, numbered 0-4-1-3-2 along it and joined in the table order of links
// 2, 0, 3, 1: the golden model runs them renumbered (reverse Cuthill-McKee) and reordered
// (by their lower point), yet names points and elements as the scenario does.
nlohmann::json scrambled_chain() {
  const int id_at[5] = {0, 4, 1, 3, 2};  // the scenario's id of the point at place p
  nlohmann::json nodes = nlohmann::json::array();
  for (int id = 0; id < 5; ++id) {
    int place = 0;
    while (id_at[place] != id)
      ++place;
    nodes.push_back({{"x", {0.1 * place, 0, 0}}, {"v", {0, 0, 0}}, {"mass", 1.0}});
  }
  nlohmann::json elements = nlohmann::json::array();
  for (int link : {2, 0, 3, 1})
    elements.push_back({{"nodes", {id_at[link], id_at[link + 1]}},
                        {"k1", 1e-3},
                        {"c1", 1e-3},
                        {"c2", 1e-3},
                        {"damper_share", 0.5}});
  return {{"object", {{"nodes", nodes}, {"elements", elements}}},
          {"time", {{"dt_s", 1e-4}, {"duration_s", 1.0}}},
          {"limits", {{"min_length_ratio", 0.5}}}};
}

TEST(RunErrors, CulpritsAreNamedInTheScenariosNumbering) {
  {
    // Link 3 (table index 2, points 3 -> 2) closes head-on and collapses first.
    nlohmann::json doc = scrambled_chain();
    doc["object"]["nodes"][3]["v"] = {1, 0, 0};
    doc["object"]["nodes"][2]["v"] = {-1, 0, 0};
    const Scenario s = testing::scenario_from_json(doc);
    GoldenModel m(s);
    ASSERT_NE(m.engine_order().visit, (std::vector<std::uint32_t>{0, 1, 2, 3}))
        << "the engine must reorder this table for the test to mean anything";
    ASSERT_FALSE(m.points_in_caller_order());
    try {
      for (int n = 0; n < 10000; ++n)
        m.step();
      FAIL() << "the collapse went unnoticed";
    } catch (const SimulationError& e) {
      EXPECT_NE(std::string(e.what()).find("element 2 (points 3 -> 2) collapsed"),
                std::string::npos)
          << e.what();
    }
  }
  {
    // Point 4 (second on the line) is driven to an infinite velocity in the first step.
    nlohmann::json doc = scrambled_chain();
    doc["object"]["nodes"][4]["mass"] = 1e-300;
    doc["loads"] = {{{"type", "force"}, {"nodes", {4}}, {"force", {1e300, 0, 0}}}};
    doc["time"]["allow_unstable_dt"] = true;  // the point is meant to blow up
    const Scenario s = testing::scenario_from_json(doc);
    GoldenModel m(s);
    try {
      m.step();
      FAIL() << "infinity went unnoticed";
    } catch (const SimulationError& e) {
      EXPECT_NE(std::string(e.what()).find("point 4 has a non-finite velocity"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace rheosim
