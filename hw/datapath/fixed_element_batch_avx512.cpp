// The fixed-point element circuit, eight elements at a time (fixed_element_batch.hpp). Compiled
// with -mavx512f -mavx512dq; called only where the processor has both. The exact values are the
// scalar kernels' (fixed_kernels.hpp): products in one 64-bit multiply where the operands'
// bounds keep them within int64, else from IFMA's 52-bit multiply-adds or in 128 bits as four
// 32 x 32-bit partial products; sums in int64 with their overflow tested; every condition
// under which a scalar kernel would saturate or leave its int64 path marks the lane, except in
// the operations the plan finds `bounded` (the formats keep them in range, and in int64):
// those are not tested.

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
// A count precomputed with the plan, taken from memory by the shift itself.
RHEOSIM_INLINE __m128i count(const FixedShiftCount& c) {
  return _mm_load_si128(reinterpret_cast<const __m128i*>(c.bits));
}
// The lanes whose sign bit is set.
RHEOSIM_INLINE Mask negative(V x) {
  return _mm512_movepi64_mask(x);
}
// What marks lanes: two vectors that gather tests without mask registers (a test is then one
// or two vector instructions): lanes where `nonzero` is not 0, and lanes where `negative` has
// its sign bit set.
struct Marks {
  V nonzero = _mm512_setzero_si512();
  V negative = _mm512_setzero_si512();
  Mask resolve() const {
    return static_cast<Mask>(_mm512_test_epi64_mask(nonzero, nonzero) |
                             _mm512_movepi64_mask(negative));
  }
};
// A comparison's lanes set to all ones in `nonzero` (a masked ternary logic of constant 1s,
// which needs no vector of ones). ORed into a mask register instead, the marks formed one
// chain of k-register instructions a group, which held the batch back by 3-6 %.
RHEOSIM_INLINE void mark(Marks& marked, Mask more) {
  marked.nonzero =
      _mm512_mask_ternarylogic_epi64(marked.nonzero, more, marked.nonzero, marked.nonzero, 0xff);
}
RHEOSIM_INLINE void mark_nonzero(Marks& marked, V x) {
  marked.nonzero = _mm512_or_si512(marked.nonzero, x);
}
RHEOSIM_INLINE void mark_negative(Marks& marked, V x) {
  marked.negative = _mm512_or_si512(marked.negative, x);
}
// Lanes where a != b.
RHEOSIM_INLINE void mark_unequal(Marks& marked, V a, V b) {
  marked.nonzero = _mm512_ternarylogic_epi64(marked.nonzero, a, b, 0xf6);  // n | (a ^ b)
}
// Lanes outside a FixedRange.
RHEOSIM_INLINE void mark_outside(Marks& marked, V r, const FixedRange& range) {
  mark_nonzero(marked, _mm512_srl_epi64(_mm512_add_epi64(r, all(range.offset)), count(range.bits)));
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

// FixedRounder's rounding of an exact 128-bit product into [min, max]: (p + half) >> shift,
// which must fit in 64 bits, for shifts of 1..63; the high half of p + half >> (shift - 64)
// beyond (below 2^63: p < 2^126); p itself, which must fit in 64 bits and for a left shift in
// [lo, hi], from 0 down.
RHEOSIM_INLINE V round_product(Wide p, const FixedBatchMultiplier& k, Marks& marked) {
  if (__builtin_expect(k.shift >= 1 && k.shift <= 63, 1)) {
    const V lo = _mm512_add_epi64(p.lo, all(k.half));
    const Mask carry = _mm512_cmplt_epu64_mask(lo, p.lo);
    const V hi = _mm512_mask_add_epi64(p.hi, carry, p.hi, all(1));
    const V r = _mm512_or_si512(_mm512_srl_epi64(lo, count(k.by_shift)),
                                _mm512_sll_epi64(hi, count(k.by_64_less_shift)));
    if (k.bounded) return r;
    mark_unequal(marked, _mm512_sra_epi64(hi, count(k.by_shift)), _mm512_srai_epi64(r, 63));
    if (k.range_checked) mark_outside(marked, r, k.range);
    return r;
  }
  if (k.shift >= 64) {
    const V lo = _mm512_add_epi64(p.lo, all(k.half_lo));
    const Mask carry = _mm512_cmplt_epu64_mask(lo, p.lo);
    const V high = _mm512_add_epi64(p.hi, all(k.half_hi));
    const V r = _mm512_sra_epi64(_mm512_mask_add_epi64(high, carry, high, all(1)),
                                 count(k.by_shift_less_64));
    if (k.range_checked && !k.bounded) mark_outside(marked, r, k.range);
    return r;
  }
  if (!k.bounded) {
    mark_unequal(marked, p.hi, _mm512_srai_epi64(p.lo, 63));  // beyond int64
    mark_outside(marked, p.lo, k.range);  // [min, max], or [lo, hi] before the left shift
  }
  if (k.shift == 0) return p.lo;
  return _mm512_sll_epi64(p.lo, count(k.by_minus_shift));
}

// What the element circuit knows of a product's operands where the batch computes it: nothing,
// that b is not negative (a length or a reciprocal, in the lanes the batch keeps), or that a
// and b are the one value (a square). The IFMA form skips the absolute values and signs that
// this makes known; the general product is the same for all three.
enum class Operands { any, nonnegative_b, square };

// Whether every lane's b is within the multiplier's b_limit (none where it has none).
template <Operands kOperands>
RHEOSIM_INLINE bool within_limit(V b, const FixedBatchMultiplier& k) {
  if (kOperands == Operands::square || k.b_limit == 0) return false;
  const V magnitude = kOperands == Operands::nonnegative_b ? b : _mm512_abs_epi64(b);
  return _mm512_cmpgt_epu64_mask(magnitude, all(k.b_limit)) == 0;
}

template <Operands kOperands = Operands::any>
RHEOSIM_INLINE V mul(V a, V b, const FixedBatchMultiplier& k, Marks& marked) {
  if (k.exact_in_int64 || within_limit<kOperands>(b, k)) {
    // The operands' bounds (or b's, found within its limit) keep a b + half within int64: its
    // floor >> shift is the rounding, which fits in 64 bits and is marked only where it leaves
    // the destination.
    const V r = _mm512_sra_epi64(_mm512_add_epi64(_mm512_mullo_epi64(a, b), all(k.half)),
                                 count(k.by_shift));
    if (k.range_checked && !k.bounded) mark_outside(marked, r, k.range);
    return r;
  }
#if defined(__AVX512IFMA__)
  // Operands below 2^52 in magnitude (by their formats or bounds, or found so in all lanes; else
  // the general product): the magnitude's product |p| = h 2^52 + l (h, l < 2^52) from two 52-bit
  // multiply-adds. Truncating |p| + half gives the floor of p + half for p >= 0; for p < 0,
  // -(|p| + 2^s - 1 - half) >> s is that floor. The bias (below 2^s) is added to l by the
  // multiply-add itself (from s = 64 on, its digits from 2^52 up to h), and the shift is taken
  // in the radix 2^52: for s <= 52, (h 2^52 + l) >> s = h 2^(52 - s) + (l >> s); for s > 52,
  // (h + (l >> 52)) >> (s - 52).
  if (k.ifma != 0) {
    const V ma = _mm512_abs_epi64(a);
    const V mb = kOperands == Operands::square          ? ma
                 : kOperands == Operands::nonnegative_b ? b
                                                        : _mm512_abs_epi64(b);
    const V both = kOperands == Operands::square ? ma : _mm512_or_si512(ma, mb);
    if (k.ifma == 2 || _mm512_test_epi64_mask(both, all(-(std::int64_t(1) << 52))) == 0) {
      // The lanes whose product is negative (a zero product: either way 0).
      const Mask minus = kOperands == Operands::square          ? Mask(0)
                         : kOperands == Operands::nonnegative_b ? negative(a)
                                                                : negative(_mm512_xor_si512(a, b));
      auto by_sign = [&](std::int64_t positive, std::int64_t negative) {
        return kOperands == Operands::square
                   ? all(positive)
                   : _mm512_mask_blend_epi64(minus, all(positive), all(negative));
      };
      const V lo = _mm512_madd52lo_epu64(by_sign(k.half, k.half_negative), ma, mb);
      const V hi = _mm512_madd52hi_epu64(
          k.shift < 64 ? _mm512_setzero_si512() : by_sign(k.half_high, k.half_negative_high), ma,
          mb);
      V q;
      if (k.shift <= 52) {
        // h > 2^(s + 11) puts the result above 2^63, beyond either bound; otherwise
        // h 2^(52 - s) <= 2^63 and l >> s <= 2^(52 - s): the sum does not wrap. As
        // h <= 2^52 - 2 (the largest product is (2^52 - 1)^2), from s = 40 on the sum stays
        // below 2^64 and the comparison with the bound below is all the test there is to make.
        if (k.shift < 40 && !k.bounded)
          mark_negative(marked, _mm512_sub_epi64(all(k.high_limit), hi));
        q = _mm512_add_epi64(_mm512_sll_epi64(hi, count(k.by_52_less_shift)),
                             _mm512_srl_epi64(lo, count(k.by_shift)));
      } else {
        q = _mm512_srl_epi64(_mm512_add_epi64(hi, _mm512_srli_epi64(lo, 52)),
                             count(k.by_shift_less_52));
      }
      // q against max as unsigned magnitudes (q may reach 2^64 from s = 40 on), whatever the
      // sign: a negative product of exactly |min| = max + 1 fits, and is marked all the same
      // (the scalar circuit finishes its lane), for one comparison without a choice of bound.
      if (!k.bounded) mark(marked, _mm512_cmpgt_epu64_mask(q, all(k.max)));
      if (kOperands == Operands::square) return q;
      return _mm512_mask_sub_epi64(q, minus, _mm512_setzero_si512(), q);
    }
  }
#endif
  return round_product(multiply(a, b), k, marked);
}

// x 2^s, marked where it leaves int64 (FixedAdder's int64 path then falls back).
RHEOSIM_INLINE V scale(V x, int s, const FixedShiftCount& by, Marks& marked) {
  if (s == 0) return x;
  const V y = _mm512_sll_epi64(x, count(by));
  mark_unequal(marked, _mm512_sra_epi64(y, count(by)), x);
  return y;
}

// FixedAdder::finish: an exact int64 value rounded by `shift` bits into [min, max], or for a
// finer destination bounded by [lo, hi] and shifted left.
RHEOSIM_INLINE V finish(V exact, const FixedBatchAdder& k, Marks& marked) {
  if (k.shift < 0) {
    mark_outside(marked, exact, k.range);  // [lo, hi] before the shift
    return _mm512_sll_epi64(exact, count(k.by_shift));
  }
  if (k.shift > 0) {
    const V biased = _mm512_add_epi64(exact, all(k.half));
    if (!k.cannot_overflow)  // half >= 0: overflow only upward
      mark_negative(marked, _mm512_andnot_si512(exact, biased));
    exact = _mm512_sra_epi64(biased, count(k.by_shift));
  }
  if (k.range_checked) mark_outside(marked, exact, k.range);
  return exact;
}

// finish() where the formats keep the result in range: the rounding alone.
RHEOSIM_INLINE V finish_bounded(V exact, const FixedBatchAdder& k) {
  if (k.shift < 0) return _mm512_sll_epi64(exact, count(k.by_shift));
  if (k.shift > 0) return _mm512_sra_epi64(_mm512_add_epi64(exact, all(k.half)), count(k.by_shift));
  return exact;
}
RHEOSIM_INLINE V scaled(V x, int s, const FixedShiftCount& by) {
  return s == 0 ? x : _mm512_sll_epi64(x, count(by));
}

RHEOSIM_INLINE V add(V a, V b, const FixedBatchAdder& k, Marks& marked) {
  if (k.bounded)
    return finish_bounded(
        _mm512_add_epi64(scaled(a, k.scale_a, k.by_scale_a), scaled(b, k.scale_b, k.by_scale_b)),
        k);
  const V x = scale(a, k.scale_a, k.by_scale_a, marked);
  const V y = scale(b, k.scale_b, k.by_scale_b, marked);
  const V s = _mm512_add_epi64(x, y);
  if (!k.cannot_overflow)  // (x ^ s) & (y ^ s): the sign of the sum that of neither operand
    mark_negative(marked, _mm512_ternarylogic_epi64(x, y, s, 0x42));
  return finish(s, k, marked);
}

RHEOSIM_INLINE V sub(V a, V b, const FixedBatchAdder& k, Marks& marked) {
  if (k.bounded)
    return finish_bounded(
        _mm512_sub_epi64(scaled(a, k.scale_a, k.by_scale_a), scaled(b, k.scale_b, k.by_scale_b)),
        k);
  const V x = scale(a, k.scale_a, k.by_scale_a, marked);
  const V y = scale(b, k.scale_b, k.by_scale_b, marked);
  const V d = _mm512_sub_epi64(x, y);
  if (!k.cannot_overflow)  // (x ^ y) & (x ^ d)
    mark_negative(marked, _mm512_ternarylogic_epi64(x, y, d, 0x18));
  return finish(d, k, marked);
}

// FixedAdder::add3 for operands of one format (no scaling): a + b + c, rounded once.
RHEOSIM_INLINE V add3(V a, V b, V c, const FixedBatchAdder& k, Marks& marked) {
  const V ab = _mm512_add_epi64(a, b);
  const V abc = _mm512_add_epi64(ab, c);
  if (k.bounded) return finish_bounded(abc, k);
  if (!k.cannot_overflow)
    mark_negative(marked, _mm512_or_si512(_mm512_ternarylogic_epi64(a, b, ab, 0x42),
                                          _mm512_ternarylogic_epi64(ab, c, abc, 0x42)));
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
RHEOSIM_INLINE V square_root(V a, const FixedElementBatchPlan& p, Marks& marked) {
  const V zero = _mm512_setzero_si512(), one = all(1);
  mark(marked, _mm512_cmple_epi64_mask(a, zero));  // 0 and below: the scalar kernel's own cases
  const __m512d approx =
      _mm512_sqrt_pd(_mm512_mul_pd(_mm512_cvtepi64_pd(a), _mm512_set1_pd(p.root_scale)));
  mark(marked, _mm512_cmp_pd_mask(approx, _mm512_set1_pd(0x1p50), _CMP_NLT_UQ));
  V r = _mm512_cvttpd_epi64(approx);
  // m - r^2 modulo 2^64 (a shift beyond 63 leaves no low bits of m: 0).
  V rest = _mm512_sub_epi64(_mm512_sll_epi64(a, count(p.root_shift)), _mm512_mullo_epi64(r, r));
  // Below: (r - 1)^2 = r^2 - 2r + 1, the rest grows by 2r - 1.
  const Mask below = negative(rest);
  rest = _mm512_mask_add_epi64(rest, below, rest, _mm512_sub_epi64(_mm512_add_epi64(r, r), one));
  r = _mm512_mask_sub_epi64(r, below, r, one);
  // 0 <= rest <= 2r in one unsigned comparison.
  mark(marked, _mm512_cmpgt_epu64_mask(rest, _mm512_add_epi64(r, r)));
  if (p.root_extra_bits > 0) {
    // The root carries j more bits: nearest adds half of the last one kept; both drop them.
    if (p.nearest) r = _mm512_add_epi64(r, all(std::int64_t(1) << (p.root_extra_bits - 1)));
    r = _mm512_srl_epi64(r, count(p.root_extra_bits));
  } else if (p.nearest) {
    // sqrt(m) >= r + 1/2 exactly when m > r^2 + r.
    r = _mm512_mask_add_epi64(r, _mm512_cmpgt_epi64_mask(rest, r), r, one);
  }
  mark(marked, _mm512_cmpgt_epi64_mask(r, all(p.root_max)));
  return r;
}

// FixedReciprocal: q = floor(2^k / b) checked by its remainder (0 <= 2^k - q b < b), then
// rounded. The double candidate 2^k (1 / b) has a relative error below 3 2^-53 (b rounded to a
// double, its reciprocal rounded; the power of two exact). Below 2^50 it is within 1/4 of
// 2^k / b, q is one off at most and |2^k - q b| < 1.25 b: below 2^63 for b < 2^62 (larger b
// are marked), so the remainder is exact from the low 64 bits of 2^k and q b. Larger
// quotients, up to 2^62, where k <= 112: the remainder is then below 3 2^-53 2^k + b < 2^63,
// exact in the same way, and one more step, q += round(rest / b) (rest times the double 1 / b),
// leaves a remainder within (-b, b). A quotient one high is corrected, and the check of the
// remainder marks anything else.
RHEOSIM_INLINE V reciprocal(V b, const FixedElementBatchPlan& p, Marks& marked) {
  const V zero = _mm512_setzero_si512(), one = all(1);
  mark(marked, _mm512_cmple_epi64_mask(b, zero));
  mark(marked, _mm512_test_epi64_mask(b, all(std::int64_t(1) << 62)));  // b >= 2^62 where b > 0
  const __m512d inverse = _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_cvtepi64_pd(b));
  const __m512d estimate = _mm512_mul_pd(inverse, _mm512_set1_pd(p.reciprocal_numerator));
  mark(marked,
       _kor_mask8(_mm512_cmp_pd_mask(estimate, _mm512_set1_pd(1.0), _CMP_NGE_UQ),
                  _mm512_cmp_pd_mask(estimate, _mm512_set1_pd(p.reciprocal_limit), _CMP_NLT_UQ)));
  V q = _mm512_cvttpd_epi64(estimate);
  V rest = _mm512_sub_epi64(all(p.reciprocal_numerator_lo), _mm512_mullo_epi64(q, b));
  if (__builtin_expect(_mm512_cmp_pd_mask(estimate, _mm512_set1_pd(0x1p50), _CMP_GE_OQ) != 0, 0)) {
    // rest / b rounded to the nearest integer (the candidate was off by about 2^-52 q).
    const V steps = _mm512_cvt_roundpd_epi64(_mm512_mul_pd(_mm512_cvtepi64_pd(rest), inverse),
                                             _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    q = _mm512_add_epi64(q, steps);
    rest = _mm512_sub_epi64(rest, _mm512_mullo_epi64(steps, b));
  }
  const Mask below = negative(rest);
  rest = _mm512_mask_add_epi64(rest, below, rest, b);
  q = _mm512_mask_sub_epi64(q, below, q, one);
  // 0 <= rest < b in one unsigned comparison.
  mark(marked, _mm512_cmpge_epu64_mask(rest, b));
  // Nearest, ties toward +infinity: 2 rest >= b (rest < b < 2^62: no overflow).
  if (p.nearest)
    q = _mm512_mask_add_epi64(q, _mm512_cmpge_epi64_mask(_mm512_add_epi64(rest, rest), b), q, one);
  mark(marked, _mm512_cmpgt_epi64_mask(q, all(p.reciprocal_max)));
  return q;
}

// Components 0, 1 and 2 of the eight points at base + at[0 .. 7] (each 3 * a point index),
// one vector per component: eight loads of four values (the fourth the next point's, or the
// value the tables keep after the last point's, and dropped) and a transpose, which take less
// time here than three gathers. Plain loads: masked ones of three values took 8 % longer.
RHEOSIM_INLINE void load_points(const std::int64_t* base, const std::int32_t* at, V out[3]) {
  auto row = [&](int e) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(base + at[e]));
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
#define RHEOSIM_POINT_UPDATE fixed_point_update_batch_avx512_ifma
#define RHEOSIM_DAMPER_UPDATE fixed_damper_update_avx512_ifma
#else
#define RHEOSIM_ELEMENT_BATCH fixed_element_batch_avx512
#define RHEOSIM_ELEMENT_BATCH_PAIR fixed_element_batch_pair_avx512
#define RHEOSIM_BATCH_MULTIPLY fixed_batch_multiply_avx512
#define RHEOSIM_BATCH_SQUARE_ROOT fixed_batch_square_root_avx512
#define RHEOSIM_BATCH_RECIPROCAL fixed_batch_reciprocal_avx512
#define RHEOSIM_POINT_UPDATE fixed_point_update_batch_avx512
#define RHEOSIM_DAMPER_UPDATE fixed_damper_update_avx512
#endif
// G groups of eight elements k + 8 g .. k + 8 g + 7, operation for operation as the scalar
// circuit, side by side stage by stage so that their chains (root, reciprocal, products)
// overlap; the marks of group g in bits 8 g .. The marks stay in locals (vector registers).
template <int G>
RHEOSIM_INLINE unsigned element_groups(const FixedElementBatchPlan& p,
                                       const FixedElementBatchData& t, std::size_t k,
                                       std::int64_t* terms, std::int64_t* rate) {
  Marks m[G];
  V d0[G], d1[G], d2[G], dv0[G], dv1[G], dv2[G], l[G], inv_l[G];
  const FixedBatchMultiplier& product = p.d_squared_product;
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const std::size_t e = k + 8 * static_cast<std::size_t>(g);
    V xs[3], xe[3], vs[3], ve[3];
    load_points(t.x, t.start3 + e, xs), load_points(t.x, t.end3 + e, xe);
    load_points(t.v, t.start3 + e, vs), load_points(t.v, t.end3 + e, ve);
    d0[g] = sub(xe[0], xs[0], p.position_difference, m[g]);
    d1[g] = sub(xe[1], xs[1], p.position_difference, m[g]);
    d2[g] = sub(xe[2], xs[2], p.position_difference, m[g]);
    dv0[g] = sub(ve[0], vs[0], p.velocity_difference, m[g]);
    dv1[g] = sub(ve[1], vs[1], p.velocity_difference, m[g]);
    dv2[g] = sub(ve[2], vs[2], p.velocity_difference, m[g]);
  }
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    constexpr Operands kSquare = Operands::square;
    const V squared =
        add3(mul<kSquare>(d0[g], d0[g], product, m[g]), mul<kSquare>(d1[g], d1[g], product, m[g]),
             mul<kSquare>(d2[g], d2[g], product, m[g]), p.intermediate_sum, m[g]);
    l[g] = square_root(squared, p, m[g]);
  }
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g)
    inv_l[g] = reciprocal(l[g], p, m[g]);
  unsigned all_marked = 0;
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const std::size_t e = k + 8 * static_cast<std::size_t>(g);
    Marks mg = m[g];
    const V closing =
        add3(mul(d0[g], dv0[g], p.d_dv_product, mg), mul(d1[g], dv1[g], p.d_dv_product, mg),
             mul(d2[g], dv2[g], p.d_dv_product, mg), p.d_dot_dv_sum, mg);
    constexpr Operands kByLength = Operands::nonnegative_b;  // 1 / l >= 0 where not marked
    const V ldot = mul<kByLength>(closing, inv_l[g], p.length_rate_product, mg);
    const V damper = _mm512_loadu_si512(t.damper + e);
    const V voigt_length = sub(l[g], damper, p.length_difference, mg);
    const V stretch =
        sub(voigt_length, _mm512_loadu_si512(t.natural_length + e), p.stretch_difference, mg);
    const V k1 = _mm512_loadu_si512(t.k1 + e), c1 = _mm512_loadu_si512(t.c1 + e);
    const V c2 = _mm512_loadu_si512(t.c2 + e), inv = _mm512_loadu_si512(t.inv_c1_plus_c2 + e);
    const V drive = add(mul(k1, stretch, p.spring_product, mg),
                        mul(c1, ldot, p.damping_product, mg), p.drive_sum, mg);
    const V damper_rate = mul(inv, drive, p.damper_rate_product, mg);
    mark(mg, _mm512_cmpeq_epi64_mask(c2, all(INT64_MIN)));
    const V f = mul(_mm512_sub_epi64(_mm512_setzero_si512(), c2), damper_rate,
                    p.force_magnitude_product, mg);
    const V f_over_l = mul<kByLength>(f, inv_l[g], p.force_over_length_product, mg);
    const V term[3] = {mul(f_over_l, d0[g], p.force_output, mg),
                       mul(f_over_l, d1[g], p.force_output, mg),
                       mul(f_over_l, d2[g], p.force_output, mg)};
    const V zero = _mm512_setzero_si512();
    mark(mg, _mm512_cmplt_epi64_mask(l[g], all(p.min_length)));
    mark(mg, _mm512_cmple_epi64_mask(damper, zero));
    mark(mg, _mm512_cmple_epi64_mask(voigt_length, zero));
    store_interleaved(term, terms + 24 * g);
    _mm512_storeu_si512(rate + 8 * g, damper_rate);
    all_marked |= static_cast<unsigned>(mg.resolve()) << (8 * g);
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
  Marks marked;
  _mm512_storeu_si512(out, mul(_mm512_loadu_si512(a), _mm512_loadu_si512(b), k, marked));
  return marked.resolve();
}
unsigned RHEOSIM_BATCH_SQUARE_ROOT(const FixedElementBatchPlan& p, const std::int64_t a[8],
                                   std::int64_t out[8]) {
  Marks marked;
  _mm512_storeu_si512(out, square_root(_mm512_loadu_si512(a), p, marked));
  return marked.resolve();
}

