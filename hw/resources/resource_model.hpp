#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hw/accelerator_config.hpp"
#include "hw/numerics/fixed_circuit.hpp"

namespace rheosim::hw {

// DSP blocks, LUTs, flip-flops and block-RAM bits.
struct Resources {
  double dsp = 0, lut = 0, ff = 0, block_ram_bits = 0;
  Resources& operator+=(const Resources& o);
  Resources operator*(double n) const;
};

// The fixed-point datapath's costs by word length (docs/numerics.md, "Resources by word
// length"): multipliers in DSP blocks of `dsp_shape` tiled to their operands' widths (LUTs
// and FFs for the adders summing the tiles' partial products), adders and comparators by
// bits, digit-recurrence units (square root, reciprocal) by stages times stage width.
struct FixedPointCosts {
  DspShape dsp_shape;
  double adder_lut_per_bit = 1.0;    // a LUT and a carry-chain bit per bit
  double adder_ff_per_bit = 1.0;     // the adder's output register
  double register_ff_per_bit = 1.0;  // state held in registers (the spatial fabric's)
};

// The editable cost table (default_cost_table.json): per operator and number format (float)
// or per bit (fixed point), per memory bit and port, a fixed part (DMA, registers, control),
// and devices' capacities.
struct CostTable {
  std::map<std::string, std::map<std::string, Resources>> operators;  // format -> op -> cost
  FixedPointCosts fixed_point;
  double block_bits = 36864;    // bits per block RAM (rounding unit)
  double port_lut_per_bit = 0;  // cost of one memory port, per bit of its word
  double port_ff_per_bit = 0;
  Resources fixed;
  std::map<std::string, Resources> devices;

  static CostTable builtin();
  // Reads a table in the same format; entries missing from it keep their built-in values.
  // Throws std::invalid_argument naming the file and key.
  static CostTable from_file(const std::string& path);
};

// Fixed point: the operators of one kind and operand classes in one part of the design,
// with the widths, cost and latency of each.
struct FixedOperatorGroup {
  std::string part;  // "element_circuit", "accumulation", "node_update"
  FixedOp op;        // kind and operand classes (inputs unused)
  FixedOpWidths widths;
  std::uint64_t count = 0;  // in the whole design
  Resources each;
  std::uint32_t latency_cycles = 0;
  nlohmann::json to_json() const;
};

// What the estimate is made of, for the report.
struct ResourceEstimate {
  Resources element_circuits, accumulation, node_update, memories, fixed, total;
  std::uint64_t element_circuit_count = 0;
  std::uint64_t accumulator_adders = 0;  // one word each: 6 a unit (banked), 3 a tree adder
  std::uint64_t node_update_lanes = 0;
  std::uint64_t memory_blocks = 0;
  // number_format = fixed: the formats and the operators they size.
  bool fixed_point = false;
  FixedPointConfig formats;
  std::vector<FixedOperatorGroup> fixed_operators;
  // The element circuit's delay lines (circuit_schedule.hpp), in each circuit's figures.
  std::uint64_t delay_line_bits_per_circuit = 0;
  nlohmann::json schedule;  // the element circuit's schedule (CircuitSchedule::to_json)
  // The formats' default D and A (hw/timing/format_timing.hpp), which a scenario may override.
  std::uint32_t default_pipeline_depth_cycles = 0, default_adder_latency_cycles = 0;
  // total from the parts (after any of them changes).
  void sum_parts();
  nlohmann::json to_json() const;
};

// One fixed-point operator's cost at its widths under `costs`.
Resources fixed_operator_cost(const FixedOp& op, const FixedPointConfig& formats,
                              const FixedPointCosts& costs);
// The same for an operator of `kind` of the given widths.
Resources fixed_operator_cost(FixedOpKind kind, const FixedOpWidths& w,
                              const FixedPointCosts& costs);
// A delay line of `bits` carried `cycles` cycles: up to two cycles in flip-flops, longer ones
// in shift-register LUTs (SRLC32E, 32 cycles of one bit each) with an output flip-flop.
Resources delay_line_cost(int bits, std::uint64_t cycles);

// The sizes the estimate depends on.
struct ObjectSize {
  std::uint64_t points = 0, elements = 0, materials = 1;
  std::uint32_t max_degree = 0;
  std::uint64_t adder_tree_adders = 0;  // spatial: sum over points of their network's adders
};

// Operators of one element circuit (the kernel in sw/model/element_kernel.hpp) and of one
// node-update lane.
struct OperatorCounts {
  std::uint32_t add = 0, mul = 0, div = 0, sqrt = 0, cmp = 0;
};
OperatorCounts element_circuit_operators();
OperatorCounts node_update_lane_operators();

ResourceEstimate estimate_resources(const AcceleratorConfig& config, const ObjectSize& size,
                                    const CostTable& costs);

// Fit against a device: utilisation per resource, the binding one, and whether all fit.
struct DeviceFit {
  std::string device;
  double dsp = 0, lut = 0, ff = 0, block_ram = 0;  // fractions of capacity
  std::string limiting;
  double worst = 0;  // largest fraction
  bool fits = false;
  nlohmann::json to_json() const;
};
// Throws std::invalid_argument for a device the table does not know.
DeviceFit fit_device(const Resources& total, const CostTable& costs, const std::string& device);

}  // namespace rheosim::hw
