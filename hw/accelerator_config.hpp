#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "hw/numerics/fixed_kernels.hpp"
#include "hw/numerics/fixed_point.hpp"
#include "hw/timing/operator_library.hpp"
#include "sw/device/device_abi.hpp"

namespace rheosim::hw {

// How element results are summed per point.
enum class Fabric {
  spatial,  // paper Fig. 4: one circuit per element, a fixed adder network per point
  banked,   // P time-multiplexed circuits into banked accumulator memory (read-modify-write)
};

// Shape of the spatial fabric's per-point adder network.
enum class AdderTree {
  balanced,  // pairwise tree: depth ceil(log2(degree))
  chain,     // one adder after the other from +0 in element order: depth = degree, and the
             // golden model's summation order
};

enum class NumberFormat { float64, float32, fixed };

// Which vector batches the fixed-point datapath may use: the fastest the processor has
// (AVX-512, else AVX2), the AVX2 ones even where there is AVX-512, or none (scalar circuits).
enum class FixedBatches { fastest, avx2, none };

// The signal classes of the fixed-point datapath are part of the device ABI (error details).
using device::FixedSignal;
using device::kFixedSignalCount;

// accelerator.fixed_point: a format per signal class, one rounding and one overflow mode.
// The defaults hold every shipped scenario with room to spare (docs/numerics.md); the
// word-length search (rheosim wordlength) finds the narrowest formats for an error budget.
struct FixedPointConfig {
  FixedFormat formats[kFixedSignalCount] = {
      {8, 52},   // position: +-128 m in steps of 2e-16 m
      {8, 52},   // velocity: +-128 m/s
      {8, 52},   // damper_length
      {20, 44},  // force: +-5e5 N
      {20, 44},  // accumulator
      {24, 40},  // material: up to 8e6 (N/m, N s/m) in steps of 9e-13
      {24, 40},  // intermediate
  };
  // accelerator.fixed_point.operators: formats of single operations of the element circuit
  // that refine their class's (hw/numerics/operator_graph.hpp names them); absent ones take
  // their class's format.
  std::map<std::string, FixedFormat> operators;
  FixedMode mode;
  const FixedFormat& format(FixedSignal s) const { return formats[static_cast<int>(s)]; }
  FixedFormat& format(FixedSignal s) { return formats[static_cast<int>(s)]; }
  int total_bits() const;  // the sum of the classes' widths, the search's cost axis
};

// Which model keeps the accelerator's time; both compute with the same datapath.
enum class TimingModel {
  analytic,    // the issue-slot model, computed once per LOAD and charged per step
  structural,  // SystemC modules (hw/structural) that block each other cycle by cycle
};

// How the banked fabric keeps hazards out (docs/microarchitecture.md).
enum class HazardControl {
  scoreboard,  // the issue stage reserves every update's bank cycles and FIFO entry when it
               // issues: nothing downstream refuses; the analytic model times it exactly
  elastic,     // nothing is reserved: banks refuse, FIFOs fill, units freeze, the freeze
               // travels back; only the structural model times it
};

// What computes an element unit's results in the structural model.
enum class ElementCircuit {
  model,      // the datapath's C++ circuit (DatapathCircuits::evaluate)
  verilated,  // the emitted RTL of the element circuit compiled by Verilator, clocked with its
              // unit (fixed point, banked structural model; hw/verilated)
};

// Whether a RUN's steps overlap (banked fabric).
enum class Overlap {
  none,       // a step is elements, then accumulation, then node update
  streaming,  // a point's node update starts when its last sum retires; the next step's
              // elements issue once their points are updated
};

const char* to_string(Fabric fabric);
const char* to_string(AdderTree tree);
const char* to_string(NumberFormat format);
const char* to_string(TimingModel model);
const char* to_string(Overlap overlap);
const char* to_string(HazardControl control);
const char* to_string(ElementCircuit circuit);
unsigned real_bytes(NumberFormat format);

// Upper ends of the plausible ranges that validate() enforces.
inline constexpr std::uint32_t kMaxElementUnits = 65536;
inline constexpr std::uint32_t kMaxLatencyCycles = 1024;  // any pipeline or adder latency
inline constexpr std::uint32_t kMaxBanks = 1u << 20;
inline constexpr std::uint32_t kMaxCapacity = 1u << 30;  // points, elements, drive-table steps
inline constexpr std::uint32_t kMaxMaterials = 1u << 24;
inline constexpr std::uint32_t kMaxDmaBurstBytes = 1u << 20;
inline constexpr double kMinClockHz = 1e6, kMaxClockHz = 2e9;

// The micro-architecture. Every latency is in accelerator clock cycles.
struct AcceleratorConfig {
  TimingModel model = TimingModel::analytic;
  HazardControl hazard_control = HazardControl::scoreboard;
  Overlap overlap = Overlap::none;
  ElementCircuit element_circuit = ElementCircuit::model;
  std::uint32_t element_units = 16;          // P (banked; spatial has one circuit per element)
  std::uint32_t pipeline_depth_cycles = 64;  // D: element circuit latency
  std::uint32_t initiation_interval = 1;     // II: cycles between elements into one unit
  Fabric fabric = Fabric::banked;
  AdderTree adder_tree = AdderTree::balanced;
  std::uint32_t adder_latency_cycles = 14;  // A: accumulator adder latency
  std::uint32_t banks = 64;                 // accumulator banks, point i in bank i mod banks
  std::uint32_t node_read_ports = 0;        // point-memory reads per cycle; 0: 2 per unit
  // Entries of each element unit's result FIFO (structural model); 0: unbounded, the units
  // never wait for it.
  std::uint32_t result_fifo_depth = 0;
  static constexpr std::uint32_t kMaxResultFifoDepth = 1u << 16;
  std::uint32_t node_update_lanes = 4;  // Q: points integrated per cycle
  std::uint32_t node_update_latency_cycles = 40;
  double clock_hz = 200e6;
  NumberFormat number_format = NumberFormat::float64;
  FixedPointConfig fixed_point;  // used when number_format = fixed
  // Fixed point: the operators' latencies (accelerator.operator_library), from which the
  // element circuit's schedule and D = "auto" follow at clock_hz.
  OperatorLibrary operator_library = OperatorLibrary::builtin();
  std::uint32_t point_capacity = 1u << 20;  // local memory sizes
  std::uint32_t element_capacity = 1u << 23;
  std::uint32_t material_capacity = 1u << 16;
  std::uint32_t drive_capacity_steps = 1u << 20;  // drive-table memory [steps of one RUN]
  std::uint32_t dma_burst_bytes = 4096;           // largest DMA burst
  // Not hardware: how many host threads simulate the element circuits (--threads).
  unsigned simulation_threads = 1;
  // Not hardware: how the fixed-point datapath computes its bits, which do not depend on it
  // (tests force each way and compare): the path every scalar operator takes where it has it
  // (FixedPath::automatic: each its own fastest), and which vector batches may run.
  FixedPath fixed_scalar_path = FixedPath::automatic;
  FixedBatches fixed_batches = FixedBatches::fastest;

  std::uint32_t effective_node_read_ports() const {
    return node_read_ports ? node_read_ports : 2 * element_units;
  }
  // The structural model builds a module per unit and per bank.
  static constexpr std::uint32_t kStructuralModuleLimit = 4096;
  // Throws std::invalid_argument naming the first bad value as "accelerator.<key>": every
  // setting must lie in its plausible range (docs/cosimulation.md).
  void validate() const;
};

}  // namespace rheosim::hw
