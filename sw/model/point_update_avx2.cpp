// The semi-implicit Euler point update, four points at a time, in a function marked
// RHEOSIM_TARGET_AVX2 (AVX2 without FMA):
// each component takes the add, divide, multiply and add of semi_implicit_euler_point(), in
// its order, so the bits are the scalar update's. Per point it divides by the mass three
// times; four points' twelve components take three vector divides instead of twelve scalar
// ones, which bounded the update.

#include "sw/model/point_update_avx2.hpp"

#include <immintrin.h>

#include <cstring>

namespace rheosim {

RHEOSIM_TARGET_AVX2 double semi_implicit_euler_points_avx2(
    double* x, double* v, const double* internal, const double* external, const double* mass,
    const std::uint8_t* integrated, double dt, std::size_t begin, std::size_t end) {
  const __m256d step = _mm256_set1_pd(dt);
  __m256d sums = _mm256_setzero_pd();
  for (std::size_t i = begin; i < end; i += 4) {
    // Four points' twelve reals are three vectors: (0x 0y 0z 1x) (1y 1z 2x 2y) (2z 3x 3y 3z).
    // Each lane takes its point's mass and whether it is integrated.
    const __m256d m = _mm256_loadu_pd(mass + i);
    std::int32_t flags;
    std::memcpy(&flags, integrated + i, sizeof flags);
    const __m256i integrate =
        _mm256_cmpeq_epi64(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(flags)), _mm256_setzero_si256());
    const __m256d masses[3] = {_mm256_permute4x64_pd(m, _MM_SHUFFLE(1, 0, 0, 0)),
                               _mm256_permute4x64_pd(m, _MM_SHUFFLE(2, 2, 1, 1)),
                               _mm256_permute4x64_pd(m, _MM_SHUFFLE(3, 3, 3, 2))};
    const __m256d update[3] = {
        _mm256_castsi256_pd(_mm256_permute4x64_epi64(integrate, _MM_SHUFFLE(1, 0, 0, 0))),
        _mm256_castsi256_pd(_mm256_permute4x64_epi64(integrate, _MM_SHUFFLE(2, 2, 1, 1))),
        _mm256_castsi256_pd(_mm256_permute4x64_epi64(integrate, _MM_SHUFFLE(3, 3, 3, 2)))};
    for (int r = 0; r < 3; ++r) {
      const std::size_t at = 3 * i + 4 * static_cast<std::size_t>(r);
      const __m256d force =
          _mm256_add_pd(_mm256_loadu_pd(internal + at), _mm256_loadu_pd(external + at));
      const __m256d old_v = _mm256_loadu_pd(v + at), old_x = _mm256_loadu_pd(x + at);
      const __m256d new_v =
          _mm256_add_pd(old_v, _mm256_mul_pd(step, _mm256_div_pd(force, masses[r])));
      const __m256d new_x = _mm256_add_pd(old_x, _mm256_mul_pd(step, new_v));
      _mm256_storeu_pd(v + at, _mm256_blendv_pd(old_v, new_v, update[r]));
      _mm256_storeu_pd(x + at, _mm256_blendv_pd(old_x, new_x, update[r]));
      sums = _mm256_add_pd(sums, _mm256_and_pd(_mm256_add_pd(new_v, new_x), update[r]));
    }
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, sums);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

}  // namespace rheosim
