#include "hw/numerics/operator_graph.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hw/numerics/fixed_circuit.hpp"
#include "hw/numerics/fixed_kernels.hpp"

namespace rheosim::hw {

namespace {

using S = FixedSignal;
using K = GraphOpKind;

// Builds a graph input by input and operation by operation, returning value ids.
struct Builder {
  OperatorGraph g;
  std::vector<std::pair<std::string, int>> names;  // op name -> first value (sanity)

  int input(const std::string& name, S signal, int component = -1,
            const std::string& format_of = "", bool per_load = false, bool control = false) {
    g.inputs.push_back({name, component, signal, format_of, per_load, control});
    return g.input_count() - 1;
  }
  // Inputs must all be declared before the first operation (ids of results follow inputs).
  int op(const std::string& name, K kind, std::initializer_list<int> operands, S signal,
         bool refinable, int component = -1, bool output = false) {
    GraphOp o;
    o.name = name;
    o.component = component;
    o.kind = kind;
    int i = 0;
    for (int v : operands)
      o.operands[i++] = v;
    o.signal = signal;
    o.refinable = refinable;
    o.output = output;
    g.ops.push_back(o);
    return g.value_count() - 1;
  }
};

OperatorGraph build_element_circuit() {
  Builder b;
  b.g.name = "element_circuit";
  int xs[3], vs[3], xe[3], ve[3];
  for (int c = 0; c < 3; ++c)
    xs[c] = b.input("x_start", S::position, c);
  for (int c = 0; c < 3; ++c)
    vs[c] = b.input("v_start", S::velocity, c);
  for (int c = 0; c < 3; ++c)
    xe[c] = b.input("x_end", S::position, c);
  for (int c = 0; c < 3; ++c)
    ve[c] = b.input("v_end", S::velocity, c);
  const int damper = b.input("damper_length", S::damper_length);
  const int natural = b.input("natural_length", S::damper_length);
  const int k1 = b.input("k1", S::material);
  const int c1 = b.input("c1", S::material);
  const int c2 = b.input("c2", S::material);
  const int inv = b.input("inv_c1_plus_c2", S::material);
  const int dt = b.input("dt", S::material, -1, "", true);
  const int min_length = b.input("min_length", S::intermediate, -1, "length", true);
  const S I = S::intermediate;
  int d[3], dv[3], dd[3], ddv[3];
  for (int c = 0; c < 3; ++c)
    d[c] = b.op("d", K::sub, {xe[c], xs[c]}, I, true, c);
  for (int c = 0; c < 3; ++c)
    dv[c] = b.op("dv", K::sub, {ve[c], vs[c]}, I, true, c);
  for (int c = 0; c < 3; ++c)
    dd[c] = b.op("d_squared", K::mul, {d[c], d[c]}, I, true, c);
  const int l2 = b.op("length_squared", K::add3, {dd[0], dd[1], dd[2]}, I, true);
  const int l = b.op("length", K::sqrt, {l2}, I, true);
  const int inv_l = b.op("inverse_length", K::reciprocal, {l}, I, true);
  for (int c = 0; c < 3; ++c)
    ddv[c] = b.op("d_dv", K::mul, {d[c], dv[c]}, I, true, c);
  const int closing = b.op("d_dot_dv", K::add3, {ddv[0], ddv[1], ddv[2]}, I, true);
  const int ldot = b.op("length_rate", K::mul, {closing, inv_l}, I, true);
  const int voigt = b.op("voigt_length", K::sub, {l, damper}, I, true);
  const int stretch = b.op("stretch", K::sub, {voigt, natural}, I, true);
  const int spring = b.op("spring_term", K::mul, {k1, stretch}, I, true);
  const int damping = b.op("damping_term", K::mul, {c1, ldot}, I, true);
  const int drive = b.op("drive", K::add, {spring, damping}, I, true);
  const int rate = b.op("damper_rate", K::mul, {inv, drive}, I, true, -1, true);
  const int f = b.op("force_magnitude", K::mul_negated, {c2, rate}, I, true);
  const int f_over_l = b.op("force_over_length", K::mul, {f, inv_l}, I, true);
  for (int c = 0; c < 3; ++c)
    b.op("force_terms", K::mul, {f_over_l, d[c]}, S::force, false, c, true);
  const int increment = b.op("damper_increment", K::mul, {rate, dt}, S::damper_length, false);
  b.op("damper_next", K::add, {damper, increment}, S::damper_length, false, -1, true);
  b.op("collapsed", K::less, {l, min_length}, I, false, -1, true);
  b.op("damper_positive", K::positive, {damper}, S::damper_length, false, -1, true);
  b.op("voigt_positive", K::positive, {voigt}, I, false, -1, true);
  return b.g;
}

OperatorGraph build_bank_adder() {
  Builder b;
  b.g.name = "bank_adder";
  const int sum = b.input("sum", S::accumulator);
  const int term = b.input("term", S::force);
  b.input("subtract", S::accumulator, -1, "", false, true);
  b.input("first", S::accumulator, -1, "", false, true);
  b.op("accumulate", K::accumulate, {sum, term}, S::accumulator, false, -1, true);
  return b.g;
}

OperatorGraph build_node_update_lane() {
  Builder b;
  b.g.name = "node_update_lane";
  int x[3], v[3], sum[3], ext[3], x0[3], dir[3];
  for (int c = 0; c < 3; ++c)
    x[c] = b.input("x", S::position, c);
  for (int c = 0; c < 3; ++c)
    v[c] = b.input("v", S::velocity, c);
  for (int c = 0; c < 3; ++c)
    sum[c] = b.input("sum", S::accumulator, c);
  for (int c = 0; c < 3; ++c)
    ext[c] = b.input("external", S::accumulator, c);
  for (int c = 0; c < 3; ++c)
    x0[c] = b.input("x0", S::position, c);
  const int dt_over_m = b.input("dt_over_m", S::material);
  const int dt = b.input("dt", S::material, -1, "", true);
  const int drive_d = b.input("drive_displacement", S::position);
  const int drive_speed = b.input("drive_speed", S::velocity);
  for (int c = 0; c < 3; ++c)
    dir[c] = b.input("direction", S::material, c, "", true);
  for (int c = 0; c < 3; ++c) {
    const int total = b.op("total_force", K::add, {sum[c], ext[c]}, S::accumulator, false, c);
    const int dv = b.op("velocity_increment", K::mul, {total, dt_over_m}, S::velocity, false, c);
    const int vn = b.op("velocity_next", K::add, {v[c], dv}, S::velocity, false, c, true);
    const int dx = b.op("position_increment", K::mul, {vn, dt}, S::position, false, c);
    b.op("position_next", K::add, {x[c], dx}, S::position, false, c, true);
  }
  for (int c = 0; c < 3; ++c) {
    const int offset = b.op("drive_offset", K::mul, {drive_d, dir[c]}, S::position, false, c);
    b.op("drive_position", K::add, {x0[c], offset}, S::position, false, c, true);
    b.op("drive_velocity", K::mul, {drive_speed, dir[c]}, S::velocity, false, c, true);
  }
  return b.g;
}

// The scaling of FixedSquareRoot: the root of a 2^shift, j extra bits rounded off at the end.
struct RootScaling {
  int shift = 0, extra_bits = 0;
};
RootScaling root_scaling(const FixedFormat& a, const FixedFormat& to) {
  const int k = 2 * to.fraction_bits - a.fraction_bits;
  RootScaling r;
  r.extra_bits = k >= 0 ? 0 : (1 - k) / 2;
  r.shift = k + 2 * r.extra_bits;
  return r;
}

}  // namespace

const char* to_string(GraphOpKind kind) {
  switch (kind) {
    case K::add:
      return "add";
    case K::sub:
      return "sub";
    case K::add3:
      return "add3";
    case K::mul:
      return "mul";
    case K::mul_negated:
      return "mul_negated";
    case K::sqrt:
      return "sqrt";
    case K::reciprocal:
      return "reciprocal";
    case K::less:
      return "less";
    case K::positive:
      return "positive";
    case K::accumulate:
      return "accumulate";
  }
  return "?";
}

int operand_count(GraphOpKind kind) {
  switch (kind) {
    case K::add3:
      return 3;
    case K::sqrt:
    case K::reciprocal:
    case K::positive:
      return 1;
    default:
      return 2;
  }
}

std::string OperatorGraph::value_name(int value) const {
  const std::string base =
      is_input(value) ? inputs[static_cast<std::size_t>(value)].name : op_of(value).name;
  const int c =
      is_input(value) ? inputs[static_cast<std::size_t>(value)].component : op_of(value).component;
  return c < 0 ? base : base + "[" + std::to_string(c) + "]";
}

int OperatorGraph::find(const std::string& wanted, int component) const {
  for (int v = 0; v < value_count(); ++v) {
    const bool input = is_input(v);
    const std::string& n = input ? inputs[static_cast<std::size_t>(v)].name : op_of(v).name;
    const int c = input ? inputs[static_cast<std::size_t>(v)].component : op_of(v).component;
    if (n == wanted && c == component) return v;
  }
  return -1;
}

int OperatorGraph::find_first(const std::string& wanted) const {
  const int scalar = find(wanted, -1);
  return scalar >= 0 ? scalar : find(wanted, 0);
}

const OperatorGraph& element_circuit_graph() {
  static const OperatorGraph g = build_element_circuit();
  return g;
}
const OperatorGraph& bank_adder_graph() {
  static const OperatorGraph g = build_bank_adder();
  return g;
}
const OperatorGraph& node_update_lane_graph() {
  static const OperatorGraph g = build_node_update_lane();
  return g;
}

const std::vector<std::string>& refinable_operator_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const GraphOp& op : element_circuit_graph().ops)
      if (op.refinable && std::find(n.begin(), n.end(), op.name) == n.end()) n.push_back(op.name);
    return n;
  }();
  return names;
}

