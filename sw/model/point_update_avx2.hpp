#pragma once

// The semi-implicit Euler point update four points at a time with AVX2
// (point_update_avx2.cpp, marked RHEOSIM_TARGET_AVX2), and the choice of it at run time.

#include <cstddef>
#include <cstdint>

#include "sw/model/point_update.hpp"
#include "sw/util/cpu_features.hpp"

namespace rheosim {

// semi_implicit_euler_points() in double precision over [begin, end), a multiple of four
// points, four at a time: the same IEEE operations in the same order as the scalar update, so
// the same bits. Call only where the CPU has AVX2. The returned sum is formed in another order
// than the scalar one's; it is only asked whether it is finite.
double semi_implicit_euler_points_avx2(double* x, double* v, const double* internal,
                                       const double* external, const double* mass,
                                       const std::uint8_t* integrated, double dt, std::size_t begin,
                                       std::size_t end);

// semi_implicit_euler_points() with AVX2 where the CPU has it, the last points of fewer than
// four in scalar code (the golden model's step and the float64 datapath's node update both
// take it).
inline double semi_implicit_euler_points_fast(double* x, double* v, const double* internal,
                                              const double* external, const double* mass,
                                              const std::uint8_t* integrated, double dt,
                                              std::size_t begin, std::size_t end) {
  static const bool avx2 = cpu_has_avx2();
  double sum = 0.0;
  std::size_t rest = begin;
  if (avx2) {
    rest = begin + (end - begin) / 4 * 4;
    sum = semi_implicit_euler_points_avx2(x, v, internal, external, mass, integrated, dt, begin,
                                          rest);
  }
  return sum +
         semi_implicit_euler_points(x, v, internal, external, mass, integrated, dt, rest, end);
}

}  // namespace rheosim
