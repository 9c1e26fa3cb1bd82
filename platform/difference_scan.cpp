#include "platform/difference_scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#define RHEOSIM_SCAN_AVX2 1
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

#ifdef RHEOSIM_SCAN_AVX2
// The AVX2 scans, four lanes at a time, in functions marked RHEOSIM_TARGET_AVX2 (chosen at run
// time).
bool use_avx2(bool allowed) {
  static const bool has = cpu_has_avx2();
  return allowed && has;
}

// ArrayDifference over four lanes: max(x, m) returns m where x is a NaN, as std::max(m, x)
// does, and the largest of values does not depend on their order.
class WideLanes {
 public:
  RHEOSIM_TARGET_AVX2 WideLanes()
      : largest_(_mm256_setzero_pd()),
        unordered_(_mm256_setzero_pd()),
        bits_(_mm256_setzero_pd()) {}
  RHEOSIM_TARGET_AVX2 void note(const double* a, const double* b) {
    note(_mm256_loadu_pd(a), _mm256_loadu_pd(b));
  }
  RHEOSIM_TARGET_AVX2 void note(__m256d x, __m256d y) {
    bits_ = _mm256_or_pd(bits_, _mm256_xor_pd(x, y));
    const __m256d difference = _mm256_and_pd(_mm256_sub_pd(x, y), magnitude());
    unordered_ = _mm256_or_pd(unordered_, _mm256_cmp_pd(difference, difference, _CMP_UNORD_Q));
    largest_ = _mm256_max_pd(difference, largest_);
  }
  // Both sets of lanes into one ArrayDifference.
  RHEOSIM_TARGET_AVX2 static ArrayDifference combined(const WideLanes& p, const WideLanes& q) {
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
  RHEOSIM_TARGET_AVX2 static __m256d magnitude() {
    return _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffff));
  }

 private:
  __m256d largest_, unordered_, bits_;
};

// The first count values, count a multiple of kWidestScanValues: two sets of lanes, eight
// values a round, two short dependency chains per array.
RHEOSIM_TARGET_AVX2 ArrayDifference difference_of_avx2(const double* a, const double* b,
                                                       std::size_t count) {
  WideLanes lanes[2];
  for (std::size_t j = 0; j < count; j += kWidestScanValues)
    for (int k = 0; k < 2; ++k)
      lanes[k].note(a + j + 4 * k, b + j + 4 * k);
  return WideLanes::combined(lanes[0], lanes[1]);
}

// The same through a map: b's values gathered, four at a time.
RHEOSIM_TARGET_AVX2 ArrayDifference mapped_difference_of_avx2(const double* a, const double* b,
                                                              const std::uint32_t* at,
                                                              std::size_t count) {
  WideLanes lanes[2];
  for (std::size_t j = 0; j < count; j += kWidestScanValues)
    for (int k = 0; k < 2; ++k) {
      const std::size_t i = j + 4 * static_cast<std::size_t>(k);
      // Four loads rather than a gather: on this machine's processor (AMD Zen 4) a gather of
      // four took about 12 cycles, four loads and their inserts about 3 (the fixed-point
      // datapath's D check fell from 6 % to under 2 % of its co-simulation's time).
      const __m256d mapped = _mm256_set_pd(b[at[i + 3]], b[at[i + 2]], b[at[i + 1]], b[at[i]]);
      lanes[k].note(_mm256_loadu_pd(a + i), mapped);
    }
  return WideLanes::combined(lanes[0], lanes[1]);
}

RHEOSIM_TARGET_AVX2 PointsDifference points_difference_of_avx2(const double* x, const double* gx,
                                                               const double* v, const double* gv,
                                                               const double* f, const double* gf,
                                                               std::size_t count) {
  WideLanes position[2], velocity[2], force[2];
  __m256d golden_force[2] = {_mm256_setzero_pd(), _mm256_setzero_pd()};
  for (std::size_t j = 0; j < count; j += kWidestScanValues)
    for (int k = 0; k < 2; ++k) {
      const std::size_t i = j + 4 * static_cast<std::size_t>(k);
      position[k].note(x + i, gx + i);
      velocity[k].note(v + i, gv + i);
      force[k].note(f + i, gf + i);
      golden_force[k] = _mm256_max_pd(
          _mm256_and_pd(_mm256_loadu_pd(gf + i), WideLanes::magnitude()), golden_force[k]);
    }
  PointsDifference d;
  d.position = WideLanes::combined(position[0], position[1]);
  d.velocity = WideLanes::combined(velocity[0], velocity[1]);
  d.force = WideLanes::combined(force[0], force[1]);
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, _mm256_max_pd(golden_force[0], golden_force[1]));
  for (const double lane : lanes)
    d.largest_golden_force = lane > d.largest_golden_force ? lane : d.largest_golden_force;
  return d;
}
#endif
}  // namespace

ArrayDifference difference_of(const double* a, const double* b, std::size_t count,
                              bool allow_avx2) {
  std::size_t wide = count - count % 4;
  ArrayDifference d;
#ifdef RHEOSIM_SCAN_AVX2
  if (use_avx2(allow_avx2))
    wide = count - count % kWidestScanValues, d = difference_of_avx2(a, b, wide);
  else
#endif
    d = portable_difference_of(a, b, wide);
  for (std::size_t j = wide; j < count; ++j)
    d.note(a[j], b[j]);
  return d;
}

ArrayDifference mapped_difference_of(const double* a, const double* b, const std::uint32_t* at,
                                     std::size_t count, bool allow_avx2) {
  std::size_t wide = 0;
  ArrayDifference d;
#ifdef RHEOSIM_SCAN_AVX2
  if (use_avx2(allow_avx2))
    wide = count - count % kWidestScanValues, d = mapped_difference_of_avx2(a, b, at, wide);
#else
  (void)allow_avx2;
#endif
  for (std::size_t j = wide; j < count; ++j)
    d.note(a[j], b[at[j]]);
  return d;
}

PointsDifference points_difference_of(const double* x, const double* gx, const double* v,
                                      const double* gv, const double* f, const double* gf,
                                      std::size_t count, bool allow_avx2) {
  std::size_t wide = count - count % 4;
  PointsDifference d;
#ifdef RHEOSIM_SCAN_AVX2
  if (use_avx2(allow_avx2))
    wide = count - count % kWidestScanValues,
    d = points_difference_of_avx2(x, gx, v, gv, f, gf, wide);
  else
#endif
    d = portable_points_difference_of(x, gx, v, gv, f, gf, wide);
  for (std::size_t j = wide; j < count; ++j) {
    d.position.note(x[j], gx[j]);
    d.velocity.note(v[j], gv[j]);
    d.force.note(f[j], gf[j]);
    d.largest_golden_force = std::max(d.largest_golden_force, std::abs(gf[j]));
  }
  return d;
}

}  // namespace rheosim::platform