FixedFormat operator_format(const std::string& name, const FixedPointConfig& fixed) {
  const OperatorGraph& g = element_circuit_graph();
  const int v = g.find_first(name);
  if (v < 0 || g.is_input(v))
    throw std::invalid_argument("operator_format: no operation '" + name + "'");
  return value_format(g, v, fixed);
}

FixedFormat value_format(const OperatorGraph& graph, int value, const FixedPointConfig& fixed) {
  if (graph.is_input(value)) {
    const GraphInput& in = graph.inputs[static_cast<std::size_t>(value)];
    if (!in.format_of.empty()) return operator_format(in.format_of, fixed);
    return fixed.format(in.signal);
  }
  const GraphOp& op = graph.op_of(value);
  if (op.refinable) {
    const auto it = fixed.operators.find(op.name);
    if (it != fixed.operators.end()) return it->second;
  }
  return fixed.format(op.signal);
}

namespace {

// Bounds as unsigned 128-bit magnitudes; from 2^127 on they are this, which stands for
// "unbounded": any result formed from it is unbounded too, however far it is then shifted
// right. Every value's own bound is at most 2^63 (its format's), so a product of two is exact
// (at most 2^126).
__extension__ typedef unsigned __int128 Bound;
constexpr int kBoundBits = 127;
const Bound kUnbounded = Bound(1) << kBoundBits;

int bit_length(Bound x) {
  int n = 0;
  for (; x > 0; x >>= 1)
    ++n;
  return n;
}
Bound capped(Bound x) {
  return x < kUnbounded ? x : kUnbounded;
}
// x 2^n (n >= 0), capped.
Bound shifted_up(Bound x, int n) {
  if (x == 0) return 0;
  return bit_length(x) + n > kBoundBits ? kUnbounded : x << n;
}
Bound plus(Bound a, Bound b) {
  if (a >= kUnbounded || b >= kUnbounded) return kUnbounded;
  return capped(a + b);  // both below 2^127: no wrap
}
Bound times(Bound a, Bound b) {
  if (a == 0 || b == 0) return 0;
  return bit_length(a) + bit_length(b) > 128 ? kUnbounded : capped(a * b);
}
// An exact magnitude bound in units of 2^-fraction_bits rounded into `to`: by a right shift at
// most one unit up (either rounding, either sign), by a left shift exact.
Bound rounded_into(Bound exact, int fraction_bits, const FixedFormat& to) {
  if (exact >= kUnbounded) return kUnbounded;
  const int shift = fraction_bits - to.fraction_bits;
  if (shift <= 0) return shifted_up(exact, -shift);
  return (shift >= 127 ? 0 : exact >> shift) + 1;
}

}  // namespace

