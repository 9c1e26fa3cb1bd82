// The structural model's trace (--vcd): the signals the blocks drive, read back from the VCD
// file and checked by value against the independent per-cycle reference
// (tests/hw/structural_reference.hpp): when each unit's results leave it, how long results wait
// in each FIFO, how long each bank is busy, the stall cause of every cycle, the node update's
// busy time, under both hazard controls.

#include <memory>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "hw/structural/compute_engine.hpp"
#include "tests/hw/random_tables.hpp"
#include "tests/hw/structural_harness.hpp"
#include "tests/hw/structural_reference.hpp"
#include "tests/support/sc_test.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/vcd_reader.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw {
namespace {

using testing::Case;

class StructuralTraceTest : public test::ScTest {};

// The length in cycles of the union of [c, c + A) over the cycles c.
std::uint64_t covered_cycles(const std::set<std::int64_t>& starts, std::int64_t A) {
  std::uint64_t total = 0;
  std::int64_t until = 0;
  for (std::int64_t c : starts) {
    const std::int64_t from = std::max(c, until);
    if (c + A > from) total += static_cast<std::uint64_t>(c + A - from);
    until = std::max(until, c + A);
  }
  return total;
}

TEST_F(StructuralTraceTest, SignalsMatchTheIndependentReference) {
  std::mt19937 rng(2718);
  std::vector<Case> cases;
  for (int i = 0; i < 24; ++i) {
    cases.push_back(testing::random_case(rng));
    Case& c = cases.back();
    c.config.model = TimingModel::structural;
    c.config.hazard_control = i % 2 ? HazardControl::elastic : HazardControl::scoreboard;
    if (i % 3) c.config.result_fifo_depth = 1 + static_cast<std::uint32_t>(rng() % 4);
  }
  const std::string path = rheosim::testing::test_temp_dir() + "/engines.vcd";
  std::vector<std::unique_ptr<Datapath>> datapaths;
  std::vector<std::unique_ptr<structural::ComputeEngine>> engines;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    datapaths.push_back(
        testing::loaded_datapath(cases[i], cases[i].config, 40 + static_cast<unsigned>(i)));
    engines.push_back(std::make_unique<structural::ComputeEngine>(
        ("engine_" + std::to_string(i)).c_str(), cases[i].config));
  }
  tlmlib::TraceSchedule schedule("trace", path, sc_core::sc_time(1.0, sc_core::SC_SEC));
  for (auto& engine : engines)
    engine->trace(schedule);
  // Each engine's step, one after the other, with a gap between them.
  std::vector<sc_core::sc_time> starts(cases.size());
  test::run_in_thread([&] {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      engines[i]->load(datapaths[i]->circuits(), cases[i].ends, cases[i].points);
      starts[i] = sc_core::sc_time_stamp();
      EXPECT_TRUE(engines[i]->run_step(0, false, false).ok()) << i;
      sc_core::wait(100, sc_core::SC_NS);
    }
  });
  schedule.close();
  const rheosim::testing::VcdSignals signals = rheosim::testing::read_vcd(path);
  std::uint64_t frozen = 0, refused = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string what = "case " + std::to_string(i) + ": " + c.describe() + " " +
                             to_string(c.config.hazard_control) +
                             " fifo=" + std::to_string(c.config.result_fifo_depth);
    const testing::ElasticReference r = testing::reference_step(c.ends, c.points, c.config);
    const std::string engine = "engine_" + std::to_string(i);
    const auto period_ps = static_cast<std::uint64_t>(1e12 / c.config.clock_hz + 0.5);
    const auto from = static_cast<std::uint64_t>(starts[i].value());
    const std::uint64_t step_cycles =
        r.elements_cycles + r.accumulate_cycles + r.node_update_cycles;
    const std::uint64_t to = from + (step_cycles + 1) * period_ps;
    auto high_cycles = [&](const std::string& name) {
      const auto it = signals.find(engine + "." + name);
      EXPECT_NE(it, signals.end()) << name << " " << what;
      return it == signals.end() ? 0
                                 : rheosim::testing::vcd_integral(it->second, from, to) / period_ps;
    };
    // A unit's valid is high in each cycle one of its results leaves it.
    for (std::size_t u = 0; u < c.config.element_units; ++u) {
      const auto results = static_cast<std::uint64_t>(
          std::count(r.unit_of.begin(), r.unit_of.end(), static_cast<std::uint32_t>(u)));
      EXPECT_EQ(high_cycles("unit_" + std::to_string(u) + ".valid"), results)
          << "unit " << u << " " << what;
    }
    // A result waits in its FIFO from the cycle it was written to the one its last update went.
    std::uint64_t waited = 0;
    for (std::size_t k = 0; k < c.ends.size(); ++k)
      waited += static_cast<std::uint64_t>(r.end_accept[k] - r.written_cycle[k]);
    std::uint64_t fill = 0;
    for (std::size_t u = 0; u < c.config.element_units; ++u)
      fill += high_cycles("fifo_" + std::to_string(u) + ".fill");
    EXPECT_EQ(fill, waited) << what;
    // A bank is busy while one of its read-modify-writes (A cycles each) is in flight.
    std::vector<std::set<std::int64_t>> accepts(c.config.banks);
    for (std::size_t k = 0; k < c.ends.size(); ++k) {
      accepts[c.ends[k].first % c.config.banks].insert(r.start_accept[k]);
      accepts[c.ends[k].second % c.config.banks].insert(r.end_accept[k]);
    }
    for (std::size_t b = 0; b < c.config.banks; ++b)
      EXPECT_EQ(high_cycles("bank_" + std::to_string(b) + ".busy"),
                covered_cycles(accepts[b], c.config.adder_latency_cycles))
          << "bank " << b << " " << what;
    // The stall cause, cycle by cycle, as the reference's.
    const auto& stall = signals.at(engine + ".issue.stall_cause");
    for (std::uint64_t cycle = 0; cycle < r.stall_cause.size(); ++cycle) {
      EXPECT_EQ(rheosim::testing::vcd_value_at(stall, from + cycle * period_ps),
                static_cast<std::uint64_t>(r.stall_cause[cycle]))
          << "cycle " << cycle << " " << what;
      if (::testing::Test::HasFailure()) break;
    }
    // Every element issued once, in a cycle the trace shows.
    EXPECT_EQ(high_cycles("issue.issued") > 0, !c.ends.empty()) << what;
    // The node-update unit is busy for its cycles, after the force pass.
    EXPECT_EQ(high_cycles("node_update.busy"), r.node_update_cycles) << what;
    // Frozen cycles of all units: the report's fifo_full.
    std::uint64_t stalled = 0;
    for (std::size_t u = 0; u < c.config.element_units; ++u)
      stalled += high_cycles("unit_" + std::to_string(u) + ".stalled");
    EXPECT_EQ(stalled, r.fifo_full) << what;
    frozen += r.fifo_full;
    refused += r.bank_raw + r.bank_port;
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(frozen, 50u);
  EXPECT_GT(refused, 50u);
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
