#pragma once

// The fixed-point operations of the datapath with their formats fixed when the datapath is
// configured, so that a step costs integer multiplies, adds and shifts only. Each operator
// instance chooses how it computes once, when it is built, from its own operand and result
// formats (an operator with formats of its own gets its own choice):
//   FixedPath::int64    every exact value, the rounding bias included, provably fits in int64
//                       for any operands of the formats: int64 arithmetic, no overflow checks;
//   FixedPath::checked  int64 arithmetic with overflow checks; where a value leaves int64 that
//                       operation takes the wide path (adders, whose sums rarely need it);
//   FixedPath::wide     the exact value in 128 bits, rounded in two 64-bit halves;
//   FixedPath::general  the general operation of fixed_point.hpp.
// Every path gives the general operation's raw result and overflow flag for the same formats
// and mode. tests/hw/fixed_point_test.cpp forces each path and compares it with the general
// operation (which it compares with SystemC's sc_fix), on random formats and operands and at
// the formats and operands where one path hands over to the next.
//
// Operands are raw values of their formats (within [min_raw, max_raw]), as every value of the
// datapath is: the int64 path's bounds rest on that.

#include <cmath>
#include <cstdint>

#include "hw/numerics/fixed_point.hpp"

// The operators' common paths are inlined into their callers (the element circuit, the node
// update): as calls they cost about as much again. Their general paths are not.
#define RHEOSIM_FIXED_INLINE inline __attribute__((always_inline))

namespace rheosim::hw {

enum class FixedPath : std::uint8_t {
  automatic,  // only as a request: the fastest path that is exact for the formats
  int64,
  checked,
  wide,
  general,
};
const char* to_string(FixedPath path);

// Rounds an exact value with `from` fraction bits (0..126) into a destination format: the
// 128-bit rounding of the wide paths.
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