GraphValueBounds graph_value_bounds(const OperatorGraph& graph, const FixedPointConfig& fixed) {
  GraphValueBounds b;
  const auto count = static_cast<std::size_t>(graph.value_count());
  b.largest.assign(count, 0);
  b.saturation_free.assign(count, true);
  auto largest_of = [&](const FixedFormat& f) { return Bound(1) << (f.width() - 1); };
  for (int v = 0; v < graph.input_count(); ++v) {
    const GraphInput& in = graph.inputs[static_cast<std::size_t>(v)];
    b.largest[static_cast<std::size_t>(v)] =
        in.control ? 1 : static_cast<FixedWide>(largest_of(value_format(graph, v, fixed)));
  }
  for (int v = graph.input_count(); v < graph.value_count(); ++v) {
    const GraphOp& op = graph.op_of(v);
    const auto at = static_cast<std::size_t>(v);
    if (op.kind == GraphOpKind::less || op.kind == GraphOpKind::positive) {
      b.largest[at] = 1;
      continue;
    }
    const FixedFormat to = value_format(graph, v, fixed);
    const int n = operand_count(op.kind);
    FixedFormat f[3];
    Bound m[3] = {0, 0, 0};
    int fine = 0;
    for (int j = 0; j < n; ++j) {
      f[j] = value_format(graph, op.operands[j], fixed);
      m[j] = static_cast<Bound>(b.largest[static_cast<std::size_t>(op.operands[j])]);
      fine = std::max(fine, f[j].fraction_bits);
    }
    Bound exact = 0;
    switch (op.kind) {
      case GraphOpKind::add:
      case GraphOpKind::sub:
      case GraphOpKind::add3:
      case GraphOpKind::accumulate:  // (first ? 0 : a) -/+ b: at most |a| + |b|
        for (int j = 0; j < n; ++j)
          exact = plus(exact, shifted_up(m[j], fine - f[j].fraction_bits));
        exact = rounded_into(exact, fine, to);
        break;
      case GraphOpKind::mul:
      case GraphOpKind::mul_negated:
        exact = rounded_into(times(m[0], m[1]), f[0].fraction_bits + f[1].fraction_bits, to);
        break;
      case GraphOpKind::sqrt: {
        // sqrt(a 2^-na) in units of 2^-n: sqrt(a 2^(2 n - na)), one more for the rounding and
        // one for the long double's own.
        const long double root = std::sqrt(
            std::ldexp(static_cast<long double>(m[0]), 2 * to.fraction_bits - f[0].fraction_bits));
        exact = root >= std::ldexp(1.0L, kBoundBits)
                    ? kUnbounded
                    : capped(static_cast<Bound>(std::ceil(root)) + 2);
        break;
      }
      case GraphOpKind::reciprocal:
        // 1 / b for b of at least one unit (0 and below fail): 2^(nb + n) at most, rounded.
        exact = plus(shifted_up(1, f[0].fraction_bits + to.fraction_bits), 1);
        break;
      default:
        exact = kUnbounded;
        break;
    }
    b.saturation_free[at] = exact <= static_cast<Bound>(to.max_raw());
    b.largest[at] = static_cast<FixedWide>(std::min(exact, largest_of(to)));
  }
  return b;
}

