// The fixed-point element circuit, eight elements at a time (fixed_element_batch.hpp). Compiled
// with -mavx512f -mavx512dq; called only where the processor has both. The exact values are the
// scalar kernels' (fixed_kernels.hpp): products in 128 bits as four 32 x 32-bit partial
// products, sums in int64 with their overflow tested; every condition under which a scalar
// kernel would saturate or leave its int64 path marks the lane.

// GCC 12 reports the intrinsics' own _mm512_undefined_epi32() sources as uninitialised where
// they are inlined; the instructions never read them.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <immintrin.h>

#include "hw/datapath/fixed_element_batch.hpp"

namespace rheosim::hw {

namespace {

// Every helper inlined: a call would pass its vectors through the stack.
#define RHEOSIM_INLINE inline __attribute__((always_inline))

using V = __m512i;
using Mask = __mmask8;

// A 128-bit value per lane, two's complement in hi:lo.
struct Wide {
  V hi, lo;
};

RHEOSIM_INLINE V all(std::int64_t x) {
  return _mm512_set1_epi64(x);
}
RHEOSIM_INLINE __m128i count(int bits) {
  return _mm_cvtsi32_si128(bits);
}
// The lanes whose sign bit is set.
RHEOSIM_INLINE Mask negative(V x) {
  return _mm512_movepi64_mask(x);
}

// The unsigned 128-bit product of a and b.
RHEOSIM_INLINE Wide multiply_unsigned(V a, V b) {
  const V low32 = all(0xffffffff);
  const V ah = _mm512_srli_epi64(a, 32), bh = _mm512_srli_epi64(b, 32);
  const V p00 = _mm512_mul_epu32(a, b), p01 = _mm512_mul_epu32(a, bh);
  const V p10 = _mm512_mul_epu32(ah, b), p11 = _mm512_mul_epu32(ah, bh);
  // Bits 32..95 gathered below 2^34: no carry is lost.
  const V middle =
      _mm512_add_epi64(_mm512_add_epi64(_mm512_srli_epi64(p00, 32), _mm512_and_si512(p01, low32)),
                       _mm512_and_si512(p10, low32));
  Wide w;
  w.lo = _mm512_or_si512(_mm512_slli_epi64(middle, 32), _mm512_and_si512(p00, low32));
  w.hi =
      _mm512_add_epi64(_mm512_add_epi64(p11, _mm512_srli_epi64(p01, 32)),
                       _mm512_add_epi64(_mm512_srli_epi64(p10, 32), _mm512_srli_epi64(middle, 32)));
  return w;
}

// The signed product: the unsigned one less 2^64 b where a < 0 and 2^64 a where b < 0.
RHEOSIM_INLINE Wide multiply(V a, V b) {
  Wide w = multiply_unsigned(a, b);
  const V fix = _mm512_add_epi64(_mm512_and_si512(_mm512_srai_epi64(a, 63), b),
                                 _mm512_and_si512(_mm512_srai_epi64(b, 63), a));
  w.hi = _mm512_sub_epi64(w.hi, fix);
  return w;
}

// Lanes outside [min, max]; none for a 64-bit format, whose range is every int64.
RHEOSIM_INLINE Mask out_of_range(V r, std::int64_t min, std::int64_t max) {
  if (max == INT64_MAX && min == INT64_MIN) return 0;
  return static_cast<Mask>(_mm512_cmpgt_epi64_mask(r, all(max)) |
                           _mm512_cmplt_epi64_mask(r, all(min)));
}

// FixedRounder's 64-bit-shift path: (p + half) >> shift, which must fit in 64 bits and in
// [min, max].
RHEOSIM_INLINE V round_product(Wide p, const FixedBatchMultiplier& k, Mask& marked) {
  const V lo = _mm512_add_epi64(p.lo, all(k.half));
  const Mask carry = _mm512_cmplt_epu64_mask(lo, p.lo);
  const V hi = _mm512_mask_add_epi64(p.hi, carry, p.hi, all(1));
  const V r = _mm512_or_si512(_mm512_srl_epi64(lo, count(k.shift)),
                              _mm512_sll_epi64(hi, count(64 - k.shift)));
  marked |=
      _mm512_cmpneq_epi64_mask(_mm512_sra_epi64(hi, count(k.shift)), _mm512_srai_epi64(r, 63));
  marked |= out_of_range(r, k.min, k.max);
  return r;
}

RHEOSIM_INLINE V mul(V a, V b, const FixedBatchMultiplier& k, Mask& marked) {
#if defined(__AVX512IFMA__)
  // Operands below 2^52 in magnitude (all lanes, else the general product): the magnitude's
  // product |p| = h 2^52 + l (h, l < 2^52) from two 52-bit multiply-adds. Truncating |p| + half
  // gives the floor of p + half for p >= 0; for p < 0, -(|p| + 2^s - 1 - half) >> s is that
  // floor. The bias (below 2^s) is added to l by the multiply-add itself, and the shift is
  // taken in the radix 2^52: for s <= 52, (h 2^52 + l) >> s = h 2^(52 - s) + (l >> s); for
  // s > 52, (h + (l >> 52)) >> (s - 52).
  const V ma = _mm512_abs_epi64(a), mb = _mm512_abs_epi64(b);
  if (_mm512_test_epi64_mask(_mm512_or_si512(ma, mb), all(-(std::int64_t(1) << 52))) == 0) {
    const Mask minus = negative(_mm512_xor_si512(a, b));  // a zero product: either way 0
    const V bias = _mm512_mask_blend_epi64(minus, all(k.half), all(k.half_negative));
    const V lo = _mm512_madd52lo_epu64(bias, ma, mb);
    const V hi = _mm512_madd52hi_epu64(_mm512_setzero_si512(), ma, mb);
    V q;
    if (k.shift <= 52) {
      // h > 2^(s + 11) puts the result above 2^63, beyond either bound; otherwise h 2^(52 - s)
      // <= 2^63 and l >> s <= 2^(52 - s): the sum does not wrap. As h <= 2^52 - 2 (the largest
      // product is (2^52 - 1)^2), from s = 40 on the sum stays below 2^64 and the comparison
      // with the bound below is all the test there is to make.
      if (k.shift < 40)
        marked |= _mm512_cmpgt_epu64_mask(hi, all(std::int64_t(1) << (k.shift + 11)));
      q = _mm512_add_epi64(_mm512_sll_epi64(hi, count(52 - k.shift)),
                           _mm512_srl_epi64(lo, count(k.shift)));
    } else {
      q = _mm512_srl_epi64(_mm512_add_epi64(hi, _mm512_srli_epi64(lo, 52)), count(k.shift - 52));
    }
    marked |= _mm512_cmpgt_epu64_mask(
        q, _mm512_mask_blend_epi64(minus, all(k.max), all(k.magnitude_of_min)));
    return _mm512_mask_sub_epi64(q, minus, _mm512_setzero_si512(), q);
  }
#endif
  return round_product(multiply(a, b), k, marked);
}

// x 2^s, marked where it leaves int64 (FixedAdder's int64 path then falls back).
RHEOSIM_INLINE V scale(V x, int s, Mask& marked) {
  if (s == 0) return x;
  const V y = _mm512_sll_epi64(x, count(s));
  marked |= _mm512_cmpneq_epi64_mask(_mm512_sra_epi64(y, count(s)), x);
  return y;
}

// FixedAdder::finish: an exact int64 value rounded by `shift` bits into [min, max].
RHEOSIM_INLINE V finish(V exact, const FixedBatchAdder& k, Mask& marked) {
  if (k.shift > 0) {
    const V biased = _mm512_add_epi64(exact, all(k.half));
    if (!k.cannot_overflow)
      marked |= negative(_mm512_andnot_si512(exact, biased));  // half >= 0: overflow only upward
    exact = _mm512_sra_epi64(biased, count(k.shift));
  }
  marked |= out_of_range(exact, k.min, k.max);
  return exact;
}

RHEOSIM_INLINE V add(V a, V b, const FixedBatchAdder& k, Mask& marked) {
  const V x = scale(a, k.scale_a, marked), y = scale(b, k.scale_b, marked);
  const V s = _mm512_add_epi64(x, y);
  if (!k.cannot_overflow)
    marked |= negative(_mm512_and_si512(_mm512_xor_si512(x, s), _mm512_xor_si512(y, s)));
  return finish(s, k, marked);
}

RHEOSIM_INLINE V sub(V a, V b, const FixedBatchAdder& k, Mask& marked) {
  const V x = scale(a, k.scale_a, marked), y = scale(b, k.scale_b, marked);
  const V d = _mm512_sub_epi64(x, y);
  if (!k.cannot_overflow)
    marked |= negative(_mm512_and_si512(_mm512_xor_si512(x, y), _mm512_xor_si512(x, d)));
  return finish(d, k, marked);
}

// FixedAdder::add3 for operands of one format (no scaling): a + b + c, rounded once.
V add3(V a, V b, V c, const FixedBatchAdder& k, Mask& marked) {
  const V ab = _mm512_add_epi64(a, b);
  marked |= negative(_mm512_and_si512(_mm512_xor_si512(a, ab), _mm512_xor_si512(b, ab)));
  const V abc = _mm512_add_epi64(ab, c);
  marked |= negative(_mm512_and_si512(_mm512_xor_si512(ab, abc), _mm512_xor_si512(c, abc)));
  return finish(abc, k, marked);
}

// FixedSquareRoot for radicands whose root a double places within a unit. The double root
// of m = a 2^shift has a relative error below 2^-52 (a rounded to a double, then the rounded
// root), so below 2^50 it is within 1/4 of sqrt(m): its integer part r is floor(sqrt(m)) or one
// off either way, and |m - r^2| < 1.25 (2 sqrt(m) + 1) < 2^52. The remainder is then exact from
// the low 64 bits of m and r^2 (one 64-bit multiply). A candidate one high (the double rounded
// up to the next integer) is corrected; one low, which the rounding all but rules out (the
// error stays within half a unit in the last place of the root), fails the check of
// 0 <= m - r^2 <= 2 r, the definition of floor(sqrt(m)), and is marked.
RHEOSIM_INLINE V square_root(V a, const FixedElementBatchPlan& p, Mask& marked) {
  const V zero = _mm512_setzero_si512(), one = all(1);
  marked |= _mm512_cmple_epi64_mask(a, zero);  // 0 and below: the scalar kernel's own cases
  const __m512d approx =
      _mm512_sqrt_pd(_mm512_mul_pd(_mm512_cvtepi64_pd(a), _mm512_set1_pd(p.root_scale)));
  marked |= static_cast<Mask>(~_mm512_cmp_pd_mask(approx, _mm512_set1_pd(0x1p50), _CMP_LT_OQ));
  V r = _mm512_cvttpd_epi64(approx);
  // m - r^2 modulo 2^64 (the shift is at most 63).
  V rest = _mm512_sub_epi64(_mm512_sll_epi64(a, count(p.root_shift)), _mm512_mullo_epi64(r, r));
  // Below: (r - 1)^2 = r^2 - 2r + 1, the rest grows by 2r - 1.
  const Mask below = negative(rest);
  rest = _mm512_mask_add_epi64(rest, below, rest, _mm512_sub_epi64(_mm512_add_epi64(r, r), one));
  r = _mm512_mask_sub_epi64(r, below, r, one);
  // 0 <= rest <= 2r in one unsigned comparison.
  marked |= _mm512_cmpgt_epu64_mask(rest, _mm512_add_epi64(r, r));
  // Nearest: sqrt(m) >= r + 1/2 exactly when m > r^2 + r.
  if (p.nearest) r = _mm512_mask_add_epi64(r, _mm512_cmpgt_epi64_mask(rest, r), r, one);
  marked |= _mm512_cmpgt_epi64_mask(r, all(p.root_max));
  return r;
}

// FixedReciprocal for quotients a double places within a unit: q = floor(2^k / b) checked by
// its remainder (0 <= 2^k - q b < b), then rounded. The double quotient's relative error is
// below 2^-52 too, so below 2^50 it is within 1/4 of 2^k / b, q is one off at most and
// |2^k - q b| < 1.25 b: below 2^63 for b < 2^62 (larger b are marked), so the remainder is
// exact from the low 64 bits of 2^k and q b. As with the root, a quotient one high is
// corrected and one low (not seen) is marked by the check.
RHEOSIM_INLINE V reciprocal(V b, const FixedElementBatchPlan& p, Mask& marked) {
  const V zero = _mm512_setzero_si512(), one = all(1);
  marked |= _mm512_cmple_epi64_mask(b, zero);
  marked |= _mm512_test_epi64_mask(b, all(std::int64_t(1) << 62));  // b >= 2^62 where b > 0
  const __m512d estimate =
      _mm512_div_pd(_mm512_set1_pd(p.reciprocal_numerator), _mm512_cvtepi64_pd(b));
  marked |= static_cast<Mask>(~(_mm512_cmp_pd_mask(estimate, _mm512_set1_pd(1.0), _CMP_GE_OQ) &
                                _mm512_cmp_pd_mask(estimate, _mm512_set1_pd(0x1p50), _CMP_LT_OQ)));
  V q = _mm512_cvttpd_epi64(estimate);
  V rest = _mm512_sub_epi64(all(p.reciprocal_numerator_lo), _mm512_mullo_epi64(q, b));
  const Mask below = negative(rest);
  rest = _mm512_mask_add_epi64(rest, below, rest, b);
  q = _mm512_mask_sub_epi64(q, below, q, one);
  // 0 <= rest < b in one unsigned comparison.
  marked |= _mm512_cmpge_epu64_mask(rest, b);
  // Nearest, ties toward +infinity: 2 rest >= b (rest < b < 2^62: no overflow).
  if (p.nearest)
    q = _mm512_mask_add_epi64(q, _mm512_cmpge_epi64_mask(_mm512_add_epi64(rest, rest), b), q, one);
  marked |= _mm512_cmpgt_epi64_mask(q, all(p.reciprocal_max));
  return q;
}

// Components 0, 1 and 2 of the eight points at base + at[0 .. 7] (each 3 * a point index),
// one vector per component: eight loads of three values and a transpose, which take less
// time here than three gathers.
RHEOSIM_INLINE void load_points(const std::int64_t* base, const std::int32_t* at, V out[3]) {
  // Lanes 0-2 of a row; the masked load reads nothing past the point.
  auto row = [&](int e) {
    return _mm512_castsi512_si256(_mm512_maskz_loadu_epi64(static_cast<Mask>(0x7), base + at[e]));
  };
  auto rows = [&](int e) {
    return _mm512_inserti64x4(_mm512_castsi256_si512(row(e)), row(e + 4), 1);
  };
  // (x y z -) of points e and e + 4 in the two halves.
  const V r0 = rows(0), r1 = rows(1), r2 = rows(2), r3 = rows(3);
  const V xz01 = _mm512_unpacklo_epi64(r0, r1), y01 = _mm512_unpackhi_epi64(r0, r1);
  const V xz23 = _mm512_unpacklo_epi64(r2, r3), y23 = _mm512_unpackhi_epi64(r2, r3);
  const V first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const V second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  out[0] = _mm512_permutex2var_epi64(xz01, first, xz23);
  out[1] = _mm512_permutex2var_epi64(y01, first, y23);
  out[2] = _mm512_permutex2var_epi64(xz01, second, xz23);
}

// The inverse: (x0 y0 z0 x1 y1 z1 ... z7) from the x, y and z vectors, in three stores. Output
// vector k holds entries 8 k .. 8 k + 7, entry i being component i % 3 of point i / 3; each is
// x and y merged first, then z.
RHEOSIM_INLINE void store_interleaved(const V in[3], std::int64_t* out) {
  const V xy[3] = {_mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10),
                   _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5),
                   _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0)};
  const V with_z[3] = {_mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7),
                       _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7),
                       _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15)};
  for (int k = 0; k < 3; ++k)
    _mm512_storeu_si512(out + 8 * k,
                        _mm512_permutex2var_epi64(_mm512_permutex2var_epi64(in[0], xy[k], in[1]),
                                                  with_z[k], in[2]));
}

