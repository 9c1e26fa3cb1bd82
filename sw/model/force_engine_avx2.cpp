// The engine's element pass, four elements at a time with AVX2, in functions marked
// RHEOSIM_TARGET_AVX2 (AVX2 without FMA):
// every operation is the IEEE add, multiply, divide or square root that evaluate_element()
// performs, in the same order, so the results are bit-identical with the scalar path.

#include <immintrin.h>

#include <algorithm>
#include <cstdint>

#include "sw/model/force_engine_tables.hpp"
#include "sw/util/cpu_features.hpp"

namespace rheosim {

namespace {

RHEOSIM_TARGET_AVX2 __m128i load4(const std::int32_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// The masked form with a zero source: the same instruction as _mm256_i32gather_pd, without
// GCC's false "uninitialized" warning for the unmasked intrinsic's undefined source.
RHEOSIM_TARGET_AVX2 __m256d gather(const double* base, __m128i index) {
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, all, 8);
}

// The three components of a point, as lanes 0-2; lane 3 is the real after them, or zero (and
// nothing past the three read) where `last` (the point may be the array's last).
template <bool last>
RHEOSIM_TARGET_AVX2 __m256d load3(const double* p) {
  if constexpr (last)
    return _mm256_maskload_pd(p, _mm256_setr_epi64x(-1, -1, -1, 0));
  else
    return _mm256_loadu_pd(p);
}

// Per element of four, end - start of position and velocity, each as one (x, y, z, -) row.
template <bool last>
RHEOSIM_TARGET_AVX2 void differences(const std::int32_t* start3, const std::int32_t* end3,
                                     const double* x, const double* v, __m256d (&d)[4],
                                     __m256d (&dv)[4]) {
  for (int j = 0; j < 4; ++j) {
    const std::int32_t s = start3[j], e = end3[j];
    d[j] = _mm256_sub_pd(load3<last>(x + e), load3<last>(x + s));
    dv[j] = _mm256_sub_pd(load3<last>(v + e), load3<last>(v + s));
  }
}

// Rows r0..r3 of (x, y, z, 0) to the columns x, y and z across the four rows.
RHEOSIM_TARGET_AVX2 void transpose(__m256d r0, __m256d r1, __m256d r2, __m256d r3, __m256d& x,
                                   __m256d& y, __m256d& z) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  x = _mm256_permute2f128_pd(t0, t2, 0x20);
  y = _mm256_permute2f128_pd(t1, t3, 0x20);
  z = _mm256_permute2f128_pd(t0, t2, 0x31);
}

}  // namespace

