#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hw/datapath/datapath.hpp"
#include "platform/numerics_limits.hpp"
#include "sw/golden/golden_model.hpp"

namespace rheosim::platform {

// How the accelerator's numbers compare with the golden model's over a run.
struct NumericsSummary {
  std::int64_t checks = 0;
  bool bit_exact = true;                    // every compared value had the same bits
  std::int64_t first_difference_step = -1;  // first check that was not bit-exact
  double max_abs_position_error_m = 0.0;
  double max_abs_velocity_error_m_per_s = 0.0;
  double max_abs_damper_length_error_m = 0.0;
  // Largest force difference on any point [N], and that relative to the largest golden force
  // seen in the run so far (a run starting at rest has no force to be relative to).
  double max_abs_force_error_N = 0.0;
  double max_rel_force_error = 0.0;
  // What force differences are judged against (check.force_rel_tolerance): the largest golden
  // force so far, or, once a difference was beyond that, the largest golden per-point sum of
  // its elements' force magnitudes so far [N]. Reordering a point's sum of d terms can move it
  // by up to about d u times that sum, which can far exceed the net forces where the element
  // forces nearly cancel (a mesh at rest under load).
  double force_scale_N = 0.0;
  std::string golden_error;  // the golden model stopped (its message)
  // Against `limits`: false from the first compared value beyond them, which
  // `tolerance_failure` names (step, point or element, figure, both values, the limit).
  NumericsLimits limits;
  bool within_tolerance = true;
  std::string tolerance_failure;
  nlohmann::json to_json() const;
};

// Runs the golden model in lock step with the co-simulation and compares states every k
// steps: positions, velocities, damper lengths, and the internal forces of the step.
class LockstepChecker {
 public:
  // Without limits nothing is out of tolerance.
  LockstepChecker(const Scenario& scenario, std::int64_t every_steps, unsigned threads = 1,
                  const NumericsLimits& limits = {false, std::numeric_limits<double>::infinity(),
                                                  std::numeric_limits<double>::infinity(), ""});

  // After device step `steps_done` (hw-integrate): the device's local memories, elements in
  // table order, `order[position]` the scenario index.
  void after_device_step(std::int64_t steps_done, const hw::DatapathView& view,
                         const std::vector<std::uint32_t>& order);
  // After host step `steps_done` (sw-integrate): the host's state and the rates it used.
  void after_host_step(std::int64_t steps_done, const MotionState& state, const Rates& rates);

  const NumericsSummary& summary() const { return summary_; }
  double golden_seconds() const { return golden_seconds_; }
  std::int64_t golden_steps() const { return golden_.step_index(); }
  // Where the golden model's indenter is now [m] (its residual dent at the run's end).
  double golden_indenter_displacement_m() const { return golden_.indenter_displacement_m(); }

 private:
  bool advance(std::int64_t steps_done);  // false when no comparison is due
  // damper_length[j] is at table position pos = damper_order[j] (damper_order nullptr: j),
  // which holds element order[pos] (order nullptr: pos) of the scenario's numbering; `layout`
  // changes whenever either may have (DatapathView::layout).
  void compare(const double* x, const double* v, const double* force, const double* damper_length,
               const std::uint32_t* order, const std::uint32_t* damper_order, std::uint64_t layout,
               std::int64_t step);
  // Where the golden model holds the element whose D the device has at j: nullptr where that
  // is j itself (the device and the golden model visit elements in the same sequence, as
  // their engines do), else a map built once per layout.
  const std::uint32_t* golden_positions(const std::uint32_t* order,
                                        const std::uint32_t* damper_order, std::uint64_t layout,
                                        std::size_t elements);
  // Records the first value of this check beyond the limits, if there is one.
  void check_limits(const double* x, const double* v, const double* force,
                    const std::vector<double>& damper_length, std::int64_t step);

  // The largest per-point, per-component sum of |f e| over the golden model's elements in its
  // current state [N].
  double element_force_magnitude_sum_N();
  bool force_beyond(double difference_N) const;

  GoldenModel golden_;
  std::vector<double> magnitude_sums_;
  double element_sum_scale_N_ = 0.0;  // largest element_force_magnitude_sum_N() so far
  std::int64_t every_;
  NumericsSummary summary_;
  double golden_seconds_ = 0.0;
  double force_scale_N_ = 0.0;  // largest golden force component so far
  std::vector<double> damper_scenario_order_;
  struct GoldenPositions {
    const std::uint32_t *order = nullptr, *damper_order = nullptr;
    std::uint64_t layout = 0;
    std::size_t elements = 0;
    bool built = false, identity = false;
    std::vector<std::uint32_t> map;
  } golden_positions_;
};

// Wall time per step of the golden model on this scenario, from up to `max_steps` steps (at
// least one). For reports when no lock-step check ran.
double measure_golden_seconds_per_step(const Scenario& scenario, std::int64_t max_steps,
                                       unsigned threads = 1);

}  // namespace rheosim::platform