#if defined(__AVX512IFMA__)
#define RHEOSIM_ELEMENT_BATCH fixed_element_batch_avx512_ifma
#define RHEOSIM_ELEMENT_BATCH_PAIR fixed_element_batch_pair_avx512_ifma
#define RHEOSIM_BATCH_MULTIPLY fixed_batch_multiply_avx512_ifma
#define RHEOSIM_BATCH_SQUARE_ROOT fixed_batch_square_root_avx512_ifma
#define RHEOSIM_BATCH_RECIPROCAL fixed_batch_reciprocal_avx512_ifma
#else
#define RHEOSIM_ELEMENT_BATCH fixed_element_batch_avx512
#define RHEOSIM_ELEMENT_BATCH_PAIR fixed_element_batch_pair_avx512
#define RHEOSIM_BATCH_MULTIPLY fixed_batch_multiply_avx512
#define RHEOSIM_BATCH_SQUARE_ROOT fixed_batch_square_root_avx512
#define RHEOSIM_BATCH_RECIPROCAL fixed_batch_reciprocal_avx512
#endif
// G groups of eight elements k + 8 g .. k + 8 g + 7 side by side, each step for all of them,
// so that one group's long chain (root, reciprocal, products) overlaps the others'.
template <int G>
RHEOSIM_INLINE unsigned element_groups(const FixedElementBatchPlan& p,
                                       const FixedElementBatchData& t, std::size_t k,
                                       std::int64_t* terms, std::int64_t* rate) {
  Mask marked[G] = {};
  V d[G][3], dv[G][3], l[G], inv_l[G], damper[G], voigt_length[G], damper_rate[G], term[G][3];
  for (int g = 0; g < G; ++g) {
    const std::size_t e = k + 8 * static_cast<std::size_t>(g);
    V xs[3], xe[3], vs[3], ve[3];
    load_points(t.x, t.start3 + e, xs), load_points(t.x, t.end3 + e, xe);
    load_points(t.v, t.start3 + e, vs), load_points(t.v, t.end3 + e, ve);
    for (int c = 0; c < 3; ++c) {
      d[g][c] = sub(xe[c], xs[c], p.position_difference, marked[g]);
      dv[g][c] = sub(ve[c], vs[c], p.velocity_difference, marked[g]);
    }
  }
  const FixedBatchMultiplier& product = p.intermediate_product;
  for (int g = 0; g < G; ++g) {
    Mask& m = marked[g];
    const V squared = add3(mul(d[g][0], d[g][0], product, m), mul(d[g][1], d[g][1], product, m),
                           mul(d[g][2], d[g][2], product, m), p.intermediate_sum, m);
    l[g] = square_root(squared, p, m);
  }
  for (int g = 0; g < G; ++g)
    inv_l[g] = reciprocal(l[g], p, marked[g]);
  const FixedBatchMultiplier& material_product = p.material_product;
  for (int g = 0; g < G; ++g) {
    Mask& m = marked[g];
    const std::size_t e = k + 8 * static_cast<std::size_t>(g);
    const V closing = add3(mul(d[g][0], dv[g][0], product, m), mul(d[g][1], dv[g][1], product, m),
                           mul(d[g][2], dv[g][2], product, m), p.intermediate_sum, m);
    const V ldot = mul(closing, inv_l[g], product, m);
    damper[g] = _mm512_loadu_si512(t.damper + e);
    voigt_length[g] = sub(l[g], damper[g], p.length_difference, m);
    const V stretch =
        sub(voigt_length[g], _mm512_loadu_si512(t.natural_length + e), p.length_difference, m);
    const V k1 = _mm512_loadu_si512(t.k1 + e), c1 = _mm512_loadu_si512(t.c1 + e);
    const V c2 = _mm512_loadu_si512(t.c2 + e), inv = _mm512_loadu_si512(t.inv_c1_plus_c2 + e);
    const V drive = add(mul(k1, stretch, material_product, m), mul(c1, ldot, material_product, m),
                        p.intermediate_sum, m);
    damper_rate[g] = mul(inv, drive, material_product, m);
    // f = -c2 Ddot as (-c2) Ddot, the same exact product; -c2 wraps only for INT64_MIN.
    m |= _mm512_cmpeq_epi64_mask(c2, all(INT64_MIN));
    const V f =
        mul(_mm512_sub_epi64(_mm512_setzero_si512(), c2), damper_rate[g], material_product, m);
    const V f_over_l = mul(f, inv_l[g], product, m);
    for (int c = 0; c < 3; ++c)
      term[g][c] = mul(f_over_l, d[g][c], p.force_output, m);
  }
  unsigned all_marked = 0;
  for (int g = 0; g < G; ++g) {
    Mask& m = marked[g];
    // The scalar circuit's checks: a collapse, and D outside (0, l).
    const V zero = _mm512_setzero_si512();
    m |= _mm512_cmplt_epi64_mask(l[g], all(p.min_length));
    m |= _mm512_cmple_epi64_mask(damper[g], zero);
    m |= _mm512_cmple_epi64_mask(voigt_length[g], zero);
    store_interleaved(term[g], terms + 24 * g);
    _mm512_storeu_si512(rate + 8 * g, damper_rate[g]);
    all_marked |= static_cast<unsigned>(m) << (8 * g);
  }
  return all_marked;
}

}  // namespace

