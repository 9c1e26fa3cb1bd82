#include "hw/numerics/fixed_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rheosim::hw {

namespace {

[[noreturn]] void refuse(const char* op, FixedPath path, const std::string& formats) {
  throw std::invalid_argument(std::string("fixed-point ") + op + " " + formats + ": no " +
                              to_string(path) + " path for these formats");
}

// The largest magnitude of a raw value of `f` scaled by 2^s: 2^(width - 1 + s), as a double
// (exact: a power of two).
double aligned_bound(const FixedFormat& f, int s) {
  return std::ldexp(1.0, f.width() - 1 + s);
}

}  // namespace

const char* to_string(FixedPath path) {
  switch (path) {
    case FixedPath::automatic:
      return "automatic";
    case FixedPath::int64:
      return "int64";
    case FixedPath::checked:
      return "checked";
    case FixedPath::wide:
      return "wide";
    case FixedPath::general:
      return "general";
  }
  return "?";
}

FixedInt64Rounder::FixedInt64Rounder(int from_fraction_bits, const FixedFormat& to,
                                     Rounding rounding)
    : max_(to.max_raw()), min_(to.min_raw()) {
  const int shift = from_fraction_bits - to.fraction_bits;
  if (shift > 0) {
    // Beyond 63 bits every exact value below 2^62 rounds to 0 (nearest) or to its floor, 0 or
    // -1 (truncate): a shift of 63 with a bias of 2^62 gives the same.
    down_ = std::min(shift, 63);
    half_ = rounding == Rounding::truncate ? 0 : std::int64_t(1) << (down_ - 1);
  } else if (shift < 0) {
    up_ = -shift;  // at most 63: from >= 0, to has at most 63 fraction bits
    hi_ = static_cast<std::int64_t>(FixedWide(max_) >> up_);
    lo_ = static_cast<std::int64_t>(-((-FixedWide(min_)) >> up_));
  }
}

FixedMultiplier::FixedMultiplier(const FixedFormat& fa, const FixedFormat& fb,
                                 const FixedFormat& to, Rounding rounding, FixedPath path)
    : round_(fa.fraction_bits + fb.fraction_bits, to, rounding),
      narrow_(fa.fraction_bits + fb.fraction_bits, to, rounding),
      fa_(fa),
      fb_(fb),
      to_(to),
      mode_{rounding, Overflow::saturate} {
  const bool exact = int64_exact(fa, fb);
  if (path == FixedPath::automatic) path = exact ? FixedPath::int64 : FixedPath::wide;
  if ((path == FixedPath::int64 && !exact) || path == FixedPath::checked)
    refuse("multiply", path, fa.to_string() + " x " + fb.to_string() + " -> " + to.to_string());
  path_ = path;
}

std::int64_t FixedMultiplier::general(std::int64_t a, std::int64_t b, bool negate,
                                      bool& overflowed) const {
  const FixedWide product = FixedWide(a) * b;  // fixed_mul's exact product
  const FixedResult r =
      fixed_round(negate ? -product : product, fa_.fraction_bits + fb_.fraction_bits, to_, mode_);
  overflowed |= r.overflowed;
  return r.raw;
}

bool FixedAdder::int64_exact(const FixedFormat& fa, const FixedFormat& fb) {
  const int fine = std::max(fa.fraction_bits, fb.fraction_bits);
  return aligned_bound(fa, fine - fa.fraction_bits) + aligned_bound(fb, fine - fb.fraction_bits) <
         0x1p62;
}

bool FixedAdder::add3_int64_exact(const FixedFormat& fa, const FixedFormat& fb) {
  const int fine = std::max(fa.fraction_bits, fb.fraction_bits);
  return 3 * aligned_bound(fa, fine - fa.fraction_bits) < 0x1p62;
}