  RHEOSIM_FIXED_INLINE std::int64_t operator()(FixedWide exact, bool& overflowed) const {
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

// The same rounding for exact values below 2^62 in magnitude, in int64: (exact + half) >> shift
// with the bias and the shift fitted to 64 bits, or exact 2^up with its bounds checked first.
class FixedInt64Rounder {
 public:
  // |exact| < 2^62: then exact + half, half <= 2^62, stays below 2^63.
  static constexpr std::int64_t kLimit = std::int64_t(1) << 62;

  FixedInt64Rounder() = default;
  FixedInt64Rounder(int from_fraction_bits, const FixedFormat& to, Rounding rounding);

  RHEOSIM_FIXED_INLINE std::int64_t operator()(std::int64_t exact, bool& overflowed) const {
    if (up_ > 0) {
      if (exact > hi_) return overflowed = true, max_;
      if (exact < lo_) return overflowed = true, min_;
      return static_cast<std::int64_t>(static_cast<std::uint64_t>(exact) << up_);
    }
    exact = (exact + half_) >> down_;  // >> of a negative value is floor
    if (exact > max_) return overflowed = true, max_;
    if (exact < min_) return overflowed = true, min_;
    return exact;
  }

 private:
  int down_ = 0, up_ = 0;  // at most one of them nonzero; each at most 63
  std::int64_t half_ = 0, hi_ = 0, lo_ = 0, max_ = 0, min_ = 0;
};

// a * b, a in `fa`, b in `fb`, into `to`: int64 where |a b| < 2^62 for any operands, that is
// where the operands' widths add up to 63 bits or less; else the 128-bit product.
class FixedMultiplier {
 public:
  FixedMultiplier() = default;
  // Throws std::invalid_argument for a forced int64 path that the formats do not allow, or for
  // FixedPath::checked, which a multiplier does not have.
  FixedMultiplier(const FixedFormat& fa, const FixedFormat& fb, const FixedFormat& to,
                  Rounding rounding, FixedPath path = FixedPath::automatic);
  static bool int64_exact(const FixedFormat& fa, const FixedFormat& fb) {
    return fa.width() + fb.width() <= 63;
  }

  RHEOSIM_FIXED_INLINE std::int64_t operator()(std::int64_t a, std::int64_t b,
                                               bool& overflowed) const {
    if (path_ == FixedPath::int64) return narrow_(a * b, overflowed);
    if (__builtin_expect(path_ == FixedPath::wide, 1)) return round_(FixedWide(a) * b, overflowed);
    return general(a, b, false, overflowed);
  }
  // -(a * b), rounded once: a product whose constant is stored negated.
  RHEOSIM_FIXED_INLINE std::int64_t negated(std::int64_t a, std::int64_t b,
                                            bool& overflowed) const {
    if (path_ == FixedPath::int64) return narrow_(-(a * b), overflowed);
    if (__builtin_expect(path_ == FixedPath::wide, 1))
      return round_(-(FixedWide(a) * b), overflowed);
    return general(a, b, true, overflowed);
  }
  FixedPath path() const { return path_; }

 private:
  std::int64_t general(std::int64_t a, std::int64_t b, bool negate, bool& overflowed) const;

  FixedPath path_ = FixedPath::wide;
  FixedRounder round_;
  FixedInt64Rounder narrow_;
  FixedFormat fa_, fb_, to_;
  FixedMode mode_;
};

// a + b and a - b, a in `fa`, b in `fb`, into `to`: both aligned to the finer operand. int64
// where the aligned operands' largest magnitudes add up to less than 2^62; else int64 with its
// overflow tested (the aligned operands and their sum), a sum that leaves int64 taking the
// 128-bit path; the 128-bit path alone where an operand's alignment alone may leave int64.
class FixedAdder {
 public:
  FixedAdder() = default;
  // Throws std::invalid_argument for a forced int64 or checked path the formats do not allow.
  FixedAdder(const FixedFormat& fa, const FixedFormat& fb, const FixedFormat& to, Rounding rounding,
             FixedPath path = FixedPath::automatic);
  // Whether add and sub (and add3, whose three operands are in `fa`) are exact in int64 for
  // any operands of the formats.
  static bool int64_exact(const FixedFormat& fa, const FixedFormat& fb);
  static bool add3_int64_exact(const FixedFormat& fa, const FixedFormat& fb);

  RHEOSIM_FIXED_INLINE std::int64_t add(std::int64_t a, std::int64_t b, bool& overflowed) const {
    if (path_ == FixedPath::int64) return narrow_(align_a(a) + align_b(b), overflowed);
    if (__builtin_expect(path_ == FixedPath::checked, 1)) {
      std::int64_t sa, sb, sum;
      if (!__builtin_mul_overflow(a, scale_a64_, &sa) &&
          !__builtin_mul_overflow(b, scale_b64_, &sb) && !__builtin_add_overflow(sa, sb, &sum))
        return finish(sum, overflowed);
    }
    if (path_ == FixedPath::general) return general(a, b, 1, overflowed);
    return round_(a * scale_a_ + b * scale_b_, overflowed);
  }
  RHEOSIM_FIXED_INLINE std::int64_t sub(std::int64_t a, std::int64_t b, bool& overflowed) const {
    if (path_ == FixedPath::int64) return narrow_(align_a(a) - align_b(b), overflowed);
    if (__builtin_expect(path_ == FixedPath::checked, 1)) {
      std::int64_t sa, sb, difference;
      if (!__builtin_mul_overflow(a, scale_a64_, &sa) &&
          !__builtin_mul_overflow(b, scale_b64_, &sb) &&
          !__builtin_sub_overflow(sa, sb, &difference))
        return finish(difference, overflowed);
    }
    if (path_ == FixedPath::general) return general(a, b, -1, overflowed);
    return round_(a * scale_a_ - b * scale_b_, overflowed);
  }
  // a + b + c, all three in `fa` (= `fb`), rounded once: an adder tree that keeps its carries.
  RHEOSIM_FIXED_INLINE std::int64_t add3(std::int64_t a, std::int64_t b, std::int64_t c,
                                         bool& overflowed) const {
    if (add3_path_ == FixedPath::int64) return narrow_(align_a(a + b + c), overflowed);
    if (__builtin_expect(add3_path_ == FixedPath::checked, 1)) {
      std::int64_t ab, abc, scaled;
      if (!__builtin_add_overflow(a, b, &ab) && !__builtin_add_overflow(ab, c, &abc) &&
          !__builtin_mul_overflow(abc, scale_a64_, &scaled))
        return finish(scaled, overflowed);
    }
    if (add3_path_ == FixedPath::general) return general3(a, b, c, overflowed);
    return round_((FixedWide(a) + b + c) * scale_a_, overflowed);
  }
  FixedPath path() const { return path_; }
  FixedPath add3_path() const { return add3_path_; }

 private:
  std::int64_t align_a(std::int64_t a) const {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) << shift_a_);
  }
  std::int64_t align_b(std::int64_t b) const {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(b) << shift_b_);
  }
  // An exact int64 value with the finer operand's fraction bits into the destination, any
  // int64 value (the checked path's): the bias's addition tested, a left shift bounded first.
  RHEOSIM_FIXED_INLINE std::int64_t finish(std::int64_t exact, bool& overflowed) const {
    if (shift_ > 0) {
      std::int64_t biased;
      if (__builtin_add_overflow(exact, half_, &biased)) return round_(exact, overflowed);
      exact = biased >> shift_;  // >> of a negative value is floor
    } else if (shift_ < 0) {
      if (exact > hi_) return overflowed = true, max_;
      if (exact < lo_) return overflowed = true, min_;
      return static_cast<std::int64_t>(static_cast<std::uint64_t>(exact) << -shift_);
    }
    if (exact > max_) return overflowed = true, max_;
    if (exact < min_) return overflowed = true, min_;
    return exact;
  }
  // sign +1: a + b, -1: a - b.
  std::int64_t general(std::int64_t a, std::int64_t b, int sign, bool& overflowed) const;
  std::int64_t general3(std::int64_t a, std::int64_t b, std::int64_t c, bool& overflowed) const;

  FixedPath path_ = FixedPath::wide, add3_path_ = FixedPath::wide;
  int shift_a_ = 0, shift_b_ = 0;  // the alignment, for the int64 path
  FixedWide scale_a_ = 1, scale_b_ = 1;
  FixedRounder round_;
  FixedInt64Rounder narrow_;
  std::int64_t scale_a64_ = 1, scale_b64_ = 1;
  int shift_ = 0;  // the checked path's: > 0 right, < 0 left (at most 63 either way)
  std::int64_t half_ = 0, hi_ = 0, lo_ = 0, max_ = 0, min_ = 0;
  FixedFormat fa_, fb_, to_;
  FixedMode mode_;
};

