#pragma once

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

// The element state's update D += dt Ddot (model.md, "Time integration"), shared with the
// accelerator's element-state update.
template <class Real>
inline Real advance_damper_length(Real damper_length, Real damper_rate, Real dt) {
  return damper_length + dt * damper_rate;
}

}  // namespace rheosim
