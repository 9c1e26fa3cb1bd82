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

const FixedPath kPaths[] = {FixedPath::automatic, FixedPath::int64, FixedPath::checked,
                            FixedPath::wide, FixedPath::general};

// The instances of an operator on every path it has for its formats (a path it does not have
// is refused at construction, which is checked here too), with the path's name.
template <class Op, class Make>
std::vector<std::pair<std::string, Op>> on_every_path(Make make) {
  std::vector<std::pair<std::string, Op>> out;
  for (const FixedPath path : kPaths) {
    try {
      const Op op = make(path);
      EXPECT_NE(op.path(), FixedPath::automatic);
      if (path != FixedPath::automatic) {
        EXPECT_EQ(op.path(), path);
      }
      out.emplace_back(std::string(" [") + to_string(path) + " -> " + to_string(op.path()) + "]",
                       op);
    } catch (const std::invalid_argument&) {
      EXPECT_NE(path, FixedPath::automatic);
      EXPECT_NE(path, FixedPath::wide);
      EXPECT_NE(path, FixedPath::general);
    }
  }
  return out;
}

// Adds, subtracts, three-input adds, products and negated products of a and b (and c) on every
// path the formats give, against the general operations and, for add, subtract and multiply,
// against sc_fix.
void check_adders_and_multipliers(const FixedFormat& fa, const FixedFormat& fb,
                                  const FixedFormat& to, std::int64_t a, std::int64_t b,
                                  std::int64_t c, const std::string& label) {
  const sc_fix xa = from_raw(a, fa), xb = from_raw(b, fb);
  for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
    const FixedMode mode{rounding, Overflow::saturate};
    const std::string what = label + fa.to_string() + " " + std::to_string(a) + ", " +
                             fb.to_string() + " " + std::to_string(b) + " -> " + to.to_string() +
                             (rounding == Rounding::nearest ? " nearest" : " truncate");
    const FixedResult add = fixed_add(a, fa, b, fb, to, mode);
    const FixedResult sub = fixed_sub(a, fa, b, fb, to, mode);
    const FixedResult mul = fixed_mul(a, fa, b, fb, to, mode);
    expect_equal(add, oracle(xa + xb, to, rounding), "general add " + what);
    expect_equal(sub, oracle(xa - xb, to, rounding), "general sub " + what);
    expect_equal(mul, oracle(xa * xb, to, rounding), "general mul " + what);
    // -(a b) exactly, rounded once.
    const FixedResult negated =
        fixed_round(-(FixedWide(a) * b), fa.fraction_bits + fb.fraction_bits, to, mode);
    expect_equal(negated, oracle(-(xa * xb), to, rounding), "general negated mul " + what);
    for (const auto& [path, adder] : on_every_path<FixedAdder>(
             [&](FixedPath p) { return FixedAdder(fa, fb, to, rounding, p); })) {
      bool of = false;
      std::int64_t got = adder.add(a, b, of);
      expect_same(got, of, add, "add" + path + " " + what);
      of = false;
      got = adder.sub(a, b, of);
      expect_same(got, of, sub, "sub" + path + " " + what);
      if (fb == fa && fa.width() <= 62) {
        // a + b + c rounded once: the exact sum of three, as the general add of (a + b) held
        // exactly in a wide enough format and then c.
        const FixedFormat wide{fa.integer_bits + 2, fa.fraction_bits};
        of = false;
        got = adder.add3(a, b, c, of);
        const FixedResult ab = fixed_add(a, fa, b, fb, wide, mode);
        ASSERT_FALSE(ab.overflowed);
        expect_same(got, of, fixed_add(ab.raw, wide, c, fb, to, mode), "add3" + path + " " + what);
      }
    }
    for (const auto& [path, multiplier] : on_every_path<FixedMultiplier>(
             [&](FixedPath p) { return FixedMultiplier(fa, fb, to, rounding, p); })) {
      bool of = false;
      std::int64_t got = multiplier(a, b, of);
      expect_same(got, of, mul, "mul" + path + " " + what);
      of = false;
      got = multiplier.negated(a, b, of);
      expect_same(got, of, negated, "negated mul" + path + " " + what);
    }
  }
}

