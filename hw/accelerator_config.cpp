#include "hw/accelerator_config.hpp"

#include <cmath>
#include <stdexcept>

namespace rheosim::hw {

const char* to_string(Fabric fabric) {
  return fabric == Fabric::spatial ? "spatial" : "banked";
}
const char* to_string(AdderTree tree) {
  return tree == AdderTree::chain ? "chain" : "balanced";
}
const char* to_string(NumberFormat format) {
  return format == NumberFormat::float32 ? "float32" : "float64";
}
const char* to_string(TimingModel model) {
  return model == TimingModel::structural ? "structural" : "analytic";
}
const char* to_string(Overlap overlap) {
  return overlap == Overlap::streaming ? "streaming" : "none";
}
unsigned real_bytes(NumberFormat format) {
  return format == NumberFormat::float32 ? 4 : 8;
}

void AcceleratorConfig::validate() const {
  auto bad = [](const std::string& key, const std::string& rule) {
    throw std::invalid_argument("accelerator." + key + ": " + rule);
  };
  if (element_units < 1 || element_units > 65536) bad("element_units", "must be in [1, 65536]");
  if (pipeline_depth_cycles < 1) bad("pipeline_depth_cycles", "must be >= 1");
  if (initiation_interval < 1) bad("initiation_interval", "must be >= 1");
  if (initiation_interval > pipeline_depth_cycles)
    bad("initiation_interval",
        "must not exceed pipeline_depth_cycles (a unit holds an element "
        "at most as long as it takes to compute it)");
  if (adder_latency_cycles < 1) bad("adder_latency_cycles", "must be >= 1");
  if (banks < 1 || banks > (1u << 20)) bad("banks", "must be in [1, 2^20]");
  if (node_update_lanes > 65536) bad("node_update_lanes", "must be <= 65536");
  if (drive_capacity_steps < 1) bad("drive_capacity_steps", "must be >= 1");
  if (node_read_ports == 1)
    bad("node_read_ports", "must be 0 (2 per unit) or >= 2: an element reads two points");
  if (node_update_lanes < 1) bad("node_update_lanes", "must be >= 1");
  if (node_update_latency_cycles < 1) bad("node_update_latency_cycles", "must be >= 1");
  if (!(clock_hz > 0.0) || !std::isfinite(clock_hz)) bad("clock_hz", "must be a finite number > 0");
  if (point_capacity < 1) bad("point_capacity", "must be >= 1");
  if (element_capacity < 1) bad("element_capacity", "must be >= 1");
  if (material_capacity < 1) bad("material_capacity", "must be >= 1");
  if (overlap == Overlap::streaming && fabric == Fabric::spatial)
    bad("overlap",
        "streaming is modelled for the banked fabric only (the spatial fabric's adder networks "
        "finish together); use overlap = none with fabric = spatial");
  if (model == TimingModel::structural && fabric == Fabric::banked) {
    const std::string limit = std::to_string(kStructuralModuleLimit);
    if (element_units > kStructuralModuleLimit)
      bad("element_units",
          "must be <= " + limit + " with accelerator.model = structural (a module per unit)");
    if (banks > kStructuralModuleLimit)
      bad("banks",
          "must be <= " + limit + " with accelerator.model = structural (a module per bank)");
  }
  if (dma_burst_bytes < 8 || dma_burst_bytes % 8 != 0)
    bad("dma_burst_bytes", "must be a multiple of 8, at least 8");
}

}  // namespace rheosim::hw
