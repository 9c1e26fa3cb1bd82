#pragma once

// The fixed-point operations of the datapath with their formats fixed when the datapath is
// configured, so that a step costs integer multiplies, adds and shifts only. Each kernel gives
// the same raw result and overflow flag as the general operation in fixed_point.hpp with the
// same formats and mode (tests/hw/fixed_kernels_test.cpp checks them against each other on
// random operands; fixed_point_test.cpp checks the general ones against SystemC's sc_fix).

#include <cmath>
#include <cstdint>

#include "hw/numerics/fixed_point.hpp"

namespace rheosim::hw {

// Rounds an exact value with `from` fraction bits (0..126) into a destination format.
class FixedRounder {
 public:
  FixedRounder() = default;
  FixedRounder(int from_fraction_bits, const FixedFormat& to, Rounding rounding)
      : shift_(from_fraction_bits - to.fraction_bits), max_(to.max_raw()), min_(to.min_raw()) {
    if (shift_ > 0) {
      half_ = rounding == Rounding::nearest ? FixedWide(1) << (shift_ - 1) : 0;
    } else if (shift_ < 0) {
      // Exact values beyond [lo, hi] saturate before the scaling could overflow.
      const int up = -shift_;
      scale_ = up >= 64 ? 0 : FixedWide(1) << up;
      hi_ = up >= 64 ? 0 : FixedWide(max_) >> up;
      lo_ = up >= 64 ? 0 : -((-FixedWide(min_)) >> up);
    }
  }

  std::int64_t operator()(FixedWide exact, bool& overflowed) const {
    if (__builtin_expect(shift_ > 0 && shift_ < 64, 1)) {
      // The 128-bit shift in two 64-bit halves: the low word of the result, and what is left
      // above it, which must be its sign extension for the result to fit in 64 bits.
      const FixedWide biased = exact + half_;
      const auto low = static_cast<std::uint64_t>(biased);
      const auto high = static_cast<std::int64_t>(biased >> 64);
      const auto result = static_cast<std::int64_t>(
          (low >> shift_) | (static_cast<std::uint64_t>(high) << (64 - shift_)));
      if ((high >> shift_) != (result >> 63)) return overflowed = true, high < 0 ? min_ : max_;
      if (result > max_) return overflowed = true, max_;
      if (result < min_) return overflowed = true, min_;
      return result;
    }
    if (shift_ > 0) {
      exact = (exact + half_) >> shift_;  // >> of a negative value is floor
    } else if (shift_ < 0) {
      if (exact > hi_) return overflowed = true, max_;
      if (exact < lo_) return overflowed = true, min_;
      exact *= scale_;
    }
    if (exact > max_) return overflowed = true, max_;
    if (exact < min_) return overflowed = true, min_;
    return static_cast<std::int64_t>(exact);
  }

 private:
  int shift_ = 0;
  FixedWide half_ = 0, scale_ = 1, hi_ = 0, lo_ = 0;
  std::int64_t max_ = 0, min_ = 0;
};

// a * b, a in `fa`, b in `fb`, into `to`.
class FixedMultiplier {
 public:
  FixedMultiplier() = default;
  FixedMultiplier(const FixedFormat& fa, const FixedFormat& fb, const FixedFormat& to,
                  Rounding rounding)
      : round_(fa.fraction_bits + fb.fraction_bits, to, rounding) {}
  std::int64_t operator()(std::int64_t a, std::int64_t b, bool& overflowed) const {
    return round_(FixedWide(a) * b, overflowed);
  }
  // -(a * b), rounded once: a product whose constant is stored negated.
  std::int64_t negated(std::int64_t a, std::int64_t b, bool& overflowed) const {
    return round_(-(FixedWide(a) * b), overflowed);
  }