unsigned RHEOSIM_BATCH_RECIPROCAL(const FixedElementBatchPlan& p, const std::int64_t b[8],
                                  std::int64_t out[8]) {
  Marks marked;
  _mm512_storeu_si512(out, reciprocal(_mm512_loadu_si512(b), p, marked));
  return marked.resolve();
}

unsigned RHEOSIM_ELEMENT_BATCH_PAIR(const FixedElementBatchPlan& p, const FixedElementBatchData& t,
                                    std::size_t k, std::int64_t terms[48], std::int64_t rate[16]) {
  return element_groups<2>(p, t, k, terms, rate);
}

// The node update and the damper update, their products from IFMA where the build has it.
unsigned RHEOSIM_POINT_UPDATE(const FixedNodeBatchPlan& p, std::int64_t* x, std::int64_t* v,
                              const std::int64_t* force, const std::int64_t* external,
                              const std::int64_t* dt_over_m, const std::int64_t* moves,
                              std::int64_t dt, std::size_t i) {
  const std::size_t j = 3 * i;
  V new_x[3], new_v[3];
  Mask update[3];
  unsigned marked = 0;
  for (int g = 0; g < 3; ++g) {
    const std::size_t o = j + 8 * static_cast<std::size_t>(g);
    Marks m;
    const V total =
        add(_mm512_loadu_si512(force + o), _mm512_loadu_si512(external + o), p.accumulator_sum, m);
    new_v[g] = add(_mm512_loadu_si512(v + o),
                   mul(total, _mm512_loadu_si512(dt_over_m + o), p.velocity_increment, m),
                   p.velocity_sum, m);
    new_x[g] = add(_mm512_loadu_si512(x + o), mul(new_v[g], all(dt), p.position_increment, m),
                   p.position_sum, m);
    update[g] = _mm512_test_epi64_mask(_mm512_loadu_si512(moves + o), all(1));
    // Saturations in fixed points' lanes do not count.
    if (m.resolve() & update[g]) marked |= 1u << g;
  }
  if (marked) return marked;
  for (int g = 0; g < 3; ++g) {
    const std::size_t o = j + 8 * static_cast<std::size_t>(g);
    _mm512_mask_storeu_epi64(v + o, update[g], new_v[g]);
    _mm512_mask_storeu_epi64(x + o, update[g], new_x[g]);
  }
  return 0;
}

