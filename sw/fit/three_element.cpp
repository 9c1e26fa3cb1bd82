#include "sw/fit/three_element.hpp"

#include <cmath>

namespace rheosim {

std::vector<double> displacement_from_force(const ThreeElementParams& p,
                                            const std::vector<double>& t_s,
                                            const std::vector<double>& force_N) {
  std::vector<double> x(t_s.size(), 0.0);
  double u = 0.0, d = 0.0;          // Voigt part and damper extensions
  const double rate = p.k1 / p.c1;  // the Voigt part's relaxation rate [1/s]
  for (std::size_t i = 1; i < t_s.size(); ++i) {
    const double h = t_s[i] - t_s[i - 1];
    const double f0 = force_N[i - 1];
    const double slope = (force_N[i] - f0) / h;  // [N/s]
    // du/dt = (F - k1 u)/c1 with F = f0 + slope tau has the particular solution
    // u_p = F/k1 - slope c1/k1^2; the rest decays as exp(-k1 tau/c1).
    const double lag = slope * p.c1 / (p.k1 * p.k1);
    const double u_p0 = f0 / p.k1 - lag;
    const double u_ph = force_N[i] / p.k1 - lag;
    u = u_ph + (u - u_p0) * std::exp(-rate * h);
    d += (f0 * h + 0.5 * slope * h * h) / p.c2;
    x[i] = u + d;
  }
  return x;
}

std::vector<double> force_from_displacement(const ThreeElementParams& p,
                                            const std::vector<double>& t_s,
                                            const std::vector<double>& displacement_m) {
  std::vector<double> force(t_s.size(), 0.0);
  const double c_sum = p.c1 + p.c2;
  const double rate = p.k1 / c_sum;  // the Voigt part's rate with the damper free [1/s]
  double u = 0.0;
  for (std::size_t i = 1; i < t_s.size(); ++i) {
    const double h = t_s[i] - t_s[i - 1];
    const double v = (displacement_m[i] - displacement_m[i - 1]) / h;
    // du/dt = -rate u + c2 v/(c1 + c2): u relaxes toward u_inf = c2 v/k1 (the Voigt part's
    // extension when the damper flows at the imposed rate). -expm1 keeps 1 - exp(-rate h)
    // accurate for short intervals.
    const double u_inf = p.c2 * v / p.k1;
    u += (u_inf - u) * -std::expm1(-rate * h);
    force[i] = p.c2 * (p.k1 * u + p.c1 * v) / c_sum;
  }
  return force;
}

}  // namespace rheosim
