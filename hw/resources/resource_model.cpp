#include "hw/resources/resource_model.hpp"

#include "hw/timing/circuit_schedule.hpp"

#include "hw/timing/format_timing.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace rheosim::hw {

extern const char* const kDefaultCostTable;  // default_cost_table.json, compiled in

Resources& Resources::operator+=(const Resources& o) {
  dsp += o.dsp, lut += o.lut, ff += o.ff, block_ram_bits += o.block_ram_bits;
  return *this;
}

Resources Resources::operator*(double n) const {
  return {dsp * n, lut * n, ff * n, block_ram_bits * n};
}

namespace {

Resources read_resources(const nlohmann::json& j, const std::string& where, Resources r = {}) {
  if (!j.is_object()) throw std::invalid_argument(where + ": expected an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!it.value().is_number() || it.value().get<double>() < 0)
      throw std::invalid_argument(where + "." + it.key() + ": expected a number >= 0");
    const double v = it.value().get<double>();
    if (it.key() == "dsp")
      r.dsp = v;
    else if (it.key() == "lut")
      r.lut = v;
    else if (it.key() == "ff")
      r.ff = v;
    else if (it.key() == "block_ram_bits")
      r.block_ram_bits = v;
    else
      throw std::invalid_argument(where + "." + it.key() +
                                  ": unknown key (dsp, lut, ff, block_ram_bits)");
  }
  return r;
}

void read_fixed_point_costs(FixedPointCosts& f, const nlohmann::json& j, const std::string& where) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = where + "." + it.key();
    if (it.key() == "about") continue;
    if (!it.value().is_number()) throw std::invalid_argument(key + ": expected a number");
    const double v = it.value().get<double>();
    if (it.key() == "dsp_a_bits" || it.key() == "dsp_b_bits") {
      // A signed port of one bit carries only the sign: no chunk of a wider word fits it.
      if (!(v >= 2 && v <= 64 && v == std::floor(v)))
        throw std::invalid_argument(key + ": expected a whole number of bits in [2, 64]");
      (it.key() == "dsp_a_bits" ? f.dsp_shape.a_bits : f.dsp_shape.b_bits) = static_cast<int>(v);
    } else if (it.key() == "adder_lut_per_bit" || it.key() == "adder_ff_per_bit" ||
               it.key() == "register_ff_per_bit") {
      if (!(v >= 0)) throw std::invalid_argument(key + ": expected a number >= 0");
      (it.key() == "adder_lut_per_bit"  ? f.adder_lut_per_bit
       : it.key() == "adder_ff_per_bit" ? f.adder_ff_per_bit
                                        : f.register_ff_per_bit) = v;
    } else {
      throw std::invalid_argument(key +
                                  ": unknown key (dsp_a_bits, dsp_b_bits, adder_lut_per_bit, "
                                  "adder_ff_per_bit, register_ff_per_bit)");
    }
  }
}

void merge(CostTable& t, const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw std::invalid_argument(where + ": a cost table is a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = it.key();
    const nlohmann::json& v = it.value();
    if (key == "about") continue;
    if (!v.is_object()) throw std::invalid_argument(where + "." + key + ": expected an object");
    if (key == "operators") {
      for (auto f = v.begin(); f != v.end(); ++f) {
        if (f.key() == "fixed")
          throw std::invalid_argument(where +
                                      ".operators.fixed: fixed point is charged by word length; "
                                      "set its costs under fixed_point");
        if (!f.value().is_object())
          throw std::invalid_argument(where + ".operators." + f.key() + ": expected an object");
        for (auto op = f.value().begin(); op != f.value().end(); ++op)
          t.operators[f.key()][op.key()] =
              read_resources(op.value(), where + ".operators." + f.key() + "." + op.key(),
                             t.operators[f.key()][op.key()]);
      }
    } else if (key == "memory") {
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_number())
          throw std::invalid_argument(where + ".memory." + m.key() + ": expected a number");
        const double x = m.value().get<double>();
        if (m.key() == "block_bits")
          t.block_bits = x;
        else if (m.key() == "port_lut_per_bit")
          t.port_lut_per_bit = x;
        else if (m.key() == "port_ff_per_bit")
          t.port_ff_per_bit = x;
        else
          throw std::invalid_argument(where + ".memory." + m.key() + ": unknown key");
      }
      if (!(t.block_bits > 0))
        throw std::invalid_argument(where + ".memory.block_bits: must be > 0");
    } else if (key == "fixed_point") {
      read_fixed_point_costs(t.fixed_point, v, where + ".fixed_point");
    } else if (key == "fixed") {
      t.fixed = read_resources(v, where + ".fixed", t.fixed);
    } else if (key == "devices") {
      for (auto d = v.begin(); d != v.end(); ++d) {
        const std::string name = where + ".devices." + d.key();
        const Resources cap = read_resources(d.value(), name, t.devices[d.key()]);
        // A capacity of 0 would make any use of it an infinite fraction of the device.
        if (!(cap.dsp > 0 && cap.lut > 0 && cap.ff > 0 && cap.block_ram_bits > 0))
          throw std::invalid_argument(
              name + ": every capacity (dsp, lut, ff, block_ram_bits) must be > 0");
        t.devices[d.key()] = cap;
      }
    } else {
      throw std::invalid_argument(where + "." + key +
                                  ": unknown key (operators, fixed_point, memory, fixed, devices)");
    }
  }
}

