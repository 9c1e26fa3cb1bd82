#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "hw/datapath/datapath.hpp"
#include "sw/golden/external_forces.hpp"
#include "sw/golden/step_rules.hpp"
#include "sw/model/element_table.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::platform {

// The largest magnitude each fixed-point signal class (device::FixedSignal) meets in a run,
// for choosing integer bits (`rheosim wordlength`). Figures come from the state the datapath
// (hw-integrate) or the host (sw-integrate) holds after every step, in double precision: the
// element circuit is re-evaluated on that state with a recording number type, so every
// intermediate result of sw/model/element_kernel.hpp's operation sequence (products, sums, l,
// 1/l, l', Voigt stretch, D', f, f/l) is seen, not bounded.
class RangeTracker {
 public:
  explicit RangeTracker(const Scenario& scenario);

  // The state after step `steps_done`: device memories with elements in table order
  // (`order[position]` the scenario index).
  void after_device_step(std::int64_t steps_done, const hw::DatapathView& view,
                         const std::vector<std::uint32_t>& order);
  // The host's state after step `steps_done` (sw-integrate), elements in scenario order.
  void after_host_step(std::int64_t steps_done, const MotionState& state);

  // numerics.ranges: one max_abs per class and the figures behind it.
  nlohmann::json to_json() const;

 private:
  // x, v: 3N flat; damper(k) is element k's D (scenario order).
  template <class DamperOf>
  void observe(std::int64_t steps_done, const double* x, const double* v, DamperOf damper);

  const Scenario& scenario_;
  ElementTable table_;
  ExternalForces external_;
  std::vector<double> point_force_;  // 3N, internal forces rebuilt from the element terms
  std::int64_t steps_seen_ = 0;
  // Per class.
  double position_ = 0, velocity_ = 0, damper_length_ = 0, force_ = 0, accumulator_ = 0,
         material_ = 0, intermediate_ = 0;
  // Figures behind them.
  double internal_force_ = 0, external_force_ = 0, inverse_length_ = 0, f_over_l_ = 0,
         damper_rate_ = 0, damper_increment_ = 0, dt_over_m_ = 0;
  double min_length_m_ = std::numeric_limits<double>::infinity();
  // The element circuit's operations (the refinable ones are reported, by name): the largest
  // magnitude of each, from its operator graph evaluated in double precision.
  struct GraphSource {
    enum Kind {
      none,
      x_start,
      v_start,
      x_end,
      v_end,
      damper_length,
      natural_length,
      k1,
      c1,
      c2,
      inv_c1_plus_c2,
      dt
    } kind = none;
    int component = 0;
  };
  std::vector<GraphSource> graph_source_;  // per graph input
  std::vector<double> graph_values_;       // inputs, then operations
  std::vector<double> operator_max_;       // per operation
};

}  // namespace rheosim::platform