std::size_t RHEOSIM_DAMPER_UPDATE(const FixedNodeBatchPlan& plan, std::int64_t* damper,
                                  const std::int64_t* damper_rate, std::int64_t dt,
                                  std::size_t begin, std::size_t end) {
  // The plan copied: D's stores cannot then change it, and its counts and flags stay in
  // registers across the groups.
  const FixedNodeBatchPlan p = plan;
  const V step = all(dt);
  std::size_t k = begin;
  for (; k + 8 <= end; k += 8) {
    Marks marked;
    const V d = add(_mm512_loadu_si512(damper + k),
                    mul(_mm512_loadu_si512(damper_rate + k), step, p.damper_increment, marked),
                    p.damper_sum, marked);
    if (marked.resolve() != 0) break;
    _mm512_storeu_si512(damper + k, d);
  }
  return k;
}

// The rest once, in the build without IFMA.
#if !defined(__AVX512IFMA__)
unsigned fixed_batch_add_avx512(const FixedBatchAdder& k, const std::int64_t a[8],
                                const std::int64_t b[8], bool subtract, std::int64_t out[8]) {
  Marks marked;
  const V x = _mm512_loadu_si512(a), y = _mm512_loadu_si512(b);
  _mm512_storeu_si512(out, subtract ? sub(x, y, k, marked) : add(x, y, k, marked));
  return marked.resolve();
}

