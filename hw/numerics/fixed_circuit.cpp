#include "hw/numerics/fixed_circuit.hpp"

#include <algorithm>
#include <stdexcept>

#include "sw/model/element_kernel.hpp"
#include "sw/model/force_accumulation.hpp"

namespace rheosim::hw {

namespace {

// The operator list being traced (one trace at a time: the lists are built once, under the
// function-local statics' initialisation guard).
std::vector<FixedOp>* g_trace = nullptr;

// A real that records what is done with it. A default-constructed or converted value is a
// constant (the 1 of 1/l, the kernel's starting extremes), which takes no width of its own.
struct TracedReal {
  int op = -1;  // the operator that produced it; -1: an input or a constant
  FixedSignal signal = FixedSignal::intermediate;
  bool constant = true;

  TracedReal() = default;
  TracedReal(double) {}  // NOLINT: a constant, standing in for a literal in the templates
  static TracedReal input(FixedSignal s) {
    TracedReal t;
    t.signal = s;
    t.constant = false;
    return t;
  }
};

TracedReal record(FixedOpKind kind, const TracedReal& a, const TracedReal& b) {
  // A constant operand (a limit compared against) is held in its partner's format.
  const TracedReal& x = a.constant ? b : a;
  const TracedReal& y = b.constant ? a : b;
  g_trace->push_back({kind, x.signal, y.signal, FixedSignal::intermediate, x.op, y.op});
  TracedReal r;
  r.op = static_cast<int>(g_trace->size()) - 1;
  r.constant = false;
  return r;
}

TracedReal operator+(const TracedReal& a, const TracedReal& b) {
  return record(FixedOpKind::add, a, b);
}
TracedReal operator-(const TracedReal& a, const TracedReal& b) {
  return record(FixedOpKind::add, a, b);
}
TracedReal operator-(const TracedReal& a) {
  return a;  // a sign flip, folded into the operator that takes it
}
TracedReal operator*(const TracedReal& a, const TracedReal& b) {
  return record(FixedOpKind::mul, a, b);
}
TracedReal operator/(const TracedReal& a, const TracedReal& b) {
  // The kernel divides only to take 1/l; a general divider would need a cost model of its own.
  if (!a.constant)
    throw std::logic_error("fixed_element_circuit: the kernel divides by a value other than 1");
  return record(FixedOpKind::reciprocal, b, b);
}
bool operator<(const TracedReal& a, const TracedReal& b) {
  record(FixedOpKind::compare, a, b);
  return false;
}
TracedReal sqrt(const TracedReal& a) {
  return record(FixedOpKind::sqrt, a, a);
}

std::vector<FixedOp> trace_element_circuit() {
  std::vector<FixedOp> ops;
  g_trace = &ops;
  using R = TracedReal;
  const R p = R::input(FixedSignal::position), v = R::input(FixedSignal::velocity);
  const R xi[3] = {p, p, p}, vi[3] = {v, v, v}, xj[3] = {p, p, p}, vj[3] = {v, v, v};
  const R m = R::input(FixedSignal::material);
  const R damper_length = R::input(FixedSignal::damper_length);
  const R natural_length = R::input(FixedSignal::damper_length);
  const ElementOutputT<R> out = evaluate_element(xi, vi, xj, vj, damper_length, natural_length,
                                                 MaterialParamsT<R>{m, m, m, m});
  PassExtremesT<R> extremes;
  extremes.note(out, damper_length);
  g_trace = nullptr;
  for (const R* f : {&out.fe_x, &out.fe_y, &out.fe_z})
    ops.at(static_cast<std::size_t>(f->op)).result = FixedSignal::force;
  return ops;
}

std::vector<FixedOp> node_update_lane() {
  using S = FixedSignal;
  std::vector<FixedOp> ops;
  auto op = [&](FixedOpKind kind, S a, S b, S result, int in_a, int in_b) {
    ops.push_back({kind, a, b, result, in_a, in_b});
    return static_cast<int>(ops.size()) - 1;
  };
  for (int c = 0; c < 3; ++c) {
    const int force = op(FixedOpKind::add, S::accumulator, S::accumulator, S::accumulator, -1, -1);
    const int dv = op(FixedOpKind::mul, S::accumulator, S::material, S::velocity, force, -1);
    const int v = op(FixedOpKind::add, S::velocity, S::velocity, S::velocity, dv, -1);
    const int dx = op(FixedOpKind::mul, S::velocity, S::material, S::position, v, -1);
    op(FixedOpKind::add, S::position, S::position, S::position, dx, -1);
  }
  const int dd = op(FixedOpKind::mul, S::intermediate, S::material, S::damper_length, -1, -1);
  op(FixedOpKind::add, S::damper_length, S::damper_length, S::damper_length, dd, -1);
  return ops;
}

}  // namespace

const char* to_string(FixedOpKind kind) {
  switch (kind) {
    case FixedOpKind::mul:
      return "mul";
    case FixedOpKind::reciprocal:
      return "reciprocal";
    case FixedOpKind::sqrt:
      return "sqrt";
    case FixedOpKind::compare:
      return "compare";
    case FixedOpKind::add:
      break;
  }
  return "add";
}

const std::vector<FixedOp>& fixed_element_circuit() {
  static const std::vector<FixedOp> ops = trace_element_circuit();
  return ops;
}

const std::vector<FixedOp>& fixed_node_update_lane() {
  static const std::vector<FixedOp> ops = node_update_lane();
  return ops;
}

int aligned_bits(const FixedFormat& a, const FixedFormat& b) {
  return std::max(a.integer_bits, b.integer_bits) + std::max(a.fraction_bits, b.fraction_bits);
}

std::uint64_t dsp_chunks(int bits, int port_bits) {
  if (bits <= port_bits) return 1;
  return 1 + static_cast<std::uint64_t>((bits - port_bits + port_bits - 2) / (port_bits - 1));
}

std::uint64_t dsp_tiles(int a_bits, int b_bits, const DspShape& shape) {
  if (a_bits < 1 || b_bits < 1 || shape.a_bits < 2 || shape.b_bits < 2)
    throw std::invalid_argument("dsp_tiles: widths must be >= 1 bit (ports >= 2)");
  return std::min(dsp_chunks(a_bits, shape.a_bits) * dsp_chunks(b_bits, shape.b_bits),
                  dsp_chunks(b_bits, shape.a_bits) * dsp_chunks(a_bits, shape.b_bits));
}

FixedOpWidths fixed_op_widths(const FixedOp& op, const FixedPointConfig& fixed) {
  const FixedFormat& a = fixed.format(op.a);
  const FixedFormat& b = fixed.format(op.b);
  const FixedFormat& r = fixed.format(op.result);
  FixedOpWidths w;
  w.result_bits = r.width();
  switch (op.kind) {
    case FixedOpKind::add:
    case FixedOpKind::compare:
      w.a_bits = w.b_bits = aligned_bits(a, b);
      break;
    case FixedOpKind::mul:
      w.a_bits = a.width();
      w.b_bits = b.width();
      break;
    case FixedOpKind::sqrt:
      w.a_bits = w.b_bits = a.width();
      w.stages = std::max(1, a.integer_bits / 2 + r.fraction_bits);  // ceil((m - 1) / 2)
      w.stage_bits = r.width() + 2;
      break;
    case FixedOpKind::reciprocal:
      w.a_bits = w.b_bits = a.width();
      w.stages = std::max(1, r.integer_bits - 1 + r.fraction_bits);
      w.stage_bits = a.width() + 2;
      break;
  }
  return w;
}

std::uint64_t critical_path_cycles(const std::vector<FixedOp>& ops,
                                   const std::vector<std::uint32_t>& latency) {
  if (latency.size() != ops.size())
    throw std::invalid_argument("critical_path_cycles: one latency per operator");
  // Operators are listed after the operators they take from (the trace's order).
  std::vector<std::uint64_t> done(ops.size(), 0);
  std::uint64_t last = 0;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    std::uint64_t ready = 0;
    for (int in : {ops[i].input_a, ops[i].input_b})
      if (in >= 0) ready = std::max(ready, done.at(static_cast<std::size_t>(in)));
    done[i] = ready + latency[i];
    last = std::max(last, done[i]);
  }
  return last;
}

}  // namespace rheosim::hw