// The sequence of FixedDatapath::element_circuit, operation for operation.
unsigned RHEOSIM_ELEMENT_BATCH(const FixedElementBatchPlan& p, const FixedElementBatchData& t,
                               std::size_t k, std::int64_t terms[24], std::int64_t rate[8]) {
  return element_groups<1>(p, t, k, terms, rate);
}
unsigned RHEOSIM_BATCH_MULTIPLY(const FixedBatchMultiplier& k, const std::int64_t a[8],
                                const std::int64_t b[8], std::int64_t out[8]) {
  Mask marked = 0;
  _mm512_storeu_si512(out, mul(_mm512_loadu_si512(a), _mm512_loadu_si512(b), k, marked));
  return marked;
}
unsigned RHEOSIM_BATCH_SQUARE_ROOT(const FixedElementBatchPlan& p, const std::int64_t a[8],
                                   std::int64_t out[8]) {
  Mask marked = 0;
  _mm512_storeu_si512(out, square_root(_mm512_loadu_si512(a), p, marked));
  return marked;
}

unsigned RHEOSIM_BATCH_RECIPROCAL(const FixedElementBatchPlan& p, const std::int64_t b[8],
                                  std::int64_t out[8]) {
  Mask marked = 0;
  _mm512_storeu_si512(out, reciprocal(_mm512_loadu_si512(b), p, marked));
  return marked;
}

