// The lock-step checker's scans four values at a time with AVX2. Compiled with -mavx2: only
// what is defined here may use AVX2 instructions, so nothing here is an inline function
// shared with the portable code (a linker could keep this file's copy for both).

#include <immintrin.h>

#include "platform/difference_scan.hpp"

namespace rheosim::platform {

namespace {

// ArrayDifference over four lanes: max(x, m) returns m where x is a NaN, as std::max(m, x)
// does, and the largest of values does not depend on their order.
class Lanes {
 public:
  void note(const double* a, const double* b) {
    const __m256d x = _mm256_loadu_pd(a), y = _mm256_loadu_pd(b);
    bits_ = _mm256_or_pd(bits_, _mm256_xor_pd(x, y));
    const __m256d difference = _mm256_and_pd(_mm256_sub_pd(x, y), magnitude());
    unordered_ = _mm256_or_pd(unordered_, _mm256_cmp_pd(difference, difference, _CMP_UNORD_Q));
    largest_ = _mm256_max_pd(difference, largest_);
  }
  // Both sets of lanes into one ArrayDifference.
  static ArrayDifference combined(const Lanes& p, const Lanes& q) {
    alignas(32) double lanes[4];
    alignas(32) std::uint64_t words[4];
    _mm256_store_pd(lanes, _mm256_max_pd(p.largest_, q.largest_));  // neither holds a NaN
    _mm256_store_pd(reinterpret_cast<double*>(words), _mm256_or_pd(p.bits_, q.bits_));
    ArrayDifference d;
    for (int j = 0; j < 4; ++j) {
      d.largest = lanes[j] > d.largest ? lanes[j] : d.largest;
      d.bits |= words[j];
    }
    d.not_a_number = _mm256_movemask_pd(_mm256_or_pd(p.unordered_, q.unordered_)) != 0;
    return d;
  }
  static __m256d magnitude() { return _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffff)); }

 private:
  __m256d largest_ = _mm256_setzero_pd(), unordered_ = _mm256_setzero_pd();
  __m256d bits_ = _mm256_setzero_pd();
};

}  // namespace

// Two sets of lanes, eight values a round: two short dependency chains per array.
ArrayDifference difference_of_avx2(const double* a, const double* b, std::size_t count) {
  Lanes lanes[2];
  for (std::size_t j = 0; j < count; j += kAvx2Values)
    for (int k = 0; k < 2; ++k)
      lanes[k].note(a + j + 4 * k, b + j + 4 * k);
  return Lanes::combined(lanes[0], lanes[1]);
}

PointsDifference points_difference_of_avx2(const double* x, const double* gx, const double* v,
                                           const double* gv, const double* f, const double* gf,
                                           std::size_t count) {
  Lanes position[2], velocity[2], force[2];
  __m256d golden_force[2] = {_mm256_setzero_pd(), _mm256_setzero_pd()};
  for (std::size_t j = 0; j < count; j += kAvx2Values)
    for (int k = 0; k < 2; ++k) {
      const std::size_t i = j + 4 * static_cast<std::size_t>(k);
      position[k].note(x + i, gx + i);
      velocity[k].note(v + i, gv + i);
      force[k].note(f + i, gf + i);
      golden_force[k] = _mm256_max_pd(_mm256_and_pd(_mm256_loadu_pd(gf + i), Lanes::magnitude()),
                                      golden_force[k]);
    }
  PointsDifference d;
  d.position = Lanes::combined(position[0], position[1]);
  d.velocity = Lanes::combined(velocity[0], velocity[1]);
  d.force = Lanes::combined(force[0], force[1]);
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, _mm256_max_pd(golden_force[0], golden_force[1]));
  for (const double lane : lanes)
    d.largest_golden_force = lane > d.largest_golden_force ? lane : d.largest_golden_force;
  return d;
}

}  // namespace rheosim::platform
