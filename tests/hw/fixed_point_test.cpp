// The datapath's fixed-point type against SystemC's sc_fix (add, subtract, multiply, conversion
// from double, every rounding and overflow mode) and against exact GMP integer arithmetic
// (divide, reciprocal, square root), on random formats and operands; and the datapath's
// precomputed kernels (fixed_kernels.hpp) against those general operations.

#define SC_INCLUDE_FX
#include <gmpxx.h>

#include <random>
#include <systemc>

#include <gtest/gtest.h>

#include "hw/numerics/fixed_kernels.hpp"
#include "hw/numerics/fixed_point.hpp"

namespace rheosim::hw {
namespace {

using sc_dt::sc_fix;

sc_dt::sc_q_mode q_mode(Rounding r) {
  return r == Rounding::nearest ? sc_dt::SC_RND : sc_dt::SC_TRN;
}

sc_fix make(const FixedFormat& f, Rounding r) {
  return sc_fix(f.width(), f.integer_bits, q_mode(r), sc_dt::SC_SAT);
}

std::int64_t raw_of(const sc_fix& x, int width) {
  const auto bits = static_cast<std::uint64_t>(x.range(width - 1, 0).to_uint64());
  if (width == 64) return static_cast<std::int64_t>(bits);
  const std::uint64_t sign = std::uint64_t(1) << (width - 1);
  return static_cast<std::int64_t>((bits ^ sign) - sign);  // sign-extend
}

sc_fix from_raw(std::int64_t raw, const FixedFormat& f) {
  sc_fix x = make(f, Rounding::truncate);
  x = sc_dt::sc_fxval(static_cast<sc_dt::int64>(raw)) >> f.fraction_bits;
  return x;
}

struct Oracle {
  std::int64_t raw;
  bool overflowed;
};

// The oracle's result of `exact` in `to`: sc_fix quantizes and saturates; the same value in a
// format with 80 more integer bits tells whether saturation was needed.
Oracle oracle(const sc_dt::sc_fxval& exact, const FixedFormat& to, Rounding r) {
  sc_fix result = make(to, r);
  result = exact;
  sc_fix wide(to.width() + 80, to.integer_bits + 80, q_mode(r), sc_dt::SC_SAT);
  wide = exact;
  return {raw_of(result, to.width()), wide != result};
}

struct Random {
  std::mt19937_64 rng{2026};
  FixedFormat format() {
    // Negative integer bits too: formats narrower than a unit.
    std::uniform_int_distribution<int> m(-8, 24), n(0, 40);
    FixedFormat f{m(rng), n(rng)};
    if (f.width() > 64) f.fraction_bits = 64 - f.integer_bits;
    if (f.width() < 2) f.fraction_bits = 2 - f.integer_bits;
    return f;
  }
  std::int64_t raw(const FixedFormat& f) {
    std::uniform_int_distribution<std::int64_t> u(f.min_raw(), f.max_raw());
    // Small values too: they exercise rounding near zero.
    return rng() % 4 == 0 ? u(rng) >> std::uniform_int_distribution<int>(0, 40)(rng) : u(rng);
  }
};

void expect_equal(const FixedResult& got, const Oracle& want, const std::string& what) {
  EXPECT_EQ(got.raw, want.raw) << what;
  EXPECT_EQ(got.overflowed, want.overflowed) << what;
}

TEST(FixedPoint, AddSubtractMultiplyMatchScFixInEveryMode) {
  Random r;
  for (int trial = 0; trial < 20000; ++trial) {
    const FixedFormat fa = r.format(), fb = r.format(), to = r.format();
    const std::int64_t a = r.raw(fa), b = r.raw(fb);
    const sc_fix xa = from_raw(a, fa), xb = from_raw(b, fb);
    ASSERT_EQ(raw_of(xa, fa.width()), a);
    for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      const FixedMode mode{rounding, Overflow::saturate};
      const std::string what = fa.to_string() + " " + std::to_string(a) + ", " + fb.to_string() +
                               " " + std::to_string(b) + " -> " + to.to_string() +
                               (rounding == Rounding::nearest ? " nearest" : "");
      expect_equal(fixed_add(a, fa, b, fb, to, mode), oracle(xa + xb, to, rounding), "add " + what);
      expect_equal(fixed_sub(a, fa, b, fb, to, mode), oracle(xa - xb, to, rounding), "sub " + what);
      expect_equal(fixed_mul(a, fa, b, fb, to, mode), oracle(xa * xb, to, rounding), "mul " + what);
      if (HasFailure()) return;
    }
  }
}

TEST(FixedPoint, ConversionFromDoubleMatchesScFix) {
  Random r;
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-80, 40);
  for (int trial = 0; trial < 20000; ++trial) {
    const FixedFormat to = r.format();
    const double value = std::ldexp(mantissa(r.rng), exponent(r.rng));
    for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      const FixedResult got = fixed_from_double(value, to, {rounding, Overflow::saturate});
      expect_equal(got, oracle(sc_dt::sc_fxval(value), to, rounding),
                   std::to_string(value) + " -> " + to.to_string());
      if (HasFailure()) return;
    }
  }
}

