#pragma once

#include <string>
#include <vector>

#include "sw/model/integrator.hpp"
#include "sw/model/object.hpp"

namespace rheosim {

// The explicit-integration time-step bounds of model.md ("Time integration"). On the fast time
// scale an element acts on its points as a spring k_eff = k1 c2 / (c1 + c2) and a damper
// c_eff = c1 c2 / (c1 + c2); a point of mass m feels the sums K and C over its own elements
// (deg k_eff and deg c_eff for one material), and each damper relaxes on its own at the rate
// k1 / (c1 + c2).
// - Semi-implicit Euler: with g = dt C / m and h = dt^2 K / m the point is stable when g < 2 and
//   h < 4 - 2 g (Jury's test on z^2 - (2 - g - h) z + (1 - g)), that is
//   dt < 8 / (b + sqrt(b^2 + 16 a)) with a = K / m, b = 2 C / m; the damper needs
//   dt k1 / (c1 + c2) < 2.
// - RK4: dt lambda inside RK4's stability region |1 + z + z^2/2 + z^3/6 + z^4/24| <= 1 for the
//   point's two eigenvalues lambda of m s^2 + C s + K and for the damper's -k1 / (c1 + c2)
//   (the largest such dt before the first exit, found numerically).
// They are estimates, not guarantees (the degree bounds the coupling of several directions):
// the run still checks for blow-up as it goes.
struct StabilityEstimate {
  double max_dt_s = 0.0;
  std::string limit;  // which bound, where, with which values
};

// `integrated[i]` is false for points that do not integrate (fixed ones).
StabilityEstimate estimate_stable_dt(const Object& object, const std::vector<bool>& integrated,
                                     Integrator integrator);

// The largest s >= 0 with |R(s z)| <= 1 on [0, s] for RK4's stability function R, for a
// direction z in the left half-plane (z = re + i im, re <= 0); infinity for z = 0.
double rk4_stable_scale(double re, double im);

}  // namespace rheosim
