// The element circuit's schedule (hw/timing/circuit_schedule.hpp): its critical path against
// the longest path found by brute force over the operator graph (every path from an input to
// an output enumerated), a multiply widened past one DSP48E2 tile (27 x 18) growing its latency
// and D by as much, and the delay lines the resource model charges.

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hw/numerics/operator_graph.hpp"
#include "hw/resources/resource_model.hpp"
#include "hw/timing/circuit_schedule.hpp"

namespace rheosim::hw {
namespace {

struct Path {
  std::uint64_t cycles = 0;
  std::vector<int> ops;  // from the inputs to the output
};

// Every path ending in operation i, walked back through every operand: the longest.
Path longest_path_to(const OperatorGraph& g, const std::vector<std::uint32_t>& latency, int i) {
  Path best;
  const GraphOp& op = g.ops[static_cast<std::size_t>(i)];
  for (int k = 0; k < operand_count(op.kind); ++k) {
    const int v = op.operands[k];
    if (g.is_input(v)) continue;
    const Path p = longest_path_to(g, latency, v - g.input_count());
    if (p.cycles > best.cycles) best = p;
  }
  best.cycles += latency[static_cast<std::size_t>(i)];
  best.ops.push_back(i);
  return best;
}

Path longest_path(const OperatorGraph& g, const std::vector<std::uint32_t>& latency) {
  Path best;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    if (!g.ops[i].output) continue;
    const Path p = longest_path_to(g, latency, static_cast<int>(i));
    if (p.cycles > best.cycles) best = p;
  }
  return best;
}

CircuitSchedule schedule(const FixedPointConfig& fixed, double clock_hz = 200e6,
                         std::uint32_t depth = 0) {
  return schedule_circuit(element_circuit_graph(), fixed, OperatorLibrary::builtin(), clock_hz,
                          DspShape{}, depth);
}

FixedPointConfig uniform(const char* format) {
  FixedPointConfig f;
  for (FixedFormat& x : f.formats)
    x = FixedFormat::parse(format);
  return f;
}

TEST(CircuitSchedule, CriticalPathIsTheLongestPathByBruteForce) {
  std::vector<FixedPointConfig> sets = {FixedPointConfig{}, uniform("Q8.19"), uniform("Q16.40")};
  // Random per-operator formats, so that other paths compete.
  std::mt19937_64 rng(26);
  for (int n = 0; n < 20; ++n) {
    FixedPointConfig f = uniform("Q10.30");
    for (const std::string& name : refinable_operator_names()) {
      const int m = 2 + static_cast<int>(rng() % 14), frac = 8 + static_cast<int>(rng() % 40);
      f.operators[name] = FixedFormat{m, frac};
    }
    sets.push_back(f);
  }
  for (double clock_hz : {100e6, 200e6, 400e6})
    for (const FixedPointConfig& f : sets) {
      const CircuitSchedule s = schedule(f, clock_hz);
      const Path want = longest_path(element_circuit_graph(), s.latency);
      EXPECT_EQ(s.critical_depth, want.cycles);
      EXPECT_EQ(s.depth, s.critical_depth);
      // The path the schedule names is a chain of operands as long as the longest.
      std::uint64_t named = 0;
      for (std::size_t k = 0; k < s.critical_path.size(); ++k) {
        const int i = s.critical_path[k];
        named += s.latency[static_cast<std::size_t>(i)];
        if (k == 0) continue;
        const GraphOp& op = element_circuit_graph().ops[static_cast<std::size_t>(i)];
        const int previous = element_circuit_graph().input_count() + s.critical_path[k - 1];
        EXPECT_GE(std::count(op.operands, op.operands + 3, previous), 1) << op.name;
      }
      EXPECT_EQ(named, want.cycles);
      // Every operation starts once its operands are ready.
      for (std::size_t i = 0; i < s.start.size(); ++i)
        EXPECT_EQ(s.ready[i], s.start[i] + s.latency[i]);
    }
}

TEST(CircuitSchedule, WideningAMultiplyPastADspTileRaisesItsLatencyAndD) {
  // f e = (f / l) d: 18 x 27 bits is one 27 x 18 block (turned); 19 x 27 needs two.
  FixedPointConfig f;
  f.operators["d"] = FixedFormat::parse("Q-2.29");                 // 27 bits
  f.operators["force_over_length"] = FixedFormat::parse("Q8.10");  // 18 bits
  const OperatorGraph& g = element_circuit_graph();
  const std::size_t terms = static_cast<std::size_t>(g.find("force_terms", 0) - g.input_count());
  const CircuitSchedule one = schedule(f);
  f.operators["force_over_length"] = FixedFormat::parse("Q8.11");  // 19 bits
  const CircuitSchedule two = schedule(f);
  EXPECT_EQ(dsp_tiles(18, 27, DspShape{}), 1u);
  EXPECT_EQ(dsp_tiles(19, 27, DspShape{}), 2u);
  EXPECT_GT(two.latency[terms], one.latency[terms]);
  // The product ends every path to the force terms: D grows by its latency's growth.
  EXPECT_EQ(two.critical_depth - one.critical_depth, two.latency[terms] - one.latency[terms]);
  EXPECT_GT(two.critical_depth, one.critical_depth);
}

TEST(CircuitSchedule, DelayLinesAreChargedAndGrowWithD) {
  AcceleratorConfig c;
  c.number_format = NumberFormat::fixed;
  const CircuitSchedule at_critical = schedule_element_circuit(c);
  c.pipeline_depth_cycles = at_critical.critical_depth;
  const ObjectSize size{1000, 4000, 1, 8, 0};
  const ResourceEstimate e = estimate_resources(c, size, CostTable::builtin());
  EXPECT_EQ(e.delay_line_bits_per_circuit, at_critical.delay_line_bits());
  // d, carried from its difference to the force terms, alone is 3 x 64 bits for over 100 cycles.
  EXPECT_GT(e.delay_line_bits_per_circuit, 3u * 64 * 100);
  c.pipeline_depth_cycles = at_critical.critical_depth + 100;
  const ResourceEstimate longer = estimate_resources(c, size, CostTable::builtin());
  // The three force terms alone are carried 100 cycles more.
  EXPECT_GE(
      longer.delay_line_bits_per_circuit,
      e.delay_line_bits_per_circuit + 100u * 3 * c.fixed_point.format(FixedSignal::force).width());
  EXPECT_GT(longer.element_circuits.lut + longer.element_circuits.ff,
            e.element_circuits.lut + e.element_circuits.ff);
}

TEST(CircuitSchedule, AClockTheLibraryCannotMeetIsRefusedNamingIt) {
  for (double clock_hz : {2e9, 700e6}) {
    try {
      schedule(FixedPointConfig{}, clock_hz);
      ADD_FAILURE() << "scheduled at " << clock_hz;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("accelerator.clock_hz"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace rheosim::hw
