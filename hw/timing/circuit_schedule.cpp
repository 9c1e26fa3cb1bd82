#include "hw/timing/circuit_schedule.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "hw/resources/resource_model.hpp"

namespace rheosim::hw {

std::uint32_t graph_op_latency(const OperatorGraph& graph, const GraphOp& op,
                               const FixedPointConfig& fixed, const OperatorLibrary& library,
                               double clock_hz, const DspShape& dsp) {
  const GraphOpWidths w = graph_op_widths(graph, op, fixed);
  switch (op.kind) {
    case GraphOpKind::add:
    case GraphOpKind::sub:
    case GraphOpKind::accumulate:
    case GraphOpKind::less:
      return library.adder_cycles(w.a_bits, clock_hz);
    case GraphOpKind::positive:
      // A sign and a zero test: no carry chain; one LUT level, in a cycle.
      return 1;
    case GraphOpKind::add3:
      return library.adder_cycles(w.a_bits + 2, clock_hz);
    case GraphOpKind::mul:
    case GraphOpKind::mul_negated:
      return library.multiplier_cycles(w.a_bits, w.b_bits, dsp_tiles(w.a_bits, w.b_bits, dsp),
                                       clock_hz);
    case GraphOpKind::sqrt:
    case GraphOpKind::reciprocal:
      return library.digit_recurrence_cycles(w.iterations, w.result_bits, clock_hz);
  }
  return 1;
}

CircuitSchedule schedule_circuit(const OperatorGraph& g, const FixedPointConfig& fixed,
                                 const OperatorLibrary& library, double clock_hz,
                                 const DspShape& dsp, std::uint32_t depth) {
  CircuitSchedule s;
  s.graph = &g;
  s.clock_hz = clock_hz;
  const std::size_t n = g.ops.size();
  s.start.assign(n, 0);
  s.latency.assign(n, 0);
  s.ready.assign(n, 0);
  auto ready_of = [&](int value) -> std::uint32_t {
    return g.is_input(value) ? 0 : s.ready[static_cast<std::size_t>(value - g.input_count())];
  };
  std::vector<int> last_operand(n, -1);  // the operand ready last (the critical path's way back)
  for (std::size_t i = 0; i < n; ++i) {
    const GraphOp& op = g.ops[i];
    std::uint32_t start = 0;
    for (int k = 0; k < operand_count(op.kind); ++k) {
      const int v = op.operands[k];
      if (ready_of(v) >= start && !g.is_input(v)) last_operand[i] = v - g.input_count();
      start = std::max(start, ready_of(v));
    }
    s.start[i] = start;
    s.latency[i] = graph_op_latency(g, op, fixed, library, clock_hz, dsp);
    s.ready[i] = start + s.latency[i];
  }
  int last = -1;
  for (std::size_t i = 0; i < n; ++i)
    if (g.ops[i].output && (last < 0 || s.ready[i] > s.ready[static_cast<std::size_t>(last)]))
      last = static_cast<int>(i);
  s.critical_depth = last >= 0 ? s.ready[static_cast<std::size_t>(last)] : 0;
  s.depth = std::max(s.critical_depth, depth);
  for (int i = last; i >= 0; i = last_operand[static_cast<std::size_t>(i)])
    s.critical_path.insert(s.critical_path.begin(), i);

  // Delay lines: each value from its ready cycle to its last use (an output: to cycle
  // depth - 1, whose values the result FIFO takes; one ready in `depth` is the FIFO's).
  for (int v = 0; v < g.value_count(); ++v) {
    const bool input = g.is_input(v);
    if (input && g.inputs[static_cast<std::size_t>(v)].per_load) continue;
    const std::uint32_t from = ready_of(v);
    std::uint32_t to = from;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < operand_count(g.ops[i].kind); ++k)
        if (g.ops[i].operands[k] == v) to = std::max(to, s.start[i]);
    if (!input && g.op_of(v).output && s.depth > 0) to = std::max(to, s.depth - 1);
    if (to <= from) continue;
    const GraphOp* op = input ? nullptr : &g.op_of(v);
    const bool bit = (op && (op->kind == GraphOpKind::less || op->kind == GraphOpKind::positive)) ||
                     (input && g.inputs[static_cast<std::size_t>(v)].control);
    s.delay_lines.push_back(
        {v, g.value_name(v), bit ? 1 : value_format(g, v, fixed).width(), from, to});
  }
  // One flag line per class that saturates in the circuit, from the first operation of the
  // class ready to the outputs.
  std::set<int> classes;
  for (std::size_t i = 0; i < n; ++i) {
    const GraphOpKind k = g.ops[i].kind;
    if (k == GraphOpKind::less || k == GraphOpKind::positive) continue;
    classes.insert(static_cast<int>(g.ops[i].signal));
  }
  for (int c : classes) {
    const auto signal = static_cast<FixedSignal>(c);
    s.flag_classes.push_back(signal);
    std::uint32_t first = s.depth;
    for (std::size_t i = 0; i < n; ++i)
      if (static_cast<int>(g.ops[i].signal) == c) first = std::min(first, s.ready[i]);
    if (s.depth > 0 && first < s.depth - 1)
      s.delay_lines.push_back(
          {-1, std::string("saturated.") + to_string(signal), 1, first, s.depth - 1});
  }
  return s;
}

CircuitSchedule schedule_element_circuit(const AcceleratorConfig& config, std::uint32_t depth) {
  static const DspShape shape = CostTable::builtin().fixed_point.dsp_shape;
  return schedule_circuit(element_circuit_graph(), config.fixed_point, config.operator_library,
                          config.clock_hz, shape, depth);
}

std::uint64_t CircuitSchedule::delay_line_bits() const {
  std::uint64_t bits = 0;
  for (const DelayLine& l : delay_lines)
    bits += l.total_bits();
  return bits;
}

std::string CircuitSchedule::critical_path_text() const {
  std::string t;
  for (int i : critical_path)
    t += (t.empty() ? "" : " -> ") + graph->ops[static_cast<std::size_t>(i)].name + " (" +
         std::to_string(latency[static_cast<std::size_t>(i)]) + ")";
  return t;
}

nlohmann::json CircuitSchedule::to_json() const {
  nlohmann::json ops = nlohmann::json::array();
  for (std::size_t i = 0; i < graph->ops.size(); ++i)
    ops.push_back({{"operation", graph->value_name(graph->input_count() + static_cast<int>(i))},
                   {"kind", to_string(graph->ops[i].kind)},
                   {"start_cycle", start[i]},
                   {"latency_cycles", latency[i]},
                   {"ready_cycle", ready[i]}});
  nlohmann::json lines = nlohmann::json::array();
  for (const DelayLine& l : delay_lines)
    lines.push_back({{"value", l.name},
                     {"bits", l.bits},
                     {"from_cycle", l.from},
                     {"to_cycle", l.to},
                     {"total_bits", l.total_bits()}});
  nlohmann::json path = nlohmann::json::array();
  for (int i : critical_path)
    path.push_back(graph->ops[static_cast<std::size_t>(i)].name);
  return {{"circuit", graph->name},
          {"clock_hz", clock_hz},
          {"depth_cycles", depth},
          {"critical_path_cycles", critical_depth},
          {"critical_path", path},
          {"operations", ops},
          {"delay_line_bits", delay_line_bits()},
          {"delay_lines", lines}};
}

}  // namespace rheosim::hw
