#pragma once

#include <nlohmann/json.hpp>

#include "hw/resources/resource_model.hpp"
#include "platform/platform_config.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::platform {

// The sizes of the scenario's object that the resource estimate needs.
hw::ObjectSize object_size(const Scenario& scenario, hw::AdderTree tree);

// The resource estimate of the configured accelerator for the scenario, held against the
// configured device. Throws ConfigError for an unknown device or a bad cost table.
struct ResourceFigures {
  hw::ResourceEstimate estimate;
  hw::DeviceFit fit;
  // {"dsp", "lut", "ff", "block_ram_bits", ..., "fit": {...}}
  nlohmann::json to_json() const;
};
ResourceFigures resource_figures(const Scenario& scenario, const PlatformConfig& config);
inline nlohmann::json resource_report(const Scenario& scenario, const PlatformConfig& config) {
  return resource_figures(scenario, config).to_json();
}

}  // namespace rheosim::platform