unsigned RHEOSIM_ELEMENT_BATCH_PAIR(const FixedElementBatchPlan& p, const FixedElementBatchData& t,
                                    std::size_t k, std::int64_t terms[48], std::int64_t rate[16]) {
  return element_groups<2>(p, t, k, terms, rate);
}

// The rest once, in the build without IFMA.
#if !defined(__AVX512IFMA__)
unsigned fixed_point_update_batch_avx512(const FixedNodeBatchPlan& p, std::int64_t* x,
                                         std::int64_t* v, const std::int64_t* force,
                                         const std::int64_t* external,
                                         const std::int64_t* dt_over_m, const std::int64_t* moves,
                                         std::int64_t dt, std::size_t i) {
  const std::size_t j = 3 * i;
  V new_x[3], new_v[3];
  Mask update[3];
  unsigned marked = 0;
  for (int g = 0; g < 3; ++g) {
    const std::size_t o = j + 8 * static_cast<std::size_t>(g);
    Mask m = 0;
    const V total =
        add(_mm512_loadu_si512(force + o), _mm512_loadu_si512(external + o), p.accumulator_sum, m);
    new_v[g] = add(_mm512_loadu_si512(v + o),
                   mul(total, _mm512_loadu_si512(dt_over_m + o), p.velocity_increment, m),
                   p.velocity_sum, m);
    new_x[g] = add(_mm512_loadu_si512(x + o), mul(new_v[g], all(dt), p.position_increment, m),
                   p.position_sum, m);
    update[g] = _mm512_test_epi64_mask(_mm512_loadu_si512(moves + o), all(1));
    if (m & update[g]) marked |= 1u << g;  // saturations in fixed points' lanes do not count
  }
  if (marked) return marked;
  for (int g = 0; g < 3; ++g) {
    const std::size_t o = j + 8 * static_cast<std::size_t>(g);
    _mm512_mask_storeu_epi64(v + o, update[g], new_v[g]);
    _mm512_mask_storeu_epi64(x + o, update[g], new_x[g]);
  }
  return 0;
}