// GMP's exact floor of n / d (d > 0), then the rounding mode.
mpz_class exact_quotient(const mpz_class& n, const mpz_class& d, Rounding rounding) {
  mpz_class q;
  if (rounding == Rounding::truncate) {
    mpz_fdiv_q(q.get_mpz_t(), n.get_mpz_t(), d.get_mpz_t());
  } else {
    const mpz_class n2 = 2 * n + d, d2 = 2 * d;  // floor(n / d + 1/2)
    mpz_fdiv_q(q.get_mpz_t(), n2.get_mpz_t(), d2.get_mpz_t());
  }
  return q;
}

Oracle saturate(const mpz_class& q, const FixedFormat& to) {
  if (q > mpz_class(std::to_string(to.max_raw()))) return {to.max_raw(), true};
  if (q < mpz_class(std::to_string(to.min_raw()))) return {to.min_raw(), true};
  return {std::stoll(q.get_str()), false};
}

mpz_class pow2(int k) {
  mpz_class p = 1;
  mpz_mul_2exp(p.get_mpz_t(), p.get_mpz_t(), static_cast<mp_bitcnt_t>(k));
  return p;
}

TEST(FixedPoint, DivisionAndReciprocalAreExactlyRounded) {
  Random r;
  for (int trial = 0; trial < 20000; ++trial) {
    const FixedFormat fa = r.format(), fb = r.format(), to = r.format();
    const int k = fb.fraction_bits - fa.fraction_bits + to.fraction_bits;
    if (k > 62 || k < -61) continue;  // within the documented limit for any operands
    const std::int64_t a = r.raw(fa), b = r.raw(fb);
    if (b == 0) continue;
    for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      // raw result = a 2^k / b
      mpz_class n = mpz_class(std::to_string(a)), d = mpz_class(std::to_string(b));
      if (k >= 0)
        n *= pow2(k);
      else
        d *= pow2(-k);
      if (d < 0) n = -n, d = -d;
      const Oracle want = saturate(exact_quotient(n, d, rounding), to);
      expect_equal(fixed_div(a, fa, b, fb, to, {rounding, Overflow::saturate}), want,
                   "div " + std::to_string(a) + " / " + std::to_string(b));
      if (HasFailure()) return;
    }
  }
  // Reciprocals of values in a datapath-like format.
  const FixedFormat length{8, 40}, inverse{24, 36};
  for (int trial = 0; trial < 5000; ++trial) {
    const std::int64_t b = r.raw(length);
    if (b == 0) continue;
    mpz_class n = pow2(length.fraction_bits + inverse.fraction_bits), d(std::to_string(b));
    if (d < 0) n = -n, d = -d;
    expect_equal(fixed_reciprocal(b, length, inverse, {Rounding::nearest, Overflow::saturate}),
                 saturate(exact_quotient(n, d, Rounding::nearest), inverse),
                 "1 / " + std::to_string(b));
  }
  EXPECT_TRUE(fixed_div(5, length, 0, length, inverse, {}).overflowed);
}

