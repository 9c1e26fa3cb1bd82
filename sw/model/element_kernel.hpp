#pragma once

// The three-element model of one element (model.md, eqs. 1-5, in the damper-length form of
// "Time integration"), written as the sequence of scalar operations an element circuit
// performs. The golden model and the accelerator model both call this one template: in double
// precision they then agree bit for bit, and the operation list is also what the resource
// estimate counts.

#include <cmath>

namespace rheosim {

// A material as the datapath holds it. The reciprocal of c1 + c2 is precomputed once per
// material (host side), so a circuit needs one divider, for 1/l.
template <class Real>
struct MaterialParamsT {
  Real k1;              // spring of the Voigt part [N/m]
  Real c1;              // damper of the Voigt part [N s/m]
  Real c2;              // series damper [N s/m]
  Real inv_c1_plus_c2;  // 1 / (c1 + c2) [m/(N s)]
};
using MaterialParams = MaterialParamsT<double>;

// What an element circuit emits: the force f e on the END point (its negation goes to the
// start point), the rate of the damper length D, and the current and Voigt-part lengths (for
// the validity checks: l > 0 and 0 < D < l, that is l - D > 0).
template <class Real>
struct ElementOutputT {
  Real fe_x, fe_y, fe_z;  // f * e [N]
  Real damper_rate;       // dD/dt [m/s]
  Real length;            // l [m]
  Real voigt_length;      // l - D = a l [m]
};
using ElementOutput = ElementOutputT<double>;

template <class Real>
inline MaterialParamsT<Real> make_material_params(Real k1, Real c1, Real c2) {
  return {k1, c1, c2, Real(1) / (c1 + c2)};
}

// xi, vi: start point position and velocity; xj, vj: end point. Each is a pointer to three
// consecutive components. `damper_length` is the element's D [m], `natural_length` the L of
// its Voigt part [m].
template <class Real>
inline ElementOutputT<Real> evaluate_element(const Real* xi, const Real* vi, const Real* xj,
                                             const Real* vj, Real damper_length,
                                             Real natural_length, const MaterialParamsT<Real>& p) {
  using std::sqrt;
  const Real dx = xj[0] - xi[0];
  const Real dy = xj[1] - xi[1];
  const Real dz = xj[2] - xi[2];
  const Real dvx = vj[0] - vi[0];
  const Real dvy = vj[1] - vi[1];
  const Real dvz = vj[2] - vi[2];
  const Real l = sqrt(dx * dx + dy * dy + dz * dz);  // (3)
  const Real inv_l = Real(1) / l;
  const Real ldot = (dx * dvx + dy * dvy + dz * dvz) * inv_l;  // (4)
  const Real voigt_length = l - damper_length;                 // a l
  // Ddot = (k1 (l - D - L) + c1 ldot) / (c1 + c2); f = -c2 Ddot, the force both parts carry.
  const Real damper_rate =
      (p.k1 * (voigt_length - natural_length) + p.c1 * ldot) * p.inv_c1_plus_c2;
  const Real f = -p.c2 * damper_rate;
  const Real f_over_l = f * inv_l;  // f e = (f / l) d  (5)
  return {f_over_l * dx, f_over_l * dy, f_over_l * dz, damper_rate, l, voigt_length};
}

}  // namespace rheosim
