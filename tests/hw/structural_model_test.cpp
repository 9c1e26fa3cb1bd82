// The structural model (hw/structural) against the analytic one: every phase and every stall
// cause of a force pass, and the node update, on hundreds of random tables and
// configurations, with the modules running on the accelerator clock. SystemC elaborates once
// per process, so each test builds all its engines first and runs them in one simulation.

#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "hw/structural/structural_model.hpp"
#include "hw/timing/step_timing.hpp"
#include "tests/hw/random_tables.hpp"
#include "tests/support/sc_test.hpp"

namespace rheosim::hw {
namespace {

using testing::Case;

struct Measured {
  StepTiming first, second;
  std::uint64_t node_update = 0;
  sc_core::sc_time pass_time;  // simulated time the first pass took
};

class StructuralModelTest : public test::ScTest {};

// Builds an engine per case, runs two force passes and a node update on each from one thread
// and returns what they measured.
std::vector<Measured> run_engines(const std::vector<Case>& cases) {
  std::vector<std::unique_ptr<structural::ComputeEngine>> engines;
  for (std::size_t i = 0; i < cases.size(); ++i)
    engines.push_back(std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), cases[i].config));
  std::vector<Measured> measured(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      engines[i]->load(cases[i].ends, cases[i].points);
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      measured[i].first = engines[i]->force_pass();
      measured[i].pass_time = sc_core::sc_time_stamp() - start;
      measured[i].second = engines[i]->force_pass();  // the fabric starts every pass afresh
      measured[i].node_update = engines[i]->node_update();
    }
  });
  return measured;
}

void expect_equal(const StepTiming& s, const StepTiming& a, const std::string& what) {
  EXPECT_EQ(s.elements_cycles, a.elements_cycles) << what;
  EXPECT_EQ(s.accumulate_cycles, a.accumulate_cycles) << what;
  EXPECT_EQ(s.issue_span_cycles, a.issue_span_cycles) << what;
  EXPECT_EQ(s.stalls.memory_port, a.stalls.memory_port) << what;
  EXPECT_EQ(s.stalls.raw_hazard, a.stalls.raw_hazard) << what;
  EXPECT_EQ(s.stalls.bank_conflict, a.stalls.bank_conflict) << what;
  EXPECT_EQ(s.stalls.operand_wait, a.stalls.operand_wait) << what;
  EXPECT_DOUBLE_EQ(s.unit_utilization, a.unit_utilization) << what;
}

TEST_F(StructuralModelTest, BankedFabricEqualsTheAnalyticModelOnRandomTables) {
  std::mt19937 rng(915);
  std::vector<Case> cases;
  for (int i = 0; i < 300; ++i) {
    cases.push_back(testing::random_case(rng));
    cases.back().config.model = TimingModel::structural;
    cases.back().config.node_update_lanes = 1 + static_cast<std::uint32_t>(rng() % 9);
    cases.back().config.node_update_latency_cycles = 1 + static_cast<std::uint32_t>(rng() % 50);
  }
  const std::vector<Measured> measured = run_engines(cases);
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const StepTiming a = banked_step_timing(c.ends, c.points, c.config);
    const std::string what = "case " + std::to_string(i) + ": " + c.describe();
    expect_equal(measured[i].first, a, what);
    expect_equal(measured[i].second, a, what + " (second pass)");
    EXPECT_EQ(measured[i].node_update, node_update_cycles(c.points, c.config)) << what;
    // The modules took that long on the clock, not zero time.
    EXPECT_EQ(measured[i].pass_time, static_cast<double>(a.force_pass_cycles()) *
                                         sc_core::sc_time(1.0 / c.config.clock_hz, sc_core::SC_SEC))
        << what;
    seen.memory_port += a.stalls.memory_port;
    seen.raw_hazard += a.stalls.raw_hazard;
    seen.bank_conflict += a.stalls.bank_conflict;
  }
  EXPECT_GT(seen.memory_port, 500u);
  EXPECT_GT(seen.raw_hazard, 500u);
  EXPECT_GT(seen.bank_conflict, 500u);
}

