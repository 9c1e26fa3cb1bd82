#pragma once

#include <cstddef>
#include <cstdint>

namespace rheosim {

// The semi-implicit Euler update of one free point: v += dt (F / m); x += dt v (the new v),
// with F = internal + external. Shared with the accelerator's node-update unit.
template <class Real>
inline void semi_implicit_euler_point(Real* x, Real* v, const Real* internal, const Real* external,
                                      Real mass, Real dt) {
  for (int c = 0; c < 3; ++c) {
    v[c] = v[c] + dt * ((internal[c] + external[c]) / mass);
    x[c] = x[c] + dt * v[c];
  }
}

// semi_implicit_euler_point() of every point i in [begin, end) with integrated[i] == 0: x, v,
// internal and external are 3 reals a point, mass and integrated one a point; other points
// keep their values. Returns a sum of the updated x and v that is non-finite where one of them
// is (infinity or NaN anywhere makes it so; positions can overflow alone).
template <class Real>
inline Real semi_implicit_euler_points(Real* x, Real* v, const Real* internal, const Real* external,
                                       const Real* mass, const std::uint8_t* integrated, Real dt,
                                       std::size_t begin, std::size_t end) {
  Real sum = 0;
  for (std::size_t i = begin; i < end; ++i) {
    if (integrated[i] != 0) continue;
    Real* xi = x + 3 * i;
    Real* vi = v + 3 * i;
    semi_implicit_euler_point(xi, vi, internal + 3 * i, external + 3 * i, mass[i], dt);
    sum += ((vi[0] + vi[1]) + vi[2]) + ((xi[0] + xi[1]) + xi[2]);
  }
  return sum;
}

// The element state's update D += dt Ddot (model.md, "Time integration"), shared with the
// accelerator's element-state update.
template <class Real>
inline Real advance_damper_length(Real damper_length, Real damper_rate, Real dt) {
  return damper_length + dt * damper_rate;
}

}  // namespace rheosim
