// The fixed-point element circuit eight elements at a time with AVX2 (two groups of four lanes,
// stage by stage), for processors without AVX-512: the same operations and marks as the AVX-512
// batch (fixed_element_batch_avx512.cpp), each AVX-512 instruction it lacks written out: 64-bit
// arithmetic shifts, unsigned comparisons, absolute values, the 64 x 64-bit products (four
// 32 x 32-bit partial products), the conversions to and from double. Its shapes: products
// shifted by 1..63 (FixedElementBatchPlan::avx2_usable), roots and reciprocals whose double
// candidate is below 2^50 (other lanes are marked). Every function is marked for AVX2
// (RHEOSIM_TARGET_AVX2, as the rest of the program's AVX2 code) and called only where the
// processor has it; the file includes nothing with inline functions it shares with others.

#if defined(__x86_64__)

// The vectors pass between the functions of this file only, all inlined into AVX2 ones: the
// ABI of a vector argument without AVX enabled (GCC's note) never applies.
#pragma GCC diagnostic ignored "-Wpsabi"

#include <immintrin.h>

#include "hw/datapath/fixed_element_batch.hpp"

namespace rheosim::hw {

namespace {

#define RHEOSIM_AVX2 inline __attribute__((target("avx2"), always_inline))

using Y = __m256i;

RHEOSIM_AVX2 Y all(std::int64_t x) {
  return _mm256_set1_epi64x(x);
}
RHEOSIM_AVX2 Y zero() {
  return _mm256_setzero_si256();
}
RHEOSIM_AVX2 __m128i count(const FixedShiftCount& c) {
  return _mm_load_si128(reinterpret_cast<const __m128i*>(c.bits));
}
RHEOSIM_AVX2 __m128i count(int bits) {
  return _mm_cvtsi32_si128(bits);
}
// All ones in the lanes where x < 0.
RHEOSIM_AVX2 Y sign(Y x) {
  return _mm256_cmpgt_epi64(zero(), x);
}
// x >> n, arithmetic (n in 0..63): the logical shift with the sign's bits shifted in.
RHEOSIM_AVX2 Y sra(Y x, __m128i n, __m128i n_complement) {
  return _mm256_or_si256(_mm256_srl_epi64(x, n), _mm256_sll_epi64(sign(x), n_complement));
}
RHEOSIM_AVX2 Y sra(Y x, int n) {
  return sra(x, count(n), count(64 - n));
}
RHEOSIM_AVX2 Y abs64(Y x) {
  const Y s = sign(x);
  return _mm256_sub_epi64(_mm256_xor_si256(x, s), s);
}
// Unsigned a > b.
RHEOSIM_AVX2 Y gtu(Y a, Y b) {
  const Y bias = all(INT64_MIN);
  return _mm256_cmpgt_epi64(_mm256_xor_si256(a, bias), _mm256_xor_si256(b, bias));
}
// a b modulo 2^64.
RHEOSIM_AVX2 Y mullo(Y a, Y b) {
  const Y cross = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), b),
                                   _mm256_mul_epu32(a, _mm256_srli_epi64(b, 32)));
  return _mm256_add_epi64(_mm256_mul_epu32(a, b), _mm256_slli_epi64(cross, 32));
}
// A uint64 to double, rounded once: its high and low 32 bits as exact doubles (the 2^84 and
// 2^52 magic numbers), and their sum rounded as a conversion rounds. (The callers' operands
// are positive; other lanes are marked.)
RHEOSIM_AVX2 __m256d to_double(Y x) {
  const Y low = _mm256_blend_epi32(x, _mm256_castpd_si256(_mm256_set1_pd(0x1p52)), 0xaa);
  const Y high =
      _mm256_or_si256(_mm256_srli_epi64(x, 32), _mm256_castpd_si256(_mm256_set1_pd(0x1p84)));
  const __m256d h = _mm256_sub_pd(_mm256_castsi256_pd(high), _mm256_set1_pd(0x1p84 + 0x1p52));
  return _mm256_add_pd(h, _mm256_castsi256_pd(low));
}
// A double in [0, 2^51) to the nearest int64 (the callers' corrections take either neighbour).
RHEOSIM_AVX2 Y to_int(__m256d d) {
  const __m256d magic = _mm256_set1_pd(0x1p52);
  return _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(d, magic)), _mm256_castpd_si256(magic));
}