Resources cost(const CostTable& t, const std::string& format, const char* op) {
  const auto f = t.operators.find(format);
  if (f == t.operators.end())
    throw std::invalid_argument("cost table: no operators for number format " + format);
  const auto o = f->second.find(op);
  if (o == f->second.end())
    throw std::invalid_argument("cost table: no '" + std::string(op) + "' for " + format);
  return o->second;
}

Resources operators_cost(const CostTable& t, const std::string& format, const OperatorCounts& n) {
  Resources r;
  r += cost(t, format, "add") * n.add;
  r += cost(t, format, "mul") * n.mul;
  r += cost(t, format, "div") * n.div;
  r += cost(t, format, "sqrt") * n.sqrt;
  r += cost(t, format, "cmp") * n.cmp;
  return r;
}

}  // namespace

CostTable CostTable::builtin() {
  CostTable t;
  merge(t, nlohmann::json::parse(kDefaultCostTable), "built-in cost table");
  return t;
}

CostTable CostTable::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read cost table '" + path + "'");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument("cost table '" + path + "' is not valid JSON");
  CostTable t = builtin();
  merge(t, j, "cost table '" + path + "'");
  return t;
}

OperatorCounts element_circuit_operators() {
  // evaluate_element(): 6 differences, |d|^2 (3 mul, 2 add), sqrt, 1/l, d.dv (3 mul, 2 add)
  // times 1/l, l - D, Ddot = (k1 (l - D - L) + c1 ldot) / (c1 + c2) (3 mul, 2 add/sub),
  // f = -c2 Ddot (1 mul), f/l and f e (4 mul); the validity checks l >= l_min, D > 0 and
  // l - D > 0 are three compares. (tests/hw/operator_count_test.cpp counts them.)
  return {13, 15, 1, 1, 3};
}

OperatorCounts node_update_lane_operators() {
  // Per point 3 x (F_int + F_ext, / m, x dt, + v, x dt, + x): 9 add, 3 div, 6 mul; per element
  // D + dt Ddot: 1 mul, 1 add; the finiteness check: 1 add.
  return {11, 7, 3, 0, 0};
}

Resources fixed_operator_cost(const FixedOp& op, const FixedPointConfig& formats,
                              const FixedPointCosts& costs) {
  return fixed_operator_cost(op.kind, fixed_op_widths(op, formats), costs);
}

Resources delay_line_cost(int bits, std::uint64_t cycles) {
  Resources r;
  if (cycles <= 2) {
    r.ff = static_cast<double>(bits) * static_cast<double>(cycles);
  } else {
    r.lut = static_cast<double>(bits) * static_cast<double>((cycles - 1 + 31) / 32);
    r.ff = bits;
  }
  return r;
}

