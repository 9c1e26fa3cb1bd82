#pragma once

#include <nlohmann/json.hpp>

#include "hw/resources/resource_model.hpp"
#include "platform/platform_config.hpp"
#include "platform/yosys_synth.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::platform {

// The sizes of the scenario's object that the resource estimate needs.
hw::ObjectSize object_size(const Scenario& scenario, hw::AdderTree tree);

// Synthesized counts of one of each fixed-point circuit (rheosim resources --synth), as
// resources: DSP48E2 blocks, LUTs (shift-register LUTs among them), flip-flops, block-RAM bits.
struct SynthesizedCircuits {
  hw::Resources element_circuit, bank_adder, node_update_lane;
  nlohmann::json details;  // per circuit: Yosys's counts, the cache entry, whether reused
};
hw::Resources synthesized_resources(const SynthCounts& counts);

// The resource estimate of the configured accelerator for the scenario, held against the
// configured device. Throws ConfigError for an unknown device or a bad cost table. With
// synthesized counts, the element circuits, the accumulation adders and the node-update lanes
// are those counts times the circuits the design has, the rest the cost table's; the table's
// own figures stay beside them.
struct ResourceFigures {
  hw::ResourceEstimate estimate;
  hw::DeviceFit fit;
  bool synthesized = false;
  hw::ResourceEstimate cost_table;  // the table's estimate, where `estimate` is synthesized
  hw::DeviceFit cost_table_fit;
  nlohmann::json synthesis;
  // {"dsp", "lut", "ff", "block_ram_bits", ..., "fit": {...}}; synthesized also "basis"
  // ("synthesized"), "breakdown.<block>.cost_table", "cost_table" {totals, fit}, "synthesis".
  nlohmann::json to_json() const;
};
ResourceFigures resource_figures(const Scenario& scenario, const PlatformConfig& config,
                                 const SynthesizedCircuits* synthesized = nullptr);
inline nlohmann::json resource_report(const Scenario& scenario, const PlatformConfig& config) {
  return resource_figures(scenario, config).to_json();
}

}  // namespace rheosim::platform
