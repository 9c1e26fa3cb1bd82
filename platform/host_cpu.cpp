#include "platform/host_cpu.hpp"

#include <cstdio>
#include <string>

#include "tlm/log.hpp"

namespace rheosim::platform {

namespace {

tlmlib::InitiatorConfig port_config(const HostCpuConfig& c) {
  tlmlib::InitiatorConfig p;
  p.quantum = sc_core::sc_time(c.quantum_s, sc_core::SC_SEC);
  p.max_burst_bytes = c.burst_bytes;
  p.use_dmi = false;  // every access crosses the interconnect, where it is timed and counted
  return p;
}

}  // namespace

HostCpu::HostCpu(const sc_core::sc_module_name& name, const HostCpuConfig& config)
    : sc_module(name),
      port_(std::make_unique<tlmlib::Initiator>("port", port_config(config))),
      out(port_->out),
      irq("irq"),
      config_(config) {
  SC_HAS_PROCESS(HostCpu);
  SC_THREAD(thread);
}

HostCpu::~HostCpu() = default;

void HostCpu::thread() {
  if (program_) program_(*this);
  port_->sync();
  finished_ = true;
}

// tlmlib reports failed accesses as BusError; the driver expects DeviceBusError.
template <class F>
auto HostCpu::guarded(F&& access) -> decltype(access()) {
  try {
    return access();
  } catch (const tlmlib::BusError& e) {
    throw DeviceBusError(e.what());
  }
}

std::uint32_t HostCpu::read32(std::uint64_t address) {
  if (is_device(address)) port_->sync();
  return guarded([&] { return port_->read32(address); });
}

void HostCpu::write32(std::uint64_t address, std::uint32_t value) {
  // A register write may start a command: it must happen at the host's true time.
  if (is_device(address)) port_->sync();
  guarded([&] { port_->write32(address, value); });
}

std::uint64_t HostCpu::read64(std::uint64_t address) {
  if (is_device(address)) port_->sync();
  return guarded([&] { return port_->read64(address); });
}

void HostCpu::write64(std::uint64_t address, std::uint64_t value) {
  if (is_device(address)) port_->sync();
  guarded([&] { port_->write64(address, value); });
}

void HostCpu::read_block(std::uint64_t address, void* data, std::size_t bytes) {
  guarded([&] { port_->burst_read(address, data, bytes); });
}

void HostCpu::write_block(std::uint64_t address, const void* data, std::size_t bytes) {
  guarded([&] { port_->burst_write(address, data, bytes); });
}

void HostCpu::wait_for_interrupt() {
  port_->sync();
  const sc_core::sc_time start = sc_core::sc_time_stamp();
  if (config_.poll_interval_s > 0) {
    const sc_core::sc_time interval(config_.poll_interval_s, sc_core::SC_SEC);
    const sc_core::sc_time timeout(config_.poll_timeout_s, sc_core::SC_SEC);
    while (true) {
      if (read32(config_.poll_address) & config_.poll_mask) break;
      if (sc_core::sc_time_stamp() - start > timeout) {
        char limit[32];
        std::snprintf(limit, sizeof limit, "%g", config_.poll_timeout_s);
        throw DeviceBusError(
            std::string("the device did not complete its command within host.poll_timeout_s (") +
            limit + " s of polling)");
      }
      port_->inc(interval);
      port_->sync();
    }
  } else {
    while (!irq.read())
      sc_core::wait(irq.value_changed_event());
  }
  wait_time_ += sc_core::sc_time_stamp() - start;
  ++interrupts_;
  tlmlib::log(*this, sc_core::SC_HIGH, [&] {
    return std::string(config_.poll_interval_s > 0 ? "the command's completion polled"
                                                   : "interrupt") +
           " after waiting " + (sc_core::sc_time_stamp() - start).to_string();
  });
}

void HostCpu::mark(const char* phase) {
  port_->sync();
  tlmlib::log(*this, sc_core::SC_MEDIUM, [&] {
    return std::string("program phase '") + phase + "'" +
           (std::string(phase) == "steps"    ? ": set-up done, the time steps start"
            : std::string(phase) == "finish" ? ": the time steps are done, reading back"
                                             : "");
  });
  if (phase_observer_) phase_observer_(phase);
}

void HostCpu::compute(std::uint64_t operations, std::uint64_t bytes) {
  const double cycles = static_cast<double>(operations) * config_.cycles_per_op +
                        static_cast<double>(bytes) * config_.cycles_per_byte;
  const sc_core::sc_time t(cycles / config_.clock_hz, sc_core::SC_SEC);
  compute_time_ += t;
  port_->inc(t);
}

}  // namespace rheosim::platform
