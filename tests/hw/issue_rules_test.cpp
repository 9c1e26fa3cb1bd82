// The analytic issue-slot model against an independent brute-force reference: a plain
// cycle-by-cycle simulator written here from the rules documented in step_timing.hpp and
// issue_rules.hpp, sharing no code with them. It keeps every bank-port claim ever made (a set
// per bank), looks at every unit every cycle and never skips a cycle, so a scoreboard that
// forgets a claim, mis-banks an end point or skips a stall cycle shows up as a difference.

#include <random>
#include <set>

#include <gtest/gtest.h>

#include "hw/timing/step_timing.hpp"
#include "sw/driver/issue_rules.hpp"
#include "tests/hw/random_tables.hpp"

namespace rheosim::hw {
namespace {

using testing::Case;
using testing::Ends;
using testing::random_case;

struct Reference {
  std::uint64_t elements_cycles = 0, accumulate_cycles = 0, issue_span_cycles = 0;
  std::uint64_t memory_port = 0, raw_hazard = 0, bank_conflict = 0;
};

Reference brute_force(const Ends& ends, std::size_t points, const AcceleratorConfig& c) {
  const std::uint64_t D = c.pipeline_depth_cycles, A = c.adder_latency_cycles;
  const std::uint64_t II = c.initiation_interval;
  const std::uint32_t B = c.banks;
  const std::uint32_t read_ports = c.node_read_ports ? c.node_read_ports : 2 * c.element_units;
  std::vector<std::uint64_t> unit_busy_until(c.element_units, 0);  // free when <= cycle
  std::vector<std::uint64_t> point_last_done(points, 0);           // the last update's adder exit
  std::vector<std::set<std::uint64_t>> port_claims(B);  // every cycle a bank's port was used
  Reference r;
  std::uint64_t last_issue = 0, last_done = 0;
  std::size_t next = 0;
  for (std::uint64_t cycle = 0; next < ends.size(); ++cycle) {
    std::uint32_t reads = 0;
    int cause = 0;
    while (next < ends.size()) {
      std::size_t unit = unit_busy_until.size();
      for (std::size_t u = 0; u < unit_busy_until.size(); ++u)
        if (unit_busy_until[u] <= cycle) {
          unit = u;
          break;
        }
      if (unit == unit_busy_until.size()) break;  // every unit busy: not a stall
      const std::uint32_t s = ends[next].first, e = ends[next].second;
      const std::uint64_t start_update = cycle + D;
      const std::uint64_t end_update = start_update + (s % B == e % B ? 1 : 0);
      if (reads + 2 > read_ports) {
        cause = 1;
      } else if (point_last_done[s] > start_update || point_last_done[e] > end_update) {
        cause = 2;
      } else if (port_claims[s % B].count(start_update) || port_claims[e % B].count(end_update)) {
        cause = 3;
      }
      if (cause) break;
      port_claims[s % B].insert(start_update);
      port_claims[e % B].insert(end_update);
      point_last_done[s] = start_update + A;
      point_last_done[e] = end_update + A;
      last_done = std::max({last_done, start_update + A, end_update + A});
      unit_busy_until[unit] = cycle + II;
      reads += 2;
      last_issue = cycle;
      ++next;
    }
    r.memory_port += cause == 1;
    r.raw_hazard += cause == 2;
    r.bank_conflict += cause == 3;
  }
  r.elements_cycles = last_issue + D;
  r.accumulate_cycles = last_done - r.elements_cycles;
  r.issue_span_cycles = last_issue + II;
  return r;
}

TEST(IssueRules, AnalyticModelEqualsTheBruteForceReference) {
  std::mt19937 rng(20261215);
  Reference totals;
  for (int trial = 0; trial < 600; ++trial) {
    const Case c = random_case(rng);
    const StepTiming t = banked_step_timing(c.ends, c.points, c.config);
    const Reference r = brute_force(c.ends, c.points, c.config);
    ASSERT_EQ(t.elements_cycles, r.elements_cycles) << "trial " << trial << ": " << c.describe();
    ASSERT_EQ(t.accumulate_cycles, r.accumulate_cycles)
        << "trial " << trial << ": " << c.describe();
    ASSERT_EQ(t.issue_span_cycles, r.issue_span_cycles)
        << "trial " << trial << ": " << c.describe();
    ASSERT_EQ(t.stalls.memory_port, r.memory_port) << "trial " << trial << ": " << c.describe();
    ASSERT_EQ(t.stalls.raw_hazard, r.raw_hazard) << "trial " << trial << ": " << c.describe();
    ASSERT_EQ(t.stalls.bank_conflict, r.bank_conflict) << "trial " << trial << ": " << c.describe();
    totals.memory_port += r.memory_port;
    totals.raw_hazard += r.raw_hazard;
    totals.bank_conflict += r.bank_conflict;
  }
  // The tables exercised every cause, many times over.
  EXPECT_GT(totals.memory_port, 1000u);
  EXPECT_GT(totals.raw_hazard, 1000u);
  EXPECT_GT(totals.bank_conflict, 1000u);
}

TEST(IssueRules, BankPortRemembersAnElementsTwoClaims) {
  // An element with both ends in bank 0 takes its port at t and t + 1; the next element must
  // find both taken, whichever of its updates asks.
  issue::HazardScoreboard board(8, 3, 2);
  EXPECT_EQ(board.check(0, 2, 10), issue::Block::none);
  EXPECT_EQ(board.claim(0, 2, 10), 14);                           // end point: t + 1 + A
  EXPECT_EQ(board.check(4, 1, 10), issue::Block::bank_conflict);  // bank 0 at t
  EXPECT_EQ(board.check(1, 4, 10), issue::Block::bank_conflict);  // bank 0 at t (end, other bank)
  EXPECT_EQ(board.check(1, 3, 10), issue::Block::none);           // bank 1 twice: t, t + 1
  EXPECT_EQ(board.check(4, 1, 11), issue::Block::bank_conflict);  // bank 0 at t + 1
  EXPECT_EQ(board.check(4, 1, 12), issue::Block::none);
  EXPECT_EQ(board.check(2, 5, 12), issue::Block::raw_hazard);  // point 2 busy until 14
  EXPECT_EQ(board.check(2, 5, 14), issue::Block::none);
}

TEST(IssueRules, UnitPoolFreesAfterTheInitiationInterval) {
  issue::UnitPool units(2, 3);
  EXPECT_EQ(units.free_units(0), 2u);
  EXPECT_EQ(units.take(0), 0u);
  EXPECT_EQ(units.take(1), 1u);
  EXPECT_EQ(units.free_units(2), 0u);
  EXPECT_EQ(units.next_free(), 3);
  EXPECT_EQ(units.free_units(3), 1u);
  EXPECT_EQ(units.free_units(4), 2u);
}

}  // namespace
}  // namespace rheosim::hw
