// The fixed-point datapath's resources and timing by word length: DSP tilings worked out by
// hand, the operator list against the kernel's (counted by hand from element_kernel.hpp),
// costs that never fall when a format gains bits, and the per-format timing defaults.

#include <fstream>
#include <map>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "hw/numerics/fixed_circuit.hpp"
#include "hw/resources/resource_model.hpp"
#include "hw/timing/format_timing.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::hw {
namespace {

FixedPointConfig uniform(int integer_bits, int fraction_bits) {
  FixedPointConfig f;
  for (FixedFormat& format : f.formats)
    format = {integer_bits, fraction_bits};
  return f;
}

TEST(WordLength, MultiplierTilingsOf27x18Blocks) {
  const DspShape dsp48e2;  // 27 x 18, signed
  // A word on a P-bit signed port: its top chunk takes up to P bits, each chunk below it P - 1
  // (unsigned, zero-extended). Counted here by cutting the word off chunk by chunk.
  auto chunks = [](int bits, int port) {
    std::uint64_t n = 1;
    for (int rest = bits; rest > port; rest -= port - 1)
      ++n;
    return n;
  };
  for (int a = 1; a <= 80; ++a)
    for (int b = 1; b <= 80; ++b)
      ASSERT_EQ(dsp_tiles(a, b, dsp48e2),
                std::min(chunks(a, 27) * chunks(b, 18), chunks(b, 27) * chunks(a, 18)))
          << a << "x" << b;
  struct Case {
    int a, b;
    std::uint64_t blocks;
  };
  // Worked by hand, cutting from the bottom: 36 x 27 turned is 27 on A and 36 = 17 + 17 + a
  // signed top of 2 on B (ceil(36/18) = 2 would put 18 unsigned bits into a signed 18-bit
  // port); 44 x 35 is 26 + 18 on A and 17 + 18 on B; 64 x 64 is 26 + 26 + 12 on A and
  // 17 + 17 + 17 + 13 on B.
  for (const Case& c :
       {Case{27, 18, 1}, Case{18, 27, 1}, Case{1, 1, 1}, Case{28, 18, 2}, Case{27, 19, 2},
        Case{27, 27, 2}, Case{36, 27, 3}, Case{27, 36, 3}, Case{35, 27, 2}, Case{44, 35, 4},
        Case{45, 36, 6}, Case{64, 64, 12}, Case{18, 18, 1}, Case{55, 18, 3}})
    EXPECT_EQ(dsp_tiles(c.a, c.b, dsp48e2), c.blocks) << c.a << "x" << c.b;
  // The block shape is the cost table's: 26 x 17 blocks tile 26 x 17 in one, 27 x 18 in 4.
  const DspShape smaller{26, 17};
  EXPECT_EQ(dsp_tiles(26, 17, smaller), 1u);
  EXPECT_EQ(dsp_tiles(27, 18, smaller), 2u);  // turned: 18 on A, 27 = 16 + 11 on B
  EXPECT_THROW(dsp_tiles(0, 18, dsp48e2), std::invalid_argument);
}

TEST(WordLength, CostTableHoldsTheBlockShapeAndRejectsBadOnes) {
  const CostTable t = CostTable::builtin();
  EXPECT_EQ(t.fixed_point.dsp_shape.a_bits, 27);
  EXPECT_EQ(t.fixed_point.dsp_shape.b_bits, 18);
  const std::string path = testing::test_temp_dir() + "/costs.json";
  std::ofstream(path) << R"({"fixed_point": {"dsp_a_bits": 26, "dsp_b_bits": 17}})";
  const CostTable edited = CostTable::from_file(path);
  EXPECT_EQ(edited.fixed_point.dsp_shape.a_bits, 26);
  EXPECT_EQ(edited.fixed_point.dsp_shape.b_bits, 17);
  EXPECT_EQ(edited.fixed_point.adder_lut_per_bit, t.fixed_point.adder_lut_per_bit);
  for (const auto& [bad, key] :
       {std::pair<const char*, const char*>{R"({"fixed_point": {"dsp_a_bits": 0}})", "dsp_a_bits"},
        {R"({"fixed_point": {"dsp_b_bits": 1}})", "dsp_b_bits"},
        {R"({"fixed_point": {"dsp_b_bits": 17.5}})", "dsp_b_bits"},
        {R"({"fixed_point": {"adder_lut_per_bit": -1}})", "adder_lut_per_bit"},
        {R"({"fixed_point": {"dsp_bits": 27}})", "dsp_bits"},
        {R"({"operators": {"fixed": {"mul": {"dsp": 9}}}})", ""}}) {
    std::ofstream(path) << bad;
    try {
      CostTable::from_file(path);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      // A per-operator price for fixed point would be ignored: refused, pointing at fixed_point.
      const std::string named = *key ? std::string(".fixed_point.") + key : ".operators.fixed";
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  }
}

// evaluate_element, read by hand: 6 differences (3 of positions, 3 of velocities), 2 + 2
// adds in |d|^2 and d.dv, l - D and (l - D) - L with damper-length operands, and
// k1 (..) + c1 ldot; 6 products of differences, ldot, f / l and three f e (intermediate x
// intermediate) and four with a material constant (k1, c1, 1/(c1 + c2), c2).
TEST(WordLength, ElementCircuitIsTheKernelsOperatorList) {
  const std::vector<FixedOp>& ops = fixed_element_circuit();
  std::map<std::string, int> by;
  for (const FixedOp& op : ops) {
    const bool unary = op.kind == FixedOpKind::sqrt || op.kind == FixedOpKind::reciprocal;
    std::string key = std::string(to_string(op.kind)) + " " + to_string(op.a);
    if (!unary) key += " " + std::string(to_string(op.b));
    ++by[key];
  }
  const std::map<std::string, int> expected = {
      {"add position position", 3},
      {"add velocity velocity", 3},
      {"add intermediate intermediate", 5},
      {"add intermediate damper_length", 2},
      {"mul intermediate intermediate", 11},
      {"mul material intermediate", 3},  // k1 (..), c1 ldot, c2 Ddot
      {"mul intermediate material", 1},  // (..) / (c1 + c2)
      {"sqrt intermediate", 1},
      {"reciprocal intermediate", 1},
      {"compare intermediate intermediate", 2},    // l, l - D
      {"compare damper_length damper_length", 1},  // D
  };
  EXPECT_EQ(by, expected);
  // The same totals as the float datapath's operator count (tests/hw/operator_count_test.cpp
  // holds that against the kernel itself).
  const OperatorCounts n = element_circuit_operators();
  EXPECT_EQ(ops.size(), n.add + n.mul + n.div + n.sqrt + n.cmp);
  int force_outputs = 0;
  for (const FixedOp& op : ops)
    force_outputs += op.result == FixedSignal::force;
  EXPECT_EQ(force_outputs, 3);
}

TEST(WordLength, NodeUpdateLaneMultipliesByDtOverM) {
  const std::vector<FixedOp>& ops = fixed_node_update_lane();
  const OperatorCounts f = node_update_lane_operators();
  std::uint32_t add = 0, mul = 0, other = 0;
  for (const FixedOp& op : ops)
    (op.kind == FixedOpKind::add ? add : op.kind == FixedOpKind::mul ? mul : other) += 1;
  EXPECT_EQ(mul, f.mul) << "dt/m x F replaces / m then x dt: the float lane's 7 multipliers";
  EXPECT_EQ(add + 1, f.add) << "no finiteness check in fixed point";
  EXPECT_EQ(other, 0u) << "no divider";
}

TEST(WordLength, DspBlocksOfUniformFormatsFollowTheTiling) {
  const ObjectSize size{1000, 3000, 2, 12, 0};
  AcceleratorConfig c;
  c.number_format = NumberFormat::fixed;
  c.element_units = 4;
  c.node_update_lanes = 2;
  const CostTable costs = CostTable::builtin();
  // Every class in one width W: 15 multipliers of W x W per circuit and 7 per lane (54 bits:
  // 26 + 26 + 2 on the A port, 17 + 17 + 17 + 3 on the B port, 12 blocks).
  for (const auto& [m, n, tiles] :
       {std::array<int, 3>{1, 17, 1}, {10, 17, 2}, {8, 56, 12}, {16, 16, 4}, {20, 34, 12}}) {
    c.fixed_point = uniform(m, n);
    const ResourceEstimate e = estimate_resources(c, size, costs);
    EXPECT_EQ(e.element_circuits.dsp, 4.0 * 15 * tiles) << "Q" << m << "." << n;
    EXPECT_EQ(e.node_update.dsp, 2.0 * 7 * tiles) << "Q" << m << "." << n;
    EXPECT_EQ(e.accumulation.dsp, 0.0);
    EXPECT_EQ(e.total.dsp, e.element_circuits.dsp + e.node_update.dsp);
  }
}

TEST(WordLength, FixedWordsAsWideAsFloatsTakeTheFloatsMemory) {
  // The memories' layout is the same in every format; only the words' widths differ. All
  // fixed-point classes 64 (32) bits wide: float64's (float32's) blocks exactly.
  const CostTable costs = CostTable::builtin();
  for (const ObjectSize& size : {ObjectSize{8000, 66120, 1, 18, 0}, ObjectSize{100, 300, 3, 6, 0},
                                 ObjectSize{20000, 150000, 5, 18, 0}}) {
    for (std::uint32_t units : {1u, 16u, 64u}) {
      AcceleratorConfig c;
      c.element_units = units;
      for (const auto& [format, m, n] :
           {std::tuple<NumberFormat, int, int>{NumberFormat::float64, 8, 56},
            {NumberFormat::float32, 8, 24}}) {
        c.number_format = format;
        const ResourceEstimate floating = estimate_resources(c, size, costs);
        c.number_format = NumberFormat::fixed;
        c.fixed_point = uniform(m, n);
        const ResourceEstimate fixed = estimate_resources(c, size, costs);
        EXPECT_EQ(fixed.memory_blocks, floating.memory_blocks) << to_string(format);
        EXPECT_EQ(fixed.memories.block_ram_bits, floating.memories.block_ram_bits);
        EXPECT_EQ(fixed.memories.lut, floating.memories.lut);
        EXPECT_EQ(fixed.memories.ff, floating.memories.ff);
      }
    }
  }
}

TEST(WordLength, FloatFormatsKeepTheirFigures) {
  // N = 100 points, K = 300 elements, one material, the default banked design (16 units, 32
  // read ports, 64 banks), float64, from the memory map by hand in blocks of 36864 bits:
  // element table 300 x (96 + 64) -> 2; D, dD/dt 300 x 64 -> 1 + 1; x, v 100 x 384 -> 2, in
  // 16 dual-port copies -> 32; 64 banks of 2 points x 192 -> 64; materials 256 -> 1; x0, mass,
  // mode 100 x 258 -> 1; external forces 100 x 192 -> 1: 103 blocks.
  const CostTable costs = CostTable::builtin();
  AcceleratorConfig c;
  const ResourceEstimate e = estimate_resources(c, ObjectSize{100, 300, 1, 6, 0}, costs);
  EXPECT_EQ(e.memory_blocks, 103u);
  // Port logic: 2 x 160 + 2 x 64 + 2 x 64 + 32 x 384 + 64 x 2 x 192 + 256 + 256 + 192 bits.
  const double port_bits = 320 + 128 + 128 + 32 * 384 + 64 * 2 * 192 + 256 + 256 + 192;
  EXPECT_DOUBLE_EQ(e.memories.lut, port_bits * costs.port_lut_per_bit);
  // The operators at the table's float prices: 16 circuits of 13 adders, 15 multipliers...
  const auto& f64 = costs.operators.at("float64");
  EXPECT_DOUBLE_EQ(e.element_circuits.dsp, 16 * (13 * f64.at("add").dsp + 15 * f64.at("mul").dsp));
  EXPECT_DOUBLE_EQ(e.accumulation.lut, 16 * 6 * f64.at("add").lut);
  EXPECT_FALSE(e.to_json().contains("fixed_point"));
}

TEST(WordLength, ForceSumMemoriesTakeTheAccumulatorsWidth) {
  // Every class Q8.24 (32 bits) but the accumulator, Q24.40 (64 bits): the banks' running sums
  // and the external forces (both accumulator words) are twice as wide as a force. N = 1000
  // points, K = 3000 elements, 2 materials, 4 units (8 read ports), 4 banks; the memory map by
  // hand in blocks of 36864 bits: element table 3000 x (96 + 32) -> 11; D, dD/dt 3000 x 32
  // -> 3 + 3; x, v 1000 x 192 -> 6, in 4 dual-port copies -> 24; 4 banks of 250 points x 192
  // -> 2 each, 8; materials 2 x 128 -> 1; x0, mass, mode 1000 x 130 -> 4; external forces
  // 1000 x 192 -> 6: 60 blocks. (Force-wide sums would take 1 block a bank and 3 for the
  // external forces: 53.)
  const CostTable costs = CostTable::builtin();
  ASSERT_EQ(costs.block_bits, 36864.0);
  AcceleratorConfig c;
  c.number_format = NumberFormat::fixed;
  c.fixed_point = uniform(8, 24);
  c.fixed_point.format(FixedSignal::accumulator) = {24, 40};
  c.element_units = 4;
  c.banks = 4;
  const ResourceEstimate e = estimate_resources(c, ObjectSize{1000, 3000, 2, 12, 0}, costs);
  EXPECT_EQ(e.memory_blocks, 60u);
  EXPECT_EQ(e.memories.block_ram_bits, 60 * 36864.0);
  // Port logic: 2 x 128 + 2 x 32 + 2 x 32 + 8 x 192 + 4 x 2 x 192 + 128 + 128 + 192 bits.
  const double port_bits = 256 + 64 + 64 + 8 * 192 + 4 * 2 * 192 + 128 + 128 + 192;
  EXPECT_DOUBLE_EQ(e.memories.lut, port_bits * costs.port_lut_per_bit);
  EXPECT_DOUBLE_EQ(e.memories.ff, port_bits * costs.port_ff_per_bit);
}

// More fraction bits in any one class never cost fewer resources or cycles.
TEST(WordLength, MoreFractionBitsNeverCostLess) {
  const CostTable costs = CostTable::builtin();
  const ObjectSize size{8000, 66120, 2, 18, 60000};
  for (const Fabric fabric : {Fabric::banked, Fabric::spatial}) {
    AcceleratorConfig c;
    c.number_format = NumberFormat::fixed;
    c.fabric = fabric;
    c.fixed_point = uniform(12, 4);
    for (int s = 0; s < kFixedSignalCount; ++s) {
      const auto signal = static_cast<FixedSignal>(s);
      FixedPointConfig f = c.fixed_point;
      Resources before = estimate_resources(c, size, costs).total;
      FormatTiming timing_before = default_format_timing(NumberFormat::fixed, f);
      FixedPointConfig narrower = f;
      bool grew = false;
      for (int n = 5; 12 + n <= 64; ++n) {
        f.format(signal).fraction_bits = n;
        AcceleratorConfig wider = c;
        wider.fixed_point = f;
        const Resources after = estimate_resources(wider, size, costs).total;
        const FormatTiming timing = default_format_timing(NumberFormat::fixed, f);
        const std::string at = std::string(to_string(signal)) + " Q12." + std::to_string(n);
        EXPECT_GE(after.dsp, before.dsp) << at;
        EXPECT_GE(after.lut, before.lut) << at;
        EXPECT_GE(after.ff, before.ff) << at;
        EXPECT_GE(after.block_ram_bits, before.block_ram_bits) << at;
        EXPECT_GE(timing.pipeline_depth_cycles, timing_before.pipeline_depth_cycles) << at;
        EXPECT_GE(timing.adder_latency_cycles, timing_before.adder_latency_cycles) << at;
        // And so does every single operator, in cost and in latency.
        for (const std::vector<FixedOp>* ops :
             {&fixed_element_circuit(), &fixed_node_update_lane()}) {
          const std::vector<std::uint32_t> latency = fixed_operator_latencies(*ops, f);
          const std::vector<std::uint32_t> latency_before =
              fixed_operator_latencies(*ops, narrower);
          for (std::size_t i = 0; i < ops->size(); ++i) {
            const Resources op = fixed_operator_cost((*ops)[i], f, costs.fixed_point);
            const Resources op_before = fixed_operator_cost((*ops)[i], narrower, costs.fixed_point);
            const std::string which =
                at + ", operator " + std::to_string(i) + " (" + to_string((*ops)[i].kind) + ")";
            EXPECT_GE(op.dsp, op_before.dsp) << which;
            EXPECT_GE(op.lut, op_before.lut) << which;
            EXPECT_GE(op.ff, op_before.ff) << which;
            EXPECT_GE(latency[i], latency_before[i]) << which;
          }
        }
        narrower = f;
        grew = grew || after.lut > before.lut || after.ff > before.ff;
        before = after;
        timing_before = timing;
      }
      EXPECT_TRUE(grew) << to_string(signal) << " costs nothing however wide";
    }
  }
}

TEST(WordLength, OperatorLatencies) {
  // Adders: 48 bits a cycle.
  EXPECT_EQ(fixed_adder_latency_cycles(1), 1u);
  EXPECT_EQ(fixed_adder_latency_cycles(48), 1u);
  EXPECT_EQ(fixed_adder_latency_cycles(49), 2u);
  EXPECT_EQ(fixed_adder_latency_cycles(96), 2u);
  EXPECT_EQ(fixed_adder_latency_cycles(97), 3u);
  // Multipliers: 3 register cycles; 12 tiles: 4 tree levels and a 128-bit adder (3 cycles).
  EXPECT_EQ(fixed_multiplier_latency_cycles(27, 18, 1), 3u);
  EXPECT_EQ(fixed_multiplier_latency_cycles(28, 18, 2), 3u + 1 + 1);
  EXPECT_EQ(fixed_multiplier_latency_cycles(64, 64, 12), 3u + 4 + 3);
  EXPECT_EQ(fixed_digit_recurrence_latency_cycles(52, 64), 52u + 2);
}

TEST(WordLength, FixedDepthIsTheKernelsCriticalPath) {
  // The default formats: position, velocity, D in Q8.52 (60 bits), the rest 64 bits
  // (intermediate and material Q24.40). From evaluate_element by hand, the longest path:
  // dx (60-bit sub), dx dx, the sum of three, sqrt, 1/l, ldot = d.dv / l, c1 ldot, + k1 (..),
  // x 1/(c1 + c2), x c2, f / l, x dx.
  const FixedPointConfig f;
  const std::uint32_t add64 = fixed_adder_latency_cycles(64),
                      sub60 = fixed_adder_latency_cycles(60);
  const std::uint32_t mul = fixed_multiplier_latency_cycles(64, 64, 12);
  const std::uint32_t sqrt = fixed_digit_recurrence_latency_cycles(24 / 2 + 40, 64);
  const std::uint32_t reciprocal = fixed_digit_recurrence_latency_cycles(24 - 1 + 40, 64);
  // |d|^2 is one three-input adder: a 3:2 compressor ahead of a 66-bit carry chain.
  const std::uint32_t add3 = fixed_adder_latency_cycles(64 + 2);
  const std::uint32_t by_hand = sub60 + mul + add3 + sqrt + reciprocal + 2 * mul + add64 + 4 * mul;
  const FormatTiming t = default_format_timing(NumberFormat::fixed, f);
  EXPECT_EQ(t.pipeline_depth_cycles, by_hand);
  EXPECT_EQ(t.adder_latency_cycles, 2u) << "a 64-bit accumulator adds in two pieces";
  // Narrow enough, everything adds in one cycle.
  FixedPointConfig narrow = uniform(16, 32);
  EXPECT_EQ(default_format_timing(NumberFormat::fixed, narrow).adder_latency_cycles, 1u);
  EXPECT_LT(default_format_timing(NumberFormat::fixed, narrow).pipeline_depth_cycles,
            t.pipeline_depth_cycles);
}

TEST(WordLength, FloatDefaults) {
  const AcceleratorConfig shipped;
  const FixedPointConfig unused;
  const FormatTiming f64 = default_format_timing(NumberFormat::float64, unused);
  EXPECT_EQ(f64.pipeline_depth_cycles, shipped.pipeline_depth_cycles);
  EXPECT_EQ(f64.adder_latency_cycles, shipped.adder_latency_cycles);
  EXPECT_EQ(f64.pipeline_depth_cycles, 64u);
  EXPECT_EQ(f64.adder_latency_cycles, 14u);
  // The critical path at the assumed core latencies, by hand: 4 adds, 7 multiplies, a square
  // root and a reciprocal. float64: 4 x 14 + 7 x 16 + 57 + 57 = 282; float32: 4 x 11 + 7 x 8
  // + 28 + 28 = 156. D = 64 x 156 / 282 = 35.4; A = 14 x 11 / 14.
  const FormatTiming f32 = default_format_timing(NumberFormat::float32, unused);
  EXPECT_EQ(f32.pipeline_depth_cycles, 35u);
  EXPECT_EQ(f32.adder_latency_cycles, 11u);
}

}  // namespace
}  // namespace rheosim::hw
