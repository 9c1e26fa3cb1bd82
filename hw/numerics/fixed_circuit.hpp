#pragma once

// The fixed-point datapath's operators as the resource estimate and the timing defaults see
// them: each with its kind, the signal classes of its operands (whose Qm.n formats give its
// widths) and the operators it takes its operands from (for the critical path).

#include <cstdint>
#include <vector>

#include "hw/accelerator_config.hpp"

namespace rheosim::hw {

enum class FixedOpKind { add, mul, reciprocal, sqrt, compare };
const char* to_string(FixedOpKind kind);

struct FixedOp {
  FixedOpKind kind = FixedOpKind::add;
  FixedSignal a = FixedSignal::intermediate;  // operand classes; b == a for unary operators
  FixedSignal b = FixedSignal::intermediate;
  FixedSignal result = FixedSignal::intermediate;
  int input_a = -1, input_b = -1;  // index of the operator producing the operand; -1: an input
};

// The element circuit: sw/model/element_kernel.hpp's evaluate_element and the validity
// checks of sw/model/force_accumulation.hpp's PassExtremesT::note, traced on a number type
// that records every operation, so it is the kernel's own operation list (13 adders and
// subtractors, 15 multipliers, 1 reciprocal, 1 square root, 3 comparators: the counts of
// element_circuit_operators()). Differences, products, l and 1/l are `intermediate`; the
// material constants `material`; D and L `damper_length`; the outputs f e are `force` (the
// damper rate stays an `intermediate`), as hw/datapath/fixed_datapath.cpp rounds them. Negation is
// a sign flip folded into the next operator, as in the float datapath's count.
const std::vector<FixedOp>& fixed_element_circuit();

// One node-update lane in fixed point, per point 3 x (F_int + F_ext in the accumulator,
// times the material-format constant dt/m into velocity, + v, times dt into position, + x),
// per element D + dt Ddot (an intermediate times dt into damper_length). Against the float lane
// (node_update_lane_operators()) the three dividers by m are gone (dt/m is a per-point constant:
// the same 7 multipliers do it) and so is the finiteness adder (fixed-point values are always
// finite; overflow is flagged per operator instead): 10 adders, 7 multipliers.
const std::vector<FixedOp>& fixed_node_update_lane();

// The width in bits of an adder or comparator aligning its two operands: the larger integer
// part plus the larger fraction part.
int aligned_bits(const FixedFormat& a, const FixedFormat& b);

// A DSP block's signed multiplier, a_bits x b_bits (27 x 18 in AMD/Xilinx's DSP48E2).
struct DspShape {
  int a_bits = 27, b_bits = 18;
};

// DSP blocks of a signed a_bits x b_bits multiplier tiled from `shape`'s signed blocks, in the
// better of the two orientations: dsp_chunks(a, A) dsp_chunks(b, B) or turned. A word wider
// than a port is cut into the top chunk (signed, up to the port's width) and chunks below it
// of one bit less (unsigned, zero-extended into the signed port): 1 + ceil((w - P) / (P - 1))
// chunks. A 36 x 27 product takes 3 blocks of 27 x 18 (not 2: the lower 18 bits of a chunk of
// 36 are unsigned and need 19 bits of a signed port), 44 x 35 takes 4, 64 x 64 takes 12.
std::uint64_t dsp_chunks(int bits, int port_bits);
std::uint64_t dsp_tiles(int a_bits, int b_bits, const DspShape& shape);

// An operator's widths in bits in the given formats. add, compare: a = b = the aligned width;
// mul: the two operands'. sqrt and reciprocal are digit-recurrence units of `stages` stages,
// one per result bit that can be nonzero, each a carry-save adder of `stage_bits`:
//   sqrt(a) into Qm.n: ceil((m_a - 1) / 2) integer bits (the radicand is not negative) and n
//     fraction bits; stages of the result's width + 2 (the partial remainder);
//   1 / b into Qm.n: m - 1 + n magnitude bits; stages of b's width + 2.
struct FixedOpWidths {
  int a_bits = 0, b_bits = 0, result_bits = 0;
  int stages = 0, stage_bits = 0;  // sqrt and reciprocal only
};
FixedOpWidths fixed_op_widths(const FixedOp& op, const FixedPointConfig& fixed);

// The cycles from the circuit's inputs to its last result when operator i takes latency[i]
// cycles: the longest path through the operators' dependencies.
std::uint64_t critical_path_cycles(const std::vector<FixedOp>& ops,
                                   const std::vector<std::uint32_t>& latency);

}  // namespace rheosim::hw
