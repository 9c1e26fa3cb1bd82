#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <systemc>

#include "sw/driver/device_bus.hpp"
#include "tlm/initiator.hpp"

namespace rheosim::platform {

struct HostCpuConfig {
  double clock_hz = 1.2e9;
  double cycles_per_op = 1.0;
  double cycles_per_byte = 0.25;
  std::uint32_t burst_bytes = 256;
  double quantum_s = 1e-6;
  // Register accesses below this address range are treated as device registers: the host
  // synchronises before them so that commands start at the right modelled time.
  std::uint64_t device_base = 0;
  std::uint64_t device_size = 0;
  // Completion by polling instead of the interrupt (poll_interval_s > 0): wait_for_interrupt()
  // reads poll_address over the bus every poll_interval_s until a poll_mask bit is set. The
  // reads occupy the bus as a real driver's do, competing with the device's DMA.
  double poll_interval_s = 0.0;
  std::uint64_t poll_address = 0;
  std::uint32_t poll_mask = 0;
  // A command still not complete after this much polling is a device that never finishes:
  // the wait fails instead of polling for ever (the interrupt's wait ends the simulation).
  double poll_timeout_s = 60.0;
};

// The host CPU: a TLM initiator thread that runs host software written against DeviceBus
// (the sw/ driver), charging its computation from a cost per operation and per byte.
class HostCpu : public sc_core::sc_module, public DeviceBus {
  std::unique_ptr<tlmlib::Initiator> port_;

 public:
  const char* kind() const override { return "HostCpu"; }
  tlm_utils::simple_initiator_socket<tlmlib::Initiator>& out;
  sc_core::sc_in<bool> irq;

  HostCpu(const sc_core::sc_module_name& name, const HostCpuConfig& config);
  ~HostCpu() override;

  // The software to run; started at time 0.
  void set_program(std::function<void(DeviceBus&)> program) { program_ = std::move(program); }
  bool finished() const { return finished_; }

  // Time spent computing (charged through compute()) and waiting for the interrupt.
  sc_core::sc_time compute_time() const { return compute_time_; }
  sc_core::sc_time interrupt_wait_time() const { return wait_time_; }
  std::uint64_t interrupts() const { return interrupts_; }

  // DeviceBus
  std::uint32_t read32(std::uint64_t address) override;
  void write32(std::uint64_t address, std::uint32_t value) override;
  std::uint64_t read64(std::uint64_t address) override;
  void write64(std::uint64_t address, std::uint64_t value) override;
  void read_block(std::uint64_t address, void* data, std::size_t bytes) override;
  void write_block(std::uint64_t address, const void* data, std::size_t bytes) override;
  void wait_for_interrupt() override;
  void compute(std::uint64_t operations, std::uint64_t bytes) override;
  void mark(const char* phase) override;

  // Called, at the host's synchronised time, when the program marks a phase.
  void set_phase_observer(std::function<void(const std::string&)> observer) {
    phase_observer_ = std::move(observer);
  }

 private:
  void thread();
  bool is_device(std::uint64_t address) const {
    return address >= config_.device_base && address - config_.device_base < config_.device_size;
  }
  template <class F>
  auto guarded(F&& access) -> decltype(access());

  HostCpuConfig config_;
  std::function<void(DeviceBus&)> program_;
  std::function<void(const std::string&)> phase_observer_;
  bool finished_ = false;
  sc_core::sc_time compute_time_, wait_time_;
  std::uint64_t interrupts_ = 0;
};

}  // namespace rheosim::platform