// The lanes' marks, as the AVX-512 batch gathers them: nonzero lanes of `nonzero`, lanes with
// the sign bit set in `negative`.
struct Marks {
  __attribute__((target("avx2"))) Marks()
      : nonzero(_mm256_setzero_si256()), negative(_mm256_setzero_si256()) {}
  Y nonzero, negative;
};
RHEOSIM_AVX2 void mark_nonzero(Marks& m, Y x) {
  m.nonzero = _mm256_or_si256(m.nonzero, x);
}
RHEOSIM_AVX2 void mark_negative(Marks& m, Y x) {
  m.negative = _mm256_or_si256(m.negative, x);
}
RHEOSIM_AVX2 void mark_unequal(Marks& m, Y a, Y b) {
  mark_nonzero(m, _mm256_xor_si256(a, b));
}
// All-ones lanes (a comparison's result).
RHEOSIM_AVX2 void mark_lanes(Marks& m, Y lanes) {
  mark_negative(m, lanes);
}
RHEOSIM_AVX2 void mark_outside(Marks& m, Y r, const FixedRange& range) {
  mark_nonzero(m, _mm256_srl_epi64(_mm256_add_epi64(r, all(range.offset)), count(range.bits)));
}
RHEOSIM_AVX2 unsigned resolve(const Marks& m) {
  const Y nonzero = _mm256_cmpeq_epi64(m.nonzero, zero());  // all ones where nothing
  const Y marked = _mm256_or_si256(_mm256_xor_si256(nonzero, all(-1)), m.negative);
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(marked)));
}

// The signed 128-bit product a b as hi:lo, from four 32 x 32-bit partial products.
RHEOSIM_AVX2 void multiply(Y a, Y b, Y& hi, Y& lo) {
  const Y low32 = all(0xffffffff);
  const Y ah = _mm256_srli_epi64(a, 32), bh = _mm256_srli_epi64(b, 32);
  const Y p00 = _mm256_mul_epu32(a, b), p01 = _mm256_mul_epu32(a, bh);
  const Y p10 = _mm256_mul_epu32(ah, b), p11 = _mm256_mul_epu32(ah, bh);
  const Y middle =
      _mm256_add_epi64(_mm256_add_epi64(_mm256_srli_epi64(p00, 32), _mm256_and_si256(p01, low32)),
                       _mm256_and_si256(p10, low32));
  lo = _mm256_or_si256(_mm256_slli_epi64(middle, 32), _mm256_and_si256(p00, low32));
  hi =
      _mm256_add_epi64(_mm256_add_epi64(p11, _mm256_srli_epi64(p01, 32)),
                       _mm256_add_epi64(_mm256_srli_epi64(p10, 32), _mm256_srli_epi64(middle, 32)));
  // Unsigned to signed: less 2^64 b where a < 0 and 2^64 a where b < 0.
  hi = _mm256_sub_epi64(
      hi, _mm256_add_epi64(_mm256_and_si256(sign(a), b), _mm256_and_si256(sign(b), a)));
}

// FixedRounder's 64-bit-shift path (shifts 1..63): (p + half) >> shift, which must fit in
// 64 bits and in the destination.
RHEOSIM_AVX2 Y mul(Y a, Y b, const FixedBatchMultiplier& k, Marks& m) {
  Y hi, lo;
  multiply(a, b, hi, lo);
  const Y biased = _mm256_add_epi64(lo, all(k.half));
  hi = _mm256_sub_epi64(hi, gtu(lo, biased));  // the carry: all ones is -1
  const __m128i s = count(k.by_shift), rest = count(k.by_64_less_shift);
  const Y r = _mm256_or_si256(_mm256_srl_epi64(biased, s), _mm256_sll_epi64(hi, rest));
  mark_unequal(m, sra(hi, s, rest), sra(r, 63));
  if (k.range_checked) mark_outside(m, r, k.range);
  return r;
}

RHEOSIM_AVX2 Y scale(Y x, int s, const FixedShiftCount& by, Marks& m) {
  if (s == 0) return x;
  const Y y = _mm256_sll_epi64(x, count(by));
  mark_unequal(m, sra(y, s), x);
  return y;
}

RHEOSIM_AVX2 Y finish(Y exact, const FixedBatchAdder& k, Marks& m) {
  if (k.shift < 0) {
    mark_outside(m, exact, k.range);
    return _mm256_sll_epi64(exact, count(k.by_shift));
  }
  if (k.shift > 0) {
    const Y biased = _mm256_add_epi64(exact, all(k.half));
    if (!k.cannot_overflow) mark_negative(m, _mm256_andnot_si256(exact, biased));
    exact = sra(biased, k.shift);
  }
  if (k.range_checked) mark_outside(m, exact, k.range);
  return exact;
}

