#include "hw/accelerator_config.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace rheosim::hw {

const char* to_string(Fabric fabric) {
  return fabric == Fabric::spatial ? "spatial" : "banked";
}
const char* to_string(AdderTree tree) {
  return tree == AdderTree::chain ? "chain" : "balanced";
}
const char* to_string(NumberFormat format) {
  switch (format) {
    case NumberFormat::float32:
      return "float32";
    case NumberFormat::fixed:
      return "fixed";
    case NumberFormat::float64:
      break;
  }
  return "float64";
}
int FixedPointConfig::total_bits() const {
  int bits = 0;
  for (const FixedFormat& f : formats)
    bits += f.width();
  return bits;
}
const char* to_string(TimingModel model) {
  return model == TimingModel::structural ? "structural" : "analytic";
}
const char* to_string(Overlap overlap) {
  return overlap == Overlap::streaming ? "streaming" : "none";
}
const char* to_string(HazardControl control) {
  return control == HazardControl::elastic ? "elastic" : "scoreboard";
}
const char* to_string(ElementCircuit circuit) {
  return circuit == ElementCircuit::verilated ? "verilated" : "model";
}
// A fixed-point device takes and gives float64 words on the bus: its DMA ingress rounds each
// into the signal's format and its egress converts back (docs/numerics.md).
unsigned real_bytes(NumberFormat format) {
  return format == NumberFormat::float32 ? 4 : 8;
}

// The plausible range of every setting (docs/cosimulation.md). Beyond them a design is not
// one an FPGA holds, and the timing model's work, which grows with the latencies, stays
// bounded: no setting makes a run take hours or its figures overflow.
void AcceleratorConfig::validate() const {
  auto bad = [](const std::string& key, const std::string& rule) {
    throw std::invalid_argument("accelerator." + key + ": " + rule);
  };
  auto range = [&](const char* key, std::uint64_t v, std::uint64_t lo, std::uint64_t hi) {
    if (v < lo || v > hi)
      bad(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                   std::to_string(v));
  };
  range("element_units", element_units, 1, kMaxElementUnits);
  range("pipeline_depth_cycles", pipeline_depth_cycles, 1, kMaxLatencyCycles);
  range("initiation_interval", initiation_interval, 1, kMaxLatencyCycles);
  if (initiation_interval > pipeline_depth_cycles)
    bad("initiation_interval",
        "must not exceed pipeline_depth_cycles (a unit holds an element "
        "at most as long as it takes to compute it)");
  range("adder_latency_cycles", adder_latency_cycles, 1, kMaxLatencyCycles);
  range("banks", banks, 1, kMaxBanks);
  if (node_read_ports == 1)
    bad("node_read_ports", "must be 0 (2 per unit) or >= 2: an element reads two points");
  range("node_read_ports", node_read_ports, 0, 2 * kMaxElementUnits);
  range("node_update_lanes", node_update_lanes, 1, kMaxElementUnits);
  range("node_update_latency_cycles", node_update_latency_cycles, 1, kMaxLatencyCycles);
  if (!(clock_hz >= kMinClockHz && clock_hz <= kMaxClockHz)) {
    char got[32];
    std::snprintf(got, sizeof got, "%.6g", clock_hz);
    bad("clock_hz", std::string("must be in [1e6, 2e9] Hz, got ") + got);
  }
  range("point_capacity", point_capacity, 1, kMaxCapacity);
  range("element_capacity", element_capacity, 1, kMaxCapacity);
  range("material_capacity", material_capacity, 1, kMaxMaterials);
  range("drive_capacity_steps", drive_capacity_steps, 1, kMaxCapacity);
  range("dma_burst_bytes", dma_burst_bytes, 8, kMaxDmaBurstBytes);
  if (dma_burst_bytes % 8 != 0) bad("dma_burst_bytes", "must be a multiple of 8, at least 8");
  range("result_fifo_depth", result_fifo_depth, 0, kMaxResultFifoDepth);
  if (result_fifo_depth > 0 && model != TimingModel::structural &&
      hazard_control == HazardControl::scoreboard)
    bad("result_fifo_depth",
        "a finite result FIFO (and its backpressure) is modelled by accelerator.model = "
        "structural only; use it, or result_fifo_depth = 0 (unbounded)");
  if (element_circuit == ElementCircuit::verilated &&
      (model != TimingModel::structural || number_format != NumberFormat::fixed ||
       fabric != Fabric::banked))
    bad("element_circuit",
        "\"verilated\" puts the emitted fixed-point element circuit into the structural "
        "model's element units: it needs model = \"structural\", number_format = \"fixed\" "
        "and fabric = \"banked\" (it is model = \"" +
            std::string(to_string(model)) + "\", number_format = \"" + to_string(number_format) +
            "\", fabric = \"" + to_string(fabric) + "\")");
  if (hazard_control == HazardControl::elastic && fabric == Fabric::spatial)
    bad("hazard_control",
        "elastic control applies to the banked fabric (the spatial fabric has no banks to "
        "refuse an update); use hazard_control = scoreboard with fabric = spatial");
  if (result_fifo_depth > 0 && fabric == Fabric::spatial)
    bad("result_fifo_depth",
        "the result FIFO feeds the banked fabric (the spatial fabric has an adder network per "
        "point); use result_fifo_depth = 0 with fabric = spatial");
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
}

}  // namespace rheosim::hw