void validate_operator_formats(const FixedPointConfig& fixed) {
  const std::vector<std::string>& names = refinable_operator_names();
  for (const auto& [name, format] : fixed.operators) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string known;
      for (const std::string& n : names)
        known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("accelerator.fixed_point.operators." + name +
                                  ": no such operation of the element circuit (its internal "
                                  "values: " +
                                  known + ")");
    }
  }
  // The root and the reciprocal refuse formats whose exact intermediates pass 128 bits.
  const OperatorGraph& g = element_circuit_graph();
  for (const GraphOp& op : g.ops) {
    if (op.kind != K::sqrt && op.kind != K::reciprocal) continue;
    const FixedFormat a = value_format(g, op.operands[0], fixed);
    const FixedFormat r = operator_format(op.name, fixed);
    try {
      if (op.kind == K::sqrt)
        FixedSquareRoot(a, r, fixed.mode);
      else
        FixedReciprocal(a, r, fixed.mode);
    } catch (const std::invalid_argument& e) {
      const std::string key = fixed.operators.count(op.name)
                                  ? "accelerator.fixed_point.operators." + op.name
                                  : "accelerator.fixed_point.intermediate";
      throw std::invalid_argument(key + ": " + a.to_string() + " -> " + r.to_string() + ": " +
                                  e.what());
    }
  }
}

