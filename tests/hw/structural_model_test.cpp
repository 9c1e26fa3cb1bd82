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

namespace rheosim::hw {
namespace {

// accelerator.result_fifo_depth: a result holds a FIFO entry from leaving its pipeline until
// its last update is written back; an element whose result would find the FIFO full waits.
TEST_F(StructuralModelTest, ResultFifoBackpressureAsReasonedByHand) {
  // One unit (II = 1, D = 1), A = 10, distinct points in distinct banks: the only hazard is
  // the FIFO. Element k issued in cycle c holds an entry over [c + 1, c + 11). With F entries,
  // F elements go back to back, then the next waits until the first of them has left: each
  // group of F costs A cycles, A - F of them stalls, after the first element's group.
  struct Expect {
    std::uint32_t depth;
    std::uint64_t backpressure, last_issue;
  };
  constexpr std::uint32_t K = 7, A = 10;
  // F = 2: issues at 0, 1 | 10, 11 | 20, 21 | 30: 3 x 8 stalls. F = 1: issues every 10
  // cycles: 6 x 9. F = A: an entry is free in every cycle.
  const std::vector<Expect> expect = {{2, 3 * 8, 30}, {1, 6 * 9, 60}, {A, 0, 6}, {0, 0, 6}};
  std::vector<Case> cases;
  for (const Expect& x : expect) {
    Case c;
    c.points = 2 * K;
    for (std::uint32_t k = 0; k < K; ++k)
      c.ends.emplace_back(2 * k, 2 * k + 1);
    c.config.model = TimingModel::structural;
    c.config.element_units = 1;
    c.config.initiation_interval = 1;
    c.config.pipeline_depth_cycles = 1;
    c.config.adder_latency_cycles = A;
    c.config.banks = 64;
    c.config.result_fifo_depth = x.depth;
    cases.push_back(c);
  }
  const std::vector<Measured> measured = run_engines(cases);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Expect& x = expect[i];
    const StepTiming& t = measured[i].first;
    const std::string what = "depth " + std::to_string(x.depth);
    EXPECT_EQ(t.stalls.backpressure, x.backpressure) << what;
    EXPECT_EQ(t.stalls.total(), x.backpressure) << what;
    EXPECT_EQ(t.issue_span_cycles, x.last_issue + 1) << what;
    EXPECT_EQ(t.elements_cycles, x.last_issue + 1) << what;  // + D
    EXPECT_EQ(t.accumulate_cycles, A) << what;
    expect_equal(measured[i].second, t, what + " (second pass)");
  }
}

TEST_F(StructuralModelTest, ResultFifoAsDeepAsItCanFillIsUnbounded) {
  std::mt19937 rng(31337);
  std::vector<Case> cases;
  for (int i = 0; i < 100; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    // No more results than elements can be in the FIFO, nor more than enter it in the A + 1
    // cycles a result holds its entry at most: P units, one element per II cycles each.
    const std::uint32_t A = c.config.adder_latency_cycles, II = c.config.initiation_interval;
    const std::uint32_t in_window = c.config.element_units * ((A + 1 + II - 1) / II);
    c.config.result_fifo_depth =
        i % 2 ? static_cast<std::uint32_t>(c.ends.size()) : std::max(1u, in_window);
  }
  const std::vector<Measured> measured = run_engines(cases);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    AcceleratorConfig unbounded = c.config;
    unbounded.result_fifo_depth = 0;
    unbounded.model = TimingModel::analytic;
    const std::string what = "case " + std::to_string(i) + ": " + c.describe();
    expect_equal(measured[i].first, banked_step_timing(c.ends, c.points, unbounded), what);
    EXPECT_EQ(measured[i].first.stalls.backpressure, 0u) << what;
  }
}

TEST_F(StructuralModelTest, SmallResultFifoEqualsTheBruteForceReference) {
  std::mt19937 rng(4711);
  std::vector<Case> cases;
  for (int i = 0; i < 200; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.result_fifo_depth = 1 + static_cast<std::uint32_t>(rng() % 12);
    if (i % 2) c.config.adder_latency_cycles += 20;  // a slow fabric: results held longer
  }
  const std::vector<Measured> measured = run_engines(cases);
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const testing::Reference r = testing::brute_force(c.ends, c.points, c.config);
    const StepTiming& s = measured[i].first;
    const std::string what = "case " + std::to_string(i) + ": " + c.describe() +
                             " fifo=" + std::to_string(c.config.result_fifo_depth);
    EXPECT_EQ(s.elements_cycles, r.elements_cycles) << what;
    EXPECT_EQ(s.accumulate_cycles, r.accumulate_cycles) << what;
    EXPECT_EQ(s.issue_span_cycles, r.issue_span_cycles) << what;
    EXPECT_EQ(s.stalls.memory_port, r.memory_port) << what;
    EXPECT_EQ(s.stalls.raw_hazard, r.raw_hazard) << what;
    EXPECT_EQ(s.stalls.bank_conflict, r.bank_conflict) << what;
    EXPECT_EQ(s.stalls.backpressure, r.backpressure) << what;
    expect_equal(measured[i].second, s, what + " (second pass)");
    seen += s.stalls;
  }
  EXPECT_GT(seen.backpressure, 1000u);
  EXPECT_GT(seen.raw_hazard, 100u);
  EXPECT_GT(seen.bank_conflict, 100u);
  EXPECT_GT(seen.memory_port, 100u);
}

}  // namespace
}  // namespace rheosim::hw

namespace rheosim::hw {
namespace {

// Streaming overlap through the result FIFO: one that holds every result of a RUN is
// unbounded (the analytic model's steps exactly); a small one holds the units back, and the
// FIFO's own check (never more than its depth where the results arrive) and the banks' keep
// every hazard out.
TEST_F(StructuralModelTest, StreamingThroughTheResultFifo) {
  std::mt19937 rng(99);
  std::vector<Case> cases;
  std::vector<std::size_t> run_steps;
  for (int i = 0; i < 60; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.overlap = Overlap::streaming;
    run_steps.push_back(1 + rng() % 5);
    c.config.result_fifo_depth = i % 2
                                     ? 1 + static_cast<std::uint32_t>(rng() % 8)
                                     : static_cast<std::uint32_t>(c.ends.size() * run_steps.back());
  }
  std::vector<std::unique_ptr<structural::ComputeEngine>> engines;
  for (std::size_t i = 0; i < cases.size(); ++i)
    engines.push_back(std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), cases[i].config));
  std::vector<std::vector<StepTiming>> measured(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      engines[i]->load(cases[i].ends, cases[i].points);
      measured[i] = engines[i]->run_streaming(run_steps[i]);
    }
  });
  std::uint64_t backpressure = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string what = "case " + std::to_string(i) + ": " + c.describe() +
                             " fifo=" + std::to_string(c.config.result_fifo_depth);
    ASSERT_EQ(measured[i].size(), run_steps[i]) << what;
    if (i % 2) {
      for (const StepTiming& s : measured[i])
        backpressure += s.stalls.backpressure;
      continue;
    }
    AcceleratorConfig unbounded = c.config;
    unbounded.result_fifo_depth = 0;
    StreamingTiming analytic(c.ends, c.points, unbounded);
    for (std::size_t j = 0; j < run_steps[i]; ++j) {
      expect_equal(measured[i][j], analytic.step(j), what + " step " + std::to_string(j));
      EXPECT_EQ(measured[i][j].node_update_cycles, analytic.step(j).node_update_cycles) << what;
    }
  }
  EXPECT_GT(backpressure, 500u);
}

}  // namespace
}  // namespace rheosim::hw