FixedAdder::FixedAdder(const FixedFormat& fa, const FixedFormat& fb, const FixedFormat& to,
                       Rounding rounding, FixedPath path)
    : fa_(fa), fb_(fb), to_(to), mode_{rounding, Overflow::saturate} {
  const int fine = std::max(fa.fraction_bits, fb.fraction_bits);
  shift_a_ = fine - fa.fraction_bits;
  shift_b_ = fine - fb.fraction_bits;
  scale_a_ = FixedWide(1) << shift_a_;
  scale_b_ = FixedWide(1) << shift_b_;
  round_ = FixedRounder(fine, to, rounding);
  narrow_ = FixedInt64Rounder(fine, to, rounding);
  // The checked path scales by int64 multiplies and rounds by `shift_` in int64.
  const bool checkable = shift_a_ <= 62 && shift_b_ <= 62;
  scale_a64_ = checkable ? static_cast<std::int64_t>(scale_a_) : 1;
  scale_b64_ = checkable ? static_cast<std::int64_t>(scale_b_) : 1;
  shift_ = fine - to.fraction_bits;  // in [-63, 63]
  half_ = shift_ > 0 && rounding == Rounding::nearest ? std::int64_t(1) << (shift_ - 1) : 0;
  max_ = to.max_raw();
  min_ = to.min_raw();
  if (shift_ < 0) {
    hi_ = static_cast<std::int64_t>(FixedWide(max_) >> -shift_);
    lo_ = static_cast<std::int64_t>(-((-FixedWide(min_)) >> -shift_));
  }
  auto choose = [&](bool exact) {
    FixedPath p = path;
    if (p == FixedPath::automatic)
      p = exact ? FixedPath::int64 : checkable ? FixedPath::checked : FixedPath::wide;
    if ((p == FixedPath::int64 && !exact) || (p == FixedPath::checked && !checkable))
      refuse("add", p, fa.to_string() + " + " + fb.to_string() + " -> " + to.to_string());
    return p;
  };
  path_ = choose(int64_exact(fa, fb));
  add3_path_ = choose(add3_int64_exact(fa, fb));
}

std::int64_t FixedAdder::general(std::int64_t a, std::int64_t b, int sign, bool& overflowed) const {
  const FixedResult r =
      sign > 0 ? fixed_add(a, fa_, b, fb_, to_, mode_) : fixed_sub(a, fa_, b, fb_, to_, mode_);
  overflowed |= r.overflowed;
  return r.raw;
}

std::int64_t FixedAdder::general3(std::int64_t a, std::int64_t b, std::int64_t c,
                                  bool& overflowed) const {
  // The exact sum of three (within 66 bits) aligned as fixed_add aligns, rounded once.
  const int fine = std::max(fa_.fraction_bits, fb_.fraction_bits);
  const FixedResult r = fixed_round(
      (FixedWide(a) + b + c) * (FixedWide(1) << (fine - fa_.fraction_bits)), fine, to_, mode_);
  overflowed |= r.overflowed;
  return r.raw;
}

FixedSquareRoot::FixedSquareRoot(const FixedFormat& fa, const FixedFormat& to,
                                 const FixedMode& mode, FixedPath path)
    : fa_(fa), to_(to), mode_(mode), max_(to.max_raw()) {
  // The same scaling as fixed_sqrt: the root of a 2^k, with j extra bits when k < 0.
  const int k = 2 * to.fraction_bits - fa.fraction_bits;
  extra_bits_ = k >= 0 ? 0 : (1 - k) / 2;
  shift_ = k + 2 * extra_bits_;
  scale_double_ = std::ldexp(1.0, shift_);
  fixed_sqrt(fa.max_raw(), fa, to, mode);  // throws where the general operation would
  if (path == FixedPath::automatic) path = FixedPath::int64;
  if (path == FixedPath::checked)
    refuse("square root", path, fa.to_string() + " -> " + to.to_string());
  path_ = path;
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

std::int64_t FixedSquareRoot::general(std::int64_t a, bool& overflowed) const {
  const FixedResult r = fixed_sqrt(a, fa_, to_, mode_);
  overflowed |= r.overflowed;
  return r.raw;
}

FixedReciprocal::FixedReciprocal(const FixedFormat& fb, const FixedFormat& to,
                                 const FixedMode& mode, FixedPath path)
    : fb_(fb), to_(to), mode_(mode), max_(to.max_raw()) {
  const int k = fb.fraction_bits + to.fraction_bits;
  numerator_ = std::ldexp(1.0, k);
  numerator_exact_ = FixedWide(1) << k;
  numerator_low_ = k >= 64 ? 0 : std::uint64_t{1} << k;
  fixed_reciprocal(1, fb, to, mode);  // throws where the general operation would
  if (path == FixedPath::automatic) path = FixedPath::int64;
  if (path == FixedPath::checked)
    refuse("reciprocal", path, fb.to_string() + " -> " + to.to_string());
  path_ = path;
}

std::int64_t FixedReciprocal::general(std::int64_t b, bool& overflowed) const {
  const FixedResult r = fixed_reciprocal(b, fb_, to_, mode_);
  overflowed |= r.overflowed;
  return r.raw;
}

}  // namespace rheosim::hw