Resources fixed_operator_cost(FixedOpKind kind, const FixedOpWidths& w,
                              const FixedPointCosts& costs) {
  Resources r;
  switch (kind) {
    case FixedOpKind::add:
      r.lut = w.a_bits * costs.adder_lut_per_bit;
      r.ff = w.a_bits * costs.adder_ff_per_bit;
      break;
    case FixedOpKind::compare:  // a subtractor's carry chain; its sign is the one result bit
      r.lut = w.a_bits * costs.adder_lut_per_bit;
      r.ff = costs.adder_ff_per_bit;
      break;
    case FixedOpKind::mul: {
      // The tiles' partial products are summed by tiles - 1 adders of the product's width,
      // each registered, as is the product itself.
      const double tiles = static_cast<double>(dsp_tiles(w.a_bits, w.b_bits, costs.dsp_shape));
      const double product_bits = w.a_bits + w.b_bits;
      r.dsp = tiles;
      r.lut = (tiles - 1) * product_bits * costs.adder_lut_per_bit;
      r.ff = tiles * product_bits * costs.adder_ff_per_bit;
      break;
    }
    case FixedOpKind::sqrt:
    case FixedOpKind::reciprocal:
      // A stage per result bit: a carry-save adder of the stage's width, and its partial
      // remainder (sum and carry vectors) registered for the next stage.
      r.lut = static_cast<double>(w.stages) * w.stage_bits * costs.adder_lut_per_bit;
      r.ff = 2.0 * w.stages * w.stage_bits * costs.adder_ff_per_bit;
      break;
  }
  return r;
}

namespace {

// Adds `ops` (count times each) into `total` and, grouped by kind and operand classes, into
// the estimate's operator list.
void add_fixed_operators(ResourceEstimate& e, const char* part, const std::vector<FixedOp>& ops,
                         std::uint64_t count, const FixedPointConfig& formats,
                         const FixedPointCosts& costs, Resources& total) {
  const std::vector<std::uint32_t> latency = fixed_operator_latencies(ops, formats);
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const FixedOp& op = ops[i];
    const Resources each = fixed_operator_cost(op, formats, costs);
    total += each * static_cast<double>(count);
    auto same = [&](const FixedOperatorGroup& g) {
      return g.part == part && g.op.kind == op.kind && g.op.a == op.a && g.op.b == op.b &&
             g.op.result == op.result;
    };
    auto g = std::find_if(e.fixed_operators.begin(), e.fixed_operators.end(), same);
    if (g == e.fixed_operators.end()) {
      FixedOperatorGroup group;
      group.part = part;
      group.op = {op.kind, op.a, op.b, op.result, -1, -1};
      group.widths = fixed_op_widths(op, formats);
      group.each = each;
      group.latency_cycles = latency[i];
      e.fixed_operators.push_back(group);
      g = e.fixed_operators.end() - 1;
    }
    g->count += count;
  }
}

