// The structural model (hw/structural) against the analytic one and against independent
// references: every phase and every stall cause of a step on hundreds of random tables and
// configurations, under both hazard controls, with the blocks running on the accelerator
// clock and carrying the numbers. SystemC elaborates once per process, so each test builds all
// its engines first and runs them in one simulation.

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "hw/structural/compute_engine.hpp"
#include "hw/timing/step_timing.hpp"
#include "hw/timing/streaming_timing.hpp"
#include "sw/driver/element_schedule.hpp"
#include "tests/hw/random_tables.hpp"
#include "tests/hw/structural_harness.hpp"
#include "tests/hw/structural_reference.hpp"
#include "tests/support/sc_test.hpp"

namespace rheosim::hw {
namespace {

using testing::Case;

class StructuralModelTest : public test::ScTest {};

// An engine with the datapath it computes with.
struct Bench {
  std::unique_ptr<Datapath> datapath;
  std::unique_ptr<structural::ComputeEngine> engine;
};

std::vector<Bench> benches(const std::vector<Case>& cases) {
  std::vector<Bench> b(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    b[i].datapath =
        testing::loaded_datapath(cases[i], cases[i].config, 100 + static_cast<unsigned>(i));
    b[i].engine = std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), cases[i].config);
  }
  return b;
}

struct Measured {
  StepTiming first, second;
  sc_core::sc_time step_time;  // simulated time the first step took
  bool ok = true;
};