TEST(FixedPoint, SquareRootIsExactlyRounded) {
  Random r;
  for (int trial = 0; trial < 20000; ++trial) {
    const FixedFormat fa = r.format(), to = r.format();
    const int k = 2 * to.fraction_bits - fa.fraction_bits;
    if (k > 62) continue;  // within the documented limit for any operand
    const std::int64_t a = std::abs(r.raw(fa) / 2);
    for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      // raw result = sqrt(a 2^k): with 2j extra bits the radicand is an integer.
      const int j = k >= 0 ? 0 : (1 - k) / 2;
      const mpz_class m = mpz_class(std::to_string(a)) * pow2(k + 2 * j);
      mpz_class root;
      mpz_sqrt(root.get_mpz_t(), m.get_mpz_t());  // floor(sqrt(m)) = floor(result 2^j)
      mpz_class q;
      if (rounding == Rounding::truncate) {
        mpz_fdiv_q_2exp(q.get_mpz_t(), root.get_mpz_t(), static_cast<mp_bitcnt_t>(j));
      } else {
        // floor(result + 1/2): compare (2 q + 1)^2 / 4 with a 2^k exactly.
        mpz_fdiv_q_2exp(q.get_mpz_t(), root.get_mpz_t(), static_cast<mp_bitcnt_t>(j));
        const mpz_class up = 2 * q + 1;  // result >= q + 1/2  <=>  4 a 2^k >= (2q + 1)^2
        const mpz_class lhs = 4 * m, rhs = up * up * pow2(2 * j);
        if (lhs >= rhs) q += 1;
      }
      expect_equal(fixed_sqrt(a, fa, to, {rounding, Overflow::saturate}), saturate(q, to),
                   "sqrt " + std::to_string(a) + " " + fa.to_string() + " -> " + to.to_string());
      if (HasFailure()) return;
    }
  }
  EXPECT_TRUE(fixed_sqrt(-1, FixedFormat{8, 8}, FixedFormat{8, 8}, {}).overflowed);
}

TEST(FixedPoint, FormatsParseAndNameTheirErrors) {
  EXPECT_EQ(FixedFormat::parse("Q16.32"), (FixedFormat{16, 32}));
  EXPECT_EQ(FixedFormat::parse("Q1.63").width(), 64);
  EXPECT_EQ(FixedFormat::parse("Q-3.40"), (FixedFormat{-3, 40}));
  EXPECT_EQ(FixedFormat::parse("Q0.8").width(), 8);
  for (const char* bad :
       {"Q-8.8", "Q1.0", "Q40.40", "Q-1.64", "16.32", "Q16", "Qa.b", "Q16.-2", "Q--1.8", ""}) {
    try {
      FixedFormat::parse(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos)
          << e.what();
    }
  }
}

// A result of a kernel against the general operation's.
void expect_same(std::int64_t raw, bool overflowed, const FixedResult& want,
                 const std::string& what) {
  EXPECT_EQ(raw, want.raw) << what;
  EXPECT_EQ(overflowed, want.overflowed) << what;
}

TEST(FixedKernels, AddersAndMultipliersEqualTheGeneralOperations) {
  Random r;
  for (int trial = 0; trial < 20000; ++trial) {
    // Half the trials share the operands' fraction bits and narrow the result: the adders'
    // int64 path. Extreme operands make that path overflow int64 and fall back.
    FixedFormat fa = r.format(), fb = r.format(), to = r.format();
    if (trial % 2 == 0) {
      fb = fa;
      to.fraction_bits = std::min(to.fraction_bits, fa.fraction_bits);
      if (to.width() < 2) to.integer_bits = 2 - to.fraction_bits;
    }
    const bool extreme = trial % 7 == 0;
    const std::int64_t a = extreme ? fa.max_raw() : r.raw(fa);
    const std::int64_t b = extreme ? (trial % 2 ? fb.min_raw() : fb.max_raw()) : r.raw(fb);
    const std::int64_t c = extreme ? fb.max_raw() : r.raw(fb);
    for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      const FixedMode mode{rounding, Overflow::saturate};
      const std::string what = fa.to_string() + " " + std::to_string(a) + ", " + fb.to_string() +
                               " " + std::to_string(b) + " -> " + to.to_string() +
                               (rounding == Rounding::nearest ? " nearest" : " truncate");
      const FixedAdder adder(fa, fb, to, rounding);
      const FixedMultiplier multiplier(fa, fb, to, rounding);
      bool of = false;
      std::int64_t got = adder.add(a, b, of);
      expect_same(got, of, fixed_add(a, fa, b, fb, to, mode), "add " + what);
      of = false;
      got = adder.sub(a, b, of);
      expect_same(got, of, fixed_sub(a, fa, b, fb, to, mode), "sub " + what);
      of = false;
      got = multiplier(a, b, of);
      expect_same(got, of, fixed_mul(a, fa, b, fb, to, mode), "mul " + what);
      of = false;
      got = multiplier.negated(a, b, of);
      expect_same(got, of, fixed_mul(-a, fa, b, fb, to, mode), "negated mul " + what);
      if (fb == fa && fa.width() <= 62) {
        // a + b + c rounded once: the exact sum of three in 128 bits, as the general add
        // of (a + b) held exactly in a wide enough format and then c.
        const FixedFormat wide{fa.integer_bits + 2, fa.fraction_bits};
        of = false;
        got = adder.add3(a, b, c, of);
        const FixedResult ab = fixed_add(a, fa, b, fb, wide, mode);
        ASSERT_FALSE(ab.overflowed);
        expect_same(got, of, fixed_add(ab.raw, wide, c, fb, to, mode), "add3 " + what);
      }
      if (HasFailure()) return;
    }
  }
}