namespace {

// The pass for tables visited in place (visit position q is table index q: plain loads and
// stores) or not (gathers and scattered stores by table index), compiled apart so that each
// loop carries only the pointers it uses.
template <bool in_place>
RHEOSIM_TARGET_AVX2 void element_pass(const ForceEngine::Tables& t,
                                      const ForceEngine::Tables::TermPlace& place,
                                      std::size_t begin, std::size_t end,
                                      const double* damper_length, double* damper_rate,
                                      PassExtremes& seen, double& next_sum) {
  // The tables' arrays and flags as locals: the stores below go through double pointers,
  // which could alias the Tables object itself, and its members would be read anew for every
  // four elements.
  const double* materials = t.materials.data();
  const std::int32_t* start3 = t.start3.data();
  const std::int32_t* end3 = t.end3.data();
  const std::int32_t* element = t.element.data();
  const std::int32_t* material4 = t.material4.data();
  const double* natural_length = t.natural_length.data();
  const double* x = t.x;
  const double* v = t.v;
  double* term = t.term.data();
  const ForceEngine::Tables::TermPlace terms = place;
  const __m128i one_i = _mm_set1_epi32(1), two_i = _mm_set1_epi32(2);
  const __m128i three_i = _mm_set1_epi32(3);
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d sign = _mm256_set1_pd(-0.0);
  __m256d min_length = _mm256_set1_pd(seen.min_length);
  __m256d min_damper = _mm256_set1_pd(seen.min_damper_length);
  __m256d min_voigt = _mm256_set1_pd(seen.min_voigt_length);
  double* next = t.next_damper_length;
  const __m256d dt = _mm256_set1_pd(t.dt_s);
  // The parameters of the one material all elements have, where they have one.
  const double* only = t.one_material ? materials + t.material4[0] : nullptr;
  // The new damper lengths past the cache where the tables say so (stream_next_damper_length).
  // Such stores need 16-byte alignment, which every allocation of doubles has; the check is
  // for the odd caller's array. (They are not ordered with later stores: ForceEngine::evaluate
  // fences them before its chunk is handed on.)
  const bool stream_next = next && in_place && t.stream_next_damper_length &&
                           reinterpret_cast<std::uintptr_t>(next) % alignof(__m128d) == 0;
  __m256d next_sums = _mm256_setzero_pd();
  const std::uint32_t* last_quad = std::lower_bound(
      t.last_point_quads.data(), t.last_point_quads.data() + t.last_point_quads.size(),
      static_cast<std::uint32_t>(begin / 4));
  const std::uint32_t* last_quads_end = t.last_point_quads.data() + t.last_point_quads.size();
  for (std::size_t q = begin; q < end; q += 4) {
    // Per element the differences end - start of position and velocity, each as one vector of
    // (x, y, z), then turned into vectors of four elements' x, y and z. (Gathers are slower.)
    __m256d d[4], dv[4];
    if (last_quad != last_quads_end && *last_quad == q / 4)
      differences<true>(start3 + q, end3 + q, x, v, d, dv), ++last_quad;
    else
      differences<false>(start3 + q, end3 + q, x, v, d, dv);
    __m256d dx, dy, dz, dvx, dvy, dvz;
    transpose(d[0], d[1], d[2], d[3], dx, dy, dz);
    transpose(dv[0], dv[1], dv[2], dv[3], dvx, dvy, dvz);
    // Most runs of four share a material: then its parameters are broadcast, not gathered. An
    // object of one material does not read the material indices at all.
    const std::int32_t* mat = material4 + q;
    const double* p = only;
    if (!p && mat[0] == mat[1] && mat[0] == mat[2] && mat[0] == mat[3]) p = materials + mat[0];
    __m256d k1, c1, c2, inv_c;
    if (p) {
      k1 = _mm256_set1_pd(p[0]), c1 = _mm256_set1_pd(p[1]);
      c2 = _mm256_set1_pd(p[2]), inv_c = _mm256_set1_pd(p[3]);
    } else {
      const __m128i m = load4(mat);
      k1 = gather(materials, m);
      c1 = gather(materials, _mm_add_epi32(m, one_i));
      c2 = gather(materials, _mm_add_epi32(m, two_i));
      inv_c = gather(materials, _mm_add_epi32(m, three_i));
    }
    // In place, visit position and table index are one: plain loads and stores.
    __m256d damper;
    if constexpr (in_place)
      damper = _mm256_loadu_pd(damper_length + q);
    else
      damper = gather(damper_length, load4(element + q));
    const __m256d natural = _mm256_loadu_pd(natural_length + q);

    const __m256d l = _mm256_sqrt_pd(_mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)));
    const __m256d inv_l = _mm256_div_pd(one, l);
    const __m256d ldot =
        _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy)),
                                    _mm256_mul_pd(dz, dvz)),
                      inv_l);
    const __m256d voigt = _mm256_sub_pd(l, damper);
    const __m256d rate = _mm256_mul_pd(
        _mm256_add_pd(_mm256_mul_pd(k1, _mm256_sub_pd(voigt, natural)), _mm256_mul_pd(c1, ldot)),
        inv_c);
    const __m256d f = _mm256_mul_pd(_mm256_xor_pd(c2, sign), rate);  // (-c2) Ddot
    const __m256d f_over_l = _mm256_mul_pd(f, inv_l);
    // Back to one (x, y, z, 0) record per element.
    const __m256d fx = _mm256_mul_pd(f_over_l, dx), fy = _mm256_mul_pd(f_over_l, dy);
    const __m256d fz = _mm256_mul_pd(f_over_l, dz), zero = _mm256_setzero_pd();
    const __m256d xy_lo = _mm256_unpacklo_pd(fx, fy), xy_hi = _mm256_unpackhi_pd(fx, fy);
    const __m256d z0_lo = _mm256_unpacklo_pd(fz, zero), z0_hi = _mm256_unpackhi_pd(fz, zero);
    double* out = term + 4 * terms.slot(q);  // the four slots are consecutive
    _mm256_storeu_pd(out, _mm256_permute2f128_pd(xy_lo, z0_lo, 0x20));
    _mm256_storeu_pd(out + 4, _mm256_permute2f128_pd(xy_hi, z0_hi, 0x20));
    _mm256_storeu_pd(out + 8, _mm256_permute2f128_pd(xy_lo, z0_lo, 0x31));
    _mm256_storeu_pd(out + 12, _mm256_permute2f128_pd(xy_hi, z0_hi, 0x31));
    // advance_damper_length: D + dt Ddot, a multiply and then an add, as the scalar code.
    const __m256d advanced = _mm256_add_pd(damper, _mm256_mul_pd(dt, rate));
    if (next) next_sums = _mm256_add_pd(next_sums, advanced);
    if constexpr (in_place) {
      if (damper_rate) _mm256_storeu_pd(damper_rate + q, rate);
      if (stream_next) {
        _mm_stream_pd(next + q, _mm256_castpd256_pd128(advanced));
        _mm_stream_pd(next + q + 2, _mm256_extractf128_pd(advanced, 1));
      } else if (next) {
        _mm256_storeu_pd(next + q, advanced);
      }
    } else {
      alignas(32) double rates[4], nexts[4];
      _mm256_store_pd(rates, rate);
      if (damper_rate)
        for (int j = 0; j < 4; ++j)
          damper_rate[element[q + j]] = rates[j];
      if (next) {
        _mm256_store_pd(nexts, advanced);
        for (int j = 0; j < 4; ++j)
          next[element[q + j]] = nexts[j];
      }
    }
    // min(x, m) is "x < m ? x : m", as PassExtremes::note's std::min(m, x).
    min_length = _mm256_min_pd(l, min_length);
    min_damper = _mm256_min_pd(damper, min_damper);
    min_voigt = _mm256_min_pd(voigt, min_voigt);
  }
  alignas(32) double lanes[4][4];
  _mm256_store_pd(lanes[0], min_length);
  _mm256_store_pd(lanes[1], min_damper);
  _mm256_store_pd(lanes[2], min_voigt);
  _mm256_store_pd(lanes[3], next_sums);
  next_sum += (lanes[3][0] + lanes[3][1]) + (lanes[3][2] + lanes[3][3]);
  for (int j = 0; j < 4; ++j) {
    seen.min_length = std::min(seen.min_length, lanes[0][j]);
    seen.min_damper_length = std::min(seen.min_damper_length, lanes[1][j]);
    seen.min_voigt_length = std::min(seen.min_voigt_length, lanes[2][j]);
  }
}

}  // namespace