// Two RUN steps on each engine, one after the other, from one thread.
std::vector<Measured> run_steps(std::vector<Bench>& b, const std::vector<Case>& cases) {
  std::vector<Measured> measured(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      structural::ComputeEngine& engine = *b[i].engine;
      engine.load(b[i].datapath->circuits(), cases[i].ends, cases[i].points);
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      measured[i].ok &= engine.run_step(0, false, false).ok();
      measured[i].first = engine.pass_timing();
      measured[i].step_time = sc_core::sc_time_stamp() - start;
      measured[i].ok &= engine.run_step(1, false, false).ok();  // every pass starts afresh
      measured[i].second = engine.pass_timing();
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

sc_core::sc_time cycles(std::uint64_t n, const AcceleratorConfig& c) {
  return static_cast<double>(n) * sc_core::sc_time(1.0 / c.clock_hz, sc_core::SC_SEC);
}

TEST_F(StructuralModelTest, ScoreboardEqualsTheAnalyticModelOnRandomTables) {
  std::mt19937 rng(915);
  std::vector<Case> cases;
  for (int i = 0; i < 300; ++i) {
    cases.push_back(testing::random_case(rng));
    cases.back().config.model = TimingModel::structural;
    cases.back().config.node_update_lanes = 1 + static_cast<std::uint32_t>(rng() % 9);
    cases.back().config.node_update_latency_cycles = 1 + static_cast<std::uint32_t>(rng() % 50);
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const StepTiming a = banked_step_timing(c.ends, c.points, c.config);
    const std::string what = "case " + std::to_string(i) + ": " + c.describe();
    EXPECT_TRUE(measured[i].ok) << what;
    expect_equal(measured[i].first, a, what);
    expect_equal(measured[i].second, a, what + " (second step)");
    EXPECT_EQ(measured[i].first.node_update_cycles, node_update_cycles(c.points, c.config)) << what;
    // The blocks took that long on the clock, not zero time.
    EXPECT_EQ(measured[i].step_time, cycles(a.step_cycles(), c.config)) << what;
    seen += a.stalls;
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
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    std::vector<std::uint32_t> degree(c.points, 0);
    for (const auto& [s, e] : c.ends)
      ++degree[s], ++degree[e];
    const std::uint32_t max_degree = *std::max_element(degree.begin(), degree.end());
    const StepTiming a = spatial_step_timing(c.ends.size(), c.points, max_degree, c.config);
    const std::string what =
        "case " + std::to_string(i) + ": " + c.describe() + " " + to_string(c.config.adder_tree);
    EXPECT_TRUE(measured[i].ok) << what;
    expect_equal(measured[i].first, a, what);
    EXPECT_EQ(measured[i].first.node_update_cycles, a.node_update_cycles) << what;
    EXPECT_EQ(measured[i].step_time, cycles(a.step_cycles(), c.config)) << what;
  }
}

// Streaming overlap: a RUN of several steps on both models, step by step.
TEST_F(StructuralModelTest, StreamingOverlapEqualsTheAnalyticModelOnRandomTables) {
  std::mt19937 rng(77);
  std::vector<Case> cases;
  std::vector<std::size_t> steps;
  for (int i = 0; i < 150; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.overlap = Overlap::streaming;
    c.config.node_update_lanes = 1 + static_cast<std::uint32_t>(rng() % 9);
    c.config.node_update_latency_cycles = 1 + static_cast<std::uint32_t>(rng() % 60);
    if (i % 10 == 0) c.points += 3;                     // points without elements
    steps.push_back(i % 10 == 5 ? 40 : 1 + rng() % 6);  // some long RUNs: periodicity
  }
  std::vector<Bench> b = benches(cases);
  std::vector<std::vector<StepTiming>> measured(cases.size());
  std::vector<sc_core::sc_time> run_time(cases.size());
  std::vector<std::size_t> observed(cases.size(), 0);
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      b[i].engine->load(b[i].datapath->circuits(), cases[i].ends, cases[i].points);
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      const auto outcome = b[i].engine->run_streaming(
          steps[i], false, false,
          [&, i](std::size_t step, const DatapathView&) { observed[i] += step + 1; });
      EXPECT_TRUE(outcome.ok()) << i;
      measured[i] = b[i].engine->run_timings();
      run_time[i] = sc_core::sc_time_stamp() - start;
    }
  });
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    StreamingTiming analytic(c.ends, c.points, c.config);
    const std::string what = "case " + std::to_string(i) + ": " + c.describe();
    ASSERT_EQ(measured[i].size(), steps[i]) << what;
    // Every step seen once, in order: 1 + 2 + ... + n.
    EXPECT_EQ(observed[i], steps[i] * (steps[i] + 1) / 2) << what;
    for (std::size_t j = 0; j < steps[i]; ++j) {
      const StepTiming& a = analytic.step(j);
      const StepTiming& s = measured[i][j];
      const std::string at = what + " step " + std::to_string(j);
      expect_equal(s, a, at);
      EXPECT_EQ(s.node_update_cycles, a.node_update_cycles) << at;
      seen += a.stalls;
    }
    EXPECT_EQ(run_time[i], cycles(analytic.run_cycles(steps[i]), c.config)) << what;
  }
  EXPECT_GT(seen.operand_wait, 500u);
  EXPECT_GT(seen.raw_hazard, 500u);
  EXPECT_GT(seen.bank_conflict, 500u);
}

}  // namespace
}  // namespace rheosim::hw

