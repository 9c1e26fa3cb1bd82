#include "hw/numerics/fixed_kernels.hpp"

#include <cmath>

namespace rheosim::hw {

namespace {

using i128 = FixedWide;

// floor(sqrt(a 2^shift)) for a >= 0, shift in [0, 126], given 2^shift as an integer and a double. A
// double's root is within a unit of the true one while the root stays below 2^50; above that long
// double's 64-bit significand is. Exact integer comparisons then settle the last unit.
i128 floor_sqrt(std::int64_t a, i128 scale, double scale_double) {
  if (a <= 0) return 0;
  const i128 m = a * scale;
  const double approx = std::sqrt(static_cast<double>(a) * scale_double);
  i128 root = approx < 0x1p50 ? i128(static_cast<std::int64_t>(approx))
                              : static_cast<i128>(std::sqrt(static_cast<long double>(m)));
  while (root * root > m)
    --root;
  while ((root + 1) * (root + 1) <= m)
    ++root;
  return root;
}

// A non-negative result into a format whose largest raw value is `max`.
std::int64_t fit(i128 v, std::int64_t max, bool& overflowed) {
  if (v > max) return overflowed = true, max;
  return static_cast<std::int64_t>(v);
}

}  // namespace

FixedSquareRoot::FixedSquareRoot(const FixedFormat& fa, const FixedFormat& to,
                                 const FixedMode& mode)
    : fa_(fa), to_(to), mode_(mode), max_(to.max_raw()) {
  // The same scaling as fixed_sqrt: the root of a 2^k, with j extra bits when k < 0.
  const int k = 2 * to.fraction_bits - fa.fraction_bits;
  extra_bits_ = k >= 0 ? 0 : (1 - k) / 2;
  const int shift = k + 2 * extra_bits_;
  scale_ = i128(1) << shift;
  scale_double_ = std::ldexp(1.0, shift);
  fixed_sqrt(fa.max_raw(), fa, to, mode);  // throws where the general operation would
}

std::int64_t FixedSquareRoot::operator()(std::int64_t a, bool& overflowed) const {
  if (a < 0) return overflowed = true, 0;
  const i128 root = floor_sqrt(a, scale_, scale_double_);
  const int j = extra_bits_;
  i128 q;
  if (mode_.rounding == Rounding::truncate)
    q = root >> j;
  else if (j == 0)
    q = a * scale_ > root * root + root ? root + 1 : root;  // sqrt(m) >= root + 1/2
  else
    q = (root + (i128(1) << (j - 1))) >> j;
  return fit(q, max_, overflowed);
}

FixedReciprocal::FixedReciprocal(const FixedFormat& fb, const FixedFormat& to,
                                 const FixedMode& mode)
    : fb_(fb), to_(to), mode_(mode), max_(to.max_raw()), k_(fb.fraction_bits + to.fraction_bits) {
  numerator_ = std::ldexp(1.0, k_);
  numerator_exact_ = i128(1) << k_;
  fixed_reciprocal(1, fb, to, mode);  // throws where the general operation would
}

std::int64_t FixedReciprocal::operator()(std::int64_t b, bool& overflowed) const {
  // 2^k / b for b > 0 with a quotient a double holds to within a unit; else the general path.
  const double estimate = b > 0 ? numerator_ / static_cast<double>(b) : 0.0;
  if (!(estimate >= 1.0 && estimate < 0x1p50)) {
    const FixedResult r = fixed_reciprocal(b, fb_, to_, mode_);
    overflowed |= r.overflowed;
    return r.raw;
  }
  const i128 n = numerator_exact_;
  i128 q = static_cast<std::int64_t>(estimate);
  i128 rest = n - q * b;  // floor division: 0 <= rest < b at the end
  while (rest < 0)
    --q, rest += b;
  while (rest >= b)
    ++q, rest -= b;
  if (mode_.rounding == Rounding::nearest && 2 * rest >= b) ++q;  // ties toward +infinity
  return fit(q, max_, overflowed);
}

}  // namespace rheosim::hw
