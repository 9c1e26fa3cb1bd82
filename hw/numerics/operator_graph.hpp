#pragma once

// The fixed-point circuits as operator graphs: the element circuit, the accumulator bank's
// read-modify-write adder and a node-update lane, each operation with its operands (inputs or
// other operations) and its own result format. One graph serves the timing (the schedule,
// hw/timing/circuit_schedule.hpp), the resource estimate, the datapath's scalar circuits and
// batch plans (hw/datapath/fixed_datapath.cpp), the structural model's element units and the
// RTL (hw/rtl/). docs/numerics.md lists the operations; tests/hw/operator_graph_test.cpp holds
// the element circuit's graph to the kernel's traced operator list (fixed_circuit.hpp).
//
// An operation's result format is its signal class's (accelerator.fixed_point.<class>) unless
// accelerator.fixed_point.operators.<name> refines it; only the element circuit's internal
// values may be refined: state (x, v, D, sums) and what leaves a circuit (f e) keep their
// class's format, which the memories and the bus hold.

#include <cstdint>
#include <string>
#include <vector>

#include "hw/accelerator_config.hpp"
#include "hw/numerics/fixed_point.hpp"

namespace rheosim::hw {

enum class GraphOpKind {
  add,          // a + b, aligned, rounded once into the result
  sub,          // a - b
  add3,         // a + b + c, all three in one format, rounded once (a ternary adder)
  mul,          // a b, the exact product rounded once
  mul_negated,  // -(a b), the exact product negated, then rounded (f = -c2 Ddot)
  sqrt,         // sqrt(a), exactly rounded (a digit-by-digit unit)
  reciprocal,   // 1 / a, exactly rounded (a digit-recurrence divider)
  less,         // a < b: one bit, no format
  positive,     // a > 0: one bit
  accumulate,   // the bank's read-modify-write: (first ? 0 : a) -/+ b, chosen per update
};
const char* to_string(GraphOpKind kind);
int operand_count(GraphOpKind kind);

// A circuit's input: a word of a signal class's format (or of an operation's: the collapse
// length is held in the format of l, with which it is compared).
struct GraphInput {
  std::string name;
  int component = -1;  // 0..2 for a vector's components, -1 for a scalar
  FixedSignal signal = FixedSignal::intermediate;
  std::string format_of;  // the operation whose result format it takes ("" : its class's)
  // Set once per LOAD (dt, the collapse length): held in a register, constant during a pass,
  // so it needs no delay line.
  bool per_load = false;
  // A one-bit control (the bank adder's subtract and first), not a number.
  bool control = false;
};

struct GraphOp {
  std::string name;  // its format's key; a vector's three components share it
  int component = -1;
  GraphOpKind kind = GraphOpKind::add;
  int operands[3] = {-1, -1, -1};  // value ids: inputs first, then operations' results
  // The class whose format it takes by default and whose saturation count it adds to.
  FixedSignal signal = FixedSignal::intermediate;
  bool refinable = false;  // accelerator.fixed_point.operators.<name> may set its format
  bool output = false;     // leaves the circuit
};

struct OperatorGraph {
  std::string name;  // "element_circuit", "bank_adder", "node_update_lane"
  std::vector<GraphInput> inputs;
  std::vector<GraphOp> ops;  // each after the operations it takes from