namespace rheosim::hw {
namespace {

// Scoreboard control with finite result FIFOs: each unit's FIFO holds a result from its last
// pipeline stage until its last update goes to its bank; the issue stage reserves the entry.
TEST_F(StructuralModelTest, ScoreboardResultFifoAsReasonedByHand) {
  // One unit (II = 1, D = 2), distinct points, every element's ends in one bank (B = 1, A = 1):
  // a result is written in cycle c + 1 and its updates go in c + 2 and c + 3, so it holds its
  // entry over cycles c + 2 and c + 3, and the bank's port is taken two cycles an element. The
  // bank sets the pace (an element every 2 cycles, bank_conflict stalls in between); F = 1 is
  // enough for that pace, so it adds no stall.
  constexpr std::uint32_t K = 6;
  std::vector<Case> cases;
  for (std::uint32_t depth : {0u, 1u}) {
    Case c;
    c.points = 2 * K;
    for (std::uint32_t k = 0; k < K; ++k)
      c.ends.emplace_back(2 * k, 2 * k + 1);
    c.config.model = TimingModel::structural;
    c.config.element_units = 1;
    c.config.pipeline_depth_cycles = 2;
    c.config.adder_latency_cycles = 1;
    c.config.banks = 1;
    c.config.result_fifo_depth = depth;
    cases.push_back(c);
  }
  // Two units of D = 1, A = 1, distinct banks: every element's entry is held only in the cycle
  // its result arrives; with F = 1 and II = 1 each unit takes an element every cycle.
  {
    Case c;
    c.points = 4 * K;
    for (std::uint32_t k = 0; k < 2 * K; ++k)
      c.ends.emplace_back(2 * k, 2 * k + 1);
    c.config.model = TimingModel::structural;
    c.config.element_units = 2;
    c.config.pipeline_depth_cycles = 1;
    c.config.adder_latency_cycles = 1;
    c.config.banks = 1024;
    c.config.result_fifo_depth = 1;
    cases.push_back(c);
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  for (std::size_t i = 0; i < 2; ++i) {
    const StepTiming& t = measured[i].first;
    const std::string what = "depth " + std::to_string(cases[i].config.result_fifo_depth);
    // Issues at 0, 2, 4, ..., 10: one bank_conflict stall between each.
    EXPECT_EQ(t.issue_span_cycles, 2u * (K - 1) + 1) << what;
    EXPECT_EQ(t.stalls.bank_conflict, K - 1) << what;
    EXPECT_EQ(t.stalls.backpressure, 0u) << what;
    EXPECT_EQ(t.elements_cycles, 2u * (K - 1) + 2) << what;  // the last result visible
    EXPECT_EQ(t.accumulate_cycles, 2u) << what;              // its end point's write
  }
  const StepTiming& t = measured[2].first;
  EXPECT_EQ(t.issue_span_cycles, K) << "two units, one element each a cycle";
  EXPECT_EQ(t.stalls.total(), 0u);
}

TEST_F(StructuralModelTest, ScoreboardResultFifoEqualsTheBruteForceReference) {
  std::mt19937 rng(4711);
  std::vector<Case> cases;
  for (int i = 0; i < 200; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    // A result holds its entry two cycles when its ends share a bank: with one entry and a unit
    // taking an element every cycle, the next result of the unit then finds the FIFO full.
    c.config.result_fifo_depth = 1 + static_cast<std::uint32_t>(rng() % 2);
    if (i % 2) {
      // One unit, two banks, every element's ends in one bank (alternating at random): each
      // result holds its entry two cycles, and the next one may issue a cycle later.
      c.config.element_units = 1;
      c.config.initiation_interval = 1;
      c.config.pipeline_depth_cycles = 1 + static_cast<std::uint32_t>(rng() % 30);
      c.config.banks = 2;
      c.config.result_fifo_depth = 1;
      c.points = 40 + rng() % 400;
      for (auto& [s, e] : c.ends) {
        s = static_cast<std::uint32_t>(rng() % (c.points - 2));
        e = static_cast<std::uint32_t>(s + 2 * (1 + rng() % ((c.points - 1 - s) / 2)));
      }
    }
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const testing::Reference r = testing::brute_force(c.ends, c.points, c.config);
    const StepTiming& s = measured[i].first;
    const std::string what = "case " + std::to_string(i) + ": " + c.describe() +
                             " fifo=" + std::to_string(c.config.result_fifo_depth);
    EXPECT_TRUE(measured[i].ok) << what;
    EXPECT_EQ(s.elements_cycles, r.elements_cycles) << what;
    EXPECT_EQ(s.accumulate_cycles, r.accumulate_cycles) << what;
    EXPECT_EQ(s.issue_span_cycles, r.issue_span_cycles) << what;
    EXPECT_EQ(s.stalls.memory_port, r.memory_port) << what;
    EXPECT_EQ(s.stalls.raw_hazard, r.raw_hazard) << what;
    EXPECT_EQ(s.stalls.bank_conflict, r.bank_conflict) << what;
    EXPECT_EQ(s.stalls.backpressure, r.backpressure) << what;
    expect_equal(measured[i].second, s, what + " (second step)");
    seen += s.stalls;
  }
  EXPECT_GT(seen.backpressure, 100u);
  EXPECT_GT(seen.raw_hazard, 100u);
  EXPECT_GT(seen.bank_conflict, 100u);
  EXPECT_GT(seen.memory_port, 100u);
}

// A FIFO as deep as it can ever fill under scoreboard control adds nothing: a unit's results
// each hold an entry for at most two cycles (their end point's update one cycle behind), so
// ceil(2 / II) + 1 entries are as good as unbounded.
TEST_F(StructuralModelTest, ScoreboardResultFifoAsDeepAsItCanFillIsUnbounded) {
  std::mt19937 rng(31337);
  std::vector<Case> cases;
  for (int i = 0; i < 100; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.result_fifo_depth = 2;
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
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

}  // namespace
}  // namespace rheosim::hw

namespace rheosim::hw {
namespace {

// Elastic control on a table where no two updates ever meet in a bank within A cycles (each
// point pair comes back only after every unit has issued A + 2 more elements, every point in a
// bank of its own, no end in its start point's bank): nothing refuses anything, so the elastic
// design takes the scoreboard's cycles.
TEST_F(StructuralModelTest, ElasticWithoutMeetingUpdatesTakesTheScoreboardsCycles) {
  std::mt19937 rng(2024);
  std::vector<Case> cases;
  for (int i = 0; i < 120; ++i) {
    Case c;
    AcceleratorConfig& a = c.config;
    a.model = TimingModel::structural;
    a.element_units = 1 + static_cast<std::uint32_t>(rng() % 12);
    a.initiation_interval = 1 + static_cast<std::uint32_t>(rng() % 3);
    a.pipeline_depth_cycles = a.initiation_interval + static_cast<std::uint32_t>(rng() % 30);
    a.adder_latency_cycles = 1 + static_cast<std::uint32_t>(rng() % 14);
    const std::uint32_t pairs = a.element_units * (a.adder_latency_cycles + 2);
    c.points = 2 * pairs;
    a.banks = static_cast<std::uint32_t>(c.points);
    const std::uint32_t K = 1 + static_cast<std::uint32_t>(rng() % 500);
    for (std::uint32_t k = 0; k < K; ++k)
      c.ends.emplace_back(2 * (k % pairs), 2 * (k % pairs) + 1);
    cases.push_back(c);
    cases.back().config.hazard_control = HazardControl::scoreboard;
    cases.push_back(c);
    cases.back().config.hazard_control = HazardControl::elastic;
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  for (std::size_t i = 0; i < cases.size(); i += 2) {
    const std::string what = "case " + std::to_string(i / 2) + ": " + cases[i].describe();
    const StepTiming& scoreboard = measured[i].first;
    const StepTiming& elastic = measured[i + 1].first;
    EXPECT_TRUE(measured[i].ok && measured[i + 1].ok) << what;
    expect_equal(elastic, scoreboard, what);
    EXPECT_EQ(elastic.step_cycles(), scoreboard.step_cycles()) << what;
    EXPECT_EQ(elastic.stalls.fifo_full + elastic.stalls.bank_raw + elastic.stalls.bank_port +
                  elastic.stalls.unit_stalled,
              0u)
        << what;
    EXPECT_EQ(scoreboard.stalls.raw_hazard + scoreboard.stalls.bank_conflict, 0u) << what;
  }
}

// One unit on conflict-heavy tables: its results reach the banks in issue order whatever the
// FIFO's depth, and each update goes in at the first cycle it is visible and its point and bank
// allow, so a result that becomes visible earlier (a deeper FIFO lets the unit run ahead) can
// only make the updates go earlier: a one-entry FIFO never takes fewer cycles than 64 entries,
// and it freezes the unit.
TEST_F(StructuralModelTest, ElasticShallowFifoIsNeverFasterForOneUnit) {
  std::mt19937 rng(555);
  std::vector<Case> cases;
  for (int i = 0; i < 80; ++i) {
    Case c = testing::random_case(rng);
    c.config.model = TimingModel::structural;
    c.config.hazard_control = HazardControl::elastic;
    c.config.element_units = 1;
    c.config.banks = 1 + static_cast<std::uint32_t>(rng() % 4);
    c.config.result_fifo_depth = 1;
    cases.push_back(c);
    c.config.result_fifo_depth = 64;
    cases.push_back(c);
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  std::uint64_t fifo_full = 0, refused = 0, slower = 0;
  for (std::size_t i = 0; i < cases.size(); i += 2) {
    const std::string what = "case " + std::to_string(i / 2) + ": " + cases[i].describe();
    const StepTiming& shallow = measured[i].first;
    const StepTiming& deep = measured[i + 1].first;
    EXPECT_TRUE(measured[i].ok && measured[i + 1].ok) << what;
    EXPECT_GE(shallow.step_cycles(), deep.step_cycles()) << what;
    slower += shallow.step_cycles() > deep.step_cycles();
    fifo_full += shallow.stalls.fifo_full;
    refused += shallow.stalls.bank_raw + shallow.stalls.bank_port;
  }
  EXPECT_GT(slower, 40u);
  EXPECT_GT(fifo_full, 1000u);
  EXPECT_GT(refused, 1000u);
}

// Several units: a frozen unit drops out of the issue stage's round robin while the others go
// on, so a shallow FIFO spreads the elements over the units that make progress, where a deep
// one fixes each element's unit at issue and its FIFO's oldest result can block the rest (head
// of line). Neither depth is faster on every table; both keep every FIFO within its depth and
// count what they refused.
TEST_F(StructuralModelTest, ElasticFifosStayWithinTheirDepth) {
  std::mt19937 rng(556);
  std::vector<Case> cases;
  for (int i = 0; i < 80; ++i) {
    Case c = testing::random_case(rng);
    c.config.model = TimingModel::structural;
    c.config.hazard_control = HazardControl::elastic;
    c.config.banks = 1 + static_cast<std::uint32_t>(rng() % 4);
    c.config.result_fifo_depth = 1 + static_cast<std::uint32_t>(rng() % 4);
    cases.push_back(c);
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  std::uint64_t fifo_full = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string what = "case " + std::to_string(i) + ": " + cases[i].describe();
    EXPECT_TRUE(measured[i].ok) << what;
    for (const structural::ResultFifo& f : b[i].engine->fifos)
      EXPECT_LE(f.peak_occupancy(), cases[i].config.result_fifo_depth) << what;
    fifo_full += measured[i].first.stalls.fifo_full;
  }
  EXPECT_GT(fifo_full, 1000u);
}

// One bank held not-ready from the start: every update goes to it (B = 1), so results pile up
// in the FIFOs, the units freeze, and the issue stage stops within D + F cycles of the start;
// released, the pass completes.
TEST_F(StructuralModelTest, ABankHeldNotReadyStopsTheIssueStageWithinDPlusFCycles) {
  Case c;
  c.points = 400;
  for (std::uint32_t k = 0; k < 2000; ++k)
    c.ends.emplace_back(k % 400, (k % 400 + 1 + k / 400) % 400);
  c.config.model = TimingModel::structural;
  c.config.hazard_control = HazardControl::elastic;
  c.config.element_units = 4;
  c.config.pipeline_depth_cycles = 20;
  c.config.adder_latency_cycles = 3;
  c.config.banks = 1;
  c.config.result_fifo_depth = 3;
  std::vector<Case> cases = {c};
  std::vector<Bench> b = benches(cases);
  structural::ComputeEngine& engine = *b[0].engine;
  constexpr std::int64_t kHeld = 500;
  std::uint64_t taken_while_held = 0, taken_at_release = 0;
  std::int64_t last_take_cycle = -1;
  bool ok = false;
  // Watches the units in every cycle while the bank is held, then releases it.
  test::TestThread watcher("watcher", [&] {
    std::uint64_t before = 0;
    for (std::int64_t t = 0; t < kHeld; ++t) {
      sc_core::wait(engine.clock.phase(structural::AcceleratorClock::issue));
      sc_core::wait(sc_core::SC_ZERO_TIME);  // after the issue stage's phase
      std::uint64_t taken = 0;
      for (const structural::ElementUnit& u : engine.units)
        taken += u.taken();
      if (taken > before) last_take_cycle = engine.clock.cycle();
      before = taken;
    }
    taken_while_held = before;
    engine.banks[0].hold(false);
  });
  test::run_in_thread([&] {
    engine.load(b[0].datapath->circuits(), c.ends, c.points);
    engine.banks[0].hold(true);
    ok = engine.run_step(0, false, false).ok();
    for (const structural::ElementUnit& u : engine.units)
      taken_at_release += u.taken();
  });
  const std::int64_t D = c.config.pipeline_depth_cycles, F = c.config.result_fifo_depth;
  EXPECT_TRUE(ok);
  EXPECT_GE(last_take_cycle, 0);
  EXPECT_LT(last_take_cycle, D + F) << "the issue stage took elements after D + F cycles";
  // Each unit holds at most D elements in its pipeline and F results in its FIFO.
  EXPECT_LE(taken_while_held, c.config.element_units * static_cast<std::uint64_t>(D + F));
  EXPECT_EQ(taken_at_release, c.ends.size());
  const StepTiming& t = engine.pass_timing();
  EXPECT_GE(t.stalls.unit_stalled, static_cast<std::uint64_t>(kHeld - D - F))
      << "stall travels back";
  EXPECT_GT(t.stalls.fifo_full, 0u);
  EXPECT_GT(t.stalls.bank_port, 0u);  // the held bank's refusals
}

}  // namespace
}  // namespace rheosim::hw

namespace rheosim::hw {
namespace {

// The blocks against an independent per-cycle simulator written from docs/microarchitecture.md
// alone (tests/hw/structural_reference.hpp): every phase, every stall and refusal count, and
// each FIFO's peak, under both hazard controls, with unbounded and shallow FIFOs.
TEST_F(StructuralModelTest, BothControlsEqualTheIndependentReference) {
  std::mt19937 rng(8080);
  std::vector<Case> cases;
  for (int i = 0; i < 400; ++i) {
    Case c = testing::random_case(rng);
    c.config.model = TimingModel::structural;
    c.config.hazard_control = i % 2 ? HazardControl::elastic : HazardControl::scoreboard;
    c.config.result_fifo_depth = i % 3 == 0 ? 0 : 1 + static_cast<std::uint32_t>(rng() % 4);
    c.config.node_update_lanes = 1 + static_cast<std::uint32_t>(rng() % 8);
    c.config.node_update_latency_cycles = 1 + static_cast<std::uint32_t>(rng() % 30);
    cases.push_back(c);
  }
  std::vector<Bench> b = benches(cases);
  const std::vector<Measured> measured = run_steps(b, cases);
  StallCycles seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const testing::ElasticReference r = testing::reference_step(c.ends, c.points, c.config);
    const StepTiming& s = measured[i].first;
    const std::string what = "case " + std::to_string(i) + ": " + c.describe() + " " +
                             to_string(c.config.hazard_control) +
                             " fifo=" + std::to_string(c.config.result_fifo_depth);
    EXPECT_TRUE(measured[i].ok) << what;
    EXPECT_EQ(s.elements_cycles, r.elements_cycles) << what;
    EXPECT_EQ(s.accumulate_cycles, r.accumulate_cycles) << what;
    EXPECT_EQ(s.node_update_cycles, r.node_update_cycles) << what;
    EXPECT_EQ(s.issue_span_cycles, r.issue_span_cycles) << what;
    EXPECT_EQ(s.stalls.memory_port, r.memory_port) << what;
    EXPECT_EQ(s.stalls.raw_hazard, r.raw_hazard) << what;
    EXPECT_EQ(s.stalls.bank_conflict, r.bank_conflict) << what;
    EXPECT_EQ(s.stalls.backpressure, r.backpressure) << what;
    EXPECT_EQ(s.stalls.unit_stalled, r.unit_stalled) << what;
    EXPECT_EQ(s.stalls.fifo_full, r.fifo_full) << what;
    EXPECT_EQ(s.stalls.bank_raw, r.bank_raw) << what;
    EXPECT_EQ(s.stalls.bank_port, r.bank_port) << what;
    for (std::size_t u = 0; u < b[i].engine->fifos.size(); ++u)
      EXPECT_EQ(b[i].engine->fifos[u].peak_occupancy(), r.peak_fifo[u]) << what << " unit " << u;
    expect_equal(measured[i].second, s, what + " (second step)");
    if (::testing::Test::HasFailure()) break;
    seen += s.stalls;
  }
  EXPECT_GT(seen.fifo_full, 1000u);
  EXPECT_GT(seen.bank_raw, 1000u);
  EXPECT_GT(seen.bank_port, 1000u);
  EXPECT_GT(seen.unit_stalled, 100u);
  EXPECT_GT(seen.raw_hazard, 1000u);
  EXPECT_GT(seen.backpressure, 10u);
}

// The element circuit's force term of element k as the test computes it from the state the
// datapath was given (the kernel of sw/model/element_kernel.hpp in double precision).
std::array<double, 3> force_term(const testing::LoadedState& s, const testing::Ends& ends,
                                 std::size_t k) {
  const auto [a, b] = ends[k];
  const ElementOutput out =
      evaluate_element(&s.x[3 * a], &s.v[3 * a], &s.x[3 * b], &s.v[3 * b], s.damper[k],
                       s.natural_length[k], s.materials[s.material[k]]);
  return {out.fe_x, out.fe_y, out.fe_z};
}

// What comes out of the banks is the sum of the element circuits' terms in the order the banks
// accepted them: under scoreboard control the table order, under elastic control the order the
// independent reference finds, bit for bit in float64 either way; and the node update
// integrates those sums.
TEST_F(StructuralModelTest, TheBanksSumTheTermsInTheOrderTheyAcceptThem) {
  std::mt19937 rng(1234);
  std::vector<Case> cases;
  std::vector<testing::LoadedState> states;
  std::vector<Bench> b;
  for (int i = 0; i < 60; ++i) {
    Case c = testing::random_case(rng);
    c.config.model = TimingModel::structural;
    c.config.hazard_control = i % 2 ? HazardControl::elastic : HazardControl::scoreboard;
    c.config.result_fifo_depth = i % 4 < 2 ? 0 : 2;
    cases.push_back(c);
    states.emplace_back();
    Bench bench;
    bench.datapath =
        testing::loaded_datapath(c, c.config, 500 + static_cast<unsigned>(i), &states.back());
    bench.engine = std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), c.config);
    b.push_back(std::move(bench));
  }
  std::vector<DatapathView> after(cases.size());
  std::vector<std::vector<double>> forces(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      b[i].engine->load(b[i].datapath->circuits(), cases[i].ends, cases[i].points);
      EXPECT_TRUE(b[i].engine->run_step(0, false, false).ok()) << i;
      after[i] = b[i].datapath->view();
      forces[i] = *after[i].force;
    }
  });
  std::size_t reordered = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const testing::LoadedState& s = states[i];
    const testing::ElasticReference r = testing::reference_step(c.ends, c.points, c.config);
    const std::string what = "case " + std::to_string(i) + ": " + c.describe() + " " +
                             to_string(c.config.hazard_control);
    std::vector<std::array<double, 3>> terms;
    for (std::size_t k = 0; k < c.ends.size(); ++k)
      terms.push_back(force_term(s, c.ends, k));
    for (std::size_t p = 0; p < c.points; ++p) {
      // From +0 in the accepted order: - f e at the element's start, + f e at its end.
      double sum[3] = {0, 0, 0};
      std::vector<std::uint32_t> table_order;
      for (std::uint32_t k : r.accepted_order[p]) {
        const bool start = c.ends[k].first == p;
        for (int d = 0; d < 3; ++d)
          sum[d] = start ? sum[d] - terms[k][d] : sum[d] + terms[k][d];
        table_order.push_back(k);
      }
      reordered += !std::is_sorted(table_order.begin(), table_order.end());
      if (c.config.hazard_control == HazardControl::scoreboard)
        EXPECT_TRUE(std::is_sorted(table_order.begin(), table_order.end())) << what;
      for (int d = 0; d < 3; ++d)
        ASSERT_EQ(forces[i][3 * p + d], sum[d]) << what << " point " << p << " component " << d;
      // v += dt (F / m), x += dt v with the new v: the node update from the banks' sum.
      for (int d = 0; d < 3; ++d) {
        const double v = s.v[3 * p + d] + s.dt * ((sum[d] + 0.0) / s.mass[p]);
        EXPECT_EQ((*after[i].v)[3 * p + d], v) << what << " point " << p;
        EXPECT_EQ((*after[i].x)[3 * p + d], s.x[3 * p + d] + s.dt * v) << what << " point " << p;
      }
    }
    // D + dt Ddot, through the unit's path.
    for (std::size_t k = 0; k < c.ends.size(); ++k) {
      const auto [a, e] = c.ends[k];
      const ElementOutput out =
          evaluate_element(&s.x[3 * a], &s.v[3 * a], &s.x[3 * e], &s.v[3 * e], s.damper[k],
                           s.natural_length[k], s.materials[s.material[k]]);
      EXPECT_EQ((*after[i].damper_length)[k], s.damper[k] + s.dt * out.damper_rate) << what;
    }
  }
  EXPECT_GT(reordered, 50u) << "elastic control reorders some points' sums";
}

}  // namespace
}  // namespace rheosim::hw