// The element circuit's operations (its graph, hw/numerics/operator_graph.hpp) in their own
// formats, grouped like add_fixed_operators' by kind, operand classes and widths; a
// three-input sum is two adders (a 3:2 compressor and a carry chain); the damper update is
// the node-update lane's. Latencies from the schedule.
void add_element_circuit(ResourceEstimate& e, const FixedPointConfig& formats,
                         const FixedPointCosts& costs, const CircuitSchedule& schedule,
                         Resources& total) {
  const OperatorGraph& g = *schedule.graph;
  auto signal_of = [&](int value) {
    return g.is_input(value) ? g.inputs[static_cast<std::size_t>(value)].signal
                             : g.op_of(value).signal;
  };
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const GraphOp& op = g.ops[i];
    if (op.name == "damper_increment" || op.name == "damper_next") continue;
    FixedOpKind kind = FixedOpKind::add;
    int copies = 1;
    switch (op.kind) {
      case GraphOpKind::add3:
        copies = 2;
        break;
      case GraphOpKind::mul:
      case GraphOpKind::mul_negated:
        kind = FixedOpKind::mul;
        break;
      case GraphOpKind::sqrt:
        kind = FixedOpKind::sqrt;
        break;
      case GraphOpKind::reciprocal:
        kind = FixedOpKind::reciprocal;
        break;
      case GraphOpKind::less:
      case GraphOpKind::positive:
        kind = FixedOpKind::compare;
        break;
      default:
        break;
    }
    const GraphOpWidths gw = graph_op_widths(g, op, formats);
    FixedOpWidths w;
    w.a_bits = gw.a_bits;
    w.b_bits = gw.b_bits;
    w.result_bits = gw.result_bits;
    w.stages = gw.iterations;
    w.stage_bits = gw.stage_bits;
    const FixedSignal a = signal_of(op.operands[0]);
    const FixedSignal b = op.operands[1] >= 0 ? signal_of(op.operands[1]) : a;
    const FixedOp fo{kind, a, b, op.signal, -1, -1};
    const Resources each = fixed_operator_cost(kind, w, costs);
    total += each * static_cast<double>(copies);
    auto same = [&](const FixedOperatorGroup& x) {
      return x.part == "element_circuit" && x.op.kind == kind && x.op.a == a && x.op.b == b &&
             x.op.result == op.signal && x.widths.a_bits == w.a_bits &&
             x.widths.b_bits == w.b_bits && x.widths.result_bits == w.result_bits;
    };
    auto it = std::find_if(e.fixed_operators.begin(), e.fixed_operators.end(), same);
    if (it == e.fixed_operators.end()) {
      FixedOperatorGroup group;
      group.part = "element_circuit";
      group.op = fo;
      group.widths = w;
      group.each = each;
      group.latency_cycles = schedule.latency[i];
      e.fixed_operators.push_back(group);
      it = e.fixed_operators.end() - 1;
    }
    it->count += static_cast<std::uint64_t>(copies);
  }
  // The delay lines that carry values (d, d dv, D, L, ...) to their last use.
  for (const DelayLine& line : schedule.delay_lines)
    total += delay_line_cost(line.bits, line.cycles());
}

// The bits of each kind of word the memories hold.
struct WordBits {
  double position, velocity, damper_length, damper_rate, force_sum, constant;
  double element_force;  // an element circuit's f e component
};

}  // namespace

