#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "hw/accelerator_config.hpp"
#include "sw/device/device_abi.hpp"

namespace rheosim::hw {

class DatapathCircuits;

// The outcome of a compute phase: ok, or the error the status registers will show.
struct ComputeStatus {
  device::ErrorCode code = device::ErrorCode::none;
  std::uint32_t index = 0;   // element table position or point
  std::uint32_t detail = 0;  // fixed_overflow: device::error_detail(signal, subject)
  bool ok() const { return code == device::ErrorCode::none; }
};

// Saturated results per fixed-point signal class (device::FixedSignal order).
struct FixedOverflowCounts {
  std::array<std::uint64_t, device::kFixedSignalCount> by_signal{};
  std::uint64_t total() const {
    std::uint64_t sum = 0;
    for (std::uint64_t n : by_signal)
      sum += n;
    return sum;
  }
};

// A read-only look at the local memories in double precision, for verification harnesses.
struct DatapathView {
  const std::vector<double>* x = nullptr;              // 3N
  const std::vector<double>* v = nullptr;              // 3N
  const std::vector<double>* damper_length = nullptr;  // K, table order (see damper_order) [m]
  const std::vector<double>* force = nullptr;          // 3N, internal forces of the last force pass
  const std::vector<double>* damper_rate = nullptr;    // K, as damper_length [m/s]; or null
  // Where given, damper_length and damper_rate are in this order instead (a datapath may keep
  // them as its force engine visits them): entry q is table index (*damper_order)[q].
  const std::vector<std::uint32_t>* damper_order = nullptr;
  // Changes whenever the table or damper_order may have: a reader's maps built from them stay
  // valid while it does not.
  std::uint64_t layout = 0;

  std::uint32_t table_index(std::size_t q) const {
    return damper_order ? (*damper_order)[q] : static_cast<std::uint32_t>(q);
  }
};

// The fixed-point datapath's memories as raw two's-complement words (value = raw * 2^-n of the
// word's format), for outputs that keep every bit (float64 egress rounds words wider than 53
// significant bits). Points in point order, elements in table order.
struct FixedRawState {
  FixedFormat x_format, v_format, sums_format, damper_length_format, damper_rate_format;
  std::vector<std::int64_t> x, v;  // 3N
  std::vector<std::int64_t> sums;  // 3N, the internal force sums of the last force pass
  std::vector<std::int64_t> damper_length, damper_rate;  // K
};

// The accelerator's local memories and the arithmetic of its element circuits, accumulation
// fabric and node-update unit, in the configured number format. Tables arrive as the bytes
// the DMA fetched (device_abi.hpp layouts) and leave the same way; nothing here reads the
// golden model's data.
class Datapath {
 public:
  virtual ~Datapath() = default;

  // LOAD: unpack tables. Counts are checked by the caller against the capacities.
  virtual void load_elements(const std::vector<std::uint8_t>& bytes, std::size_t count) = 0;
  virtual void load_materials(const std::vector<std::uint8_t>& bytes, std::size_t count) = 0;
  virtual void load_points(const std::vector<std::uint8_t>& bytes, std::size_t count) = 0;
  virtual void load_state(const std::vector<std::uint8_t>& bytes) = 0;
  virtual void load_damper(const std::vector<std::uint8_t>& bytes) = 0;
  virtual void load_external(const std::vector<std::uint8_t>& bytes) = 0;
  virtual void load_probe_list(const std::vector<std::uint8_t>& bytes, std::size_t count) = 0;
  virtual void load_drive(const std::vector<std::uint8_t>& bytes, std::size_t steps) = 0;
  virtual void set_constants(double dt_s, double min_length_m, const double direction[3]) = 0;
  // The end of a LOAD: builds once what every pass needs (the double-precision force engine
  // and its visit order), so that the run's steps, and their figures, do not pay for it.
  virtual void prepare_passes() {}

  // One force pass over the state: element circuits and fabric. Fails on the first element (in
  // table order) that collapsed or whose damper length left (0, l).
  virtual ComputeStatus force_pass() = 0;
  // The force pass of a RUN's step, whose node update follows at once: nothing reads Ddot
  // before the next pass, so a datapath may leave it unstored (as the golden model's Euler
  // step does); view().damper_rate is then null until the next force_pass().
  virtual ComputeStatus step_force_pass() { return force_pass(); }
  // Probe capture: positions and internal forces of the probe points, now.
  virtual void capture_probe() = 0;
  // Node update for step `drive_step` of the run (the drive record used when driving).
  virtual ComputeStatus node_update(std::size_t drive_step, bool driving) = 0;

  virtual void store_state(std::vector<std::uint8_t>& bytes) const = 0;
  virtual void store_damper(std::vector<std::uint8_t>& bytes) const = 0;
  virtual void store_forces(std::vector<std::uint8_t>& bytes) const = 0;
  virtual void store_damper_rate(std::vector<std::uint8_t>& bytes) const = 0;
  virtual void store_probe(std::vector<std::uint8_t>& bytes) const = 0;

  // The element table's (start, end) pairs in table order, for the timing model.
  virtual std::vector<std::pair<std::uint32_t, std::uint32_t>> element_ends() const = 0;
  virtual std::uint32_t max_point_degree() const = 0;
  virtual std::size_t points() const = 0;
  virtual std::size_t elements() const = 0;

  // Double-precision copies for verification; refreshed by this call.
  virtual DatapathView view() = 0;

  // Fixed point only. The first value the DMA ingress could not hold in its format since the
  // last call, with overflow = error (with saturate it is counted and clipped instead).
  virtual ComputeStatus take_ingress_status() { return {}; }
  // Saturations so far, by signal class, ingress included.
  virtual FixedOverflowCounts overflows() const { return {}; }
  // Fixed point only: the memories' raw words (nothing for a float format).
  virtual std::optional<FixedRawState> fixed_raw_state() const { return std::nullopt; }

  // The memories and circuits one operation at a time, for the structural model
  // (hw/datapath/circuits.hpp). From the first call on, the datapath keeps every table in
  // table order and its zero-time passes are not used.
  virtual DatapathCircuits& circuits() = 0;
};

std::unique_ptr<Datapath> make_datapath(const AcceleratorConfig& config);
// The fixed-point datapath (number_format = fixed), hw/datapath/fixed_datapath.cpp.
std::unique_ptr<Datapath> make_fixed_datapath(const AcceleratorConfig& config);

}  // namespace rheosim::hw
