#include "platform/platform_config.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hw/numerics/operator_graph.hpp"
#include "hw/timing/circuit_schedule.hpp"
#include "hw/timing/format_timing.hpp"
#include "hw/verilated/verilated_element_circuit.hpp"
#include "sw/util/format.hpp"

namespace rheosim::platform {

namespace {

const nlohmann::json& empty_object() {
  static const nlohmann::json empty = nlohmann::json::object();
  return empty;
}

// A section that may be absent: then every default applies.
ConfigObject section(const ConfigObject& root, const char* key) {
  if (auto s = root.optional_object(key)) return *s;
  return ConfigObject(empty_object(), key);
}

// An integer in [min_value, max_value]: the range the model checks, so that the message states
// it (accelerator.* ranges are hw::AcceleratorConfig::validate()'s).
std::uint32_t count(const ConfigObject& c, const char* key, std::uint32_t fallback,
                    std::int64_t min_value, std::int64_t max_value) {
  const std::int64_t v = c.integer(key, fallback);
  if (v < min_value || v > max_value)
    c.fail(key, "must be in [" + std::to_string(min_value) + ", " + std::to_string(max_value) +
                    "], got " + std::to_string(v));
  return static_cast<std::uint32_t>(v);
}

// A number in its plausible range [lo, hi] (docs/cosimulation.md): beyond it the figures
// (utilisations, times in SystemC's 64-bit picoseconds) stop meaning anything.
double in_range(const ConfigObject& c, const char* key, double fallback, double lo, double hi,
                const char* unit) {
  const double v = c.number(key, fallback);
  if (!(v >= lo && v <= hi))
    c.fail(key, "must be in [" + format_double(lo) + ", " + format_double(hi) + "] " + unit +
                    ", got " + format_double(v));
  return v;
}

// accelerator.fixed_point: "Qm.n" per signal class, the rounding and the overflow mode.
void read_fixed_point(const ConfigObject& c, hw::FixedPointConfig& fixed) {
  for (int s = 0; s < hw::kFixedSignalCount; ++s) {
    const char* key = device::to_string(static_cast<device::FixedSignal>(s));
    if (!c.has(key)) continue;
    const std::string text = c.string(key);
    try {
      fixed.formats[s] = hw::FixedFormat::parse(text);
    } catch (const std::invalid_argument& e) {
      c.fail(key, e.what());
    }
  }
  // operators.<name>: the format of one operation of the element circuit, refining its
  // class's (hw/numerics/operator_graph.hpp).
  if (const auto ops = c.optional_object("operators")) {
    const std::vector<std::string>& names = hw::refinable_operator_names();
    for (auto it = c.value("operators").begin(); it != c.value("operators").end(); ++it)
      if (std::find(names.begin(), names.end(), it.key()) == names.end()) {
        std::string known;
        for (const std::string& n : names)
          known += (known.empty() ? "" : ", ") + n;
        ops->fail(it.key(),
                  "no such operation of the element circuit; its internal values are " + known);
      }
    for (const std::string& name : names) {
      if (!ops->has(name)) continue;
      try {
        fixed.operators[name] = hw::FixedFormat::parse(ops->string(name));
      } catch (const std::invalid_argument& e) {
        ops->fail(name, e.what());
      }
    }
    ops->finish();
  }
  fixed.mode.rounding = c.choice("rounding", {"nearest", "truncate"}, "nearest") == "truncate"
                            ? hw::Rounding::truncate
                            : hw::Rounding::nearest;
  fixed.mode.overflow = c.choice("overflow", {"saturate", "error"}, "saturate") == "error"
                            ? hw::Overflow::error
                            : hw::Overflow::saturate;
  c.finish();
  try {
    hw::validate_operator_formats(fixed);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace

PlatformConfig read_platform_config(const ConfigObject& root) {
  PlatformConfig p;
  {
    const ConfigObject c = section(root, "accelerator");
    hw::AcceleratorConfig& a = p.accelerator;
    a.model = c.choice("model", {"analytic", "structural"}, "analytic") == "structural"
                  ? hw::TimingModel::structural
                  : hw::TimingModel::analytic;
    a.hazard_control =
        c.choice("hazard_control", {"scoreboard", "elastic"}, "scoreboard") == "elastic"
            ? hw::HazardControl::elastic
            : hw::HazardControl::scoreboard;
    a.overlap = c.choice("overlap", {"none", "streaming"}, "none") == "streaming"
                    ? hw::Overlap::streaming
                    : hw::Overlap::none;
    a.element_circuit = c.choice("element_circuit", {"model", "verilated"}, "model") == "verilated"
                            ? hw::ElementCircuit::verilated
                            : hw::ElementCircuit::model;
    a.element_units = count(c, "element_units", a.element_units, 1, hw::kMaxElementUnits);
    a.initiation_interval =
        count(c, "initiation_interval", a.initiation_interval, 1, hw::kMaxLatencyCycles);
    a.fabric = c.choice("fabric", {"banked", "spatial"}, "banked") == "spatial"
                   ? hw::Fabric::spatial
                   : hw::Fabric::banked;
    a.adder_tree = c.choice("adder_tree", {"balanced", "chain"}, "balanced") == "chain"
                       ? hw::AdderTree::chain
                       : hw::AdderTree::balanced;
    p.order = c.choice("order", {"colored", "input"}, "colored") == "input" ? ElementOrder::input
                                                                            : ElementOrder::colored;
    a.banks = count(c, "banks", a.banks, 1, hw::kMaxBanks);
    a.node_read_ports = count(c, "node_read_ports", a.node_read_ports, 0, 2 * hw::kMaxElementUnits);
    a.result_fifo_depth = count(c, "result_fifo_depth", a.result_fifo_depth, 0,
                                hw::AcceleratorConfig::kMaxResultFifoDepth);
    a.node_update_lanes =
        count(c, "node_update_lanes", a.node_update_lanes, 1, hw::kMaxElementUnits);
    a.node_update_latency_cycles = count(c, "node_update_latency_cycles",
                                         a.node_update_latency_cycles, 1, hw::kMaxLatencyCycles);
    a.clock_hz = c.positive("clock_hz", a.clock_hz);
    const std::string format =
        c.choice("number_format", {"float64", "float32", "fixed"}, "float64");
    a.number_format = format == "float32" ? hw::NumberFormat::float32
                      : format == "fixed" ? hw::NumberFormat::fixed
                                          : hw::NumberFormat::float64;
    if (auto fixed = c.optional_object("fixed_point")) {
      if (a.number_format != hw::NumberFormat::fixed)
        c.fail("fixed_point",
               "applies only with number_format = \"fixed\" (it is \"" + format + "\")");
      read_fixed_point(*fixed, a.fixed_point);
    }
    // operator_library: a file of the fixed-point operators' latencies that replaces the
    // built-in one's figures (hw/timing/default_operator_library.json's layout).
    // Read with its default (none: the built-in figures) so that the effective configuration
    // lists it.
    if (const std::string path = c.string("operator_library", ""); !path.empty()) {
      // Read as every scenario file is: FIFOs, directories, huge files and deep nesting are
      // refused before the library parses it.
      try {
        parse_json_text(read_config_text(path), "'" + path + "'");
        a.operator_library = hw::OperatorLibrary::from_file(path);
      } catch (const ConfigError& e) {
        c.fail("operator_library", e.what());
      } catch (const std::invalid_argument& e) {
        c.fail("operator_library", e.what());
      }
    }
    // The format's defaults (hw/timing/format_timing.hpp) for D and A; set, they win. Fixed
    // point's D is the element circuit's schedule at clock_hz: "auto" asks for it, and a
    // shorter D is refused (the circuit cannot give its results sooner).
    hw::FormatTiming timing;
    try {
      timing =
          hw::default_format_timing(a.number_format, a.fixed_point, a.clock_hz, a.operator_library);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    if (c.has("pipeline_depth_cycles") && c.value("pipeline_depth_cycles").is_string()) {
      c.choice("pipeline_depth_cycles", {"auto"}, "auto");
      a.pipeline_depth_cycles = timing.pipeline_depth_cycles;
    } else {
      a.pipeline_depth_cycles =
          count(c, "pipeline_depth_cycles", timing.pipeline_depth_cycles, 1, hw::kMaxLatencyCycles);
    }
    if (a.number_format == hw::NumberFormat::fixed &&
        a.pipeline_depth_cycles < timing.pipeline_depth_cycles) {
      const hw::CircuitSchedule schedule = hw::schedule_element_circuit(a);
      c.fail("pipeline_depth_cycles",
             std::to_string(a.pipeline_depth_cycles) +
                 " cycles is shorter than the element circuit's schedule at clock_hz = " +
                 format_double(a.clock_hz) + " Hz: its critical path takes " +
                 std::to_string(schedule.critical_depth) +
                 " cycles: " + schedule.critical_path_text() +
                 " (set \"auto\", a longer D, narrower formats or a slower clock)");
    }
    a.adder_latency_cycles =
        count(c, "adder_latency_cycles", timing.adder_latency_cycles, 1, hw::kMaxLatencyCycles);
    a.point_capacity = count(c, "point_capacity", a.point_capacity, 1, hw::kMaxCapacity);
    a.element_capacity = count(c, "element_capacity", a.element_capacity, 1, hw::kMaxCapacity);
    a.material_capacity = count(c, "material_capacity", a.material_capacity, 1, hw::kMaxMaterials);
    a.drive_capacity_steps =
        count(c, "drive_capacity_steps", a.drive_capacity_steps, 1, hw::kMaxCapacity);
    a.dma_burst_bytes = count(c, "dma_burst_bytes", a.dma_burst_bytes, 8, hw::kMaxDmaBurstBytes);
    c.finish();
    try {
      a.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
    // The verilated circuit is compiled into the program for one set of formats.
    if (a.element_circuit == hw::ElementCircuit::verilated) {
      if (const std::string why = hw::verilated::refusal(a); !why.empty())
        throw ConfigError("accelerator.element_circuit: " + why);
      hw::verilated::install();
    }
  }
  {
    const ConfigObject c = section(root, "bus");
    p.bus.width_bytes = count(c, "width_bytes", p.bus.width_bytes, 1, 4096);
    p.bus.clock_hz = in_range(c, "clock_hz", p.bus.clock_hz, 1e6, 2e9, "Hz");
    p.bus.latency_cycles = count(c, "latency_cycles", p.bus.latency_cycles, 0, 1024);
    p.bus.round_robin =
        c.choice("arbitration", {"first-come", "round-robin"}, "first-come") == "round-robin";
    c.finish();
  }
  {
    const ConfigObject c = section(root, "dram");
    const double size = c.positive("size_bytes", static_cast<double>(p.dram.size_bytes));
    if (size > 1e12) c.fail("size_bytes", "is beyond what this model holds (1e12)");
    p.dram.size_bytes = static_cast<std::uint64_t>(size);
    p.dram.read_latency_ns = in_range(c, "read_latency_ns", p.dram.read_latency_ns, 0, 1e4, "ns");
    p.dram.write_latency_ns =
        in_range(c, "write_latency_ns", p.dram.write_latency_ns, 0, 1e4, "ns");
    c.finish();
  }
  {
    const ConfigObject c = section(root, "host");
    p.host.clock_hz = in_range(c, "clock_hz", p.host.clock_hz, 1e6, 1e10, "Hz");
    p.host.cycles_per_op = in_range(c, "cycles_per_op", p.host.cycles_per_op, 0, 1e4, "cycles");
    p.host.cycles_per_byte =
        in_range(c, "cycles_per_byte", p.host.cycles_per_byte, 0, 1e4, "cycles");
    p.host.burst_bytes = count(c, "burst_bytes", p.host.burst_bytes, 4, 1 << 20);
    p.host.haptic_rate_hz = in_range(c, "haptic_rate_hz", p.host.haptic_rate_hz, 1, 1e6, "Hz");
    p.host.quantum_s = in_range(c, "quantum_s", p.host.quantum_s, 0, 1e-2, "s");
    p.host.poll = c.choice("completion", {"interrupt", "poll"}, "interrupt") == "poll";
    p.host.poll_interval_s =
        in_range(c, "poll_interval_s", p.host.poll_interval_s, 1e-9, 1e-2, "s");
    p.host.poll_timeout_s = in_range(c, "poll_timeout_s", p.host.poll_timeout_s, 1e-6, 1e6, "s");
    c.finish();
  }
  p.partition =
      root.choice("partition", {"hw-integrate", "sw-integrate"}, "hw-integrate") == "sw-integrate"
          ? Partition::sw_integrate
          : Partition::hw_integrate;
  {
    const ConfigObject c = section(root, "check");
    p.check.every_steps = c.integer("every_steps", p.check.every_steps);
    if (p.check.every_steps < 0) c.fail("every_steps", "must be >= 0 (0 turns the check off)");
    // Unset, they are derived from the number format (no default of their own).
    for (const char* key : {"tolerance_m", "force_rel_tolerance"}) {
      if (!c.has(key)) continue;
      const double v = c.number(key);
      if (!(v >= 0.0)) c.fail(key, "must be >= 0, got " + format_double(v));
      (std::string(key) == "tolerance_m" ? p.check.tolerance_m : p.check.force_rel_tolerance) = v;
    }
    c.finish();
  }
  {
    const ConfigObject c = section(root, "resources");
    p.resources.device = c.string("device", p.resources.device);
    p.resources.cost_table = c.string("cost_table", "");
    c.finish();
    // The resource model reads the table itself; this refuses FIFOs, huge files and deep
    // nesting before it does.
    if (!p.resources.cost_table.empty()) {
      try {
        parse_json_text(read_config_text(p.resources.cost_table),
                        "'" + p.resources.cost_table + "'");
      } catch (const ConfigError& e) {
        c.fail("cost_table", e.what());
      }
    }
  }
  {
    const ConfigObject c = section(root, "trace");
    p.trace.start_s = in_range(c, "start_s", p.trace.start_s, 0, 1e6, "s");
    p.trace.window_s = in_range(c, "window_s", p.trace.window_s, 0, 1e6, "s");
    p.trace.signals = c.strings("signals", {});
    for (std::size_t i = 0; i < p.trace.signals.size(); ++i)
      if (p.trace.signals[i].empty() || p.trace.signals[i].size() > 1000)
        c.fail("signals[" + std::to_string(i) + "]",
               "a pattern must have 1 to 1000 characters, got " +
                   std::to_string(p.trace.signals[i].size()));
    c.finish();
  }
  return p;
}

const std::vector<ModuleSection>& module_sections() {
  static const std::vector<ModuleSection> sections = {{"soc.accelerator", "accelerator"},
                                                      {"soc.bus", "bus"},
                                                      {"soc.dram", "dram"},
                                                      {"soc.host", "host"}};
  return sections;
}

std::string canonical_parameter_key(const std::string& key) {
  for (const ModuleSection& m : module_sections()) {
    const std::string prefix = std::string(m.module) + ".";
    if (key == m.module) return m.section;
    if (key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0)
      return std::string(m.section) + "." + key.substr(prefix.size());
  }
  return key;
}

std::string canonical_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return assignment;  // apply_override names the error
  return canonical_parameter_key(assignment.substr(0, eq)) + assignment.substr(eq);
}

std::vector<std::string> canonical_overrides(const std::vector<std::string>& assignments) {
  std::vector<std::string> out;
  out.reserve(assignments.size());
  for (const std::string& a : assignments)
    out.push_back(canonical_override(a));
  return out;
}

std::vector<std::string> override_keys(const std::vector<std::string>& assignments) {
  std::vector<std::string> keys;
  for (const std::string& a : assignments) {
    const std::string c = canonical_override(a);
    keys.push_back(c.substr(0, c.find('=')));
  }
  return keys;
}

std::string module_parameter_path(const std::string& key) {
  for (const ModuleSection& m : module_sections()) {
    const std::string prefix = std::string(m.section) + ".";
    if (key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0)
      return std::string(m.module) + "." + key.substr(prefix.size());
  }
  return "";
}

}  // namespace rheosim::platform