// sqrt(a), a in `fa`, into `to`: fixed_sqrt's exactly rounded result. The root of the scaled
// radicand m comes from a double candidate r, corrected by exact integer comparisons; the
// hardware it stands for is a digit-by-digit unit (docs/numerics.md). Below 2^50, the
// candidate is within 1/4 of sqrt(m), so |m - r^2| < 2^52 and the remainder is exact in int64
// from the low 64 bits of m and r^2 (the int64 path, for any format); larger roots take a long
// double's candidate and 128-bit remainders.
class FixedSquareRoot {
 public:
  FixedSquareRoot() = default;
  // Throws std::invalid_argument where fixed_sqrt would (intermediates beyond 128 bits), and
  // for a forced FixedPath::checked, which it does not have.
  FixedSquareRoot(const FixedFormat& fa, const FixedFormat& to, const FixedMode& mode,
                  FixedPath path = FixedPath::automatic);
  RHEOSIM_FIXED_INLINE std::int64_t operator()(std::int64_t a, bool& overflowed) const {
    if (a <= 0) return a < 0 ? (overflowed = true, 0) : 0;
    if (__builtin_expect(path_ == FixedPath::general, 0)) return general(a, overflowed);
    const double approx = std::sqrt(static_cast<double>(a) * scale_double_);
    if (__builtin_expect(!(approx < 0x1p50), 0)) return wide_root(a, overflowed);
    auto root = static_cast<std::int64_t>(approx);
    if (__builtin_expect(path_ == FixedPath::int64, 1)) {
      // m - r^2 modulo 2^64, exact as it is below 2^52 in magnitude.
      auto rest = static_cast<std::int64_t>(low_radicand(a) - static_cast<std::uint64_t>(root) *
                                                                  static_cast<std::uint64_t>(root));
      while (rest < 0)
        rest += 2 * root - 1, --root;  // (r - 1)^2 = r^2 - 2r + 1
      while (rest > 2 * root)
        rest -= 2 * root + 1, ++root;
      return finish(root, rest, overflowed);
    }
    const FixedWide m = FixedWide(a) << shift_;
    FixedWide square = FixedWide(root) * root;
    while (square > m)
      square -= 2 * FixedWide(root) - 1, --root;
    while (square + 2 * FixedWide(root) + 1 <= m)
      square += 2 * FixedWide(root) + 1, ++root;
    return finish(root, m - square, overflowed);
  }
  FixedPath path() const { return path_; }

