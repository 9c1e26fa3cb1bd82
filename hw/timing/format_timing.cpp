#include "hw/timing/format_timing.hpp"

#include <algorithm>
#include <cmath>

#include "hw/resources/resource_model.hpp"
#include "hw/timing/circuit_schedule.hpp"

namespace rheosim::hw {

namespace {

std::uint32_t ceil_log2(std::uint64_t n) {
  std::uint32_t levels = 0;
  while ((std::uint64_t{1} << levels) < n)
    ++levels;
  return levels;
}

// The element circuit's critical path with every operator of a kind taking that kind's
// floating-point latency.
std::uint64_t float_critical_path(const FloatOperatorLatency& l) {
  const std::vector<FixedOp>& ops = fixed_element_circuit();
  std::vector<std::uint32_t> latency;
  for (const FixedOp& op : ops) {
    switch (op.kind) {
      case FixedOpKind::add:
        latency.push_back(l.add);
        break;
      case FixedOpKind::mul:
        latency.push_back(l.mul);
        break;
      case FixedOpKind::reciprocal:
        latency.push_back(l.reciprocal);
        break;
      case FixedOpKind::sqrt:
        latency.push_back(l.sqrt);
        break;
      case FixedOpKind::compare:
        latency.push_back(l.compare);
        break;
    }
  }
  return critical_path_cycles(ops, latency);
}

std::uint32_t scaled(std::uint32_t base, double ratio) {
  return std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(base * ratio)));
}

}  // namespace

std::uint32_t fixed_adder_latency_cycles(int bits) {
  return static_cast<std::uint32_t>(
      std::max(1, (bits + kAdderBitsPerCycle - 1) / kAdderBitsPerCycle));
}

std::uint32_t fixed_multiplier_latency_cycles(int a_bits, int b_bits, std::uint64_t tiles) {
  std::uint32_t cycles = kMultiplierRegisterCycles + ceil_log2(tiles);
  if (tiles > 1) cycles += fixed_adder_latency_cycles(a_bits + b_bits);
  return cycles;
}

std::uint32_t fixed_digit_recurrence_latency_cycles(int stages, int result_bits) {
  return static_cast<std::uint32_t>(std::max(1, stages)) + fixed_adder_latency_cycles(result_bits);
}

std::vector<std::uint32_t> fixed_operator_latencies(const std::vector<FixedOp>& ops,
                                                    const FixedPointConfig& fixed) {
  static const DspShape shape = CostTable::builtin().fixed_point.dsp_shape;
  std::vector<std::uint32_t> latency;
  latency.reserve(ops.size());
  for (const FixedOp& op : ops) {
    const FixedOpWidths w = fixed_op_widths(op, fixed);
    switch (op.kind) {
      case FixedOpKind::add:
      case FixedOpKind::compare:
        latency.push_back(fixed_adder_latency_cycles(w.a_bits));
        break;
      case FixedOpKind::mul:
        latency.push_back(fixed_multiplier_latency_cycles(w.a_bits, w.b_bits,
                                                          dsp_tiles(w.a_bits, w.b_bits, shape)));
        break;
      case FixedOpKind::reciprocal:
      case FixedOpKind::sqrt:
        latency.push_back(fixed_digit_recurrence_latency_cycles(w.stages, w.result_bits));
        break;
    }
  }
  return latency;
}

FormatTiming default_format_timing(NumberFormat format, const FixedPointConfig& fixed,
                                   double clock_hz, const OperatorLibrary& library) {
  const AcceleratorConfig shipped;  // float64's defaults
  FormatTiming t{shipped.pipeline_depth_cycles, shipped.adder_latency_cycles};
  switch (format) {
    case NumberFormat::float64:
      break;
    case NumberFormat::float32: {
      const double depth_ratio = static_cast<double>(float_critical_path(kFloat32OperatorLatency)) /
                                 static_cast<double>(float_critical_path(kFloat64OperatorLatency));
      t.pipeline_depth_cycles = scaled(shipped.pipeline_depth_cycles, depth_ratio);
      t.adder_latency_cycles =
          scaled(shipped.adder_latency_cycles,
                 static_cast<double>(kFloat32OperatorLatency.add) / kFloat64OperatorLatency.add);
      break;
    }
    case NumberFormat::fixed: {
      static const DspShape shape = CostTable::builtin().fixed_point.dsp_shape;
      t.pipeline_depth_cycles =
          schedule_circuit(element_circuit_graph(), fixed, library, clock_hz, shape).critical_depth;
      t.adder_latency_cycles = library.adder_cycles(
          aligned_bits(fixed.format(FixedSignal::accumulator), fixed.format(FixedSignal::force)),
          clock_hz);
      break;
    }
  }
  return t;
}

}  // namespace rheosim::hw