// A term's three components, and the next value (lanes 0-3 of 8, the rest zero).
RHEOSIM_INLINE V load_term(const std::int64_t* t) {
  return _mm512_zextsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(t)));
}

// Point i's terms through fixed_point_sums_avx512: its sum, and whether it is a misfit.
// Lane 3 holds another term's x: never stored, never judged. kChecked false: the caller has
// bounded the sums, and nothing is kept but the sums themselves (two instructions a term).
template <bool kRounded, bool kChecked>
RHEOSIM_INLINE bool point_sum(const FixedPointSums& p, const std::uint32_t* start,
                              const std::uint32_t* offsets, const std::int64_t* terms,
                              std::size_t i, V& sum) {
  V plus = _mm512_setzero_si512(), minus = plus, magnitude = plus, seen = plus;
  const V half = all(p.round_half), big = all(INT64_C(1) << 62);
  const __m128i by = count(p.round_bits);
  // The magnitudes in uint64: a partial sum from 2^63 on (which the next could wrap) is kept
  // in the sign bits of `seen`, and beyond any limit (at most 2^63 - 1). Where terms are
  // rounded, terms from 2^62 on (which the rounding's bias could wrap) are kept there too.
  for (std::uint32_t j = start[2 * i], last = start[2 * i + 1]; j < last; ++j) {
    V term = load_term(terms + offsets[j]);
    if (kRounded) {
      if (kChecked) seen = _mm512_or_si512(seen, _mm512_add_epi64(_mm512_abs_epi64(term), big));
      term = _mm512_sra_epi64(_mm512_add_epi64(term, half), by);
    }
    plus = _mm512_add_epi64(plus, term);
    if (kChecked) {
      magnitude = _mm512_add_epi64(magnitude, _mm512_abs_epi64(term));
      seen = _mm512_or_si512(seen, magnitude);
    }
  }
  for (std::uint32_t j = start[2 * i + 1], last = start[2 * i + 2]; j < last; ++j) {
    V term = load_term(terms + offsets[j]);
    if (kRounded) {
      if (kChecked) seen = _mm512_or_si512(seen, _mm512_add_epi64(_mm512_abs_epi64(term), big));
      // -term rounded: (half - term) >> bits, subtracted as its negation is added.
      term = _mm512_sub_epi64(_mm512_setzero_si512(),
                              _mm512_sra_epi64(_mm512_sub_epi64(half, term), by));
    }
    minus = _mm512_add_epi64(minus, term);
    if (kChecked) {
      magnitude = _mm512_add_epi64(magnitude, _mm512_abs_epi64(term));
      seen = _mm512_or_si512(seen, magnitude);
    }
  }
  sum = _mm512_sub_epi64(plus, minus);
  if (!kChecked) return true;
  const Mask beyond = _kor_mask8(
      _mm512_cmpgt_epu64_mask(magnitude, all(static_cast<std::int64_t>(p.limit))), negative(seen));
  return (beyond & 0x7) == 0;
}

