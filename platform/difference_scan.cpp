#include "platform/difference_scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sw/util/cpu_features.hpp"

namespace rheosim::platform {

void ArrayDifference::note(double a, double b) {
  std::uint64_t p, q;
  std::memcpy(&p, &a, sizeof p);
  std::memcpy(&q, &b, sizeof q);
  bits |= p ^ q;
  const double difference = std::abs(a - b);
  largest = std::max(largest, difference);
  not_a_number = not_a_number || std::isnan(difference);
}

void ArrayDifference::merge(const ArrayDifference& other) {
  largest = std::max(largest, other.largest);
  not_a_number = not_a_number || other.not_a_number;
  bits |= other.bits;
}

void PointsDifference::merge(const PointsDifference& other) {
  position.merge(other.position), velocity.merge(other.velocity), force.merge(other.force);
  largest_golden_force = std::max(largest_golden_force, other.largest_golden_force);
}

namespace {

bool use_avx2(bool allowed) {
  static const bool has = cpu_has_avx2();
  return allowed && has;
}

#if defined(__SSE2__)
// ArrayDifference over two lanes at a time: max(x, m) returns m where x is a NaN, as
// std::max(m, x) does, and the largest of values does not depend on their order.
class DifferenceLanes {
 public:
  void note(const double* a, const double* b) {
    const __m128d x = _mm_loadu_pd(a), y = _mm_loadu_pd(b);
    bits_ = _mm_or_si128(bits_, _mm_xor_si128(_mm_castpd_si128(x), _mm_castpd_si128(y)));
    const __m128d difference = _mm_and_pd(_mm_sub_pd(x, y), magnitude());
    unordered_ = _mm_or_pd(unordered_, _mm_cmpunord_pd(difference, difference));
    largest_ = _mm_max_pd(difference, largest_);
  }
  void add_to(ArrayDifference& d) const {
    alignas(16) double lanes[2];
    alignas(16) std::uint64_t words[2];
    _mm_store_pd(lanes, largest_);
    _mm_store_si128(reinterpret_cast<__m128i*>(words), bits_);
    d.largest = std::max(d.largest, std::max(lanes[0], lanes[1]));
    d.bits |= words[0] | words[1];
    d.not_a_number = d.not_a_number || _mm_movemask_pd(unordered_) != 0;
  }
  static __m128d magnitude() { return _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffff)); }

 private:
  __m128d largest_ = _mm_setzero_pd(), unordered_ = _mm_setzero_pd();
  __m128i bits_ = _mm_setzero_si128();
};
#endif

// The portable scans of the first `count` values, count a multiple of 4: four values at a
// time in two sets of lanes, two short dependency chains instead of one.
ArrayDifference portable_difference_of(const double* a, const double* b, std::size_t count) {
  ArrayDifference d;
#if defined(__SSE2__)
  DifferenceLanes lanes[2];
  for (std::size_t j = 0; j < count; j += 4)
    for (int k = 0; k < 2; ++k)
      lanes[k].note(a + j + 2 * k, b + j + 2 * k);
  for (const DifferenceLanes& l : lanes)
    l.add_to(d);
#else
  for (std::size_t j = 0; j < count; ++j)
    d.note(a[j], b[j]);
#endif
  return d;
}

PointsDifference portable_points_difference_of(const double* x, const double* gx, const double* v,
                                               const double* gv, const double* f, const double* gf,
                                               std::size_t count) {
  PointsDifference d;
#if defined(__SSE2__)
  DifferenceLanes position[2], velocity[2], force[2];
  __m128d golden_force[2] = {_mm_setzero_pd(), _mm_setzero_pd()};
  for (std::size_t j = 0; j < count; j += 4)
    for (int k = 0; k < 2; ++k) {
      const std::size_t i = j + 2 * static_cast<std::size_t>(k);
      position[k].note(x + i, gx + i);
      velocity[k].note(v + i, gv + i);
      force[k].note(f + i, gf + i);
      golden_force[k] = _mm_max_pd(_mm_and_pd(_mm_loadu_pd(gf + i), DifferenceLanes::magnitude()),
                                   golden_force[k]);
    }
  alignas(16) double lanes[4];
  for (int k = 0; k < 2; ++k) {
    position[k].add_to(d.position);
    velocity[k].add_to(d.velocity);
    force[k].add_to(d.force);
    _mm_store_pd(lanes + 2 * k, golden_force[k]);
  }
  for (const double lane : lanes)
    d.largest_golden_force = std::max(d.largest_golden_force, lane);
#else
  for (std::size_t j = 0; j < count; ++j) {
    d.position.note(x[j], gx[j]);
    d.velocity.note(v[j], gv[j]);
    d.force.note(f[j], gf[j]);
    d.largest_golden_force = std::max(d.largest_golden_force, std::abs(gf[j]));
  }
#endif
  return d;
}

}  // namespace

ArrayDifference difference_of(const double* a, const double* b, std::size_t count,
                              bool allow_avx2) {
  const bool avx2 = use_avx2(allow_avx2);
  const std::size_t wide = avx2 ? count - count % kAvx2Values : count - count % 4;
  ArrayDifference d = avx2 ? difference_of_avx2(a, b, wide) : portable_difference_of(a, b, wide);
  for (std::size_t j = wide; j < count; ++j)
    d.note(a[j], b[j]);
  return d;
}

PointsDifference points_difference_of(const double* x, const double* gx, const double* v,
                                      const double* gv, const double* f, const double* gf,
                                      std::size_t count, bool allow_avx2) {
  const bool avx2 = use_avx2(allow_avx2);
  const std::size_t wide = avx2 ? count - count % kAvx2Values : count - count % 4;
  PointsDifference d = avx2 ? points_difference_of_avx2(x, gx, v, gv, f, gf, wide)
                            : portable_points_difference_of(x, gx, v, gv, f, gf, wide);
  for (std::size_t j = wide; j < count; ++j) {
    d.position.note(x[j], gx[j]);
    d.velocity.note(v[j], gv[j]);
    d.force.note(f[j], gf[j]);
    d.largest_golden_force = std::max(d.largest_golden_force, std::abs(gf[j]));
  }
  return d;
}

}  // namespace rheosim::platform