GraphOpWidths graph_op_widths(const OperatorGraph& graph, const GraphOp& op,
                              const FixedPointConfig& fixed) {
  GraphOpWidths w;
  const FixedFormat a = value_format(graph, op.operands[0], fixed);
  const FixedFormat b = op.operands[1] >= 0 ? value_format(graph, op.operands[1], fixed) : a;
  const bool has_result = op.kind != K::less && op.kind != K::positive;
  const int self = graph.input_count() + static_cast<int>(&op - graph.ops.data());
  const FixedFormat r = has_result ? value_format(graph, self, fixed) : FixedFormat{1, 1};
  w.result_bits = has_result ? r.width() : 1;
  switch (op.kind) {
    case K::add:
    case K::sub:
    case K::add3:
    case K::accumulate:
    case K::less:
      w.a_bits = w.b_bits = aligned_bits(a, b);
      break;
    case K::positive:
      w.a_bits = w.b_bits = a.width();
      break;
    case K::mul:
    case K::mul_negated:
      w.a_bits = a.width();
      w.b_bits = b.width();
      break;
    case K::sqrt: {
      w.a_bits = w.b_bits = a.width();
      const RootScaling s = root_scaling(a, r);
      w.iterations = std::max(1, (a.width() - 1 + s.shift + 1) / 2);
      w.stage_bits = w.iterations + 2;  // the remainder is below 2 root + 1
      break;
    }
    case K::reciprocal:
      w.a_bits = w.b_bits = a.width();
      w.iterations = std::max(1, r.width() - 1);
      w.stage_bits = a.width();  // the partial remainder stays below the divisor
      break;
  }
  return w;
}

std::vector<double> evaluate_graph(const OperatorGraph& graph, const std::vector<double>& inputs) {
  if (static_cast<int>(inputs.size()) != graph.input_count())
    throw std::invalid_argument("evaluate_graph: one value per input");
  std::vector<double> v(inputs);
  v.resize(static_cast<std::size_t>(graph.value_count()));
  evaluate_graph_in_place(graph, v);
  return v;
}

void evaluate_graph_in_place(const OperatorGraph& graph, std::vector<double>& v) {
  if (static_cast<int>(v.size()) != graph.value_count())
    throw std::invalid_argument("evaluate_graph_in_place: one value per input and operation");
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    const GraphOp& op = graph.ops[i];
    auto at = [&](int k) { return v[static_cast<std::size_t>(op.operands[k])]; };
    double r = 0;
    switch (op.kind) {
      case K::add:
      case K::accumulate:
        r = at(0) + at(1);
        break;
      case K::sub:
        r = at(0) - at(1);
        break;
      case K::add3:
        r = at(0) + at(1) + at(2);
        break;
      case K::mul:
        r = at(0) * at(1);
        break;
      case K::mul_negated:
        r = -(at(0) * at(1));
        break;
      case K::sqrt:
        r = std::sqrt(at(0));
        break;
      case K::reciprocal:
        r = 1.0 / at(0);
        break;
      case K::less:
        r = at(0) < at(1) ? 1 : 0;
        break;
      case K::positive:
        r = at(0) > 0 ? 1 : 0;
        break;
    }
    v[static_cast<std::size_t>(graph.input_count()) + i] = r;
  }
}

