// The operator graphs (hw/numerics/operator_graph.hpp) against the kernel: the element
// circuit's operations, by kind, are the operator list traced from the kernel's own code
// (fixed_circuit.hpp), and per-operator formats are checked by name.

#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "hw/numerics/fixed_circuit.hpp"
#include "hw/numerics/operator_graph.hpp"

namespace rheosim::hw {
namespace {

TEST(OperatorGraph, ElementCircuitIsTheKernelsTracedOperatorList) {
  // The trace counts a three-input sum as two adders and negation as folded into a product;
  // it has no damper update (D + dt Ddot is the node-update lane's in the trace).
  std::map<FixedOpKind, int> traced, graphed;
  for (const FixedOp& op : fixed_element_circuit())
    ++traced[op.kind];
  for (const GraphOp& op : element_circuit_graph().ops) {
    if (op.name == "damper_increment" || op.name == "damper_next") continue;
    switch (op.kind) {
      case GraphOpKind::add:
      case GraphOpKind::sub:
        ++graphed[FixedOpKind::add];
        break;
      case GraphOpKind::add3:
        graphed[FixedOpKind::add] += 2;
        break;
      case GraphOpKind::mul:
      case GraphOpKind::mul_negated:
        ++graphed[FixedOpKind::mul];
        break;
      case GraphOpKind::sqrt:
        ++graphed[FixedOpKind::sqrt];
        break;
      case GraphOpKind::reciprocal:
        ++graphed[FixedOpKind::reciprocal];
        break;
      case GraphOpKind::less:
      case GraphOpKind::positive:
        ++graphed[FixedOpKind::compare];
        break;
      case GraphOpKind::accumulate:
        ADD_FAILURE() << "the element circuit has no bank adder";
        break;
    }
  }
  EXPECT_EQ(graphed, traced);
  EXPECT_EQ(traced[FixedOpKind::mul], 15);
}

TEST(OperatorGraph, EveryOperationTakesOnlyEarlierValues) {
  for (const OperatorGraph* g :
       {&element_circuit_graph(), &bank_adder_graph(), &node_update_lane_graph()})
    for (std::size_t i = 0; i < g->ops.size(); ++i)
      for (int k = 0; k < operand_count(g->ops[i].kind); ++k) {
        const int v = g->ops[i].operands[k];
        EXPECT_TRUE(v >= 0 && v < g->input_count() + static_cast<int>(i))
            << g->name << " " << g->ops[i].name << " operand " << k;
      }
}

TEST(OperatorGraph, DefaultFormatsAreTheSignalClasses) {
  const FixedPointConfig fixed;
  const OperatorGraph& g = element_circuit_graph();
  for (int v = g.input_count(); v < g.value_count(); ++v) {
    const GraphOp& op = g.op_of(v);
    if (op.kind == GraphOpKind::less || op.kind == GraphOpKind::positive) continue;
    EXPECT_EQ(value_format(g, v, fixed).to_string(), fixed.format(op.signal).to_string())
        << op.name;
  }
  EXPECT_EQ(operator_format("force_terms", fixed).to_string(), "Q20.44");
  EXPECT_EQ(operator_format("length", fixed).to_string(), "Q24.40");
}

TEST(OperatorGraph, RefinedFormatsApplyToTheirOperationAndItsUsers) {
  FixedPointConfig fixed;
  fixed.operators["d_squared"] = FixedFormat::parse("Q2.30");
  const OperatorGraph& g = element_circuit_graph();
  EXPECT_EQ(operator_format("d_squared", fixed).to_string(), "Q2.30");
  const GraphOp& l2 = g.op_of(g.find("length_squared"));
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(value_format(g, l2.operands[k], fixed).to_string(), "Q2.30");
  EXPECT_EQ(operator_format("d_dv", fixed).to_string(), "Q24.40");  // the others keep theirs
}

TEST(OperatorGraph, UnknownOrUncomputableOperatorFormatsAreRefusedByName) {
  FixedPointConfig fixed;
  fixed.operators["d_cubed"] = FixedFormat::parse("Q2.30");
  try {
    validate_operator_formats(fixed);
    ADD_FAILURE() << "accepted an unknown operation";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("accelerator.fixed_point.operators.d_cubed"),
              std::string::npos)
        << e.what();
  }
  fixed.operators.clear();
  // A reciprocal whose numerator 2^(n_l + n_r) passes 128 bits.
  fixed.operators["length"] = FixedFormat::parse("Q1.63");
  fixed.operators["inverse_length"] = FixedFormat::parse("Q1.63");
  EXPECT_THROW(validate_operator_formats(fixed), std::invalid_argument);
  // The force terms leave the circuit in the force class's format: not refinable.
  fixed.operators.clear();
  fixed.operators["force_terms"] = FixedFormat::parse("Q2.30");
  EXPECT_THROW(validate_operator_formats(fixed), std::invalid_argument);
}

// Bounds from the formats alone, against closed forms: positions in Q2.20 hold |x| <= 2, so
// |d| = |x_end - x_start| reaches 4 - 2^-20 (one at the largest, one at the most negative
// value), d^2 nearly 16 and the sum of three nearly 48; the reciprocal of l reaches
// 2^20 (l one unit, 2^-20). An operation is free of saturation where its format holds that
// much, and not where the format's range is below it (where those values do saturate).
TEST(OperatorGraph, ValueBoundsFollowTheFormatsClosedForms) {
  const OperatorGraph& g = element_circuit_graph();
  auto free_of_saturation = [&](const FixedPointConfig& fixed, const char* name) {
    const int v = g.find_first(name);
    return static_cast<bool>(
        graph_value_bounds(g, fixed).saturation_free[static_cast<std::size_t>(v)]);
  };
  auto with = [](std::initializer_list<std::pair<const char*, const char*>> refined) {
    FixedPointConfig fixed;
    fixed.formats[static_cast<int>(FixedSignal::position)] = FixedFormat::parse("Q2.20");
    fixed.formats[static_cast<int>(FixedSignal::intermediate)] = FixedFormat::parse("Q12.20");
    for (const auto& [name, format] : refined)
      fixed.operators[name] = FixedFormat::parse(format);
    return fixed;
  };
  EXPECT_TRUE(free_of_saturation(with({{"d", "Q4.20"}}), "d"));          // |d| < 8
  EXPECT_FALSE(free_of_saturation(with({{"d", "Q2.20"}}), "d"));         // |d| < 2: 4 saturates
  EXPECT_TRUE(free_of_saturation(with({{"d", "Q4.20"}}), "d_squared"));  // into Q12.20
  EXPECT_TRUE(free_of_saturation(with({{"d", "Q4.20"}, {"d_squared", "Q6.20"}}), "d_squared"));
  EXPECT_FALSE(free_of_saturation(with({{"d", "Q4.20"}, {"d_squared", "Q4.20"}}), "d_squared"));
  // Rounded into fewer fraction bits: 16 plus at most a unit of 2^-10, within 32.
  EXPECT_TRUE(free_of_saturation(with({{"d", "Q4.20"}, {"d_squared", "Q6.10"}}), "d_squared"));
  EXPECT_TRUE(free_of_saturation(
      with({{"d", "Q4.20"}, {"d_squared", "Q6.20"}, {"length_squared", "Q7.20"}}),
      "length_squared"));
  EXPECT_FALSE(free_of_saturation(
      with({{"d", "Q4.20"}, {"d_squared", "Q6.20"}, {"length_squared", "Q6.20"}}),
      "length_squared"));
  // 1 / l with l in units of 2^-20: up to 2^20, which Q22 holds and Q21 (below 2^20) does not.
  EXPECT_TRUE(free_of_saturation(with({{"length", "Q12.20"}, {"inverse_length", "Q22.20"}}),
                                 "inverse_length"));
  EXPECT_FALSE(free_of_saturation(with({{"length", "Q12.20"}, {"inverse_length", "Q21.20"}}),
                                  "inverse_length"));
  // Where the rounding's unit decides: positions and d in Q0.20 (d saturates at -1/2, which it
  // then reaches), d^2 = 1/4 exactly in Q0.40, and their sum 3/4 rounded to the nearest half
  // is 1, beyond a Q1.1 sum's largest value 1/2.
  FixedPointConfig halves =
      with({{"d", "Q0.20"}, {"d_squared", "Q0.40"}, {"length_squared", "Q1.1"}});
  halves.formats[static_cast<int>(FixedSignal::position)] = FixedFormat::parse("Q0.20");
  EXPECT_FALSE(free_of_saturation(halves, "length_squared"));
  // 64-bit words: |d| reaches the intermediate format's 8 (Q4.60), so d^2 reaches 64: the
  // exact product of two 2^63 raw bounds, 2^126 in units of 2^-120, which Q8.56 holds and
  // Q7.56 (below 64) does not.
  auto wide = [](const char* squared) {
    FixedPointConfig fixed;
    fixed.formats[static_cast<int>(FixedSignal::position)] = FixedFormat::parse("Q4.60");
    fixed.formats[static_cast<int>(FixedSignal::intermediate)] = FixedFormat::parse("Q4.60");
    fixed.operators["d_squared"] = FixedFormat::parse(squared);
    return fixed;
  };
  EXPECT_TRUE(free_of_saturation(wide("Q8.56"), "d_squared"));
  EXPECT_FALSE(free_of_saturation(wide("Q7.56"), "d_squared"));
  // Under the default formats the length rate (d . dv) / l can leave the intermediate format:
  // |d . dv| reaches 3 2^8 2^8 (differences of Q8 positions and velocities, each below 2^7)
  // and 1 / l the format's 2^23, a product of 3 2^39 against the format's 2^23. So can every
  // value after it.
  const FixedPointConfig defaults;
  EXPECT_TRUE(free_of_saturation(defaults, "d"));
  EXPECT_TRUE(free_of_saturation(defaults, "d_dot_dv"));
  for (const char* name : {"length_rate", "damping_term", "drive", "damper_rate", "force_magnitude",
                           "force_over_length", "force_terms"})
    EXPECT_FALSE(free_of_saturation(defaults, name)) << name;
}

// The bounds against the circuit itself: the element graph evaluated operation by operation with
// the general operations of fixed_point.hpp (held to sc_fix by fixed_point_test.cpp), in random
// formats (classes and refined operations), on inputs anywhere their formats allow and often
// at their extremes. Every value stays within its bound, and an operation found free of
// saturation never saturates.
TEST(OperatorGraph, ValueBoundsHoldForTheCircuitsOwnValues) {
  const OperatorGraph& g = element_circuit_graph();
  std::mt19937_64 rng(31);
  auto random_format = [&](int widest) {
    const int w = 2 + static_cast<int>(rng() % static_cast<std::uint64_t>(widest - 1));
    const int n = static_cast<int>(rng() % static_cast<std::uint64_t>(std::min(63, w) + 1));
    return FixedFormat::parse("Q" + std::to_string(w - n) + "." + std::to_string(n));
  };
  auto random_raw = [&](const FixedFormat& f) -> std::int64_t {
    switch (rng() % 4) {
      case 0:
        return f.max_raw();
      case 1:
        return f.min_raw();
      case 2:
        return f.max_raw() - static_cast<std::int64_t>(rng() % 3);
      default:
        return static_cast<std::int64_t>(rng()) >> (64 - f.width());
    }
  };
  int sets = 0, free_ops = 0, bounded_hits = 0;
  while (sets < 300) {
    FixedPointConfig fixed;
    for (int c = 0; c < kFixedSignalCount; ++c)
      fixed.formats[c] = random_format(64);
    // Narrower refinements now and then, so that some operations sit at their bounds' edges.
    for (const std::string& name : refinable_operator_names())
      if (rng() % 3 == 0) fixed.operators[name] = random_format(40);
    fixed.mode.rounding = rng() % 2 ? Rounding::nearest : Rounding::truncate;
    try {
      validate_operator_formats(fixed);
    } catch (const std::invalid_argument&) {
      continue;
    }
    ++sets;
    const GraphValueBounds bounds = graph_value_bounds(g, fixed);
    for (int v = g.input_count(); v < g.value_count(); ++v)
      free_ops += bounds.saturation_free[static_cast<std::size_t>(v)];
    for (int trial = 0; trial < 40; ++trial) {
      std::vector<std::int64_t> value(static_cast<std::size_t>(g.value_count()));
      std::vector<bool> known(value.size(), true);
      for (int v = 0; v < g.input_count(); ++v)
        value[static_cast<std::size_t>(v)] = random_raw(value_format(g, v, fixed));
      for (int v = g.input_count(); v < g.value_count(); ++v) {
        const GraphOp& op = g.op_of(v);
        const auto at = static_cast<std::size_t>(v);
        if (op.kind == GraphOpKind::less || op.kind == GraphOpKind::positive) continue;
        const FixedFormat to = value_format(g, v, fixed);
        FixedFormat f[3];
        std::int64_t x[3] = {0, 0, 0};
        bool inputs_known = true;
        for (int j = 0; j < operand_count(op.kind); ++j) {
          f[j] = value_format(g, op.operands[j], fixed);
          x[j] = value[static_cast<std::size_t>(op.operands[j])];
          inputs_known = inputs_known && known[static_cast<std::size_t>(op.operands[j])];
        }
        known[at] = false;
        if (!inputs_known) continue;
        FixedResult r;
        switch (op.kind) {
          case GraphOpKind::add:
            r = fixed_add(x[0], f[0], x[1], f[1], to, fixed.mode);
            break;
          case GraphOpKind::sub:
            r = fixed_sub(x[0], f[0], x[1], f[1], to, fixed.mode);
            break;
          case GraphOpKind::add3:
            r = fixed_round(FixedWide(x[0]) + x[1] + x[2], f[0].fraction_bits, to, fixed.mode);
            break;
          case GraphOpKind::mul:
            r = fixed_mul(x[0], f[0], x[1], f[1], to, fixed.mode);
            break;
          case GraphOpKind::mul_negated:
            r = fixed_round(-(FixedWide(x[0]) * x[1]), f[0].fraction_bits + f[1].fraction_bits, to,
                            fixed.mode);
            break;
          case GraphOpKind::sqrt:
            if (x[0] < 0) continue;  // the circuit's own failure: nothing follows it
            r = fixed_sqrt(x[0], f[0], to, fixed.mode);
            break;
          case GraphOpKind::reciprocal:
            if (x[0] <= 0) continue;  // a collapse
            r = fixed_reciprocal(x[0], f[0], to, fixed.mode);
            break;
          default:
            continue;
        }
        known[at] = true;
        value[at] = r.raw;
        const FixedWide magnitude = r.raw < 0 ? -FixedWide(r.raw) : FixedWide(r.raw);
        SCOPED_TRACE(g.value_name(v) + " in " + to.to_string());
        EXPECT_LE(magnitude, bounds.largest[at]);
        if (bounds.saturation_free[at]) {
          EXPECT_FALSE(r.overflowed) << "found free of saturation, but saturated";
          // How close the values come to the bounds: the test's reach.
          bounded_hits += 2 * magnitude >= bounds.largest[at];
        }
      }
      if (HasFailure()) return;
    }
  }
  EXPECT_GT(free_ops, sets);            // the analysis finds operations free, many per set
  EXPECT_GT(bounded_hits, 100 * sets);  // and the trials reach at least half their bounds
}

}  // namespace
}  // namespace rheosim::hw
