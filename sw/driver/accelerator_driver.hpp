#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sw/device/device_abi.hpp"
#include "sw/driver/device_bus.hpp"
#include "sw/driver/element_schedule.hpp"
#include "sw/golden/step_rules.hpp"

namespace rheosim {

// The accelerator refused or failed a command; the message says which command, the error
// the device reported and, translated back to the scenario's numbering, the element or point.
struct DriverError : std::runtime_error {
  DriverError(const std::string& message, device::ErrorCode code_, std::int64_t step_)
      : std::runtime_error(message), code(code_), step(step_) {}
  device::ErrorCode code;
  std::int64_t step;  // steps the device had completed, -1 when not applicable
};

// Where the device and its DRAM buffers are.
struct DeviceMap {
  std::uint64_t registers = 0;   // accelerator register base address
  std::uint64_t dram = 0;        // start of DRAM the driver may use
  std::uint64_t dram_bytes = 0;  // its size
};

struct DeviceInfo {
  unsigned real_bytes = 8;
  HazardModel hazards;
  std::uint32_t point_capacity = 0;
  std::uint32_t element_capacity = 0;
  std::uint32_t material_capacity = 0;
};

enum class ElementOrder { input, colored };

// The accelerator's driver: table layout in DRAM, commands, interrupts and errors. It knows
// the device only through device_abi.hpp and a DeviceBus.
class AcceleratorDriver {
 public:
  AcceleratorDriver(DeviceBus& bus, DeviceMap map);

  // Reads the identification and capability registers; throws DriverError if no accelerator
  // answers there.
  const DeviceInfo& probe();

  // Lays out the DRAM tables for the scenario, writes the static ones (elements in `order`,
  // points), the initial state and external forces, and runs LOAD. `max_run_steps` bounds
  // the drive table of a RUN.
  void load(const Scenario& scenario, const StepRules& rules, ElementOrder order,
            const MotionState& state, std::int64_t max_run_steps);

  const std::vector<std::uint32_t>& element_order() const { return order_; }  // table -> scenario
  std::uint64_t dram_bytes_used() const { return dram_used_; }

  // hw-integrate: run `steps` steps on the device. External forces are re-read first when
  // `external` is given; driven points follow `drive` (one record per step) when it is given.
  void run(std::int64_t steps, const std::vector<DrivenMotion>* drive,
           const std::vector<Vec3>* external);
  // Positions and internal forces of the indenter points in the first step of the last run.
  void read_probe(std::vector<Vec3>& positions, std::vector<Vec3>& forces);

  // sw-integrate: one force pass of `state` on the device; rates in scenario order.
  void evaluate(const MotionState& state, Rates& rates);

  // The device's current state, in scenario order.
  MotionState store();

  std::int64_t device_steps();

 private:
  struct Layout {
    std::uint64_t elements, materials, points, state, damper, external, forces, damper_rate, drive,
        probe_list, probe;
  };
  void execute(device::Command command, const char* what);
  void write_reals(std::uint64_t address, const std::vector<double>& values);
  void write_state(const MotionState& state);
  void write_external(const std::vector<Vec3>& external);
  std::string describe_error(device::ErrorCode code, std::uint32_t index, std::uint64_t address,
                             std::uint32_t detail, std::int64_t steps, const char* what) const;

  DeviceBus& bus_;
  DeviceMap map_;
  DeviceInfo info_;
  bool probed_ = false;
  Layout layout_{};
  std::uint64_t dram_used_ = 0;
  std::vector<std::uint32_t> order_;  // order_[table position] = scenario element index
  std::vector<NodeId> probe_points_;
  std::size_t points_ = 0, elements_ = 0;
  std::int64_t max_run_steps_ = 0;
  std::uint32_t flags_ = 0;
  double dt_s_ = 0.0;                 // the loaded scenario's step, to name the time of a failure
  std::vector<std::uint8_t> buffer_;  // packing scratch, reused
};

}  // namespace rheosim
