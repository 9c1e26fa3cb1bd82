#include "platform/soc.hpp"

#include "sw/device/device_abi.hpp"
#include "sw/io/text_output.hpp"

namespace rheosim::platform {

namespace {

sc_core::sc_time ns(double v) {
  return sc_core::sc_time(v, sc_core::SC_NS);
}

HostCpuConfig host_config(const PlatformConfig& c) {
  HostCpuConfig h;
  h.clock_hz = c.host.clock_hz;
  h.cycles_per_op = c.host.cycles_per_op;
  h.cycles_per_byte = c.host.cycles_per_byte;
  h.burst_bytes = c.host.burst_bytes;
  h.quantum_s = c.host.quantum_s;
  h.device_base = kAcceleratorBase;
  h.device_size = kAcceleratorSize;
  if (c.host.poll) {
    h.poll_interval_s = c.host.poll_interval_s;
    h.poll_timeout_s = c.host.poll_timeout_s;
    h.poll_address = kAcceleratorBase + device::reg::kIrqStatus;
    h.poll_mask = device::kIrqDone | device::kIrqError;
  }
  return h;
}

tlmlib::InterconnectConfig bus_config(const PlatformConfig& c) {
  tlmlib::InterconnectConfig b;
  b.width_bytes = c.bus.width_bytes;
  b.clock_hz = c.bus.clock_hz;
  b.latency_cycles = c.bus.latency_cycles;
  b.arbitration =
      c.bus.round_robin ? tlmlib::Arbitration::round_robin : tlmlib::Arbitration::first_come;
  b.regions = {{"accelerator", kAcceleratorBase, kAcceleratorSize, kAcceleratorPort, 0},
               {"dram", kDramBase, c.dram.size_bytes, kDramPort, 0}};
  return b;
}

tlmlib::MemoryConfig dram_config(const PlatformConfig& c) {
  tlmlib::MemoryConfig m;
  m.size_bytes = c.dram.size_bytes;
  m.read_latency = ns(c.dram.read_latency_ns);
  m.write_latency = ns(c.dram.write_latency_ns);
  m.dmi_enabled = false;  // all traffic is timed on the bus
  return m;
}

tlmlib::InitiatorConfig dma_config(const PlatformConfig& c) {
  tlmlib::InitiatorConfig d;
  d.quantum = sc_core::sc_time(c.host.quantum_s, sc_core::SC_SEC);
  d.max_burst_bytes = c.accelerator.dma_burst_bytes;
  d.use_dmi = false;
  return d;
}

}  // namespace

Soc::Soc(const sc_core::sc_module_name& name, const PlatformConfig& config)
    : sc_module(name),
      host("host", host_config(config)),
      host_traffic("host_traffic"),
      bus("bus", bus_config(config)),
      dram("dram", dram_config(config)),
      accelerator("accelerator", config.accelerator, dma_config(config)),
      dma_traffic("dma_traffic"),
      irq("irq") {
  host.out.bind(host_traffic.in);
  host_traffic.out.bind(bus.in);  // initiator port 0
  accelerator.out.bind(dma_traffic.in);
  dma_traffic.out.bind(bus.in);  // initiator port 1
  bus.out.bind(dram.in);         // target port 0
  bus.out.bind(accelerator.in);  // target port 1
  bus.name_initiator(kHostPort, "host");
  bus.name_initiator(kDmaPort, "dma");
  bus.name_target(kDramPort, "dram");
  bus.name_target(kAcceleratorPort, "accelerator");
  accelerator.irq.bind(irq);
  host.irq.bind(irq);
  SC_HAS_PROCESS(Soc);
  SC_METHOD(watch_irq);
  sensitive << irq;
  dont_initialize();
}

namespace {

std::string parameter_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    std::string text;
    append_double(text, v.get<double>());  // 70, not 70.0
    return text;
  }
  return v.dump();
}

void describe(const sc_core::sc_object& object, const ConfigRecord* parameters, std::string& out) {
  out += object.name();
  out += ' ';
  out += object.kind();
  out += '\n';
  if (parameters)
    for (const ModuleSection& m : module_sections()) {
      if (object.name() != std::string(m.module)) continue;
      const std::string section = std::string(m.section) + ".";
      for (const ConfigEntry& e : parameters->entries()) {
        if (e.key.compare(0, section.size(), section) != 0) continue;
        out +=
            "  " + module_parameter_path(e.key) + " = " + parameter_text(e.value) + " (" + e.source;
        if (e.source != "default" && !e.default_value.is_null())
          out += ", default " + parameter_text(e.default_value);
        out += ")\n";
      }
    }
  for (const sc_core::sc_object* child : object.get_child_objects())
    describe(*child, parameters, out);
}

}  // namespace

std::string object_hierarchy(const PlatformConfig& config, const ConfigRecord* parameters) {
  Soc soc(kSocName, config);
  std::string out;
  for (const sc_core::sc_object* top : sc_core::sc_get_top_level_objects())
    describe(*top, parameters, out);
  return out;
}

void Soc::record_window(sc_core::sc_time from, sc_core::sc_time until) {
  trace_from_ = from;
  trace_until_ = until;
  host_traffic.record_window(from, until);
  dma_traffic.record_window(from, until);
  accelerator.record_phases(from, until);
}

void Soc::trace_to(const std::string& path, sc_core::sc_time from, sc_core::sc_time until,
                   const std::vector<std::string>& signals) {
  trace_ = std::make_unique<tlmlib::TraceSchedule>("trace", path, until, from);
  trace_->keep_only(signals);
  trace_->trace(irq_trace_, irq.name(), 1);
  host_traffic.trace(*trace_);
  dma_traffic.trace(*trace_);
  accelerator.trace(*trace_);
}

void Soc::watch_irq() {
  if (trace_) trace_->set(irq_trace_, sc_core::sc_time_stamp(), irq.read() ? 1 : 0);
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (now >= trace_from_ && now < trace_until_) irq_changes_.emplace_back(now, irq.read());
}

}  // namespace rheosim::platform