RHEOSIM_TARGET_AVX2 void element_pass_avx2(const ForceEngine::Tables& t,
                                           const ForceEngine::Tables::TermPlace& place,
                                           std::size_t begin, std::size_t end,
                                           const double* damper_length, double* damper_rate,
                                           PassExtremes& seen, double& next_sum) {
  if (t.in_place)
    element_pass<true>(t, place, begin, end, damper_length, damper_rate, seen, next_sum);
  else
    element_pass<false>(t, place, begin, end, damper_length, damper_rate, seen, next_sum);
}

namespace {

// The term an entry names with its sign for the point: the four reals at entry & 3 are the
// start's sign mask (from 0) or the end's (from kEndEntry).
RHEOSIM_TARGET_AVX2 __m256d signed_term(const double* term, const double* sign_masks,
                                        std::uint32_t entry) {
  return _mm256_xor_pd(_mm256_loadu_pd(term + (entry & ~3u)),
                       _mm256_loadu_pd(sign_masks + (entry & 3u)));
}

}  // namespace

RHEOSIM_TARGET_AVX2 void gather_groups_avx2(const ForceEngine::Tables& t,
                                            const std::uint32_t* groups, std::size_t count,
                                            double* force) {
  constexpr std::size_t G = ForceEngine::Tables::kGroup;
  static_assert(G == 4, "four accumulators below");
  // A start takes -f e, the term with its sign bits flipped: f + (-t) is f - t, bit for bit.
  // The four reals at entry & 3 are the start's mask (from 0) or the end's (from kEndEntry).
  static_assert(ForceEngine::Tables::kEndEntry == 3, "the masks below");
  alignas(64) static constexpr double kSignMasks[7] = {-0.0, -0.0, -0.0, 0.0, 0.0, 0.0, 0.0};
  const __m256i first3 = _mm256_setr_epi64x(-1, -1, -1, 0);
  const double* term = t.term.data();  // locals, as in the element pass
  const std::uint32_t* group_entry = t.group_entry.data();
  const std::uint32_t* group_start = t.group_start.data();
  const std::uint32_t* point_order = t.point_order.data();
  const std::size_t points = t.points;
  for (std::size_t n = 0; n < count; ++n) {
    const std::uint32_t g = groups[n];
    // Each point's sum from +0 (the records' fourth real is a zero pad and stays one).
    __m256d sum[G] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(),
                      _mm256_setzero_pd()};
    const std::uint32_t* entry = group_entry + group_start[g];
    const std::uint32_t* last = group_entry + group_start[g + 1];
    for (; entry != last; entry += G)
      for (std::size_t l = 0; l < G; ++l)
        sum[l] = _mm256_add_pd(sum[l], signed_term(term, kSignMasks, entry[l]));
    for (std::size_t l = 0; l < G; ++l) {
      const std::size_t i = g * G + l;
      if (i >= points) break;
      _mm256_maskstore_pd(force + 3 * static_cast<std::size_t>(point_order[i]), first3, sum[l]);
    }
  }
}

}  // namespace rheosim
