#pragma once

// Verilog-2005 of a fixed-point operator graph (hw/numerics/operator_graph.hpp) as its schedule
// (hw/timing/circuit_schedule.hpp) places it: one module per circuit, fully pipelined (a new
// input every cycle, II = 1), in_valid carried beside the data to out_valid `depth` cycles
// later. An operation started in cycle s with latency c computes its exact result and rounds
// and saturates it once, as hw/numerics/fixed_point.hpp does, then registers it c times; every
// value is carried by registers from the cycle it is ready to its last use, and every output
// to cycle `depth`. The square root and the reciprocal are radix-2 digit recurrences (one
// iteration per result bit), written as loops that synthesis unrolls; the registers of an
// operator follow its logic, for synthesis to retime. No vendor primitives: a multiplier is a
// `*` of its operands' widths, which synthesis maps onto DSP blocks.
//
// Ports: clk, in_valid, one `in_<name>[_<component>]` per input (a signed word of its
// format), `in_subtract` and `in_first` for a bank adder; out_valid, one `out_<name>` per
// output and `out_saturated_<class>` per signal class whose operations saturated (the OR of
// the element's saturations of that class, as the datapath counts them).

#include <string>

#include "hw/accelerator_config.hpp"
#include "hw/numerics/fixed_circuit.hpp"
#include "hw/numerics/operator_graph.hpp"
#include "hw/timing/circuit_schedule.hpp"

namespace rheosim::hw {

// The port name of a graph value: "x_start_0", "length".
std::string verilog_port_name(const OperatorGraph& graph, int value);

// The DSP blocks of `shape` the graph's multipliers tile into (dsp_tiles of each product's
// operand widths, summed): what synthesis should map them onto.
std::uint64_t graph_dsp_tiles(const OperatorGraph& graph, const FixedPointConfig& fixed,
                              const DspShape& shape);

// The module `module_name` for `schedule` (its graph) in `fixed`'s formats and rounding.
std::string emit_circuit_verilog(const CircuitSchedule& schedule, const FixedPointConfig& fixed,
                                 const std::string& module_name);

// The element circuit `rheosim_element_circuit` as `rheosim rtl` emits it for an accelerator's
// formats, rounding, clock, operator library and D (the circuits saturate; overflow = error is
// the controller's verdict on their flags).
std::string emit_element_circuit_verilog(const AcceleratorConfig& config);

}  // namespace rheosim::hw