TEST(FixedKernels, EveryPathOfAddersAndMultipliersEqualsTheGeneralOperationsAndScFix) {
  Random r;
  for (int trial = 0; trial < 10000; ++trial) {
    // Half the trials share the operands' fraction bits and narrow the result, as most of
    // the datapath's adders do. Extreme operands make the checked path leave int64.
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
    check_adders_and_multipliers(fa, fb, to, a, b, c, "");
    if (HasFailure()) return;
  }
}

// The raw values of a format where paths change hands: its ends, one inside them, and small
// values of both signs.
std::vector<std::int64_t> edges(const FixedFormat& f) {
  return {f.min_raw(),     f.min_raw() + 1, -1, 0, 1, f.max_raw() - 1, f.max_raw(),
          f.max_raw() / 3, f.min_raw() / 5};
}

// The formats where an operator's automatic path changes from int64 to the next: a product of
// widths 63 (int64) and 64 (wide); adders whose aligned operands' largest magnitudes add up
// to just below 2^62 (int64) and to 2^62 (checked); alignments of 62 (checked) and 63 (wide);
// shifts of the int64 rounding from -63 to 126, where it clamps them (63 and beyond) and
// bounds a left shift. Each at its extreme operands, on every path.
TEST(FixedKernels, EveryPathEqualsTheGeneralOperationsWherePathsHandOver) {
  struct Case {
    FixedFormat fa, fb, to;
  };
  std::vector<Case> cases;
  std::mt19937_64 rng(31);
  for (int wa = 2; wa <= 62; wa += 3) {
    for (const int wb : {63 - wa, 64 - wa}) {
      if (wb < 2) continue;
      // Fraction bits from both ends of their range, destinations that shift the product
      // by -63 .. 126.
      for (int t = 0; t < 6; ++t) {
        const int na = static_cast<int>(rng() % 64), nb = static_cast<int>(rng() % 64);
        const int nto = static_cast<int>(rng() % 64);
        const int wto = 2 + static_cast<int>(rng() % 63);
        cases.push_back({{wa - na, na}, {wb - nb, nb}, {wto - nto, nto}});
      }
    }
  }
  // The int64 rounding's largest shifts: products of formats 63 bits wide together (int64)
  // and 64 (wide: the product of the two minima, 2^62, leaves no room for the bias) with 126
  // fraction bits, into destinations of 0 .. 63 (shifts of 63 .. 126); and shifts of 62 .. 65.
  for (const int nto : {0, 1, 30, 61, 62, 63})
    for (const int wto : {2, 30, 64})
      for (const int wb : {31, 32})
        cases.push_back({{32 - 63, 63}, {wb - 63, 63}, {wto - nto, nto}});
  for (const int s : {62, 63, 64, 65}) {
    const int na = s / 2, nb = s - s / 2;
    cases.push_back({{31 - na, na}, {32 - nb, nb}, {20, 0}});
  }
  // Adders: fa = fb = Q(w).0 (aligned bound 2^w: int64 up to w = 61, then checked); an
  // alignment of s bits (fa Q2.0, fb Q(1 - s).s: bound 2^(1 + s) + 2^s, int64 up to s = 60,
  // checked to 62, wide at 63); each into coarser, equal and finer destinations.
  for (const int w : {58, 59, 60, 61, 62, 63, 64})
    for (const FixedFormat to : {FixedFormat{64, 0}, FixedFormat{8, 8}, FixedFormat{w, 0}})
      cases.push_back({{w, 0}, {w, 0}, to});
  for (const int s : {0, 1, 2, 30, 59, 60, 61, 62, 63})
    for (const FixedFormat to : {FixedFormat{8, 8}, FixedFormat{1, 63}, FixedFormat{64, 0}})
      cases.push_back({{2, 0}, {1 - s + 1, s}, to});
  // Destinations finer than the operands: left shifts of 1 .. 63 with their bounds.
  for (const int up : {1, 2, 31, 61, 62, 63})
    for (const int w : {2, 3, 20, 40, 63, 64})
      for (const int wto : {2, 20, 64})
        cases.push_back({{w, 0}, {w, 0}, {wto - up, up}});
  for (const Case& c : cases) {
    if (c.fa.width() < 2 || c.fa.width() > 64 || c.fb.width() < 2 || c.fb.width() > 64 ||
        c.to.width() < 2 || c.to.width() > 64)
      continue;
    for (const std::int64_t a : edges(c.fa))
      for (const std::int64_t b : edges(c.fb)) {
        check_adders_and_multipliers(c.fa, c.fb, c.to, a, b, b, "edge ");
        if (HasFailure()) return;
      }
  }
  // Which path each operator chose at the bound (after the bits, which say more).
  for (int wa = 2; wa <= 62; wa += 3)
    for (const int wb : {63 - wa, 64 - wa})
      EXPECT_EQ(FixedMultiplier({wa, 0}, {wb, 0}, {64, 0}, Rounding::nearest).path(),
                wa + wb <= 63 ? FixedPath::int64 : FixedPath::wide);
  EXPECT_EQ(FixedAdder({61, 0}, {61, 0}, {64, 0}, Rounding::nearest).path(), FixedPath::int64);
  EXPECT_EQ(FixedAdder({62, 0}, {62, 0}, {64, 0}, Rounding::nearest).path(), FixedPath::checked);
  EXPECT_EQ(FixedAdder({2, 0}, {1, 62}, {8, 8}, Rounding::nearest).path(), FixedPath::checked);
  EXPECT_EQ(FixedAdder({2, 0}, {1, 63}, {8, 8}, Rounding::nearest).path(), FixedPath::wide);
  EXPECT_EQ(FixedAdder({20, 0}, {20, 0}, {8, 8}, Rounding::nearest).add3_path(), FixedPath::int64);
  EXPECT_EQ(FixedAdder({61, 0}, {61, 0}, {8, 8}, Rounding::nearest).add3_path(),
            FixedPath::int64);  // 3 2^60 < 2^62
  EXPECT_EQ(FixedAdder({62, 0}, {62, 0}, {8, 8}, Rounding::nearest).add3_path(),
            FixedPath::checked);
}