RHEOSIM_AVX2 Y add(Y a, Y b, const FixedBatchAdder& k, Marks& m) {
  const Y x = scale(a, k.scale_a, k.by_scale_a, m), y = scale(b, k.scale_b, k.by_scale_b, m);
  const Y s = _mm256_add_epi64(x, y);
  if (!k.cannot_overflow)
    mark_negative(m, _mm256_and_si256(_mm256_xor_si256(x, s), _mm256_xor_si256(y, s)));
  return finish(s, k, m);
}

RHEOSIM_AVX2 Y sub(Y a, Y b, const FixedBatchAdder& k, Marks& m) {
  const Y x = scale(a, k.scale_a, k.by_scale_a, m), y = scale(b, k.scale_b, k.by_scale_b, m);
  const Y d = _mm256_sub_epi64(x, y);
  if (!k.cannot_overflow)
    mark_negative(m, _mm256_and_si256(_mm256_xor_si256(x, y), _mm256_xor_si256(x, d)));
  return finish(d, k, m);
}

RHEOSIM_AVX2 Y add3(Y a, Y b, Y c, const FixedBatchAdder& k, Marks& m) {
  const Y ab = _mm256_add_epi64(a, b), abc = _mm256_add_epi64(ab, c);
  if (!k.cannot_overflow)
    mark_negative(
        m, _mm256_or_si256(_mm256_and_si256(_mm256_xor_si256(a, ab), _mm256_xor_si256(b, ab)),
                           _mm256_and_si256(_mm256_xor_si256(ab, abc), _mm256_xor_si256(c, abc))));
  return finish(abc, k, m);
}

// As the AVX-512 batch's square_root: the candidate, here rounded to the nearest integer, is
// floor(sqrt(m)) or one above (within 1/4 of the root below 2^50), the remainder exact modulo
// 2^64, anything else marked.
RHEOSIM_AVX2 Y square_root(Y a, const FixedElementBatchPlan& p, Marks& m) {
  const Y one = all(1);
  mark_lanes(m, _mm256_cmpgt_epi64(one, a));  // 0 and below
  const __m256d approx = _mm256_sqrt_pd(_mm256_mul_pd(to_double(a), _mm256_set1_pd(p.root_scale)));
  mark_lanes(m, _mm256_castpd_si256(_mm256_cmp_pd(approx, _mm256_set1_pd(0x1p50), _CMP_NLT_UQ)));
  Y r = to_int(approx);
  Y rest = _mm256_sub_epi64(_mm256_sll_epi64(a, count(p.root_shift)), mullo(r, r));
  const Y below = sign(rest);
  rest = _mm256_add_epi64(rest,
                          _mm256_and_si256(below, _mm256_sub_epi64(_mm256_add_epi64(r, r), one)));
  r = _mm256_add_epi64(r, below);  // -1 where below
  mark_lanes(m, gtu(rest, _mm256_add_epi64(r, r)));
  if (p.root_extra_bits > 0) {
    if (p.nearest) r = _mm256_add_epi64(r, all(std::int64_t(1) << (p.root_extra_bits - 1)));
    r = _mm256_srl_epi64(r, count(p.root_extra_bits));
  } else if (p.nearest) {
    r = _mm256_sub_epi64(r, _mm256_cmpgt_epi64(rest, r));  // + 1 where m > r^2 + r
  }
  mark_lanes(m, _mm256_cmpgt_epi64(r, all(p.root_max)));
  return r;
}

// As the AVX-512 batch's reciprocal below 2^50 (larger candidates are marked).
RHEOSIM_AVX2 Y reciprocal(Y b, const FixedElementBatchPlan& p, Marks& m) {
  const Y one = all(1);
  mark_lanes(m, _mm256_cmpgt_epi64(one, b));
  mark_lanes(m, _mm256_cmpgt_epi64(b, all((std::int64_t(1) << 62) - 1)));
  const __m256d estimate = _mm256_div_pd(_mm256_set1_pd(p.reciprocal_numerator), to_double(b));
  mark_lanes(m, _mm256_castpd_si256(
                    _mm256_or_pd(_mm256_cmp_pd(estimate, _mm256_set1_pd(1.0), _CMP_NGE_UQ),
                                 _mm256_cmp_pd(estimate, _mm256_set1_pd(0x1p50), _CMP_NLT_UQ))));
  Y q = to_int(estimate);
  Y rest = _mm256_sub_epi64(all(p.reciprocal_numerator_lo), mullo(q, b));
  const Y below = sign(rest);
  rest = _mm256_add_epi64(rest, _mm256_and_si256(below, b));
  q = _mm256_add_epi64(q, below);
  mark_lanes(m, _mm256_or_si256(gtu(rest, b), _mm256_cmpeq_epi64(rest, b)));  // rest >= b
  if (p.nearest)  // 2 rest >= b, ties toward +infinity
    q = _mm256_sub_epi64(
        q, _mm256_xor_si256(_mm256_cmpgt_epi64(b, _mm256_add_epi64(rest, rest)), all(-1)));
  mark_lanes(m, _mm256_cmpgt_epi64(q, all(p.reciprocal_max)));
  return q;
}

