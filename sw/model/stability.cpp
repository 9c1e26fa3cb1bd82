#include "sw/model/stability.hpp"

#include <cmath>
#include <complex>
#include <limits>

#include "sw/util/format.hpp"

namespace rheosim {

namespace {

double rk4_gain_squared(std::complex<double> z) {
  const std::complex<double> r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
  return std::norm(r);
}

// The largest dt for a point of mass m under spring K and damper C (sums over its elements).
double point_bound(double m, double spring, double damper, Integrator integrator) {
  const double a = spring / m, b = 2.0 * damper / m;
  if (integrator == Integrator::semi_implicit_euler) return 8.0 / (b + std::sqrt(b * b + 16.0 * a));
  // Eigenvalues of m s^2 + C s + K = 0: -C/(2m) +- sqrt((C/(2m))^2 - K/m).
  const double re = -0.5 * b, disc = 0.25 * b * b - a;
  if (disc >= 0.0) {
    const double root = std::sqrt(disc);
    // The faster real mode limits dt (the slower one is further inside the region).
    const double fast = re - root;
    return rk4_stable_scale(-1.0, 0.0) / -fast;
  }
  const double im = std::sqrt(-disc), magnitude = std::hypot(re, im);
  return rk4_stable_scale(re / magnitude, im / magnitude) / magnitude;
}

double damper_bound(const Element& e, Integrator integrator) {
  const double rate = e.k1 / (e.c1 + e.c2);
  return (integrator == Integrator::semi_implicit_euler ? 2.0 : rk4_stable_scale(-1.0, 0.0)) / rate;
}

}  // namespace

double rk4_stable_scale(double re, double im) {
  const std::complex<double> z(re, im);
  const double size = std::abs(z);
  if (!(size > 0.0)) return std::numeric_limits<double>::infinity();
  const std::complex<double> unit = z / size;
  // RK4's region lies within |z| < 3: scan out to the first exit, then bisect it. The small
  // allowance keeps rounding near |R| = 1 (on the imaginary axis) from counting as an exit.
  constexpr double kAllowance = 1e-12, kStep = 1e-3;
  double inside = 0.0;
  for (double s = kStep; s < 4.0; s += kStep) {
    if (rk4_gain_squared(s * unit) > 1.0 + kAllowance) {
      double outside = s;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (inside + outside);
        (rk4_gain_squared(mid * unit) > 1.0 + kAllowance ? outside : inside) = mid;
      }
      return inside / size;
    }
    inside = s;
  }
  return std::numeric_limits<double>::infinity();  // not reached for Re z < 0
}

StabilityEstimate estimate_stable_dt(const Object& object, const std::vector<bool>& integrated,
                                     Integrator integrator) {
  const std::size_t n = object.node_count();
  std::vector<double> damper(n, 0.0), spring(n, 0.0);
  std::vector<int> degree(n, 0);
  const bool euler = integrator == Integrator::semi_implicit_euler;
  StabilityEstimate best{std::numeric_limits<double>::infinity(), "no bound applies"};
  for (std::size_t k = 0; k < object.element_count(); ++k) {
    const Element& e = object.elements[k];
    const double share = e.c2 / (e.c1 + e.c2);  // of k1 and c1 the fast time scale sees
    for (NodeId i : {e.start, e.end}) {
      spring[i] += e.k1 * share;
      damper[i] += e.c1 * share;
      ++degree[i];
    }
    const double bound = damper_bound(e, integrator);
    if (bound < best.max_dt_s)
      best = {bound,
              std::string("the damper mode of element ") + std::to_string(k) +
                  (euler ? ": dt k1 / (c1 + c2) < 2" : ": -dt k1 / (c1 + c2) in RK4's region") +
                  " with k1 = " + format_double(e.k1) + ", c1 = " + format_double(e.c1) +
                  ", c2 = " + format_double(e.c2)};
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!integrated[i] || degree[i] == 0) continue;
    const double m = object.mass_kg[i];
    const double bound = point_bound(m, spring[i], damper[i], integrator);
    if (bound < best.max_dt_s)
      best = {bound, std::string("the motion of point ") + std::to_string(i) +
                         (euler ? ": g < 2 and h < 4 - 2 g with g = dt C / m, h = dt^2 K / m"
                                : ": dt times the roots of m s^2 + C s + K in RK4's region") +
                         ", m = " + format_double(m) + " kg, degree " + std::to_string(degree[i]) +
                         ", K = sum k1 c2 / (c1 + c2) = " + format_double(spring[i]) +
                         " N/m, C = sum c1 c2 / (c1 + c2) = " + format_double(damper[i]) +
                         " N s/m"};
  }
  return best;
}

}  // namespace rheosim