 private:
  FixedRounder round_;
};

// a + b and a - b, a in `fa`, b in `fb`, into `to`: both aligned to the finer operand. While
// the aligned operands and their sum fit in int64 and the destination has no more fraction
// bits, everything is done in int64 (the common case, several times faster); an int64 overflow
// on the way falls back to the 128-bit path, which gives the same result.
class FixedAdder {
 public:
  FixedAdder() = default;
  FixedAdder(const FixedFormat& fa, const FixedFormat& fb, const FixedFormat& to, Rounding rounding)
      : scale_a_(FixedWide(1) << (fine(fa, fb) - fa.fraction_bits)),
        scale_b_(FixedWide(1) << (fine(fa, fb) - fb.fraction_bits)),
        round_(fine(fa, fb), to, rounding),
        narrow_(to.fraction_bits <= fine(fa, fb) && fine(fa, fb) - fa.fraction_bits < 63 &&
                fine(fa, fb) - fb.fraction_bits < 63),
        scale_a64_(narrow_ ? static_cast<std::int64_t>(scale_a_) : 1),
        scale_b64_(narrow_ ? static_cast<std::int64_t>(scale_b_) : 1),
        shift_(fine(fa, fb) - to.fraction_bits),
        half_(shift_ > 0 && rounding == Rounding::nearest ? std::int64_t(1) << (shift_ - 1) : 0),
        max_(to.max_raw()),
        min_(to.min_raw()) {}

  std::int64_t add(std::int64_t a, std::int64_t b, bool& overflowed) const {
    std::int64_t sa, sb, sum;
    if (narrow_ && !__builtin_mul_overflow(a, scale_a64_, &sa) &&
        !__builtin_mul_overflow(b, scale_b64_, &sb) && !__builtin_add_overflow(sa, sb, &sum))
      return finish(sum, overflowed);
    return round_(a * scale_a_ + b * scale_b_, overflowed);
  }
  std::int64_t sub(std::int64_t a, std::int64_t b, bool& overflowed) const {
    std::int64_t sa, sb, difference;
    if (narrow_ && !__builtin_mul_overflow(a, scale_a64_, &sa) &&
        !__builtin_mul_overflow(b, scale_b64_, &sb) && !__builtin_sub_overflow(sa, sb, &difference))
      return finish(difference, overflowed);
    return round_(a * scale_a_ - b * scale_b_, overflowed);
  }
  // a + b + c, all three in `fa` (= `fb`), rounded once: an adder tree that keeps its carries.
  std::int64_t add3(std::int64_t a, std::int64_t b, std::int64_t c, bool& overflowed) const {
    std::int64_t ab, abc;
    if (narrow_ && scale_a64_ == 1 && !__builtin_add_overflow(a, b, &ab) &&
        !__builtin_add_overflow(ab, c, &abc))
      return finish(abc, overflowed);
    return round_((FixedWide(a) + b + c) * scale_a_, overflowed);
  }

 private:
  static int fine(const FixedFormat& fa, const FixedFormat& fb) {
    return fa.fraction_bits > fb.fraction_bits ? fa.fraction_bits : fb.fraction_bits;
  }
  // An exact int64 value with the finer operand's fraction bits into the destination.
  std::int64_t finish(std::int64_t exact, bool& overflowed) const {
    if (shift_ > 0) {
      std::int64_t biased;
      if (__builtin_add_overflow(exact, half_, &biased)) return round_(exact, overflowed);
      exact = biased >> shift_;  // >> of a negative value is floor
    }
    if (exact > max_) return overflowed = true, max_;
    if (exact < min_) return overflowed = true, min_;
    return exact;
  }