RHEOSIM_AVX2 Y load(const std::int64_t* a) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a));
}

// Components 0, 1 and 2 of the four points at base + at[0 .. 3]: four masked loads and a
// transpose.
RHEOSIM_AVX2 void load_points(const std::int64_t* base, const std::int32_t* at, Y out[3]) {
  const Y xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
  const Y r0 = _mm256_maskload_epi64(reinterpret_cast<const long long*>(base + at[0]), xyz);
  const Y r1 = _mm256_maskload_epi64(reinterpret_cast<const long long*>(base + at[1]), xyz);
  const Y r2 = _mm256_maskload_epi64(reinterpret_cast<const long long*>(base + at[2]), xyz);
  const Y r3 = _mm256_maskload_epi64(reinterpret_cast<const long long*>(base + at[3]), xyz);
  const Y t0 = _mm256_unpacklo_epi64(r0, r1), t1 = _mm256_unpackhi_epi64(r0, r1);  // x0 x1 z0 z1
  const Y t2 = _mm256_unpacklo_epi64(r2, r3), t3 = _mm256_unpackhi_epi64(r2, r3);
  out[0] = _mm256_permute2x128_si256(t0, t2, 0x20);
  out[1] = _mm256_permute2x128_si256(t1, t3, 0x20);
  out[2] = _mm256_permute2x128_si256(t0, t2, 0x31);
}

// G groups of four elements, stage by stage; the marks of group g in bits 4 g ..
template <int G>
RHEOSIM_AVX2 unsigned element_groups(const FixedElementBatchPlan& p, const FixedElementBatchData& t,
                                     std::size_t k, std::int64_t* terms, std::int64_t* rate) {
  Marks m[G];
  Y d[G][3], dv[G][3], l[G], inv_l[G];
  const FixedBatchMultiplier& product = p.d_squared_product;
  for (int g = 0; g < G; ++g) {
    const std::size_t e = k + 4 * static_cast<std::size_t>(g);
    Y xs[3], xe[3], vs[3], ve[3];
    load_points(t.x, t.start3 + e, xs), load_points(t.x, t.end3 + e, xe);
    load_points(t.v, t.start3 + e, vs), load_points(t.v, t.end3 + e, ve);
    for (int c = 0; c < 3; ++c) {
      d[g][c] = sub(xe[c], xs[c], p.position_difference, m[g]);
      dv[g][c] = sub(ve[c], vs[c], p.velocity_difference, m[g]);
    }
  }
  for (int g = 0; g < G; ++g) {
    const Y squared =
        add3(mul(d[g][0], d[g][0], product, m[g]), mul(d[g][1], d[g][1], product, m[g]),
             mul(d[g][2], d[g][2], product, m[g]), p.intermediate_sum, m[g]);
    l[g] = square_root(squared, p, m[g]);
  }
  for (int g = 0; g < G; ++g)
    inv_l[g] = reciprocal(l[g], p, m[g]);
  unsigned all_marked = 0;
  for (int g = 0; g < G; ++g) {
    Marks& mg = m[g];
    const std::size_t e = k + 4 * static_cast<std::size_t>(g);
    const FixedBatchMultiplier& d_dv = p.d_dv_product;
    const Y closing = add3(mul(d[g][0], dv[g][0], d_dv, mg), mul(d[g][1], dv[g][1], d_dv, mg),
                           mul(d[g][2], dv[g][2], d_dv, mg), p.d_dot_dv_sum, mg);
    const Y ldot = mul(closing, inv_l[g], p.length_rate_product, mg);
    const Y damper = load(t.damper + e);
    const Y voigt_length = sub(l[g], damper, p.length_difference, mg);
    const Y stretch = sub(voigt_length, load(t.natural_length + e), p.stretch_difference, mg);
    const FixedBatchMultiplier& material = p.spring_product;
    const Y drive = add(mul(load(t.k1 + e), stretch, material, mg),
                        mul(load(t.c1 + e), ldot, p.damping_product, mg), p.drive_sum, mg);
    const Y damper_rate = mul(load(t.inv_c1_plus_c2 + e), drive, p.damper_rate_product, mg);
    const Y c2 = load(t.c2 + e);
    mark_lanes(mg, _mm256_cmpeq_epi64(c2, all(INT64_MIN)));  // -c2 wraps
    const Y f = mul(_mm256_sub_epi64(zero(), c2), damper_rate, p.force_magnitude_product, mg);
    const Y f_over_l = mul(f, inv_l[g], p.force_over_length_product, mg);
    alignas(32) std::int64_t component[3][4];
    for (int c = 0; c < 3; ++c)
      _mm256_store_si256(reinterpret_cast<__m256i*>(component[c]),
                         mul(f_over_l, d[g][c], p.force_output, mg));
    mark_lanes(mg, _mm256_cmpgt_epi64(all(p.min_length), l[g]));  // a collapse
    mark_lanes(mg, _mm256_cmpgt_epi64(all(1), damper));           // D <= 0
    mark_lanes(mg, _mm256_cmpgt_epi64(all(1), voigt_length));     // l - D <= 0
    std::int64_t* out = terms + 12 * g;
    for (int e4 = 0; e4 < 4; ++e4)
      for (int c = 0; c < 3; ++c)
        out[3 * e4 + c] = component[c][e4];
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rate + 4 * g), damper_rate);
    all_marked |= resolve(mg) << (4 * g);
  }
  return all_marked;
}

}  // namespace