// Perfect squares and their neighbours, beyond a double's 53 bits: the candidate root is then
// off by one either way and only the exact correction gives the right one.
TEST(FixedKernels, SquareRootIsExactOnPerfectSquaresBeyondDoublePrecision) {
  const FixedFormat integer{64, 0}, root_format{40, 0};
  const FixedSquareRoot nearest(integer, root_format, {Rounding::nearest, Overflow::saturate});
  const FixedSquareRoot truncate(integer, root_format, {Rounding::truncate, Overflow::saturate});
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20000; ++trial) {
    const std::int64_t r = std::uniform_int_distribution<std::int64_t>(1 << 27, 3037000499)(rng);
    bool of = false;
    EXPECT_EQ(nearest(r * r, of), r);
    EXPECT_EQ(truncate(r * r, of), r);
    EXPECT_EQ(truncate(r * r - 1, of), r - 1);  // sqrt(r^2 - 1) = r - 1/(2r) - ...
    EXPECT_EQ(nearest(r * r - 1, of), r);
    EXPECT_EQ(truncate(r * r + 2 * r, of), r);  // below (r + 1)^2
    EXPECT_FALSE(of);
    if (HasFailure()) return;
  }
}

TEST(FixedKernels, SquareRootAndReciprocalEqualTheGeneralOperations) {
  Random r;
  for (int trial = 0; trial < 20000; ++trial) {
    const FixedFormat fa = r.format(), to = r.format();
    // Operands from 1 to the format's largest, each size equally likely.
    const int bits = std::uniform_int_distribution<int>(1, fa.width() - 1)(r.rng);
    const std::int64_t a = std::uniform_int_distribution<std::int64_t>(
        1, fa.max_raw() >> (fa.width() - 1 - bits))(r.rng);
    for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      const FixedMode mode{rounding, Overflow::saturate};
      const std::string what = fa.to_string() + " " + std::to_string(a) + " -> " + to.to_string() +
                               (rounding == Rounding::nearest ? " nearest" : " truncate");
      bool of = false;
      try {
        const FixedSquareRoot root(fa, to, mode);
        const std::int64_t got = root(a, of);
        expect_same(got, of, fixed_sqrt(a, fa, to, mode), "sqrt " + what);
      } catch (const std::invalid_argument&) {
        EXPECT_THROW(fixed_sqrt(fa.max_raw(), fa, to, mode), std::invalid_argument) << what;
      }
      try {
        const FixedReciprocal reciprocal(fa, to, mode);
        for (const std::int64_t b : {a, -a}) {
          of = false;
          const std::int64_t got = reciprocal(b, of);
          expect_same(got, of, fixed_reciprocal(b, fa, to, mode), "reciprocal " + what);
        }
      } catch (const std::invalid_argument&) {
        EXPECT_THROW(fixed_reciprocal(1, fa, to, mode), std::invalid_argument) << what;
      }
      if (HasFailure()) return;
    }
  }
}

}  // namespace
}  // namespace rheosim::hw