  FixedWide scale_a_ = 1, scale_b_ = 1;
  FixedRounder round_;
  bool narrow_ = false;
  std::int64_t scale_a64_ = 1, scale_b64_ = 1;
  int shift_ = 0;
  std::int64_t half_ = 0, max_ = 0, min_ = 0;
};

// sqrt(a), a in `fa`, into `to`: fixed_sqrt's exactly rounded result. The root of the scaled
// radicand comes from a double (or long double) candidate, corrected by exact integer
// comparisons; the hardware it stands for is a digit-by-digit unit (docs/numerics.md).
class FixedSquareRoot {
 public:
  FixedSquareRoot() = default;
  // Throws std::invalid_argument where fixed_sqrt would (intermediates beyond 128 bits).
  FixedSquareRoot(const FixedFormat& fa, const FixedFormat& to, const FixedMode& mode);
  std::int64_t operator()(std::int64_t a, bool& overflowed) const {
    if (a <= 0) return a < 0 ? (overflowed = true, 0) : 0;
    // A double's root of a 2^shift is within a unit of the true one while it stays below
    // 2^50 (larger roots take a long double's); exact comparisons settle the last unit.
    const double approx = std::sqrt(static_cast<double>(a) * scale_double_);
    if (__builtin_expect(!(approx < 0x1p50), 0)) return wide_root(a, overflowed);
    const FixedWide m = FixedWide(a) << shift_;
    auto root = static_cast<std::int64_t>(approx);
    FixedWide square = FixedWide(root) * root;
    while (square > m)
      square -= 2 * FixedWide(root) - 1, --root;  // (r - 1)^2 = r^2 - 2r + 1
    while (square + 2 * FixedWide(root) + 1 <= m)
      square += 2 * FixedWide(root) + 1, ++root;
    return finish(root, m - square, overflowed);
  }

 private:
  // root = floor(sqrt(m)), rest = m - root^2: the result rounded, in range.
  std::int64_t finish(std::int64_t root, FixedWide rest, bool& overflowed) const {
    const int j = extra_bits_;
    std::int64_t q;
    if (mode_.rounding == Rounding::truncate)
      q = root >> j;
    else if (j == 0)
      q = rest > root ? root + 1 : root;  // sqrt(m) >= root + 1/2 exactly when m > root^2 + root
    else
      q = (root + (std::int64_t(1) << (j - 1))) >> j;
    if (q > max_) return overflowed = true, max_;
    return q;
  }
  std::int64_t wide_root(std::int64_t a, bool& overflowed) const;

  FixedMode mode_;
  std::int64_t max_ = 0;
  int extra_bits_ = 0;  // the root carries this many more bits, rounded off at the end
  int shift_ = 0;       // the radicand is a 2^shift_
  double scale_double_ = 1;
};

// 1 / b, b in `fb`, into `to`: fixed_reciprocal's exactly rounded result, from a double
// candidate quotient corrected with the exact remainder (a digit-recurrence divider with a
// sticky bit in hardware). Operands whose quotient a double cannot place within a unit take
// the general path.
class FixedReciprocal {
 public:
  FixedReciprocal() = default;
  FixedReciprocal(const FixedFormat& fb, const FixedFormat& to, const FixedMode& mode);
  std::int64_t operator()(std::int64_t b, bool& overflowed) const {
    // 2^k / b for b > 0 with a quotient a double holds to within a unit; else the general path.
    const double estimate = b > 0 ? numerator_ / static_cast<double>(b) : 0.0;
    if (__builtin_expect(!(estimate >= 1.0 && estimate < 0x1p50), 0)) return general(b, overflowed);
    auto q = static_cast<std::int64_t>(estimate);
    FixedWide rest = numerator_exact_ - FixedWide(q) * b;  // floor division: 0 <= rest < b
    while (rest < 0)
      --q, rest += b;
    while (rest >= b)
      ++q, rest -= b;
    if (mode_.rounding == Rounding::nearest && 2 * rest >= b) ++q;  // ties toward +infinity
    if (q > max_) return overflowed = true, max_;
    return q;
  }

 private:
  std::int64_t general(std::int64_t b, bool& overflowed) const;

  FixedFormat fb_, to_;
  FixedMode mode_;
  std::int64_t max_ = 0;
  double numerator_ = 0;  // the quotient is 2^k / b, k = n(b) + n(to)
  FixedWide numerator_exact_ = 1;
};

}  // namespace rheosim::hw
