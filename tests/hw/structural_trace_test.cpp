// The structural model's trace (--vcd): real signals (sc_trace) read back from the VCD file
// and checked by value against a separately written brute-force simulator of the issue rules
// (tests/hw/random_tables.hpp): how long each unit and bank is busy, the stall cause of every
// cycle, the elements issued, the result FIFO's fill, the node update's busy time.

#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "hw/structural/structural_model.hpp"
#include "tests/hw/random_tables.hpp"
#include "tests/support/sc_test.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/vcd_reader.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw {
namespace {

using testing::Case;

class StructuralTraceTest : public test::ScTest {};

// The length in cycles of the union of [c, c + A) over the cycles c.
std::uint64_t covered_cycles(const std::set<std::uint64_t>& starts, std::uint64_t A) {
  std::uint64_t total = 0, until = 0;
  for (std::uint64_t c : starts) {
    const std::uint64_t from = std::max(c, until);
    if (c + A > from) total += c + A - from;
    until = std::max(until, c + A);
  }
  return total;
}

TEST_F(StructuralTraceTest, SignalsMatchTheBruteForceIssueRules) {
  std::mt19937 rng(2718);
  std::vector<Case> cases;
  for (int i = 0; i < 24; ++i) {
    cases.push_back(testing::random_case(rng));
    cases.back().config.model = TimingModel::structural;
    if (i % 2) cases.back().config.result_fifo_depth = 1 + static_cast<std::uint32_t>(rng() % 6);
  }
  const std::string path = rheosim::testing::test_temp_dir() + "/engines.vcd";
  std::vector<std::unique_ptr<structural::ComputeEngine>> engines;
  for (std::size_t i = 0; i < cases.size(); ++i)
    engines.push_back(std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), cases[i].config));
  tlmlib::TraceSchedule schedule("trace", path, sc_core::sc_time(1.0, sc_core::SC_SEC));
  for (auto& engine : engines)
    engine->trace(schedule);
  // Each engine's pass and node update, one after the other, with a gap between them.
  std::vector<std::pair<sc_core::sc_time, sc_core::sc_time>> windows(cases.size());
  std::vector<std::uint64_t> node_update(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      engines[i]->load(cases[i].ends, cases[i].points);
      windows[i].first = sc_core::sc_time_stamp();
      engines[i]->force_pass();
      node_update[i] = engines[i]->node_update();
      windows[i].second = sc_core::sc_time_stamp();
      sc_core::wait(100, sc_core::SC_NS);
    }
  });
  schedule.close();
  const rheosim::testing::VcdSignals signals = rheosim::testing::read_vcd(path);
  StallCycles seen;
  std::size_t high_ii = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string what = "case " + std::to_string(i) + ": " + c.describe();
    const testing::Reference r = testing::brute_force(c.ends, c.points, c.config);
    const std::string engine = "engine_" + std::to_string(i);
    const auto period_ps = static_cast<std::uint64_t>(1e12 / c.config.clock_hz + 0.5);
    ASSERT_EQ(period_ps * static_cast<std::uint64_t>(c.config.clock_hz + 0.5),
              static_cast<std::uint64_t>(1e12))
        << "the test needs a period of whole picoseconds";
    const std::uint64_t from = static_cast<std::uint64_t>(windows[i].first.value());
    const std::uint64_t to = static_cast<std::uint64_t>(windows[i].second.value());
    auto cycles_high = [&](const std::string& name) {
      const auto it = signals.find(engine + "." + name);
      EXPECT_NE(it, signals.end()) << name << " " << what;
      return it == signals.end() ? 0
                                 : rheosim::testing::vcd_integral(it->second, from, to) / period_ps;
    };
    // A unit is busy II cycles for every element it takes.
    for (std::size_t u = 0; u < c.config.element_units; ++u)
      EXPECT_EQ(cycles_high("unit_" + std::to_string(u) + ".busy"),
                r.unit_elements[u] * c.config.initiation_interval)
          << "unit " << u << " " << what;
    // A bank is busy while one of its read-modify-writes (A cycles each) is in flight.
    for (std::size_t b = 0; b < c.config.banks; ++b)
      EXPECT_EQ(cycles_high("fabric.bank_" + std::to_string(b) + ".busy"),
                covered_cycles(r.port_claims[b], c.config.adder_latency_cycles))
          << "bank " << b << " " << what;
    // Every element issued once, in a cycle the trace shows.
    EXPECT_EQ(cycles_high("issue.issued"), c.ends.size()) << what;
    // The stall cause, cycle by cycle, as the reference's.
    const auto& stall = signals.at(engine + ".issue.stall_cause");
    for (std::uint64_t cycle = 0; cycle < r.stall_cause.size(); ++cycle) {
      const std::uint64_t t = from + cycle * period_ps;
      EXPECT_EQ(rheosim::testing::vcd_value_at(stall, t),
                static_cast<std::uint64_t>(r.stall_cause[cycle]))
          << "cycle " << cycle << " " << what;
      if (::testing::Test::HasFailure()) break;
    }
    EXPECT_EQ(rheosim::testing::vcd_value_at(stall, from + r.stall_cause.size() * period_ps), 0u)
        << what;
    // Every result holds a FIFO entry from leaving its pipeline until its last update is
    // written back: A cycles, one more when both ends share a bank. Never more than the depth.
    std::uint64_t held_cycles = 0;
    for (const auto& [s, e] : c.ends)
      held_cycles += c.config.adder_latency_cycles + (s % c.config.banks == e % c.config.banks);
    EXPECT_EQ(cycles_high("fabric.fifo.fill"), held_cycles) << what;
    if (c.config.result_fifo_depth > 0) {
      for (const auto& [t, fill] : signals.at(engine + ".fabric.fifo.fill")) {
        EXPECT_LE(fill, c.config.result_fifo_depth) << "at " << t << " ps " << what;
      }
    }
    // The node-update unit is busy for its cycles, after the force pass.
    EXPECT_EQ(cycles_high("node_update.busy"), node_update[i]) << what;
    EXPECT_EQ(node_update[i], node_update_cycles(c.points, c.config)) << what;
    seen.memory_port += r.memory_port;
    seen.raw_hazard += r.raw_hazard;
    seen.bank_conflict += r.bank_conflict;
    seen.backpressure += r.backpressure;
    high_ii += c.config.initiation_interval > 1;
  }
  // The cases cover every cause and II > 1.
  EXPECT_GT(seen.memory_port, 20u);
  EXPECT_GT(seen.raw_hazard, 20u);
  EXPECT_GT(seen.bank_conflict, 20u);
  EXPECT_GT(seen.backpressure, 20u);
  EXPECT_GT(high_ii, 5u);
}

TEST_F(StructuralTraceTest, ATraceFileThatCannotBeWrittenIsNamed) {
  try {
    tlmlib::TraceSchedule schedule("trace", "/nonexistent-dir/x.vcd",
                                   sc_core::sc_time(1.0, sc_core::SC_SEC));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.vcd: cannot write the trace"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rheosim::hw
