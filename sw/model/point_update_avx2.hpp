#pragma once

// The semi-implicit Euler point update four points at a time with AVX2
// (point_update_avx2.cpp, compiled for AVX2; call only where the CPU has it).

#include <cstddef>
#include <cstdint>

namespace rheosim {

// semi_implicit_euler_point() of every point i in [begin, end) with kind[i] == 0 (free): x, v,
// internal and external are 3 reals a point, mass and kind one a point. The same IEEE
// operations in the same order as the scalar update, so the same bits; points of other kinds
// keep theirs. Returns a sum of the updated x and v that is non-finite where one of them is.
double semi_implicit_euler_points_avx2(double* x, double* v, const double* internal,
                                       const double* external, const double* mass,
                                       const std::uint8_t* kind, double dt, std::size_t begin,
                                       std::size_t end);

}  // namespace rheosim
