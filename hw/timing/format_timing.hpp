#pragma once

// The timing defaults per number format, in one place: the element circuit's pipeline depth D
// and the accumulator adder's latency A that a scenario gets when it does not set
// accelerator.pipeline_depth_cycles or accelerator.adder_latency_cycles (the reader applies
// them, platform/platform_config.cpp; an explicit setting always wins). docs/numerics.md,
// "Timing by format", explains the figures.
//
// - float64: the model's long-standing defaults, D = 64 and A = 14 (AcceleratorConfig's).
// - float32: float64's scaled by the ratio of the single- to the double-precision latency
//   assumed for a vendor floating-point core at full clock rate (kFloatOperatorLatency): the
//   adder by the adders' ratio, the depth by the ratio of the element circuit's critical
//   paths.
// - fixed: from the element circuit's schedule (circuit_schedule.hpp): its operator graph at
//   each operation's formats, the operator library's latencies at clock_hz; D is the schedule's
//   critical path, A the latency of an accumulator adder (at 200 MHz 1 cycle up to 48 bits, 2
//   up to 96).

#include <cstdint>

#include "hw/accelerator_config.hpp"
#include "hw/numerics/fixed_circuit.hpp"
#include "hw/timing/operator_library.hpp"

namespace rheosim::hw {

struct FormatTiming {
  std::uint32_t pipeline_depth_cycles = 0;  // D
  std::uint32_t adder_latency_cycles = 0;   // A
};

// Fixed point: throws std::invalid_argument naming accelerator.clock_hz where the library has no
// pipeline stage at that clock.
FormatTiming default_format_timing(NumberFormat format, const FixedPointConfig& fixed,
                                   double clock_hz = 200e6,
                                   const OperatorLibrary& library = OperatorLibrary::builtin());

// Latencies [cycles] assumed for a floating-point core of each kind, of the order vendor
// cores take when pipelined for the highest clock rate; only their float32 : float64 ratios
// are used.
struct FloatOperatorLatency {
  std::uint32_t add, mul, reciprocal, sqrt, compare;
};
inline constexpr FloatOperatorLatency kFloat64OperatorLatency = {14, 16, 57, 57, 2};
inline constexpr FloatOperatorLatency kFloat32OperatorLatency = {11, 8, 28, 28, 2};

// Fixed point. An adder (a carry chain) closes timing on this many bits a cycle: the width of
// the DSP48E2's ALU, and about what a fabric carry chain spans with routing in a 200 MHz
// cycle. Wider adders are split into pipelined pieces, a cycle each.
inline constexpr int kAdderBitsPerCycle = 48;
// A DSP block's input, product and output registers.
inline constexpr std::uint32_t kMultiplierRegisterCycles = 3;

std::uint32_t fixed_adder_latency_cycles(int bits);
// A tiled multiplier: the DSP registers, one cycle per level of the carry-save tree that sums
// the tiles' partial products (ceil(log2(tiles)) levels), then a carry-propagate adder of the
// product's width when there is more than one tile.
std::uint32_t fixed_multiplier_latency_cycles(int a_bits, int b_bits, std::uint64_t tiles);
// A digit-recurrence unit (square root, reciprocal): one cycle per result bit (a carry-save
// partial remainder has no carry chain), then a carry-propagate adder of the result's width
// that converts and rounds.
std::uint32_t fixed_digit_recurrence_latency_cycles(int stages, int result_bits);

// The latency of each operator of a fixed-point circuit in the given formats (built-in DSP
// block shape, default_cost_table.json).
std::vector<std::uint32_t> fixed_operator_latencies(const std::vector<FixedOp>& ops,
                                                    const FixedPointConfig& fixed);

}  // namespace rheosim::hw
