#pragma once

#include <string>

#include "platform/platform_config.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::platform {

// What the lock-step check lets through before a run is "numerics out of tolerance".
struct NumericsLimits {
  // Every compared value (positions, velocities, element states, forces) must have the
  // golden model's bits.
  bool bit_exact = false;
  double position_m = 0.0;  // largest position difference [m]
  double force_rel = 0.0;   // largest force difference over the largest golden force so far
  std::string basis;        // where the limits come from, for reports and messages
};

// True when the accelerator sums every point's forces in the golden model's order: the input
// element order on the banked fabric, or the spatial fabric's chain of adders.
bool golden_summation_order(const PlatformConfig& config);
// The structural model's banks under elastic control: a point's terms are summed in the order
// its bank accepted them, which the run decides.
bool banks_sum_in_arrival_order(const PlatformConfig& config);
// How each point's sum is formed, for the report.
std::string summation_order(const PlatformConfig& config);

// The golden order in double precision: then any difference is a regression, not rounding.
bool expects_bit_exact(const PlatformConfig& config);

// The unit roundoff u of the accelerator's number format: 2^-53 for float64, 2^-24 for float32.
double unit_roundoff(hw::NumberFormat format);

// The largest coordinate magnitude of the object's initial points [m]: rounding a position is
// relative to it.
double largest_coordinate_m(const Scenario& scenario);

// The most elements meeting at one point.
std::size_t largest_point_degree(const Scenario& scenario);

// check.tolerance_m and check.force_rel_tolerance where given (either one switches from
// bit-exactness to tolerances; the other then takes its default), else bit-exact where
// expected, else the defaults for rounding that differs from the golden model's, over a run
// of N steps (docs/regression.md gives the reasoning):
//   tolerance_m         = 2 N u |x|max   (each step rounds a position and the velocity added)
//   force_rel_tolerance = N d u          (each step's force sums up to d rounded terms)
NumericsLimits numerics_limits(const Scenario& scenario, const PlatformConfig& config);

}  // namespace rheosim::platform