__attribute__((target("avx2"))) unsigned fixed_element_batch_avx2(const FixedElementBatchPlan& p,
                                                                  const FixedElementBatchData& t,
                                                                  std::size_t k,
                                                                  std::int64_t terms[24],
                                                                  std::int64_t rate[8]) {
  return element_groups<2>(p, t, k, terms, rate);
}

__attribute__((target("avx2"))) unsigned fixed_element_batch_pair_avx2(
    const FixedElementBatchPlan& p, const FixedElementBatchData& t, std::size_t k,
    std::int64_t terms[48], std::int64_t rate[16]) {
  return element_groups<2>(p, t, k, terms, rate) |
         element_groups<2>(p, t, k + 8, terms + 24, rate + 8) << 8;
}

__attribute__((target("avx2"))) unsigned fixed_batch_multiply_avx2(const FixedBatchMultiplier& k,
                                                                   const std::int64_t a[8],
                                                                   const std::int64_t b[8],
                                                                   std::int64_t out[8]) {
  unsigned marked = 0;
  for (int h = 0; h < 2; ++h) {
    Marks m;
    const Y r = mul(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 4 * h)),
                    _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * h)), k, m);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * h), r);
    marked |= resolve(m) << (4 * h);
  }
  return marked;
}

__attribute__((target("avx2"))) unsigned fixed_batch_add_avx2(const FixedBatchAdder& k,
                                                              const std::int64_t a[8],
                                                              const std::int64_t b[8],
                                                              bool subtract, std::int64_t out[8]) {
  unsigned marked = 0;
  for (int h = 0; h < 2; ++h) {
    Marks m;
    const Y x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 4 * h));
    const Y y = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * h));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 4 * h),
                        subtract ? sub(x, y, k, m) : add(x, y, k, m));
    marked |= resolve(m) << (4 * h);
  }
  return marked;
}

__attribute__((target("avx2"))) unsigned fixed_batch_square_root_avx2(
    const FixedElementBatchPlan& p, const std::int64_t a[8], std::int64_t out[8]) {
  unsigned marked = 0;
  for (int h = 0; h < 2; ++h) {
    Marks m;
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(out + 4 * h),
        square_root(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 4 * h)), p, m));
    marked |= resolve(m) << (4 * h);
  }
  return marked;
}

__attribute__((target("avx2"))) unsigned fixed_batch_reciprocal_avx2(const FixedElementBatchPlan& p,
                                                                     const std::int64_t b[8],
                                                                     std::int64_t out[8]) {
  unsigned marked = 0;
  for (int h = 0; h < 2; ++h) {
    Marks m;
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(out + 4 * h),
        reciprocal(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 4 * h)), p, m));
    marked |= resolve(m) << (4 * h);
  }
  return marked;
}

}  // namespace rheosim::hw

#endif
