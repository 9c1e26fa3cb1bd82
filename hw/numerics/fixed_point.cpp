#include "hw/numerics/fixed_point.hpp"

#include <cmath>
#include <stdexcept>

namespace rheosim::hw {

namespace {

using i128 = FixedWide;

// v 2^k for k in [0, 126]: a product, since shifting a negative value left is undefined.
i128 scale(i128 v, int k) {
  return v * (i128(1) << k);
}

// floor(n / d) for d > 0.
i128 floor_div(i128 n, i128 d) {
  i128 q = n / d;
  if ((n % d != 0) && (n < 0)) --q;
  return q;
}

// A raw integer already in `to`'s scale, brought into its range.
FixedResult fit(i128 raw, const FixedFormat& to) {
  if (raw > to.max_raw()) return {to.max_raw(), true};
  if (raw < to.min_raw()) return {to.min_raw(), true};
  return {static_cast<std::int64_t>(raw), false};
}

// Bits of |v| (0 for 0).
int bit_length(std::int64_t v) {
  const std::uint64_t u = v < 0 ? 0 - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
  return u == 0 ? 0 : 64 - __builtin_clzll(u);
}

// floor(sqrt(m)) for 0 <= m < 2^127: long double's square root (64-bit significand) is within
// a unit or two of it, and exact integer comparisons settle the last digit.
i128 isqrt(i128 m) {
  if (m <= 0) return 0;
  i128 root = static_cast<i128>(std::sqrt(static_cast<long double>(m)));
  while (root * root > m)
    --root;
  while ((root + 1) * (root + 1) <= m)
    ++root;
  return root;
}

}  // namespace

const char* to_string(Rounding rounding) {
  return rounding == Rounding::truncate ? "truncate" : "nearest";
}
const char* to_string(Overflow overflow) {
  return overflow == Overflow::error ? "error" : "saturate";
}

FixedFormat FixedFormat::parse(const std::string& text) {
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument("'" + text + "': " + why);
  };
  if (text.size() < 4 || text[0] != 'Q') fail("expected \"Qm.n\", e.g. \"Q16.32\"");
  const std::size_t dot = text.find('.');
  if (dot == std::string::npos) fail("expected \"Qm.n\", e.g. \"Q16.32\"");
  auto number = [&](const std::string& digits, bool may_be_negative) {
    const bool negative = may_be_negative && !digits.empty() && digits[0] == '-';
    const std::string magnitude = negative ? digits.substr(1) : digits;
    if (magnitude.empty() || magnitude.size() > 3 ||
        magnitude.find_first_not_of("0123456789") != std::string::npos)
      fail("expected \"Qm.n\" with whole numbers m and n (m may be negative)");
    return negative ? -std::stoi(magnitude) : std::stoi(magnitude);
  };
  FixedFormat f;
  f.integer_bits = number(text.substr(1, dot - 1), true);
  f.fraction_bits = number(text.substr(dot + 1), false);
  if (f.fraction_bits > 63) fail("n must be at most 63 fraction bits");
  if (f.width() < 2) fail("m + n must be at least 2 bits (a sign and one more)");
  if (f.width() > 64) fail("m + n must be at most 64 bits");
  return f;
}

std::string FixedFormat::to_string() const {
  return "Q" + std::to_string(integer_bits) + "." + std::to_string(fraction_bits);
}

std::int64_t FixedFormat::max_raw() const {
  return width() == 64 ? INT64_MAX : (std::int64_t(1) << (width() - 1)) - 1;
}
std::int64_t FixedFormat::min_raw() const {
  return width() == 64 ? INT64_MIN : -(std::int64_t(1) << (width() - 1));
}
double FixedFormat::resolution() const {
  return std::ldexp(1.0, -fraction_bits);
}

FixedResult fixed_round(i128 raw, int fraction_bits, const FixedFormat& to, const FixedMode& mode) {
  const int shift = fraction_bits - to.fraction_bits;
  if (shift > 0) {
    if (shift > 126) return fit(mode.rounding == Rounding::truncate && raw < 0 ? -1 : 0, to);
    const i128 half = mode.rounding == Rounding::nearest ? i128(1) << (shift - 1) : 0;
    return fit((raw + half) >> shift, to);  // >> of a negative value is floor
  }
  const int up = -shift;
  if (raw == 0) return {0, false};
  if (up >= 64) return fit(raw > 0 ? i128(to.max_raw()) + 1 : i128(to.min_raw()) - 1, to);
  const i128 hi = i128(to.max_raw()) >> up, lo = -((-i128(to.min_raw())) >> up);
  if (raw > hi) return {to.max_raw(), true};
  if (raw < lo) return {to.min_raw(), true};
  return fit(raw * (i128(1) << up), to);
}

