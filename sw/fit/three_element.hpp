#pragma once

#include <vector>

namespace rheosim {

// One three-element element (model.md): a Voigt part (spring k1 parallel to damper c1) in
// series with a damper c2, loaded along its axis and massless. With u the Voigt part's
// extension beyond its natural length and d the damper's extension, the element's extension is
// x = u + d and both parts carry the one force
//   F = k1 u + c1 du/dt = c2 dd/dt.
// Force and extension are positive in the same sense (a compression tester: both compressive).
struct ThreeElementParams {
  double k1 = 0;  // [N/m]
  double c1 = 0;  // [N s/m], > 0 here (a Voigt part without damper would jump)
  double c2 = 0;  // [N s/m]
};

// Both forward models start at rest at the first sample, Voigt part at its natural length
// (u = d = 0), and treat the input as piecewise linear between samples, for which they are
// exact (the ODE is linear with constant coefficients: an exponential integrator per interval).

// Creep-type test: force F(t) given, extension x(t) - x(t0) returned. A force step at the first
// sample (F(t0) = F0 held) gives x = F0/k1 (1 - exp(-k1 t/c1)) + F0 t/c2.
std::vector<double> displacement_from_force(const ThreeElementParams& p,
                                            const std::vector<double>& t_s,
                                            const std::vector<double>& force_N);

// Relaxation-type test: extension x(t) given (relative to its first sample), force F(t)
// returned. Between samples du/dt = (c2 v - k1 u)/(c1 + c2) with v the interval's rate, and
// F = c2 (k1 u + c1 v)/(c1 + c2); at a sample the rate of the interval that ends there is used
// (the force as the history up to that instant leaves it), and 0 at the first sample (at rest).
std::vector<double> force_from_displacement(const ThreeElementParams& p,
                                            const std::vector<double>& t_s,
                                            const std::vector<double>& displacement_m);

}  // namespace rheosim
