#pragma once

// Fixed-point arithmetic for the datapath's number formats, in plain integers: a value of
// format Qm.n is a two's-complement integer `raw` of 2 <= m + n <= 64 bits standing for
// raw * 2^-n (m integer bits, the sign among them; n <= 63). As in sc_fix, m may be zero or
// negative: holds [-1/16, 1/16) in 37 bits, for signals that never reach a unit. Each
// operation computes the exact result (in 128 bits) and then rounds it to the destination format
// and handles overflow, as SystemC's sc_fix does with the matching modes, which the tests use as
// the oracle:
//   Rounding::nearest   SC_RND  round to nearest, ties toward +infinity (add half an LSB, floor)
//   Rounding::truncate  SC_TRN  toward -infinity (drop the bits)
//   Overflow::saturate  SC_SAT  to the largest or smallest value of the format
//   Overflow::error     the result saturates and the overflow is reported to the caller
// Division, reciprocal and square root are exactly rounded in the same sense (the exact
// quotient or root, then the rounding mode), as a long-division or digit-by-digit hardware
// unit with enough iterations and a sticky bit gives.

#include <cstdint>
#include <string>

namespace rheosim::hw {

// GCC's and Clang's 128-bit integer, wide enough for any exact product of two 64-bit words.
__extension__ typedef __int128 FixedWide;

enum class Rounding { nearest, truncate };
enum class Overflow { saturate, error };
const char* to_string(Rounding rounding);
const char* to_string(Overflow overflow);

struct FixedFormat {
  int integer_bits = 32;   // m, the sign bit included (may be zero or negative)
  int fraction_bits = 32;  // n: 0 <= n <= 63, 2 <= m + n <= 64

  // "Qm.n"; throws std::invalid_argument naming the text and the rule it breaks.
  static FixedFormat parse(const std::string& text);
  std::string to_string() const;
  int width() const { return integer_bits + fraction_bits; }
  std::int64_t max_raw() const;
  std::int64_t min_raw() const;
  double resolution() const;  // 2^-n
  bool operator==(const FixedFormat& o) const {
    return integer_bits == o.integer_bits && fraction_bits == o.fraction_bits;
  }
};

// Rounding and overflow of one destination, and where an overflow is counted.
struct FixedMode {
  Rounding rounding = Rounding::nearest;
  Overflow overflow = Overflow::saturate;
};

// The outcome of one operation: the raw result and whether it had to saturate.
struct FixedResult {
  std::int64_t raw = 0;
  bool overflowed = false;
};

// An exact value raw * 2^-fraction_bits (any fraction_bits in [0, 126]) into `to`.
FixedResult fixed_round(FixedWide raw, int fraction_bits, const FixedFormat& to,
                        const FixedMode& mode);

FixedResult fixed_from_double(double value, const FixedFormat& to, const FixedMode& mode);
double fixed_to_double(std::int64_t raw, const FixedFormat& format);

FixedResult fixed_add(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode);
FixedResult fixed_sub(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode);
FixedResult fixed_mul(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode);
// a / b. A zero divisor is an overflow: the result saturates toward the sign of a (0 for 0).
// Exactly rounded while the exact intermediate |a| 2^(nb - na + n(to)) (or |b| 2^-(...))
// fits in 125 bits, which any datapath format does; beyond that std::invalid_argument.
FixedResult fixed_div(std::int64_t a, const FixedFormat& fa, std::int64_t b, const FixedFormat& fb,
                      const FixedFormat& to, const FixedMode& mode);
FixedResult fixed_reciprocal(std::int64_t b, const FixedFormat& fb, const FixedFormat& to,
                             const FixedMode& mode);
// sqrt(a) for a >= 0; a negative a is an overflow (the result saturates at 0). Exactly
// rounded while the radicand |a| 2^(2 n(to) - na) fits in 126 bits; beyond that
// std::invalid_argument.
FixedResult fixed_sqrt(std::int64_t a, const FixedFormat& fa, const FixedFormat& to,
                       const FixedMode& mode);

}  // namespace rheosim::hw