// Perfect squares and their neighbours, beyond a double's 53 bits: the candidate root is then
// off by one either way and only the exact correction gives the right one. On every path.
TEST(FixedKernels, SquareRootIsExactOnPerfectSquaresBeyondDoublePrecision) {
  const FixedFormat integer{64, 0}, root_format{40, 0};
  for (const FixedPath path : {FixedPath::int64, FixedPath::wide, FixedPath::general}) {
    SCOPED_TRACE(to_string(path));
    const FixedSquareRoot nearest(integer, root_format, {Rounding::nearest, Overflow::saturate},
                                  path);
    const FixedSquareRoot truncate(integer, root_format, {Rounding::truncate, Overflow::saturate},
                                   path);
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
}

// sqrt(a) and 1/b of `fa` into `to` on every path against the general operations.
void check_root_and_reciprocal(const FixedFormat& fa, const FixedFormat& to, std::int64_t a,
                               const std::string& label) {
  for (Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
    const FixedMode mode{rounding, Overflow::saturate};
    const std::string what = label + fa.to_string() + " " + std::to_string(a) + " -> " +
                             to.to_string() +
                             (rounding == Rounding::nearest ? " nearest" : " truncate");
    bool throws = false;
    try {
      fixed_sqrt(fa.max_raw(), fa, to, mode);
    } catch (const std::invalid_argument&) {
      throws = true;
    }
    if (throws) {
      EXPECT_THROW(FixedSquareRoot(fa, to, mode), std::invalid_argument) << what;
    } else {
      const FixedResult want = fixed_sqrt(a, fa, to, mode);
      for (const auto& [path, root] : on_every_path<FixedSquareRoot>(
               [&](FixedPath p) { return FixedSquareRoot(fa, to, mode, p); })) {
        bool of = false;
        const std::int64_t got = root(a, of);
        expect_same(got, of, want, "sqrt" + path + " " + what);
      }
    }
    throws = false;
    try {
      fixed_reciprocal(1, fa, to, mode);
    } catch (const std::invalid_argument&) {
      throws = true;
    }
    if (throws) {
      EXPECT_THROW(FixedReciprocal(fa, to, mode), std::invalid_argument) << what;
      continue;
    }
    for (const std::int64_t b : {a, -a}) {
      const FixedResult want = fixed_reciprocal(b, fa, to, mode);
      for (const auto& [path, reciprocal] : on_every_path<FixedReciprocal>(
               [&](FixedPath p) { return FixedReciprocal(fa, to, mode, p); })) {
        bool of = false;
        const std::int64_t got = reciprocal(b, of);
        expect_same(got, of, want, "reciprocal" + path + " " + what);
      }
    }
  }
}

TEST(FixedKernels, EveryPathOfSquareRootAndReciprocalEqualsTheGeneralOperations) {
  Random r;
  for (int trial = 0; trial < 10000; ++trial) {
    const FixedFormat fa = r.format(), to = r.format();
    // Operands from 1 to the format's largest, each size equally likely.
    const int bits = std::uniform_int_distribution<int>(1, fa.width() - 1)(r.rng);
    const std::int64_t a = std::uniform_int_distribution<std::int64_t>(
        1, fa.max_raw() >> (fa.width() - 1 - bits))(r.rng);
    check_root_and_reciprocal(fa, to, a, "");
    if (HasFailure()) return;
  }
}

// Where the root's double candidate reaches 2^50 (the int64 path's end: a long double's
// candidate beyond), where a quotient's double candidate leaves [1, 2^50) and where a divisor
// reaches 2^62 (the int64 path's end: the general operation beyond), with their neighbours.
TEST(FixedKernels, SquareRootAndReciprocalEqualTheGeneralOperationsWherePathsHandOver) {
  // Roots of a 2^38 about 2^50: a in Q64.0, the root in Q?.19.
  const FixedFormat radicand{64, 0}, root{40, 19};
  for (const FixedWide r : {(FixedWide(1) << 50) - 2, (FixedWide(1) << 50) - 1, FixedWide(1) << 50,
                            (FixedWide(1) << 50) + 1}) {
    const FixedWide a = (r * r) >> 38;
    for (const FixedWide near : {a - 1, a, a + 1})
      check_root_and_reciprocal(radicand, root, static_cast<std::int64_t>(near), "root edge ");
  }
  // Roots from 2^40 to 2^60.5 (of a 2^58, a in Q64.0, the root in Q32.29): the int64 path's
  // candidate and remainder would not be exact far beyond its end.
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::int64_t a = static_cast<std::int64_t>(rng() >> (1 + rng() % 42));
    check_root_and_reciprocal(radicand, {32, 29}, std::max<std::int64_t>(a, 1), "wide root ");
    if (HasFailure()) return;
  }
  // Quotients 2^k / b, k = 64 + 62 - ... : b in Q64.0 and the quotient in Q2.62 (k = 62):
  // b about 2^62 (the quotient about 1), about 2^12 (about 2^50), and the divisor bound.
  const FixedFormat divisor{64, 0}, quotient{2, 62};
  for (const std::int64_t b :
       {std::int64_t(1) << 62, (std::int64_t(1) << 62) - 1, (std::int64_t(1) << 62) + 1,
        std::int64_t(1) << 12, (std::int64_t(1) << 12) - 1, (std::int64_t(1) << 12) + 1,
        std::int64_t(3) << 60, INT64_MAX, INT64_MAX - 1})
    check_root_and_reciprocal(divisor, quotient, b, "divisor edge ");
  // And a quotient of 2^126 / b (both formats with 63 fraction bits) about the 2^50 bound.
  const FixedFormat fine{1, 63};
  for (const std::int64_t b : {std::int64_t(1) << 62, (std::int64_t(1) << 62) - 1,
                               (std::int64_t(1) << 50), (std::int64_t(1) << 50) + 1})
    check_root_and_reciprocal({2, 62}, fine, b, "fine edge ");
}

}  // namespace
}  // namespace rheosim::hw
