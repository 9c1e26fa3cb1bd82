#pragma once

#include <cstdint>
#include <functional>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "tlm/register_bank.hpp"

namespace rheosim::hw {

// What the register block asks of the controller it belongs to: whether a command runs, to
// start one, the live status, and that the interrupt registers changed.
struct RegisterBlockHooks {
  std::function<bool()> busy;
  std::function<void()> start;  // CONTROL written with START while idle
  std::function<std::uint64_t()> status;
  std::function<void()> irq_changed;  // IRQ_ENABLE or IRQ_STATUS written
};

// The accelerator's control and status registers (the map is sw/device/device_abi.hpp's) as a
// module on the bus: every register a typed member that the model reads and sets, never looked
// up by name, with the device's access rules attached where the bus meets them. Writing a
// configuration register while a command runs, or an unknown command, answers a TLM error.
class RegisterBlock : public tlmlib::RegisterBank {
 public:
  RegisterBlock(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                RegisterBlockHooks hooks);
  const char* kind() const override { return "RegisterBlock"; }

  // Capabilities (read-only, from the configuration).
  tlmlib::Register* id = nullptr;
  tlmlib::Register* format = nullptr;
  tlmlib::Register* element_units = nullptr;
  tlmlib::Register* initiation_interval = nullptr;
  tlmlib::Register* adder_latency = nullptr;
  tlmlib::Register* banks = nullptr;
  tlmlib::Register* point_capacity = nullptr;
  tlmlib::Register* element_capacity = nullptr;
  tlmlib::Register* material_capacity = nullptr;
  // Command and outcome.
  tlmlib::Register* control = nullptr;
  tlmlib::Register* status = nullptr;
  tlmlib::Register* error_code = nullptr;
  tlmlib::Register* error_index = nullptr;
  tlmlib::Register* error_detail = nullptr;
  tlmlib::Register* error_address = nullptr;
  tlmlib::Register* step_counter = nullptr;
  tlmlib::Register* irq_enable = nullptr;
  tlmlib::Register* irq_status = nullptr;
  // Configuration of the next command.
  tlmlib::Register* steps = nullptr;
  tlmlib::Register* flags = nullptr;
  tlmlib::Register* point_count = nullptr;
  tlmlib::Register* element_count = nullptr;
  tlmlib::Register* probe_count = nullptr;
  tlmlib::Register* material_count = nullptr;
  tlmlib::Register* dt = nullptr;
  tlmlib::Register* min_length = nullptr;
  tlmlib::Register* drive_direction_x = nullptr;
  tlmlib::Register* drive_direction_y = nullptr;
  tlmlib::Register* drive_direction_z = nullptr;
  // DRAM addresses of the tables.
  tlmlib::Register* element_table = nullptr;
  tlmlib::Register* point_table = nullptr;
  tlmlib::Register* state_table = nullptr;
  tlmlib::Register* damper_table = nullptr;
  tlmlib::Register* external_table = nullptr;
  tlmlib::Register* force_table = nullptr;
  tlmlib::Register* damper_rate_table = nullptr;
  tlmlib::Register* drive_table = nullptr;
  tlmlib::Register* probe_list = nullptr;
  tlmlib::Register* probe_table = nullptr;
  tlmlib::Register* material_table = nullptr;

 private:
  RegisterBlockHooks hooks_;
};

}  // namespace rheosim::hw
