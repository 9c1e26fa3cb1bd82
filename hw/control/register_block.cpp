#include "hw/control/register_block.hpp"

#include "sw/device/device_abi.hpp"

namespace rheosim::hw {

using namespace device;
using tlmlib::RegisterAccess;

RegisterBlock::RegisterBlock(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                             RegisterBlockHooks hooks)
    : RegisterBank(name, tlmlib::RegisterBankConfig{}), hooks_(std::move(hooks)) {
  auto ro = [&](const char* n, std::uint64_t offset, std::uint64_t value, unsigned width = 4) {
    return &add({n, offset, width, value, RegisterAccess::ro, nullptr, nullptr});
  };
  // Configuration cannot change under a running command: the write is refused.
  auto configuration = [&](const char* n, std::uint64_t offset, unsigned width) {
    return &add({n, offset, width, 0, RegisterAccess::rw, nullptr,
                 [this](std::uint64_t, std::uint64_t value) -> std::optional<std::uint64_t> {
                   if (hooks_.busy()) return std::nullopt;
                   return value;
                 }});
  };
  id = ro("id", reg::kId, kDeviceId);
  format = ro("format", reg::kFormat, real_bytes(config.number_format));
  element_units = ro("element_units", reg::kElementUnits, config.element_units);
  initiation_interval =
      ro("initiation_interval", reg::kInitiationInterval, config.initiation_interval);
  adder_latency = ro("adder_latency", reg::kAdderLatency, config.adder_latency_cycles);
  banks = ro("banks", reg::kBanks, config.banks);
  point_capacity = ro("point_capacity", reg::kPointCapacity, config.point_capacity);
  element_capacity = ro("element_capacity", reg::kElementCapacity, config.element_capacity);
  material_capacity = ro("material_capacity", reg::kMaterialCapacity, config.material_capacity);
  control = &add({"control", reg::kControl, 4, 0, RegisterAccess::rw, nullptr,
                  [this](std::uint64_t, std::uint64_t value) -> std::optional<std::uint64_t> {
                    const std::uint64_t command = value & kCommandMask;
                    if (hooks_.busy() || command < 1 || command > 4)
                      return std::nullopt;  // misuse: TLM error
                    if (value & kStart) hooks_.start();
                    return command;
                  }});
  status = &add({"status", reg::kStatus, 4, 0, RegisterAccess::ro,
                 [this](std::uint64_t) { return hooks_.status(); }, nullptr});
  error_code = ro("error_code", reg::kErrorCode, 0);
  error_index = ro("error_index", reg::kErrorIndex, 0);
  error_detail = ro("error_detail", reg::kErrorDetail, 0);
  irq_enable = &add({"irq_enable", reg::kIrqEnable, 4, 0, RegisterAccess::rw, nullptr,
                     [this](std::uint64_t, std::uint64_t value) -> std::optional<std::uint64_t> {
                       hooks_.irq_changed();
                       return value & (kIrqDone | kIrqError);
                     }});
  irq_status = &add({"irq_status", reg::kIrqStatus, 4, 0, RegisterAccess::w1c, nullptr,
                     [this](std::uint64_t, std::uint64_t value) -> std::optional<std::uint64_t> {
                       hooks_.irq_changed();
                       return value;
                     }});
  steps = configuration("steps", reg::kSteps, 4);
  flags = configuration("flags", reg::kFlags, 4);
  point_count = configuration("point_count", reg::kPointCount, 4);
  element_count = configuration("element_count", reg::kElementCount, 4);
  probe_count = configuration("probe_count", reg::kProbeCount, 4);
  material_count = configuration("material_count", reg::kMaterialCount, 4);
  step_counter = ro("step_counter", reg::kStepCounter, 0, 8);
  error_address = ro("error_address", reg::kErrorAddress, 0, 8);
  dt = configuration("dt", reg::kDt, 8);
  min_length = configuration("min_length", reg::kMinLength, 8);
  drive_direction_x = configuration("drive_direction_x", reg::kDriveDirection, 8);
  drive_direction_y = configuration("drive_direction_y", reg::kDriveDirection + 8, 8);
  drive_direction_z = configuration("drive_direction_z", reg::kDriveDirection + 16, 8);
  element_table = configuration("element_table", reg::kElementTable, 8);
  point_table = configuration("point_table", reg::kPointTable, 8);
  state_table = configuration("state_table", reg::kStateTable, 8);
  damper_table = configuration("damper_table", reg::kDamperTable, 8);
  external_table = configuration("external_table", reg::kExternalTable, 8);
  force_table = configuration("force_table", reg::kForceTable, 8);
  damper_rate_table = configuration("damper_rate_table", reg::kDamperRateTable, 8);
  drive_table = configuration("drive_table", reg::kDriveTable, 8);
  probe_list = configuration("probe_list", reg::kProbeList, 8);
  probe_table = configuration("probe_table", reg::kProbeTable, 8);
  material_table = configuration("material_table", reg::kMaterialTable, 8);
}

}  // namespace rheosim::hw