 private:
  // The radicand a 2^shift_ modulo 2^64.
  std::uint64_t low_radicand(std::int64_t a) const {
    return shift_ >= 64 ? 0 : static_cast<std::uint64_t>(a) << shift_;
  }
  // root = floor(sqrt(m)), rest = m - root^2: the result rounded, in range.
  template <class Rest>
  std::int64_t finish(std::int64_t root, Rest rest, bool& overflowed) const {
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
  std::int64_t general(std::int64_t a, bool& overflowed) const;

  FixedPath path_ = FixedPath::int64;
  FixedFormat fa_, to_;
  FixedMode mode_;
  std::int64_t max_ = 0;
  int extra_bits_ = 0;  // the root carries this many more bits, rounded off at the end
  int shift_ = 0;       // the radicand is a 2^shift_
  double scale_double_ = 1;
};

// 1 / b, b in `fb`, into `to`: fixed_reciprocal's exactly rounded result, from a double
// candidate quotient corrected with the exact remainder (a digit-recurrence divider with a
// sticky bit in hardware). A candidate below 2^50 is within 1/4 of the quotient, so for
// 0 < b < 2^62 the remainder is below 2^63 and exact in int64 (the int64 path); other divisors
// on the int64 path, and quotients a double cannot place within a unit on any path, take the
// general operation.
class FixedReciprocal {
 public:
  FixedReciprocal() = default;
  // Throws std::invalid_argument where fixed_reciprocal would, and for a forced
  // FixedPath::checked, which it does not have.
  FixedReciprocal(const FixedFormat& fb, const FixedFormat& to, const FixedMode& mode,
                  FixedPath path = FixedPath::automatic);
  RHEOSIM_FIXED_INLINE std::int64_t operator()(std::int64_t b, bool& overflowed) const {
    if (__builtin_expect(path_ == FixedPath::general, 0)) return general(b, overflowed);
    // 2^k / b for b > 0 with a quotient a double holds to within a unit; else the general path.
    const double estimate = b > 0 ? numerator_ / static_cast<double>(b) : 0.0;
    if (__builtin_expect(!(estimate >= 1.0 && estimate < 0x1p50), 0)) return general(b, overflowed);
    auto q = static_cast<std::int64_t>(estimate);
    if (__builtin_expect(path_ == FixedPath::int64, 1)) {
      if (__builtin_expect(b >= kInt64Divisors, 0)) return general(b, overflowed);
      // 2^k - q b modulo 2^64, exact as it is below 1.25 b < 2^63 in magnitude.
      auto rest = static_cast<std::int64_t>(numerator_low_ - static_cast<std::uint64_t>(q) *
                                                                 static_cast<std::uint64_t>(b));
      while (rest < 0)
        --q, rest += b;
      while (rest >= b)
        ++q, rest -= b;
      if (mode_.rounding == Rounding::nearest && 2 * rest >= b) ++q;  // ties toward +infinity
      if (q > max_) return overflowed = true, max_;
      return q;
    }
    FixedWide rest = numerator_exact_ - FixedWide(q) * b;  // floor division: 0 <= rest < b
    while (rest < 0)
      --q, rest += b;
    while (rest >= b)
      ++q, rest -= b;
    if (mode_.rounding == Rounding::nearest && 2 * rest >= b) ++q;  // ties toward +infinity
    if (q > max_) return overflowed = true, max_;
    return q;
  }
  FixedPath path() const { return path_; }
  static constexpr std::int64_t kInt64Divisors = std::int64_t(1) << 62;  // b below it

 private:
  std::int64_t general(std::int64_t b, bool& overflowed) const;

  FixedPath path_ = FixedPath::int64;
  FixedFormat fb_, to_;
  FixedMode mode_;
  std::int64_t max_ = 0;
  double numerator_ = 0;  // the quotient is 2^k / b, k = n(b) + n(to)
  FixedWide numerator_exact_ = 1;
  std::uint64_t numerator_low_ = 0;  // 2^k modulo 2^64
};

}  // namespace rheosim::hw
