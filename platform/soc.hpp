#pragma once

#include <memory>
#include <string>

#include <systemc>

#include "hw/accelerator.hpp"
#include "platform/host_cpu.hpp"
#include "platform/platform_config.hpp"
#include "platform/traffic_recorder.hpp"
#include "sw/scenario/config_object.hpp"
#include "tlm/interconnect.hpp"
#include "tlm/memory.hpp"

namespace rheosim::platform {

// The address map of the virtual SoC.
inline constexpr std::uint64_t kAcceleratorBase = 0x4000'0000;
inline constexpr std::uint64_t kAcceleratorSize = 0x1000;
inline constexpr std::uint64_t kDramBase = 0x8000'0000;

// Interconnect ports, in binding order.
inline constexpr std::size_t kHostPort = 0;
inline constexpr std::size_t kDmaPort = 1;
inline constexpr std::size_t kDramPort = 0;
inline constexpr std::size_t kAcceleratorPort = 1;

// Host CPU and accelerator DMA as initiators on one shared interconnect, with DRAM and the
// accelerator's registers as targets; the accelerator's interrupt wired to the host.
class Soc : public sc_core::sc_module {
 public:
  const char* kind() const override { return "Soc"; }
  Soc(const sc_core::sc_module_name& name, const PlatformConfig& config);

  HostCpu host;
  TrafficRecorder host_traffic;
  tlmlib::Interconnect bus;
  tlmlib::Memory dram;
  hw::Accelerator accelerator;
  TrafficRecorder dma_traffic;
  sc_core::sc_signal<bool> irq;

  // The analytic model's trace, written afterwards: transfers, accelerator phases and
  // interrupt edges in [from, until).
  void record_window(sc_core::sc_time from, sc_core::sc_time until);
  // The structural model's trace: the modules' real signals into the VCD file `path` as the
  // simulation runs, in [from, until); finish_trace() completes the file. Throws
  // std::runtime_error naming the file if it cannot be written.
  // `signals`: fnmatch patterns of the names kept (empty: all).
  void trace_to(const std::string& path, sc_core::sc_time from, sc_core::sc_time until,
                const std::vector<std::string>& signals = {});
  // The names of the signals the structural trace declared (kept by the filter or not).
  std::vector<std::string> traced_signals() const {
    return trace_ ? trace_->declared() : std::vector<std::string>{};
  }
  void finish_trace() {
    if (trace_) trace_->close();
  }
  const std::vector<std::pair<sc_core::sc_time, bool>>& irq_changes() const { return irq_changes_; }

 private:
  void watch_irq();
  sc_core::sc_time trace_from_ = sc_core::SC_ZERO_TIME, trace_until_ = sc_core::SC_ZERO_TIME;
  std::vector<std::pair<sc_core::sc_time, bool>> irq_changes_;
  // The interrupt line as the structural trace shows it: written within the window only.
  tlmlib::TraceSignal irq_trace_{"irq_trace"};
  std::unique_ptr<tlmlib::TraceSchedule> trace_;
};

// The SystemC object tree of the SoC `config` describes, one line per object: its
// hierarchical name, then its kind (the class name for the project's modules). With
// `parameters`, under each module that has them its parameters by module path, indented, with
// value, source and default ("  soc.accelerator.element_units = 16 (default)"). Elaborates the
// SoC, so call it once per process, instead of a run.
std::string object_hierarchy(const PlatformConfig& config,
                             const ConfigRecord* parameters = nullptr);

}  // namespace rheosim::platform