  int input_count() const { return static_cast<int>(inputs.size()); }
  int value_count() const { return input_count() + static_cast<int>(ops.size()); }
  bool is_input(int value) const { return value < input_count(); }
  const GraphOp& op_of(int value) const {
    return ops[static_cast<std::size_t>(value - input_count())];
  }
  // "d[1]", "length": a value's name with its component.
  std::string value_name(int value) const;
  // The value id of an input or an operation's result by name and component; -1 if none.
  int find(const std::string& name, int component = -1) const;
  // A named value whatever its shape: the scalar of that name, else a vector's first component
  // (whose formats and bounds its other components share); -1 if none.
  int find_first(const std::string& wanted) const;
};

// The element circuit of docs/numerics.md (FixedDatapath's sequence): inputs x_start, v_start,
// x_end, v_end (vectors), damper_length, natural_length, k1, c1, c2, inv_c1_plus_c2, dt,
// min_length; outputs force_terms (a vector), damper_rate, damper_next and three checks.
const OperatorGraph& element_circuit_graph();
// The bank's adder: sum (accumulator), term (force), the controls subtract and first ->
// accumulate (accumulator): (first ? 0 : sum) -/+ term.
const OperatorGraph& bank_adder_graph();
// One node-update lane: a free point's v += (dt/m)(F + F_ext), x += dt v and a driven point's
// x = x0 + d e, v = speed e, per component (the lane chooses by the point's mode).
const OperatorGraph& node_update_lane_graph();

// The names that accelerator.fixed_point.operators may set, in the element circuit's order.
const std::vector<std::string>& refinable_operator_names();

// The format of a value under `fixed`: an input's class (or its format_of operation's), an
// operation's refined format or its class's. Comparisons have none (a one-bit result).
FixedFormat value_format(const OperatorGraph& graph, int value, const FixedPointConfig& fixed);
// The result format of the named operation of the element circuit.
FixedFormat operator_format(const std::string& name, const FixedPointConfig& fixed);

// Bounds on every value of a graph under `fixed`, carried from its inputs' formats (a word of
// w bits holds at most 2^(w - 1) raw units in magnitude) through its operations: largest[v]
// bounds value v's magnitude in raw units of its format (at most 2^(w - 1): a result is at most
// what its format holds, as saturation keeps it), and saturation_free[v] is true for an
// operation whose exact result, rounded into its format, stays within it for all operands
// within their bounds: its saturation logic can never act. The bounds are those of the formats
// alone, so they hold for any data the memories can hold, given what the circuit demands of
// it anyway: a square root's radicand is not negative and a reciprocal's divisor at least one
// unit (for others the circuit reports a failure, and what such a unit does is not bounded).
// Inputs and comparisons: saturation_free true; a one-bit value's bound is 1.
struct GraphValueBounds {
  std::vector<FixedWide> largest;
  std::vector<bool> saturation_free;
};
GraphValueBounds graph_value_bounds(const OperatorGraph& graph, const FixedPointConfig& fixed);

// Throws std::invalid_argument naming "accelerator.fixed_point.operators.<name>" for a name no
// refinable operation has, or a format its operation cannot compute with (a square root or
// reciprocal whose exact intermediates pass 128 bits).
void validate_operator_formats(const FixedPointConfig& fixed);

// An operation's widths in bits: a, b the operands' (an adder's or comparator's aligned width
// for both), the result's; for a square root or reciprocal its iterations (one per result bit
// that can be nonzero: sqrt of a radicand with m_a integer bits into Qm.n: ceil((w_a - 1 +
// 2 n - n_a) / 2) with w_a = m_a + n_a, the root of a 2^(2 n - n_a) rounded to a whole number of
// iterations; 1 / b into a w-bit result: w - 1) and the width of its partial remainder.
struct GraphOpWidths {
  int a_bits = 0, b_bits = 0, result_bits = 0;
  int iterations = 0, stage_bits = 0;
};
GraphOpWidths graph_op_widths(const OperatorGraph& graph, const GraphOp& op,
                              const FixedPointConfig& fixed);

// The graph evaluated in double precision on `inputs` (one per input): every value, for the
// ranges of rheosim run --ranges. Comparisons give 1 or 0.
std::vector<double> evaluate_graph(const OperatorGraph& graph, const std::vector<double>& inputs);
// The same in a buffer of value_count() values whose first input_count() hold the inputs (no
// allocation: --ranges evaluates every element after every step).
void evaluate_graph_in_place(const OperatorGraph& graph, std::vector<double>& values);

// The graph evaluated with the general operations of fixed_point.hpp on raw inputs: every
// value's raw word and whether it saturated, for tests (an oracle independent of the datapath's
// kernels) and the RTL testbenches. The accumulate operation's controls are the graph's
// control inputs (nonzero: set).
struct GraphRawValues {
  std::vector<std::int64_t> raw;
  std::vector<bool> saturated;
};
GraphRawValues evaluate_graph_raw(const OperatorGraph& graph,
                                  const std::vector<std::int64_t>& inputs,
                                  const FixedPointConfig& fixed);

}  // namespace rheosim::hw
