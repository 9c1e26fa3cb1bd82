#pragma once

// The force pass of the golden model's summation order, shared by the golden model and the
// accelerator's banked fabric and spatial chain: every point's internal force receives its
// elements' terms in ascending element order, -f e at the start point and +f e at the end
// point. One template for both is what makes them agree bit for bit in double precision.

#include <algorithm>
#include <cstddef>
#include <limits>

#include "sw/model/element_kernel.hpp"

namespace rheosim {

// The smallest lengths a force pass saw, for the validity checks of model.md: l > 0 (no
// collapse) and 0 < D < l (both parts of the element keep a length). A caller that finds one
// of them out of range searches for the element to name.
template <class Real>
struct PassExtremesT {
  Real min_length = std::numeric_limits<Real>::infinity();         // min l
  Real min_damper_length = std::numeric_limits<Real>::infinity();  // min D
  Real min_voigt_length = std::numeric_limits<Real>::infinity();   // min l - D

  void note(const ElementOutputT<Real>& out, Real damper_length) {
    min_length = std::min(min_length, out.length);
    min_damper_length = std::min(min_damper_length, damper_length);
    min_voigt_length = std::min(min_voigt_length, out.voigt_length);
  }
  void merge(const PassExtremesT& other) {
    min_length = std::min(min_length, other.min_length);
    min_damper_length = std::min(min_damper_length, other.min_damper_length);
    min_voigt_length = std::min(min_voigt_length, other.min_voigt_length);
  }
  // False when some element's D left (0, l), or a length is NaN.
  bool damper_in_range() const { return min_damper_length > Real(0) && min_voigt_length > Real(0); }
};

using PassExtremes = PassExtremesT<double>;

// `elements[k]` has start, end, material and natural_length; x, v and force hold three
// consecutive reals per point; `force` must hold the starting values (zeros). Writes the
// damper rates.
template <class Real, class Record>
inline PassExtremesT<Real> scatter_element_forces(const Record* elements, std::size_t count,
                                                  const MaterialParamsT<Real>* materials,
                                                  const Real* x, const Real* v,
                                                  const Real* damper_length, Real* force,
                                                  Real* damper_rate) {
  PassExtremesT<Real> extremes;
  for (std::size_t k = 0; k < count; ++k) {
    const Record& e = elements[k];
    const ElementOutputT<Real> out = evaluate_element(
        x + 3 * e.start, v + 3 * e.start, x + 3 * e.end, v + 3 * e.end, damper_length[k],
        static_cast<Real>(e.natural_length), materials[e.material]);
    Real* fs = force + 3 * e.start;
    Real* fe = force + 3 * e.end;
    fs[0] -= out.fe_x;
    fs[1] -= out.fe_y;
    fs[2] -= out.fe_z;
    fe[0] += out.fe_x;
    fe[1] += out.fe_y;
    fe[2] += out.fe_z;
    damper_rate[k] = out.damper_rate;
    extremes.note(out, damper_length[k]);
  }
  return extremes;
}

}  // namespace rheosim
