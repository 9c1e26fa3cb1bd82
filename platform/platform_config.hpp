#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hw/accelerator_config.hpp"
#include "sw/driver/host_program.hpp"
#include "sw/scenario/config_object.hpp"

namespace rheosim::platform {

struct BusSettings {
  std::uint32_t width_bytes = 16;  // 128-bit data path
  double clock_hz = 250e6;
  std::uint32_t latency_cycles = 8;  // arbitration and address phase per transfer
  bool round_robin = false;          // arbitration; first come otherwise
};

struct DramSettings {
  std::uint64_t size_bytes = 1ull << 30;
  double read_latency_ns = 50.0;
  double write_latency_ns = 20.0;
};

struct HostSettings {
  double clock_hz = 1.2e9;
  double cycles_per_op = 1.0;     // arithmetic operation
  double cycles_per_byte = 0.25;  // host-memory traffic while packing tables
  std::uint32_t burst_bytes = 256;
  double haptic_rate_hz = 1000.0;
  double quantum_s = 1e-6;  // temporal decoupling of host and DMA
  // How the driver learns that a command ended: the interrupt, or by reading the device's
  // IRQ_STATUS register every poll_interval_s (bus traffic that competes with the DMA).
  bool poll = false;
  double poll_interval_s = 1e-6;
  double poll_timeout_s = 60.0;  // a command polled for longer fails
};

struct CheckSettings {
  std::int64_t every_steps = 1;  // compare with the golden model every k steps; 0: off
  // Largest position difference [m] and force difference relative to the largest golden force
  // a run may show. Unset: bit-exact where the golden summation order is used in float64, the
  // number format's default otherwise (platform/numerics_limits.hpp).
  std::optional<double> tolerance_m;
  std::optional<double> force_rel_tolerance;
};

struct ResourceSettings {
  std::string device = "xcvu9p";  // a device of the cost table
  std::string cost_table;         // a JSON file overriding the built-in table; "" for none
};

struct TraceSettings {
  // The VCD covers [start_s, start_s + window_s) of modelled time; window 0: ten haptic periods
  // plus 2 ms.
  double start_s = 0.0;
  double window_s = 0.0;
  // Glob patterns (fnmatch) of the hierarchical signal names the waveform trace keeps; empty:
  // every signal.
  std::vector<std::string> signals;
};

// The co-simulation's sections of a scenario: accelerator, bus, dram, host, partition, check,
// trace. Every value has a default, so every golden-model scenario also runs here.
struct PlatformConfig {
  hw::AcceleratorConfig accelerator;
  ElementOrder order = ElementOrder::colored;
  BusSettings bus;
  DramSettings dram;
  HostSettings host;
  Partition partition = Partition::hw_integrate;
  CheckSettings check;
  TraceSettings trace;
  ResourceSettings resources;
};

// Reads those sections from `root` (the caller finishes root). Throws ConfigError naming the
// key.
PlatformConfig read_platform_config(const ConfigObject& root);

// The name of the SoC's top module in every co-simulation.
inline constexpr const char* kSocName = "soc";

// Parameters that belong to a module of the SoC have a second name, the module's path, as a
// CCI user looks for them: soc.accelerator.element_units is accelerator.element_units,
// soc.bus.width_bytes is bus.width_bytes (and so for soc.dram and soc.host).
struct ModuleSection {
  const char* module;   // the module's hierarchical name
  const char* section;  // the scenario section of its parameters
};
const std::vector<ModuleSection>& module_sections();
// The scenario key a module path names (soc.accelerator.x -> accelerator.x); any other key as
// it is.
std::string canonical_parameter_key(const std::string& key);
// "KEY=VALUE" with KEY made canonical.
std::string canonical_override(const std::string& assignment);
std::vector<std::string> canonical_overrides(const std::vector<std::string>& assignments);
// The keys the overrides set, canonical.
std::vector<std::string> override_keys(const std::vector<std::string>& assignments);
// The module path of a scenario key (accelerator.x -> soc.accelerator.x), "" for a key of no
// module (time.dt_s, check.every_steps).
std::string module_parameter_path(const std::string& key);

}  // namespace rheosim::platform
