// The operator graphs (hw/numerics/operator_graph.hpp) against the kernel: the element
// circuit's operations, by kind, are the operator list traced from the kernel's own code
// (fixed_circuit.hpp), and per-operator formats are checked by name.

#include <map>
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

}  // namespace
}  // namespace rheosim::hw