template <bool kRounded, bool kChecked>
std::size_t point_sums(const FixedPointSums& p, const std::uint32_t* start,
                       const std::uint32_t* offsets, const std::int64_t* terms, std::size_t begin,
                       std::size_t end, std::int64_t* force, std::uint32_t* misfits) {
  const __m128i by = count(p.scale_bits);
  std::size_t misfit = 0;
  for (std::size_t i = begin; i < end; ++i) {
    V sum;
    if (!point_sum<kRounded, kChecked>(p, start, offsets, terms, i, sum)) {
      misfits[misfit++] = static_cast<std::uint32_t>(i);
      continue;
    }
    _mm512_mask_storeu_epi64(force + 3 * i, 0x7, _mm512_sll_epi64(sum, by));
  }
  return misfit;
}

std::size_t fixed_point_sums_avx512(const FixedPointSums& sums, const std::uint32_t* start,
                                    const std::uint32_t* offsets, const std::int64_t* terms,
                                    std::size_t begin, std::size_t end, std::int64_t* force,
                                    std::uint32_t* misfits) {
  if (!sums.checked)
    return sums.round_bits > 0
               ? point_sums<true, false>(sums, start, offsets, terms, begin, end, force, misfits)
               : point_sums<false, false>(sums, start, offsets, terms, begin, end, force, misfits);
  return sums.round_bits > 0
             ? point_sums<true, true>(sums, start, offsets, terms, begin, end, force, misfits)
             : point_sums<false, true>(sums, start, offsets, terms, begin, end, force, misfits);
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