FixedResult fixed_from_double(double value, const FixedFormat& to, const FixedMode& mode) {
  if (std::isnan(value)) return {0, true};
  if (std::isinf(value)) return {value > 0 ? to.max_raw() : to.min_raw(), true};
  if (value == 0.0) return {0, false};
  int exponent = 0;
  const double fraction = std::frexp(value, &exponent);  // value = fraction 2^exponent
  const auto mantissa = static_cast<std::int64_t>(std::ldexp(fraction, 53));  // exact
  const int bits = 53 - exponent;  // value = mantissa 2^-bits
  if (bits < 0) return fit(mantissa > 0 ? i128(to.max_raw()) + 1 : i128(to.min_raw()) - 1, to);
  if (bits > 126) {
    // Far below the last bit: only the rounding's direction is left.
    const bool down = mode.rounding == Rounding::truncate && mantissa < 0;
    return fit(down ? -1 : 0, to);
  }
  return fixed_round(mantissa, bits, to, mode);
}

double fixed_to_double(std::int64_t raw, const FixedFormat& format) {
  return std::ldexp(static_cast<double>(raw), -format.fraction_bits);
}

FixedResult fixed_add(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode) {
  const int f = std::max(fa.fraction_bits, fb.fraction_bits);
  const i128 sum = scale(a, f - fa.fraction_bits) + scale(b, f - fb.fraction_bits);
  return fixed_round(sum, f, to, mode);
}

FixedResult fixed_sub(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode) {
  const int f = std::max(fa.fraction_bits, fb.fraction_bits);
  const i128 difference = scale(a, f - fa.fraction_bits) - scale(b, f - fb.fraction_bits);
  return fixed_round(difference, f, to, mode);
}

FixedResult fixed_mul(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode) {
  return fixed_round(i128(a) * i128(b), fa.fraction_bits + fb.fraction_bits, to, mode);
}

FixedResult fixed_div(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode) {
  if (b == 0) return fit(a > 0 ? i128(to.max_raw()) + 1 : a < 0 ? i128(to.min_raw()) - 1 : 0, to);
  // The result's raw value is a 2^k / b.
  const int k = fb.fraction_bits - fa.fraction_bits + to.fraction_bits;
  // 2 n + d must stay below 2^127.
  if ((k >= 0 ? bit_length(a) + k : bit_length(b) - k) > 125)
    throw std::invalid_argument("fixed-point division " + fa.to_string() + " / " + fb.to_string() +
                                " -> " + to.to_string() + " needs more than 128-bit intermediates");
  i128 n = k >= 0 ? scale(a, k) : i128(a);
  i128 d = k >= 0 ? i128(b) : scale(b, -k);
  if (d < 0) n = -n, d = -d;
  const i128 q =
      mode.rounding == Rounding::truncate ? floor_div(n, d) : floor_div(2 * n + d, 2 * d);
  return fit(q, to);
}

FixedResult fixed_reciprocal(std::int64_t b, const FixedFormat& fb, const FixedFormat& to,
                             const FixedMode& mode) {
  return fixed_div(1, FixedFormat{2, 0}, b, fb, to, mode);
}

FixedResult fixed_sqrt(std::int64_t a, const FixedFormat& fa, const FixedFormat& to,
                       const FixedMode& mode) {
  if (a < 0) return {0, true};
  // The result's raw value is sqrt(a 2^k); with j extra result bits the radicand a 2^(k + 2j)
  // is an integer.
  const int k = 2 * to.fraction_bits - fa.fraction_bits;
  const int j = k >= 0 ? 0 : (1 - k) / 2;
  if (bit_length(a) + k + 2 * j > 126)
    throw std::invalid_argument("fixed-point square root " + fa.to_string() + " -> " +
                                to.to_string() + " needs more than 128-bit intermediates");
  const i128 m = scale(a, k + 2 * j);
  const i128 root = isqrt(m);  // floor(sqrt(a 2^k) 2^j)
  i128 q;
  if (mode.rounding == Rounding::truncate) {
    q = root >> j;
  } else if (j == 0) {
    q = m > root * root + root ? root + 1 : root;  // sqrt(m) >= root + 1/2
  } else {
    q = (root + (i128(1) << (j - 1))) >> j;
  }
  return fit(q, to);
}

}  // namespace rheosim::hw