GraphRawValues evaluate_graph_raw(const OperatorGraph& graph,
                                  const std::vector<std::int64_t>& inputs,
                                  const FixedPointConfig& fixed) {
  if (static_cast<int>(inputs.size()) != graph.input_count())
    throw std::invalid_argument("evaluate_graph_raw: one word per input");
  GraphRawValues out;
  out.raw = inputs;
  out.raw.resize(static_cast<std::size_t>(graph.value_count()));
  out.saturated.assign(static_cast<std::size_t>(graph.value_count()), false);
  const FixedMode mode{fixed.mode.rounding, Overflow::saturate};
  for (std::size_t i = 0; i < graph.ops.size(); ++i) {
    const GraphOp& op = graph.ops[i];
    const int self = graph.input_count() + static_cast<int>(i);
    auto raw = [&](int k) { return out.raw[static_cast<std::size_t>(op.operands[k])]; };
    auto fmt = [&](int k) { return value_format(graph, op.operands[k], fixed); };
    FixedResult r;
    switch (op.kind) {
      case K::add:
        r = fixed_add(raw(0), fmt(0), raw(1), fmt(1), value_format(graph, self, fixed), mode);
        break;
      case K::sub:
        r = fixed_sub(raw(0), fmt(0), raw(1), fmt(1), value_format(graph, self, fixed), mode);
        break;
      case K::accumulate: {
        const int sub_id = graph.find("subtract"), first_id = graph.find("first");
        const bool subtract = sub_id >= 0 && out.raw[static_cast<std::size_t>(sub_id)] != 0;
        const bool first = first_id >= 0 && out.raw[static_cast<std::size_t>(first_id)] != 0;
        const std::int64_t sum = first ? 0 : raw(0);
        r = subtract
                ? fixed_sub(sum, fmt(0), raw(1), fmt(1), value_format(graph, self, fixed), mode)
                : fixed_add(sum, fmt(0), raw(1), fmt(1), value_format(graph, self, fixed), mode);
        break;
      }
      case K::add3: {
        // The exact sum of three words of one format, rounded once.
        const FixedFormat f = fmt(0);
        r = fixed_round(FixedWide(raw(0)) + raw(1) + raw(2), f.fraction_bits,
                        value_format(graph, self, fixed), mode);
        break;
      }
      case K::mul:
        r = fixed_mul(raw(0), fmt(0), raw(1), fmt(1), value_format(graph, self, fixed), mode);
        break;
      case K::mul_negated:
        r = fixed_round(-(FixedWide(raw(0)) * raw(1)), fmt(0).fraction_bits + fmt(1).fraction_bits,
                        value_format(graph, self, fixed), mode);
        break;
      case K::sqrt:
        r = fixed_sqrt(raw(0), fmt(0), value_format(graph, self, fixed), mode);
        break;
      case K::reciprocal:
        r = fixed_reciprocal(raw(0), fmt(0), value_format(graph, self, fixed), mode);
        break;
      case K::less:
        r.raw = raw(0) < raw(1) ? 1 : 0;  // one format (the collapse length is held in l's)
        break;
      case K::positive:
        r.raw = raw(0) > 0 ? 1 : 0;
        break;
    }
    out.raw[static_cast<std::size_t>(self)] = r.raw;
    out.saturated[static_cast<std::size_t>(self)] = r.overflowed;
  }
  return out;
}

}  // namespace rheosim::hw
