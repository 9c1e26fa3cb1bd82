#include "hw/resources/resource_model.hpp"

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

void merge(CostTable& t, const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw std::invalid_argument(where + ": a cost table is a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = it.key();
    const nlohmann::json& v = it.value();
    if (key == "about") continue;
    if (!v.is_object()) throw std::invalid_argument(where + "." + key + ": expected an object");
    if (key == "operators") {
      for (auto f = v.begin(); f != v.end(); ++f) {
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
                                  ": unknown key (operators, memory, fixed, devices)");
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

ResourceEstimate estimate_resources(const AcceleratorConfig& c, const ObjectSize& n,
                                    const CostTable& t) {
  ResourceEstimate e;
  const std::string format = to_string(c.number_format);
  const double w = real_bytes(c.number_format) * 8.0;
  const bool spatial = c.fabric == Fabric::spatial;
  e.element_circuit_count = spatial ? n.elements : c.element_units;
  e.element_circuits = operators_cost(t, format, element_circuit_operators()) *
                       static_cast<double>(e.element_circuit_count);
  const Resources adder = cost(t, format, "add");
  if (spatial) {
    e.accumulation = adder * (3.0 * static_cast<double>(n.adder_tree_adders));
  } else {
    e.accumulation = adder * (6.0 * c.element_units);  // two read-modify-write ports per unit
  }
  e.node_update = operators_cost(t, format, node_update_lane_operators()) * c.node_update_lanes;

  // Memories, rounded up to whole blocks; each bank or copy is a memory of its own.
  auto blocks = [&](double bits) { return bits > 0 ? std::ceil(bits / t.block_bits) : 0.0; };
  const double N = static_cast<double>(n.points), K = static_cast<double>(n.elements);
  double block_count = 0, port_bits = 0;
  auto memory = [&](double bits, double copies, double ports, double word_bits) {
    block_count += copies * blocks(bits);
    port_bits += ports * word_bits;
  };
  const double read_ports = c.effective_node_read_ports();
  if (spatial) {
    // Every circuit wired to its points: state lives in registers.
    e.memories.ff += N * 12.0 * w + K * 3.0 * w;
  } else {
    memory(K * (96.0 + w), 1, 2, 96.0 + w);             // element table
    memory(K * w, 1, 2, w);                             // D
    memory(K * w, 1, 2, w);                             // dD/dt
    const double copies = std::ceil(read_ports / 2.0);  // dual-port blocks
    memory(N * 6.0 * w, copies, read_ports, 6.0 * w);   // x, v for the circuits
    const double banks = c.banks;
    for (std::uint32_t b = 0; b < c.banks; ++b)
      memory(std::ceil(N / banks) * 3.0 * w, 1, 2, 3.0 * w);
  }
  memory(static_cast<double>(n.materials) * 4.0 * w, 1, 1, 4.0 * w);  // material table
  memory(N * (4.0 * w + 2.0), 1, 1, 4.0 * w);                         // x0, mass, mode
  memory(N * 3.0 * w, 1, 1, 3.0 * w);                                 // external forces
  e.memory_blocks = static_cast<std::uint64_t>(block_count);
  e.memories.block_ram_bits += block_count * t.block_bits;
  e.memories.lut += port_bits * t.port_lut_per_bit;
  e.memories.ff += port_bits * t.port_ff_per_bit;
  e.fixed = t.fixed;
  e.total = e.element_circuits;
  e.total += e.accumulation;
  e.total += e.node_update;
  e.total += e.memories;
  e.total += e.fixed;
  return e;
}

nlohmann::json ResourceEstimate::to_json() const {
  auto j = [](const Resources& r) {
    return nlohmann::json{
        {"dsp", r.dsp}, {"lut", r.lut}, {"ff", r.ff}, {"block_ram_bits", r.block_ram_bits}};
  };
  return {{"dsp", total.dsp},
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
