#pragma once

// An operator graph (hw/numerics/operator_graph.hpp) scheduled into pipeline stages for a clock:
// each operation starts in the cycle its last operand is ready (as soon as possible) and takes
// its latency from the operator library (operator_library.hpp) at its formats' widths; each
// value is carried by a delay line from the cycle it is ready to its last use. The element
// circuit's depth is the structural model's D (accelerator.pipeline_depth_cycles = "auto"), and
// the RTL (hw/rtl/) is built stage for stage from the schedule.
//
// Cycle convention (docs/rtl.md): the circuit's inputs are there in cycle 0, the cycle its
// element issues; an operation started in cycle s with latency c has its result registered c
// times and ready in cycle s + c; the result of depth D is written into the result FIFO at the
// end of cycle D - 1, so the circuit's outputs are those of cycle D - 1 and the register of an
// operation ready in cycle D is the FIFO's.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hw/numerics/fixed_circuit.hpp"
#include "hw/numerics/operator_graph.hpp"
#include "hw/timing/operator_library.hpp"

namespace rheosim::hw {

struct DelayLine {
  int value = -1;  // the graph's value id; -1 for a saturation flag's line
  std::string name;
  int bits = 0;
  std::uint32_t from = 0, to = 0;  // ready in `from`, carried to its last use in `to`
  std::uint64_t cycles() const { return to - from; }
  std::uint64_t total_bits() const { return static_cast<std::uint64_t>(bits) * cycles(); }
};

struct CircuitSchedule {
  const OperatorGraph* graph = nullptr;
  double clock_hz = 0;
  // Per operation of the graph.
  std::vector<std::uint32_t> start, latency, ready;
  std::uint32_t critical_depth = 0;  // the longest path: the fewest cycles the circuit takes
  std::uint32_t depth = 0;           // as built: critical_depth, or an explicit longer D
  std::vector<int> critical_path;    // operation indices, from the inputs to the last result
  // Values carried past the cycle they are ready in, and per saturation class one flag line
  // (a bit that ORs the class's saturations along the pipeline).
  std::vector<DelayLine> delay_lines;
  std::vector<FixedSignal> flag_classes;  // the classes whose saturations the circuit reports

  std::uint64_t delay_line_bits() const;
  // "d (2) -> d_squared (10) -> ...": each operation of the critical path with its latency.
  std::string critical_path_text() const;
  nlohmann::json to_json() const;
};

// `depth` 0: the critical path's; larger: the outputs are carried to it.
CircuitSchedule schedule_circuit(const OperatorGraph& graph, const FixedPointConfig& fixed,
                                 const OperatorLibrary& library, double clock_hz,
                                 const DspShape& dsp, std::uint32_t depth = 0);
// The element circuit for an accelerator's formats, clock and library (built-in DSP shape).
CircuitSchedule schedule_element_circuit(const AcceleratorConfig& config, std::uint32_t depth = 0);

// One operation's latency [cycles] at its formats' widths.
std::uint32_t graph_op_latency(const OperatorGraph& graph, const GraphOp& op,
                               const FixedPointConfig& fixed, const OperatorLibrary& library,
                               double clock_hz, const DspShape& dsp);

}  // namespace rheosim::hw