namespace rheosim::hw {
namespace {

// Fixed point: the blocks' step on random tables equals the zero-time fixed datapath's (its
// batched kernels and exact sums, another code path) bit for bit, under both controls, in
// whatever order the banks accepted the updates: integer sums do not depend on it.
TEST_F(StructuralModelTest, FixedPointStepsEqualTheZeroTimeDatapathUnderBothControls) {
  std::mt19937 rng(3141);
  std::vector<Case> cases;
  std::vector<Bench> b;
  std::vector<std::unique_ptr<Datapath>> zero_time;
  for (int i = 0; i < 60; ++i) {
    Case c = testing::random_case(rng);
    c.config.model = TimingModel::structural;
    c.config.number_format = NumberFormat::fixed;
    c.config.hazard_control = i % 2 ? HazardControl::elastic : HazardControl::scoreboard;
    c.config.result_fifo_depth = i % 3 == 0 ? 0 : 2;
    cases.push_back(c);
    Bench bench;
    bench.datapath = testing::loaded_datapath(c, c.config, 700 + static_cast<unsigned>(i));
    bench.engine = std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), c.config);
    b.push_back(std::move(bench));
    zero_time.push_back(testing::loaded_datapath(c, c.config, 700 + static_cast<unsigned>(i)));
  }
  std::vector<std::vector<double>> x(cases.size()), v(cases.size()), d(cases.size()),
      f(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      b[i].engine->load(b[i].datapath->circuits(), cases[i].ends, cases[i].points);
      for (std::size_t step = 0; step < 3; ++step)
        EXPECT_TRUE(b[i].engine->run_step(step, false, false).ok()) << i;
      const DatapathView view = b[i].datapath->view();
      x[i] = *view.x, v[i] = *view.v, d[i] = *view.damper_length, f[i] = *view.force;
    }
  });
  std::size_t compared = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string what = "case " + std::to_string(i) + ": " + cases[i].describe() + " " +
                             to_string(cases[i].config.hazard_control);
    Datapath& z = *zero_time[i];
    z.prepare_passes();
    for (std::size_t step = 0; step < 3; ++step) {
      ASSERT_TRUE(z.step_force_pass().ok()) << what;
      ASSERT_TRUE(z.node_update(step, false).ok()) << what;
    }
    const DatapathView view = z.view();
    EXPECT_EQ(x[i], *view.x) << what;
    EXPECT_EQ(v[i], *view.v) << what;
    EXPECT_EQ(d[i], *view.damper_length) << what;
    EXPECT_EQ(f[i], *view.force) << what;
    EXPECT_EQ(b[i].datapath->overflows().by_signal, z.overflows().by_signal) << what;
    compared += x[i].size();
  }
  EXPECT_GT(compared, 10000u);
}

}  // namespace
}  // namespace rheosim::hw
