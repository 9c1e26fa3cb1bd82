// The analytic issue-slot model against an independent brute-force reference: a plain
// cycle-by-cycle simulator (tests/hw/random_tables.hpp) written from the rules documented in
// step_timing.hpp and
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

using testing::brute_force;
using testing::Case;
using testing::Ends;
using testing::random_case;
using testing::Reference;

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

// The lowest-numbered free unit takes the next element. One element a cycle into four units
// with II = 3: when the fourth element comes, unit 0 (free again since that cycle) and unit 3
// (never used) are free, and unit 0 takes it; so element k goes to unit k mod 3 and unit 3
// never gets one. With demand that varies from cycle to cycle, the units taken are the
// lowest-numbered of those free then, worked out cycle by cycle below.
TEST(IssueRules, TheLowestNumberedFreeUnitIsServedFirst) {
  issue::UnitPool steady(4, 3);
  for (std::int64_t k = 0; k < 12; ++k) {
    ASSERT_EQ(steady.free_units(k), k < 3 ? 4u - static_cast<std::uint32_t>(k) : 2u) << k;
    EXPECT_EQ(steady.take(k), static_cast<std::uint32_t>(k % 3)) << "element " << k;
  }
  // Three units, II = 2. Cycle 0 takes three (0, 1, 2: all busy until 2); cycle 2 takes two
  // (0, 1: busy until 4; unit 2 is free); cycle 3 takes one (2, the only free one: until 5);
  // cycle 4 takes one (0; unit 1 is free too); cycle 5 takes two (1 and 2).
  issue::UnitPool uneven(3, 2);
  const std::vector<std::pair<std::int64_t, std::vector<std::uint32_t>>> cycles = {
      {0, {0, 1, 2}}, {2, {0, 1}}, {3, {2}}, {4, {0}}, {5, {1, 2}}};
  for (const auto& [cycle, want] : cycles) {
    ASSERT_GE(uneven.free_units(cycle), want.size()) << "cycle " << cycle;
    for (std::uint32_t unit : want)
      EXPECT_EQ(uneven.take(cycle), unit) << "cycle " << cycle;
  }
  EXPECT_EQ(uneven.free_units(5), 0u);
  EXPECT_EQ(uneven.next_free(), 6);
}

}  // namespace
}  // namespace rheosim::hw