ResourceEstimate estimate_resources(const AcceleratorConfig& c, const ObjectSize& n,
                                    const CostTable& t) {
  ResourceEstimate e;
  const bool fixed = c.number_format == NumberFormat::fixed;
  const bool spatial = c.fabric == Fabric::spatial;
  e.element_circuit_count = spatial ? n.elements : c.element_units;
  const double adders = spatial ? 3.0 * static_cast<double>(n.adder_tree_adders)
                                : 6.0 * c.element_units;  // two read-modify-write ports a unit
  e.accumulator_adders = static_cast<std::uint64_t>(adders);
  e.node_update_lanes = c.node_update_lanes;
  WordBits word{};
  if (fixed) {
    const FixedPointConfig& f = c.fixed_point;
    e.fixed_point = true;
    e.formats = f;
    const FormatTiming timing =
        default_format_timing(NumberFormat::fixed, f, c.clock_hz, c.operator_library);
    const CircuitSchedule schedule = schedule_element_circuit(c, c.pipeline_depth_cycles);
    e.delay_line_bits_per_circuit = schedule.delay_line_bits();
    e.schedule = schedule.to_json();
    e.default_pipeline_depth_cycles = timing.pipeline_depth_cycles;
    e.default_adder_latency_cycles = timing.adder_latency_cycles;
    // One accumulator adder: a force into a running sum.
    const FixedOp accumulate{FixedOpKind::add,
                             FixedSignal::accumulator,
                             FixedSignal::force,
                             FixedSignal::accumulator,
                             -1,
                             -1};
    add_element_circuit(e, f, t.fixed_point, schedule, e.element_circuits);
    e.element_circuits = e.element_circuits * static_cast<double>(e.element_circuit_count);
    for (FixedOperatorGroup& g : e.fixed_operators)
      g.count *= e.element_circuit_count;
    add_fixed_operators(e, "accumulation", {accumulate}, static_cast<std::uint64_t>(adders), f,
                        t.fixed_point, e.accumulation);
    add_fixed_operators(e, "node_update", fixed_node_update_lane(), c.node_update_lanes, f,
                        t.fixed_point, e.node_update);
    auto bits = [&](FixedSignal s) { return static_cast<double>(f.format(s).width()); };
    word = {bits(FixedSignal::position),      bits(FixedSignal::velocity),
            bits(FixedSignal::damper_length), bits(FixedSignal::intermediate),
            bits(FixedSignal::accumulator),   bits(FixedSignal::material),
            bits(FixedSignal::force)};
  } else {
    const std::string format = to_string(c.number_format);
    const double w = real_bytes(c.number_format) * 8.0;
    e.element_circuits = operators_cost(t, format, element_circuit_operators()) *
                         static_cast<double>(e.element_circuit_count);
    e.accumulation = cost(t, format, "add") * adders;
    e.node_update = operators_cost(t, format, node_update_lane_operators()) * c.node_update_lanes;
    word = {w, w, w, w, w, w, w};
  }

  // Memories, rounded up to whole blocks; each bank or copy is a memory of its own. Every
  // word is as wide as its fields' formats.
  auto blocks = [&](double bits) { return bits > 0 ? std::ceil(bits / t.block_bits) : 0.0; };
  const double N = static_cast<double>(n.points), K = static_cast<double>(n.elements);
  double block_count = 0, port_bits = 0;
  auto memory = [&](double bits, double copies, double ports, double word_bits) {
    block_count += copies * blocks(bits);
    port_bits += ports * word_bits;
  };
  const double read_ports = c.effective_node_read_ports();
  const double state_bits = 3.0 * word.position + 3.0 * word.velocity;  // x, v of a point
  if (spatial) {
    // Every circuit wired to its points: state lives in registers (x, v, x0, external force
    // per point; D, dD/dt, L per element).
    const double point_bits = state_bits + 3.0 * word.position + 3.0 * word.force_sum;
    const double element_bits = 2.0 * word.damper_length + word.damper_rate;
    e.memories.ff +=
        (N * point_bits + K * element_bits) * (fixed ? t.fixed_point.register_ff_per_bit : 1.0);
  } else {
    // A table beyond element_capacity is streamed from DRAM: local memory holds the capacity.
    const double local_k = std::min(K, static_cast<double>(c.element_capacity));
    const double element_word = 96.0 + word.damper_length;           // start, end, material, L
    memory(local_k * element_word, 1, 2, element_word);              // element table
    memory(local_k * word.damper_length, 1, 2, word.damper_length);  // D
    memory(local_k * word.damper_rate, 1, 2, word.damper_rate);      // dD/dt
    const double copies = std::ceil(read_ports / 2.0);               // dual-port blocks
    memory(N * state_bits, copies, read_ports, state_bits);          // x, v for the circuits
    const double banks = c.banks;
    for (std::uint32_t b = 0; b < c.banks; ++b)
      memory(std::ceil(N / banks) * 3.0 * word.force_sum, 1, 2, 3.0 * word.force_sum);
    // A finite result FIFO: per entry an element's f e and both its point indices (0 is the
    // unbounded FIFO of the model, which no design builds: nothing is charged).
    const double result_word = 3.0 * word.element_force + 64.0;
    if (c.result_fifo_depth > 0)
      memory(static_cast<double>(c.result_fifo_depth) * result_word, 1, 2, result_word);
  }
  const double material_word = 4.0 * word.constant;  // k1, c1, c2, 1/(c1 + c2)
  memory(static_cast<double>(n.materials) * material_word, 1, 1, material_word);
  const double point_word = 3.0 * word.position + word.constant;  // x0, mass (fixed: dt/m)
  memory(N * (point_word + 2.0), 1, 1, point_word);               // and the mode
  memory(N * 3.0 * word.force_sum, 1, 1, 3.0 * word.force_sum);   // external forces
  e.memory_blocks = static_cast<std::uint64_t>(block_count);
  e.memories.block_ram_bits += block_count * t.block_bits;
  e.memories.lut += port_bits * t.port_lut_per_bit;
  e.memories.ff += port_bits * t.port_ff_per_bit;
  e.fixed = t.fixed;
  e.sum_parts();
  return e;
}

void ResourceEstimate::sum_parts() {
  total = element_circuits;
  total += accumulation;
  total += node_update;
  total += memories;
  total += fixed;
}