unsigned fixed_damper_update_batch_avx512(const FixedNodeBatchPlan& p, std::int64_t* damper,
                                          const std::int64_t* damper_rate, std::int64_t dt,
                                          std::size_t k) {
  Mask marked = 0;
  const V d = add(_mm512_loadu_si512(damper + k),
                  mul(_mm512_loadu_si512(damper_rate + k), all(dt), p.damper_increment, marked),
                  p.damper_sum, marked);
  if (marked) return marked;
  _mm512_storeu_si512(damper + k, d);
  return 0;
}

void fixed_widen_avx512(const std::int64_t* from, std::size_t count, double resolution,
                        double* to) {
  const __m512d scale = _mm512_set1_pd(resolution);
  std::size_t j = 0;
  for (; j + 8 <= count; j += 8)
    _mm512_storeu_pd(to + j,
                     _mm512_mul_pd(_mm512_cvtepi64_pd(_mm512_loadu_si512(from + j)), scale));
  const Mask rest = static_cast<Mask>((1u << (count - j)) - 1);
  _mm512_mask_storeu_pd(
      to + j, rest,
      _mm512_mul_pd(_mm512_cvtepi64_pd(_mm512_maskz_loadu_epi64(rest, from + j)), scale));
}

std::uint64_t fixed_max_magnitude_avx512(const std::int64_t* values, std::size_t count) {
  V largest = _mm512_setzero_si512();
  std::size_t j = 0;
  for (; j + 8 <= count; j += 8)
    largest = _mm512_max_epu64(largest, _mm512_abs_epi64(_mm512_loadu_si512(values + j)));
  const Mask rest = static_cast<Mask>((1u << (count - j)) - 1);
  largest = _mm512_max_epu64(largest, _mm512_abs_epi64(_mm512_maskz_loadu_epi64(rest, values + j)));
  return _mm512_reduce_max_epu64(largest);
}

#endif

}  // namespace rheosim::hw
