#include "hw/numerics/fixed_kernels.hpp"

#include <cmath>

namespace rheosim::hw {

FixedSquareRoot::FixedSquareRoot(const FixedFormat& fa, const FixedFormat& to,
                                 const FixedMode& mode)
    : mode_(mode), max_(to.max_raw()) {
  // The same scaling as fixed_sqrt: the root of a 2^k, with j extra bits when k < 0.
  const int k = 2 * to.fraction_bits - fa.fraction_bits;
  extra_bits_ = k >= 0 ? 0 : (1 - k) / 2;
  shift_ = k + 2 * extra_bits_;
  scale_double_ = std::ldexp(1.0, shift_);
  fixed_sqrt(fa.max_raw(), fa, to, mode);  // throws where the general operation would
}

// Roots of 2^50 and more: a long double's 64-bit significand places them within a unit.
std::int64_t FixedSquareRoot::wide_root(std::int64_t a, bool& overflowed) const {
  const FixedWide m = FixedWide(a) << shift_;
  auto root = static_cast<FixedWide>(std::sqrt(static_cast<long double>(m)));
  while (root * root > m)
    --root;
  while ((root + 1) * (root + 1) <= m)
    ++root;
  return finish(static_cast<std::int64_t>(root), m - root * root, overflowed);
}

FixedReciprocal::FixedReciprocal(const FixedFormat& fb, const FixedFormat& to,
                                 const FixedMode& mode)
    : fb_(fb), to_(to), mode_(mode), max_(to.max_raw()) {
  const int k = fb.fraction_bits + to.fraction_bits;
  numerator_ = std::ldexp(1.0, k);
  numerator_exact_ = FixedWide(1) << k;
  fixed_reciprocal(1, fb, to, mode);  // throws where the general operation would
}

std::int64_t FixedReciprocal::general(std::int64_t b, bool& overflowed) const {
  const FixedResult r = fixed_reciprocal(b, fb_, to_, mode_);
  overflowed |= r.overflowed;
  return r.raw;
}

}  // namespace rheosim::hw