nlohmann::json ResourceEstimate::to_json() const {
  auto j = [](const Resources& r) {
    return nlohmann::json{
        {"dsp", r.dsp}, {"lut", r.lut}, {"ff", r.ff}, {"block_ram_bits", r.block_ram_bits}};
  };
  nlohmann::json out = {{"dsp", total.dsp},
                        {"lut", total.lut},
                        {"ff", total.ff},
                        {"block_ram_bits", total.block_ram_bits},
                        {"memory_blocks", memory_blocks},
                        {"element_circuits", element_circuit_count},
                        {"breakdown",
                         {{"element_circuits", j(element_circuits)},
                          {"accumulation", j(accumulation)},
                          {"node_update", j(node_update)},
                          {"memories", j(memories)},
                          {"fixed", j(fixed)}}}};
  if (fixed_point) {
    nlohmann::json classes = nlohmann::json::object();
    for (int s = 0; s < kFixedSignalCount; ++s)
      classes[to_string(static_cast<FixedSignal>(s))] = formats.formats[s].to_string();
    nlohmann::json ops = nlohmann::json::array();
    for (const FixedOperatorGroup& g : fixed_operators)
      ops.push_back(g.to_json());
    out["fixed_point"] = {{"formats", classes},
                          {"total_bits", formats.total_bits()},
                          {"default_pipeline_depth_cycles", default_pipeline_depth_cycles},
                          {"default_adder_latency_cycles", default_adder_latency_cycles},
                          {"delay_line_bits_per_circuit", delay_line_bits_per_circuit},
                          {"schedule", schedule},
                          {"operators", ops}};
  }
  return out;
}

nlohmann::json FixedOperatorGroup::to_json() const {
  const bool unary = op.kind == FixedOpKind::sqrt || op.kind == FixedOpKind::reciprocal;
  const std::string operands =
      unary ? to_string(op.a) : std::string(to_string(op.a)) + " x " + to_string(op.b);
  // A multiplier's two operand widths; the aligned width of an adder or comparator; the
  // operand of a square root or reciprocal.
  const std::string bits = op.kind == FixedOpKind::mul
                               ? std::to_string(widths.a_bits) + "x" + std::to_string(widths.b_bits)
                               : std::to_string(widths.a_bits);
  nlohmann::json j = {{"part", part},
                      {"kind", to_string(op.kind)},
                      {"operands", operands},
                      {"result", to_string(op.result)},
                      {"bits", bits},
                      {"count", count},
                      {"latency_cycles", latency_cycles},
                      {"each", {{"dsp", each.dsp}, {"lut", each.lut}, {"ff", each.ff}}}};
  if (unary) j["stages"] = widths.stages;
  return j;
}

DeviceFit fit_device(const Resources& total, const CostTable& costs, const std::string& device) {
  const auto it = costs.devices.find(device);
  if (it == costs.devices.end()) {
    std::string known;
    for (const auto& [name, _] : costs.devices)
      known += (known.empty() ? "" : ", ") + name;
    throw std::invalid_argument("resources.device: '" + device + "' is not in the cost table (" +
                                known + ")");
  }
  const Resources& cap = it->second;
  DeviceFit f;
  f.device = device;
  auto frac = [](double used, double capacity) {
    return capacity > 0 ? used / capacity : (used > 0 ? INFINITY : 0.0);
  };
  f.dsp = frac(total.dsp, cap.dsp);
  f.lut = frac(total.lut, cap.lut);
  f.ff = frac(total.ff, cap.ff);
  f.block_ram = frac(total.block_ram_bits, cap.block_ram_bits);
  const std::pair<const char*, double> all[] = {
      {"dsp", f.dsp}, {"lut", f.lut}, {"ff", f.ff}, {"block_ram", f.block_ram}};
  for (const auto& [name, v] : all)
    if (v >= f.worst) f.worst = v, f.limiting = name;
  f.fits = f.worst <= 1.0;
  return f;
}

nlohmann::json DeviceFit::to_json() const {
  return {{"device", device},
          {"fits", fits},
          {"limiting", limiting},
          {"worst_utilization", worst},
          {"margin", 1.0 - worst},
          {"utilization", {{"dsp", dsp}, {"lut", lut}, {"ff", ff}, {"block_ram", block_ram}}}};
}

}  // namespace rheosim::hw