TEST_F(StructuralModelTest, SpatialFabricEqualsTheAnalyticModelOnRandomTables) {
  std::mt19937 rng(4242);
  std::vector<Case> cases;
  for (int i = 0; i < 100; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.fabric = Fabric::spatial;
    c.config.adder_tree = rng() % 2 ? AdderTree::chain : AdderTree::balanced;
    if (i == 0) c.ends.clear();  // no elements: no force-pass cycles at all
  }
  const std::vector<Measured> measured = run_engines(cases);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    std::vector<std::uint32_t> degree(c.points, 0);
    for (const auto& [s, e] : c.ends)
      ++degree[s], ++degree[e];
    const std::uint32_t max_degree = *std::max_element(degree.begin(), degree.end());
    const StepTiming a = spatial_step_timing(c.ends.size(), c.points, max_degree, c.config);
    const std::string what =
        "case " + std::to_string(i) + ": " + c.describe() + " " + to_string(c.config.adder_tree);
    expect_equal(measured[i].first, a, what);
    EXPECT_EQ(measured[i].node_update, a.node_update_cycles) << what;
  }
}

}  // namespace
}  // namespace rheosim::hw

namespace rheosim::hw {
namespace {

// Streaming overlap: a RUN of several steps on both models, step by step.
TEST_F(StructuralModelTest, StreamingOverlapEqualsTheAnalyticModelOnRandomTables) {
  std::mt19937 rng(77);
  std::vector<Case> cases;
  std::vector<std::size_t> run_steps;
  for (int i = 0; i < 150; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.overlap = Overlap::streaming;
    c.config.node_update_lanes = 1 + static_cast<std::uint32_t>(rng() % 9);
    c.config.node_update_latency_cycles = 1 + static_cast<std::uint32_t>(rng() % 60);
    if (i % 10 == 0) c.points += 3;                         // points without elements
    run_steps.push_back(i % 10 == 5 ? 40 : 1 + rng() % 6);  // some long RUNs: periodicity
  }
  std::vector<std::unique_ptr<structural::ComputeEngine>> engines;
  for (std::size_t i = 0; i < cases.size(); ++i)
    engines.push_back(std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), cases[i].config));
  std::vector<std::vector<StepTiming>> measured(cases.size());
  std::vector<sc_core::sc_time> run_time(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      engines[i]->load(cases[i].ends, cases[i].points);
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      measured[i] = engines[i]->run_streaming(run_steps[i]);
      run_time[i] = sc_core::sc_time_stamp() - start;
    }
  });
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    StreamingTiming analytic(c.ends, c.points, c.config);
    const std::string what = "case " + std::to_string(i) + ": " + c.describe();
    ASSERT_EQ(measured[i].size(), run_steps[i]) << what;
    for (std::size_t j = 0; j < run_steps[i]; ++j) {
      const StepTiming& a = analytic.step(j);
      const StepTiming& s = measured[i][j];
      const std::string at = what + " step " + std::to_string(j);
      expect_equal(s, a, at);
      EXPECT_EQ(s.node_update_cycles, a.node_update_cycles) << at;
      EXPECT_EQ(s.stalls.operand_wait, a.stalls.operand_wait) << at;
      seen += a.stalls;
    }
    EXPECT_EQ(run_time[i], static_cast<double>(analytic.run_cycles(run_steps[i])) *
                               sc_core::sc_time(1.0 / c.config.clock_hz, sc_core::SC_SEC))
        << what;
  }
  EXPECT_GT(seen.operand_wait, 500u);
  EXPECT_GT(seen.raw_hazard, 500u);
  EXPECT_GT(seen.bank_conflict, 500u);
}

}  // namespace
}  // namespace rheosim::hw
