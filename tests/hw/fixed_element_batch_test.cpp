// The AVX-512 element batch (hw/datapath/fixed_element_batch.hpp) lane by lane against the
// element circuit written here from the general operations of fixed_point.hpp (which
// fixed_point_test.cpp checks against sc_fix), on random elements from the ordinary to the
// degenerate: a lane the batch does not mark must be one the general operations finish without
// a saturation or a failure, with the same raw terms and damper rate; and ordinary lanes must
// mostly be finished by the batch, so that the fast path is the one tested.

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "hw/accelerator_config.hpp"
#include "hw/datapath/fixed_element_batch.hpp"
#include "hw/datapath/point_incidence.hpp"
#include "hw/numerics/fixed_point.hpp"

namespace rheosim::hw {
namespace {

using Raw = std::int64_t;

struct Lane {
  Raw xi[3], xj[3], vi[3], vj[3], damper, natural_length, k1, c1, c2, inv;
};

struct Outcome {
  bool clean = true;  // nothing saturated, no collapse, D within (0, l)
  Raw terms[3] = {0, 0, 0};
  Raw rate = 0;
};

// The circuit of fixed_datapath_test.cpp's reference, for one element.
Outcome general_circuit(const Lane& e, const FixedPointConfig& fx, Raw min_length) {
  const FixedMode mode = fx.mode;
  const FixedFormat &P = fx.format(FixedSignal::position), &V = fx.format(FixedSignal::velocity),
                    &Dl = fx.format(FixedSignal::damper_length), &F = fx.format(FixedSignal::force),
                    &M = fx.format(FixedSignal::material),
                    &I = fx.format(FixedSignal::intermediate);
  Outcome o;
  auto take = [&](const FixedResult& r) {
    o.clean &= !r.overflowed;
    return r.raw;
  };
  Raw d[3], dv[3];
  FixedWide squares = 0, closing_exact = 0;
  for (int c = 0; c < 3; ++c) {
    d[c] = take(fixed_sub(e.xj[c], P, e.xi[c], P, I, mode));
    dv[c] = take(fixed_sub(e.vj[c], V, e.vi[c], V, I, mode));
  }
  for (int c = 0; c < 3; ++c) {
    squares += take(fixed_mul(d[c], I, d[c], I, I, mode));
    closing_exact += take(fixed_mul(d[c], I, dv[c], I, I, mode));
  }
  const Raw squared = take(fixed_round(squares, I.fraction_bits, I, mode));
  const Raw l = take(fixed_sqrt(squared, I, I, mode));
  const Raw inv_l = take(fixed_reciprocal(l, I, I, mode));
  const Raw closing = take(fixed_round(closing_exact, I.fraction_bits, I, mode));
  const Raw ldot = take(fixed_mul(closing, I, inv_l, I, I, mode));
  const Raw voigt = take(fixed_sub(l, I, e.damper, Dl, I, mode));
  const Raw stretch = take(fixed_sub(voigt, I, e.natural_length, Dl, I, mode));
  const Raw spring = take(fixed_mul(e.k1, M, stretch, I, I, mode));
  const Raw viscous = take(fixed_mul(e.c1, M, ldot, I, I, mode));
  const Raw drive = take(fixed_add(spring, I, viscous, I, I, mode));
  o.rate = take(fixed_mul(e.inv, M, drive, I, I, mode));
  const Raw force =
      take(fixed_round(-(FixedWide(e.c2) * o.rate), M.fraction_bits + I.fraction_bits, I, mode));
  const Raw f_over_l = take(fixed_mul(force, I, inv_l, I, I, mode));
  for (int c = 0; c < 3; ++c)
    o.terms[c] = take(fixed_mul(f_over_l, I, d[c], I, F, mode));
  o.clean &= !(l < min_length) && e.damper > 0 && voigt > 0;
  return o;
}

FixedPointConfig formats(const std::vector<std::string>& names, Rounding rounding) {
  FixedPointConfig fx;
  for (int s = 0; s < kFixedSignalCount && s < static_cast<int>(names.size()); ++s)
    fx.formats[s] = FixedFormat::parse(names[s]);
  fx.mode.rounding = rounding;
  return fx;
}

// A random element: the ends `spread` apart (log-uniform), velocities up to `speed` m/s, the
// damper and natural lengths shares of l that are now and then out of (0, l).
Lane random_lane(std::mt19937_64& rng, const FixedPointConfig& fx, double spread, double decades,
                 double speed) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  auto in = [&](double value, FixedSignal s) {
    return fixed_from_double(value, fx.format(s), fx.mode).raw;
  };
  Lane e;
  const double length = spread * std::pow(10.0, -decades * unit(rng));
  double l2 = 0;
  for (int c = 0; c < 3; ++c) {
    const double base = 0.05 * u(rng), offset = length * u(rng);
    l2 += offset * offset;
    e.xi[c] = in(base, FixedSignal::position);
    e.xj[c] = in(base + offset, FixedSignal::position);
    e.vi[c] = in(speed * u(rng) * std::pow(10.0, -3.0 * unit(rng)), FixedSignal::velocity);
    e.vj[c] = in(speed * u(rng) * std::pow(10.0, -3.0 * unit(rng)), FixedSignal::velocity);
  }
  const double l = std::sqrt(l2);
  e.damper = in(l * (-0.05 + 1.0 * unit(rng)), FixedSignal::damper_length);
  e.natural_length = in(l * (0.2 + 0.8 * unit(rng)), FixedSignal::damper_length);
  const double k1 = std::pow(10.0, 4.0 * unit(rng)), c1 = std::pow(10.0, -2.0 + 3.0 * unit(rng));
  const double c2 = std::pow(10.0, -1.0 + 3.0 * unit(rng));
  e.k1 = in(k1, FixedSignal::material);
  e.c1 = in(c1, FixedSignal::material);
  e.c2 = in(c2, FixedSignal::material);
  e.inv = in(1.0 / (c1 + c2), FixedSignal::material);
  return e;
}

struct Counts {
  int lanes = 0, clean = 0, finished = 0;
};

// Groups of eight random lanes through the batch; every unmarked lane checked.
using Batch = unsigned (*)(const FixedElementBatchPlan&, const FixedElementBatchData&, std::size_t,
                           std::int64_t*, std::int64_t*);

// A batch of sixteen lanes: one call of a pair, or two of a single group.
struct BatchKind {
  const char* name;
  Batch batch;
  bool pair;
  bool avx2 = false;  // the AVX2 build: its shapes only (plan.avx2_usable), candidates below 2^50
};

// Groups of sixteen random lanes through the batch; every unmarked lane checked.
Counts check_batches(const BatchKind& kind, const FixedPointConfig& fx, double spread,
                     double decades, double speed, int groups, std::uint64_t seed) {
  FixedElementBatchPlan plan = make_fixed_element_batch_plan(fx);
  EXPECT_TRUE(plan.usable);
  const Raw min_length = fixed_from_double(1e-4, fx.format(FixedSignal::intermediate), fx.mode).raw;
  plan.min_length = min_length;
  std::mt19937_64 rng(seed);
  Counts n;
  constexpr int kLanes = 16;
  for (int g = 0; g < groups; ++g) {
    // x and v with the value after the last point's that the batch's tables keep.
    std::vector<Raw> x(6 * kLanes + 1), v(6 * kLanes + 1), k1(kLanes), c1(kLanes), c2(kLanes),
        inv(kLanes), natural(kLanes), damper(kLanes), terms(3 * kLanes), rate(kLanes);
    std::vector<std::int32_t> start3(kLanes), end3(kLanes);
    Lane lanes[kLanes];
    for (int e = 0; e < kLanes; ++e) {
      const Lane& a = lanes[e] = random_lane(rng, fx, spread, decades, speed);
      start3[e] = 6 * e;
      end3[e] = 6 * e + 3;
      for (int c = 0; c < 3; ++c) {
        x[6 * e + c] = a.xi[c];
        x[6 * e + 3 + c] = a.xj[c];
        v[6 * e + c] = a.vi[c];
        v[6 * e + 3 + c] = a.vj[c];
      }
      k1[e] = a.k1;
      c1[e] = a.c1;
      c2[e] = a.c2;
      inv[e] = a.inv;
      natural[e] = a.natural_length;
      damper[e] = a.damper;
    }
    const FixedElementBatchData data = {x.data(),       v.data(),     start3.data(), end3.data(),
                                        k1.data(),      c1.data(),    c2.data(),     inv.data(),
                                        natural.data(), damper.data()};
    const unsigned marked =
        kind.pair ? kind.batch(plan, data, 0, terms.data(), rate.data())
                  : kind.batch(plan, data, 0, terms.data(), rate.data()) |
                        kind.batch(plan, data, 8, terms.data() + 24, rate.data() + 8) << 8;
    for (int e = 0; e < kLanes; ++e) {
      const Outcome want = general_circuit(lanes[e], fx, min_length);
      ++n.lanes;
      n.clean += want.clean;
      if (marked & (1u << e)) continue;
      ++n.finished;
      SCOPED_TRACE("group " + std::to_string(g) + " lane " + std::to_string(e));
      EXPECT_TRUE(want.clean) << "the batch finished a lane that saturates or fails";
      if (!want.clean) continue;
      EXPECT_EQ(rate[e], want.rate);
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(terms[3 * e + c], want.terms[c]) << "component " << c;
    }
  }
  return n;
}

const std::vector<std::vector<std::string>> kFormatSets = {
    {},  // the defaults: Q8.52 x, v, D; Q20.44 force, accumulator; Q24.40 material, intermediate
    {"Q4.44", "Q4.44", "Q4.44", "Q12.36", "Q12.36", "Q16.32", "Q16.32"},
    {"Q4.28", "Q4.28", "Q4.28", "Q16.16", "Q16.16", "Q16.16", "Q16.16"},
    {"Q8.19", "Q8.19", "Q8.19", "Q8.19", "Q8.19", "Q8.19", "Q8.19"},
    {"Q4.44", "Q1.44", "Q4.44", "Q-1.40", "Q0.40", "Q16.32", "Q8.32"},  // saturates often
    // 64-bit positions: differences of far-apart points leave int64 and take FixedAdder's
    // 128-bit path, though they fit the intermediate format.
    {"Q1.63", "Q8.52", "Q8.52", "Q20.44", "Q20.44", "Q24.40", "Q24.40"},
    // The word-length search's answers (docs/numerics.md): differences of velocities into a
    // finer intermediate (a left shift after the sum).
    {"Q1.29", "Q1.23", "Q1.36", "Q2.15", "Q3.15", "Q10.26", "Q10.28"},
    {"Q1.39", "Q1.33", "Q1.42", "Q2.25", "Q3.25", "Q10.38", "Q10.38"},
    // Force terms shifted left by 4 (a force finer than the product of two intermediates);
    // products shifted by more than 63 (62-bit intermediates into a coarse force), reciprocals
    // up to 2^57, and every difference into a finer intermediate.
    {"Q-2.40", "Q-2.40", "Q-2.40", "Q12.44", "Q12.44", "Q16.20", "Q12.20"},
    {"Q2.20", "Q2.20", "Q2.20", "Q12.8", "Q12.8", "Q16.46", "Q12.50"},
};

// A random format per class that holds the lattice-like elements of random_lane: integer bits
// from what the class needs (positions within 0.07 m, lengths within 0.04 m, constants up to
// 10^4, intermediates up to about 10^3, forces up to 10^3) to six more, any fraction bits the
// width allows. Products then shift by anything from 0 to more than 63 and differences round
// into coarser or finer intermediates.
std::vector<std::string> random_formats(std::mt19937_64& rng) {
  const int needed[kFixedSignalCount] = {-2, -2, -3, 11, 11, 15, 12};
  std::vector<std::string> out;
  for (int c = 0; c < kFixedSignalCount; ++c) {
    const int m = needed[c] + static_cast<int>(rng() % 7);
    const int lowest = std::max(0, 2 - m), highest = std::min(63, 64 - m);
    const int n =
        lowest + static_cast<int>(rng() % static_cast<std::uint64_t>(highest - lowest + 1));
    out.push_back("Q" + std::to_string(m) + "." + std::to_string(n));
  }
  return out;
}

// Both builds of the batch (AVX-512 F and DQ, and with IFMA's products where there is IFMA),
// one group and a pair of groups side by side.
std::vector<BatchKind> batches() {
  std::vector<BatchKind> out;
  if (fixed_element_batch_available()) {
    out.push_back({"avx512", fixed_element_batch_avx512, false});
    out.push_back({"avx512 pair", fixed_element_batch_pair_avx512, true});
  }
  if (fixed_element_batch_ifma_available()) {
    out.push_back({"avx512 ifma", fixed_element_batch_avx512_ifma, false});
    out.push_back({"avx512 ifma pair", fixed_element_batch_pair_avx512_ifma, true});
  }
  if (fixed_element_batch_avx2_available()) {
    out.push_back({"avx2", fixed_element_batch_avx2, false, true});
    out.push_back({"avx2 pair", fixed_element_batch_pair_avx2, true, true});
  }
  return out;
}

// Whether a build of the batch takes these formats, and whether the ordinary elements'
// reciprocals (1/l up to 500 per metre) stay below its candidates' limit of 2^50 (the AVX2
// build has no correction step beyond; it marks those lanes).
bool takes(const BatchKind& kind, const FixedPointConfig& fx) {
  return !kind.avx2 || make_fixed_element_batch_plan(fx).avx2_usable;
}
bool carries_ordinary(const BatchKind& kind, const FixedPointConfig& fx) {
  return !kind.avx2 || fx.format(FixedSignal::intermediate).fraction_bits <= 41;
}

TEST(FixedElementBatch, UnmarkedLanesEqualTheGeneralOperations) {
  if (batches().empty()) GTEST_SKIP() << "no AVX-512 F and DQ or AVX2 here";
  for (const BatchKind& kind : batches()) {
    std::uint64_t seed = 1;
    for (const auto& names : kFormatSets)
      for (const Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
        const FixedPointConfig fx = formats(names, rounding);
        if (!takes(kind, fx)) continue;
        SCOPED_TRACE(std::string(kind.name) + " " +
                     fx.format(FixedSignal::intermediate).to_string() + " " + to_string(rounding));
        // Lattice-like elements, then lengths and speeds over many decades (collapses,
        // saturating products, reciprocals beyond the format, operands beyond 2^52).
        const Counts ordinary = check_batches(kind, fx, 0.02, 1.0, 0.05, 400, seed++);
        const Counts wild = check_batches(kind, fx, 5.0, 6.0, 50.0, 400, seed++);
        // The fast path carries ordinary elements: nearly all the lanes the general
        // operations finish cleanly.
        if (carries_ordinary(kind, fx)) {
          EXPECT_GE(ordinary.finished, ordinary.clean * 9 / 10);
        }
        EXPECT_GT(ordinary.clean, ordinary.lanes / 10);
        EXPECT_GT(wild.lanes, wild.finished);  // and the unusual ones are marked, not finished
      }
  }
}

// Radicands and divisors at the rounding boundaries: m = r^2 + r (the root just below a half
// unit), r^2 + r + 1 (just above), perfect squares and their neighbours, and divisors of the
// numerator, in every planned intermediate format and both roundings.
TEST(FixedElementBatch, SquareRootAndReciprocalEqualTheGeneralOperationsAtTheirBoundaries) {
  if (batches().empty()) GTEST_SKIP() << "no AVX-512 F and DQ or AVX2 here";
  std::mt19937_64 rng(99);
  for (const auto& names : kFormatSets)
    for (const Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      const FixedPointConfig fx = formats(names, rounding);
      const FixedFormat& I = fx.format(FixedSignal::intermediate);
      SCOPED_TRACE(I.to_string() + " " + to_string(rounding));
      const FixedElementBatchPlan plan = make_fixed_element_batch_plan(fx);
      const int shift = plan.root_shift;
      std::vector<Raw> radicands, divisors;
      for (int n = 0; n < 4000; ++n) {
        // Radicands a (m = a 2^shift) about m = r^2 + r, where the root is just below r + 1/2
        // (r = t 2^shift - 1), and about perfect squares (r = t 2^ceil(shift / 2)), r < 2^50.
        auto push = [&](FixedWide a) {
          for (FixedWide near : {a - 1, a, a + 1})
            if (near > 0 && near <= I.max_raw()) radicands.push_back(static_cast<Raw>(near));
        };
        if (shift < 50) {
          const FixedWide t =
              1 + static_cast<FixedWide>(rng() % (std::uint64_t{1} << (49 - shift)));
          push(((t << shift) - 1) * t);
        }
        const int half = (shift + 1) / 2;
        const FixedWide t = 1 + static_cast<FixedWide>(rng() % (std::uint64_t{1} << (49 - half)));
        push((t * t) << (2 * half - shift));
        push(static_cast<Raw>(rng() >> (1 + rng() % 63)));
        // Radicands beyond 2^53 just above a square f^2 2^-shift: rounded down to a double,
        // they give a double root below f, a candidate one low.
        const int above = (53 + shift + 1) / 2;
        if (above < 50) {
          const FixedWide f =
              (FixedWide(1) << above) +
              static_cast<FixedWide>(rng() % (std::uint64_t{1} << 49));  // below 2^50
          push((f * f + (FixedWide(1) << shift) - 1) >> shift);
        }
        const auto b = static_cast<Raw>(rng() >> (1 + rng() % 63));
        if (b > 0 && b <= I.max_raw()) {
          divisors.push_back(b);
          if (b > 1) divisors.push_back(b - 1);
        }
      }
      for (int k = 0; k < 63 && k < I.width() - 1; ++k)
        divisors.push_back(Raw{1} << k);  // exact quotients
      // Divisors near 2^63 just below 2^k / f, whose double (rounded up) puts the double
      // quotient below f: the remainder of a quotient one or two low, more than 2^63, must not
      // wrap into a passing one.
      const int k = 2 * I.fraction_bits;
      if (k - 63 >= 2) {
        const FixedWide low = FixedWide(1) << (k - 63);
        for (int n = 0; n < 1000; ++n) {
          const FixedWide f =
              low + 1 + static_cast<FixedWide>(rng() % static_cast<std::uint64_t>(low / 4));
          const FixedWide b = (FixedWide(1) << k) / f;
          if (b <= I.max_raw()) divisors.push_back(static_cast<Raw>(b));
        }
      }
      using Unit = unsigned (*)(const FixedElementBatchPlan&, const std::int64_t*, std::int64_t*);
      // (The AVX2 build marks candidates from 2^50 on: the reciprocals of a fine intermediate
      // are mostly beyond.)
      auto check = [&](const std::vector<Raw>& operands, bool root, Unit unit, bool mostly = true) {
        int finished = 0;
        for (std::size_t g = 0; g + 8 <= operands.size(); g += 8) {
          Raw out[8];
          const Raw* in = &operands[g];
          const unsigned marked = unit(plan, in, out);
          for (int e = 0; e < 8; ++e) {
            if (marked & (1u << e)) continue;
            const Raw a = operands[g + e];
            const FixedResult want =
                root ? fixed_sqrt(a, I, I, fx.mode) : fixed_reciprocal(a, I, I, fx.mode);
            EXPECT_FALSE(want.overflowed) << (root ? "sqrt " : "1/") << a;
            EXPECT_EQ(out[e], want.raw) << (root ? "sqrt " : "1/") << a;
            ++finished;
          }
        }
        if (mostly) {
          EXPECT_GT(finished, static_cast<int>(operands.size()) / 4);
        }
      };
      if (fixed_element_batch_available()) {
        SCOPED_TRACE("avx512");
        check(radicands, true, fixed_batch_square_root_avx512);
        check(divisors, false, fixed_batch_reciprocal_avx512);
      }
      if (fixed_element_batch_ifma_available()) {
        SCOPED_TRACE("avx512 ifma");
        check(radicands, true, fixed_batch_square_root_avx512_ifma);
        check(divisors, false, fixed_batch_reciprocal_avx512_ifma);
      }
      if (fixed_element_batch_avx2_available()) {
        SCOPED_TRACE("avx2");
        check(radicands, true, fixed_batch_square_root_avx2);
        check(divisors, false, fixed_batch_reciprocal_avx2, I.fraction_bits <= 41);
      }
    }
}

// Eight lanes of a batch multiplier (`name`'s build) against fixed_mul: each lane marked
// exactly where the product saturates, and an unmarked lane's result the general one. The IFMA
// form bounds magnitudes by max for both signs, so that there a product of exactly the
// destination's minimum may be marked too (the scalar circuit then finishes it).
void expect_products_of_fixed_mul(const std::string& name, const FixedFormat& a_format,
                                  const FixedFormat& b_format, const FixedFormat& to,
                                  Rounding rounding, const Raw a[8], const Raw b[8],
                                  const Raw out[8], unsigned marked) {
  for (int e = 0; e < 8; ++e) {
    const FixedResult want = fixed_mul(a[e], a_format, b[e], b_format, to, {rounding});
    SCOPED_TRACE(name + " " + a_format.to_string() + " x " + b_format.to_string() + " -> " +
                 to.to_string() + ": " + std::to_string(a[e]) + " x " + std::to_string(b[e]));
    const unsigned lane_marked = (marked >> e) & 1u;
    const bool ifma_at_minimum =
        name == "avx512 ifma" && !want.overflowed && want.raw == to.min_raw() && lane_marked == 1;
    if (!ifma_at_minimum) EXPECT_EQ(lane_marked, want.overflowed ? 1u : 0u);
    if (lane_marked == 0) EXPECT_EQ(out[e], want.raw);
  }
}

// Products of every shift (-63..126) into formats of every width, with operands from a few bits
// to the full 64 (on both sides of IFMA's 2^52), against fixed_mul.
TEST(FixedElementBatch, ProductsEqualTheGeneralOperationAtEveryShift) {
  if (batches().empty()) GTEST_SKIP() << "no AVX-512 F and DQ or AVX2 here";
  using Multiply = unsigned (*)(const FixedBatchMultiplier&, const std::int64_t*,
                                const std::int64_t*, std::int64_t*);
  std::vector<std::pair<const char*, Multiply>> multipliers;
  if (fixed_element_batch_available())
    multipliers.push_back({"avx512", fixed_batch_multiply_avx512});
  if (fixed_element_batch_ifma_available())
    multipliers.push_back({"avx512 ifma", fixed_batch_multiply_avx512_ifma});
  // The AVX2 build: products shifted by 1..63 (its plans take no others).
  if (fixed_element_batch_avx2_available())
    multipliers.push_back({"avx2", fixed_batch_multiply_avx2});
  std::mt19937_64 rng(7);
  // Operands of up to `most` bits (52: every lane within IFMA's multiply-adds, now and then at
  // their largest, where the 104-bit products reach the top of the shifted result).
  auto operand = [&](const FixedFormat& f, int most) {
    const int width = std::min(f.width(), most);
    const int bits = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(width));
    Raw r = static_cast<Raw>(rng() >> (64 - bits));
    if (most == 52 && rng() % 2 == 0) {
      // In [2^51, 2^52), half of them near the top: products of 102 to 104 bits.
      const int below = rng() % 2 ? 10 : 51;
      r = (Raw{1} << 52) - 1 - static_cast<Raw>(rng() % (std::uint64_t{1} << below));
    }
    if (rng() & 1) r = -r;
    return std::clamp(r, f.min_raw(), f.max_raw());
  };
  for (const auto& [name, multiply] : multipliers)
    for (const Rounding rounding : {Rounding::nearest, Rounding::truncate})
      for (int trial = 0; trial < 3000; ++trial) {
        // Operand and destination formats of 2..64 bits with 0..63 fraction bits: the
        // product's shift anywhere in -63..126.
        auto random_format = [&] {
          FixedFormat f;
          f.fraction_bits = static_cast<int>(rng() % 64);
          const int width = 2 + static_cast<int>(rng() % 63);
          f.integer_bits = width - f.fraction_bits;
          return f;
        };
        FixedFormat a_format = random_format(), b_format = random_format(), to = random_format();
        if (trial % 4 == 3) {
          // Every shift in turn with 64-bit operand formats and an integer (or, for negative
          // shifts, a fine) destination: with 52-bit operands the largest products reach 2^63
          // and beyond after any shift.
          const int shift = -63 + (trial / 4) % 190;
          a_format.fraction_bits = std::clamp(shift, 0, 63);
          b_format.fraction_bits = std::clamp(shift - a_format.fraction_bits, 0, 63);
          a_format.integer_bits = 64 - a_format.fraction_bits;
          b_format.integer_bits = 64 - b_format.fraction_bits;
          to.fraction_bits = shift < 0 ? -shift : 0;
          to.integer_bits = (rng() % 2 ? 64 : 2 + static_cast<int>(rng() % 63)) - to.fraction_bits;
          if (to.width() < 2) to.integer_bits = 2 - to.fraction_bits;
        }
        bool usable = true;
        const FixedBatchMultiplier k =
            make_fixed_batch_multiplier(a_format, b_format, to, rounding, usable);
        if (!usable) continue;
        if (std::string(name) == "avx2" && (k.shift < 1 || k.shift > 63)) continue;
        Raw a[8], b[8], out[8];
        const int most = trial % 2 ? 52 : 64;
        for (int e = 0; e < 8; ++e) {
          a[e] = operand(a_format, most);
          b[e] = operand(b_format, most);
          // Now and then -2^i 2^j landing on the destination's most negative value, or one
          // unit beyond: its magnitude is one more than the largest positive value's.
          const int eb = static_cast<int>(rng() % static_cast<std::uint64_t>(b_format.width() - 1));
          const int ea = to.width() - 1 + k.shift - eb + static_cast<int>(rng() % 2);
          if (e % 2 == 0 && ea >= 0 && ea <= a_format.width() - 1 && ea < most && eb < most) {
            a[e] = static_cast<Raw>(0 - (std::uint64_t{1} << ea));
            b[e] = Raw{1} << eb;
          }
        }
        expect_products_of_fixed_mul(name, a_format, b_format, to, rounding, a, b, out,
                                     multiply(k, a, b, out));
      }
}

// What the operands' bounds let a product skip (fixed_batch_product_bounds): one 64-bit
// multiply where they keep it and its rounding's half within int64, IFMA's form without its
// lane test where both are below 2^52, and (fixed_batch_operand_limit) the 64-bit multiply where
// every lane's b is found within its limit. Bounds whose product lies from 2^60 to 2^106 are
// offered; operands at the bounds (the largest products, both signs) and within them give
// fixed_mul's result and marks. A bound taken too freely shows as a wrong product at its ends.
TEST(FixedElementBatch, ProductsWithinTheirOperandsBoundsEqualTheGeneralOperation) {
  if (!fixed_element_batch_available()) GTEST_SKIP() << "no AVX-512 F and DQ here";
  using Multiply = unsigned (*)(const FixedBatchMultiplier&, const std::int64_t*,
                                const std::int64_t*, std::int64_t*);
  std::vector<std::pair<const char*, Multiply>> multipliers = {
      {"avx512", fixed_batch_multiply_avx512}};
  if (fixed_element_batch_ifma_available())
    multipliers.push_back({"avx512 ifma", fixed_batch_multiply_avx512_ifma});
  std::mt19937_64 rng(11);
  auto unit = [&] { return std::ldexp(static_cast<double>(rng() >> 11), -53); };  // [0, 1)
  // A magnitude of about 2^bits, at least 1 and at most 2^63.
  auto about = [](double bits) {
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::exp2(std::min(bits, 63.0))));
  };
  int exact = 0, refused = 0, ifma_by_bounds = 0, within_limit = 0;
  for (const auto& [name, multiply] : multipliers)
    for (const Rounding rounding : {Rounding::nearest, Rounding::truncate})
      for (int trial = 0; trial < 20000; ++trial) {
        FixedFormat a_format, b_format, to;
        a_format.fraction_bits = static_cast<int>(rng() % 64);
        a_format.integer_bits = 2 + static_cast<int>(rng() % 63) - a_format.fraction_bits;
        b_format.fraction_bits = static_cast<int>(rng() % 64);
        b_format.integer_bits = 2 + static_cast<int>(rng() % 63) - b_format.fraction_bits;
        // Mostly the int64 path's shifts (1..63), and now and then one beyond them on either
        // side (-8..0, 64..104), which neither bound may let into it.
        const int shift = trial % 4 != 0 ? 1 + static_cast<int>(rng() % 63)
                          : rng() % 2    ? -8 + static_cast<int>(rng() % 9)
                                         : 64 + static_cast<int>(rng() % 41);
        to.fraction_bits = a_format.fraction_bits + b_format.fraction_bits - shift;
        if (to.fraction_bits < 0 || to.fraction_bits > 63) continue;
        to.integer_bits = 2 + static_cast<int>(rng() % 63) - to.fraction_bits;
        bool usable = true;
        FixedBatchMultiplier k =
            make_fixed_batch_multiplier(a_format, b_format, to, rounding, usable);
        ASSERT_TRUE(usable);
        ASSERT_FALSE(k.exact_in_int64) << "set without bounds";
        const int ifma_of_formats = k.ifma;
        // Bounds within the operands' formats whose product is about 2^60 .. 2^106.
        const auto format_bound = [](const FixedFormat& f) {
          return std::uint64_t{1} << (f.width() - 1);
        };
        const double product_bits = 60.0 + 46.0 * unit();
        const double a_bits = unit() * product_bits;
        const std::uint64_t la = std::min(format_bound(a_format), about(a_bits));
        std::uint64_t lb = std::min(format_bound(b_format), about(product_bits - a_bits));
        fixed_batch_product_bounds(k, la, lb);
        fixed_batch_operand_limit(k, la);
        const long double largest = static_cast<long double>(la) * lb + k.half;
        if (k.exact_in_int64) {
          ++exact;
          EXPECT_TRUE(shift >= 1 && shift <= 63) << "the int64 path at shift " << shift;
        } else {
          ++refused;
          if (shift >= 1 && shift <= 63)
            EXPECT_GE(largest, 0x1p62L) << "refused a product far within int64";
          ifma_by_bounds += ifma_of_formats == 1 && k.ifma == 2;
          // Half the time every b within its limit (none outside shifts 1..63).
          if (shift < 1 || shift > 63) EXPECT_EQ(k.b_limit, 0) << "a limit at shift " << shift;
          if (k.b_limit > 0 && trial % 2 == 0) {
            lb = std::min(lb, static_cast<std::uint64_t>(k.b_limit));
            ++within_limit;
          }
        }
        // Lanes 0..3 at the bounds, in all four pairs of signs (+bound clamped to the format's
        // largest value); lanes 4..7 anywhere within them.
        auto at = [](std::uint64_t bound, const FixedFormat& f, bool negative) {
          const FixedWide value = negative ? -FixedWide(bound) : FixedWide(bound);
          return static_cast<Raw>(std::clamp<FixedWide>(value, f.min_raw(), f.max_raw()));
        };
        auto inside = [&](std::uint64_t bound, const FixedFormat& f) {
          const FixedWide value = FixedWide(rng() % bound) * (rng() % 2 ? 1 : -1);
          return static_cast<Raw>(std::clamp<FixedWide>(value, f.min_raw(), f.max_raw()));
        };
        Raw a[8], b[8], out[8];
        for (int e = 0; e < 8; ++e) {
          a[e] = e < 4 ? at(la, a_format, e % 2 == 1) : inside(la, a_format);
          b[e] = e < 4 ? at(lb, b_format, e == 1 || e == 2) : inside(lb, b_format);
        }
        expect_products_of_fixed_mul(name, a_format, b_format, to, rounding, a, b, out,
                                     multiply(k, a, b, out));
      }
  // Each way was offered often.
  EXPECT_GT(exact, 1000) << refused << " refused";
  EXPECT_GT(refused, 1000) << exact << " exact";
  EXPECT_GT(ifma_by_bounds, 500);
  EXPECT_GT(within_limit, 1000);
}

// Sums and differences of operands of any two formats (alignments of 0..63 bits) into
// destinations coarser or finer (shifts of -63..63), with operands that land on the
// destination's ends and one unit beyond, against fixed_add and fixed_sub: a lane the batch
// does not mark has the general operation's result, and no lane that saturates goes unmarked.
TEST(FixedElementBatch, SumsEqualTheGeneralOperationsAtEveryShift) {
  if (batches().empty()) GTEST_SKIP() << "no AVX-512 F and DQ or AVX2 here";
  std::mt19937_64 rng(8);
  auto random_format = [&] {
    FixedFormat f;
    f.fraction_bits = static_cast<int>(rng() % 64);
    f.integer_bits = 2 + static_cast<int>(rng() % 63) - f.fraction_bits;
    return f;
  };
  int finished = 0, lanes = 0;
  for (const Rounding rounding : {Rounding::nearest, Rounding::truncate})
    for (int trial = 0; trial < 4000; ++trial) {
      FixedFormat fa = random_format(), fb = trial % 3 ? random_format() : fa, to = random_format();
      if (trial % 5 == 0) to.fraction_bits = std::min(63, to.fraction_bits + 20);  // finer
      if (to.width() > 64) to.integer_bits = 64 - to.fraction_bits;
      bool usable = true;
      const FixedBatchAdder k = make_fixed_batch_adder(fa, fb, to, rounding, usable);
      ASSERT_TRUE(usable);
      Raw a[8], b[8], out[8];
      for (int e = 0; e < 8; ++e) {
        auto operand = [&](const FixedFormat& f) {
          const int bits = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(f.width()));
          Raw r = static_cast<Raw>(rng() >> (64 - bits));
          if (rng() & 1) r = -r;
          return std::clamp(r, f.min_raw(), f.max_raw());
        };
        a[e] = operand(fa);
        b[e] = e % 4 == 3 ? 0 : operand(fb);
        if (e % 4 == 3) {
          // a alone on the destination's largest or smallest value, or one unit beyond it
          // (the bound before a left shift), where fa holds it exactly.
          const int up = to.fraction_bits - fa.fraction_bits;
          FixedWide target = (rng() & 1) ? FixedWide(to.max_raw()) : FixedWide(to.min_raw());
          if (up >= 0) {
            target = (target >> up) + static_cast<int>(rng() % 3) - 1;
            if (target >= fa.min_raw() && target <= fa.max_raw()) a[e] = static_cast<Raw>(target);
          }
        }
      }
      for (const bool subtract : {false, true})
        for (const bool avx2 : {false, true}) {
          if (avx2 ? !fixed_element_batch_avx2_available() : !fixed_element_batch_available())
            continue;
          SCOPED_TRACE(avx2 ? "avx2" : "avx512");
          const unsigned marked = avx2 ? fixed_batch_add_avx2(k, a, b, subtract, out)
                                       : fixed_batch_add_avx512(k, a, b, subtract, out);
          for (int e = 0; e < 8; ++e) {
            const FixedMode mode{rounding, Overflow::saturate};
            const FixedResult want = subtract ? fixed_sub(a[e], fa, b[e], fb, to, mode)
                                              : fixed_add(a[e], fa, b[e], fb, to, mode);
            SCOPED_TRACE(fa.to_string() + (subtract ? " - " : " + ") + fb.to_string() + " -> " +
                         to.to_string() + ": " + std::to_string(a[e]) + ", " +
                         std::to_string(b[e]));
            ++lanes;
            if (want.overflowed) {
              EXPECT_TRUE(marked & (1u << e)) << "a saturating lane went unmarked";
            } else if (!(marked & (1u << e))) {
              EXPECT_EQ(out[e], want.raw);
              ++finished;
            }
          }
          if (HasFailure()) return;
        }
    }
  EXPECT_GT(finished, lanes / 2);  // the batch carries most of them
}

// The fabric's sums in AVX-512 lanes against the fabric's adders one term after the other
// (fixed_add of each +-term into the accumulator, in table order): random incidence lists
// with terms from a few bits to the force format's ends (near 2^63 in 64-bit forces), into
// accumulators finer, equal and coarser (the terms then rounded). A point the lanes finish
// has the adders' sums, and any point whose adders saturate is left to them.
TEST(FixedElementBatch, FabricSumsEqualTheAddersInOrder) {
  if (!fixed_element_batch_available()) GTEST_SKIP() << "no AVX-512 F and DQ here";
  std::mt19937_64 rng(12);
  int finished = 0, points_seen = 0, bounded_trials = 0;
  for (int trial = 0; trial < 300; ++trial) {
    FixedFormat force, accumulator;
    force.fraction_bits = static_cast<int>(rng() % 64);
    force.integer_bits = 2 + static_cast<int>(rng() % 63) - force.fraction_bits;
    if (trial % 4 == 0) force.integer_bits = 64 - force.fraction_bits;  // terms near 2^63
    accumulator.fraction_bits = static_cast<int>(rng() % 64);
    accumulator.integer_bits = 2 + static_cast<int>(rng() % 63) - accumulator.fraction_bits;
    const Rounding rounding = trial % 2 ? Rounding::nearest : Rounding::truncate;
    const FixedMode mode{rounding, Overflow::saturate};
    // The datapath's settings for these formats.
    const FixedPointSums sums = make_fixed_point_sums(force, accumulator, rounding);
    // 40 elements, 12 points, each element's ends at random.
    const std::size_t elements = 40, points = 12;
    std::vector<Raw> terms(3 * elements);
    for (Raw& t : terms) {
      const int bits = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(force.width()));
      t = static_cast<Raw>(rng() >> (64 - bits));
      if (rng() & 1) t = -t;
      if (rng() % (trial % 4 == 0 ? 4 : 16) == 0) t = rng() & 1 ? force.max_raw() : force.min_raw();
      t = std::clamp(t, force.min_raw(), force.max_raw());
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ends;
    for (std::size_t e = 0; e < elements; ++e)
      ends.emplace_back(static_cast<std::uint32_t>(rng() % points),
                        static_cast<std::uint32_t>(rng() % points));
    const PointIncidence in = build_point_incidence(ends, points);
    // The lanes' wiring: per point the terms it adds, then those it subtracts.
    std::vector<std::uint32_t> start, offsets;
    for (std::size_t i = 0; i < points; ++i)
      for (const std::uint32_t end_bit : {1u, 0u}) {
        start.push_back(static_cast<std::uint32_t>(offsets.size()));
        for (std::uint32_t j = in.start[i]; j < in.start[i + 1]; ++j)
          if ((in.entries[j] & 1) == end_bit) offsets.push_back(3 * (in.entries[j] >> 1));
      }
    start.push_back(static_cast<std::uint32_t>(offsets.size()));
    terms.push_back(0);  // the lanes load four values
    std::vector<Raw> got(3 * points, -7);
    std::vector<std::uint32_t> misfits(points);
    const std::size_t n = fixed_point_sums_avx512(sums, start.data(), offsets.data(), terms.data(),
                                                  0, points, got.data(), misfits.data());
    misfits.resize(n);
    // Where the largest term bounds every sum, the sums without checks, too: no point may
    // saturate then, and every sum must be the adders'.
    std::uint64_t largest = 0;
    for (const Raw t : terms)
      largest = std::max(largest,
                         t < 0 ? 0 - static_cast<std::uint64_t>(t) : static_cast<std::uint64_t>(t));
    const bool bounded = fixed_point_sums_bounded(sums, largest, in.max_degree());
    std::vector<Raw> unchecked(3 * points, -7);
    if (bounded) {
      ++bounded_trials;
      FixedPointSums without_checks = sums;
      without_checks.checked = false;
      EXPECT_EQ(fixed_point_sums_avx512(without_checks, start.data(), offsets.data(), terms.data(),
                                        0, points, unchecked.data(), misfits.data()),
                0u);
    }
    for (std::size_t i = 0; i < points; ++i) {
      bool saturated = false;
      Raw want[3] = {0, 0, 0};
      for (int c = 0; c < 3; ++c)
        for (std::uint32_t j = in.start[i]; j < in.start[i + 1]; ++j) {
          const std::uint32_t e = in.entries[j];
          const Raw t = terms[3 * (e >> 1) + c];
          const FixedResult r = e & 1
                                    ? fixed_add(want[c], accumulator, t, force, accumulator, mode)
                                    : fixed_sub(want[c], accumulator, t, force, accumulator, mode);
          saturated |= r.overflowed;
          want[c] = r.raw;
        }
      const bool misfit = std::find(misfits.begin(), misfits.end(), i) != misfits.end();
      SCOPED_TRACE(force.to_string() + " into " + accumulator.to_string() + ", point " +
                   std::to_string(i));
      ++points_seen;
      if (bounded) {
        EXPECT_FALSE(saturated) << "a bound that holds let a point's adders saturate";
        for (int c = 0; c < 3; ++c)
          EXPECT_EQ(unchecked[3 * i + c], want[c]) << "component " << c << " without checks";
      }
      if (saturated) {
        EXPECT_TRUE(misfit) << "a point whose adders saturate was summed in the lanes";
      } else if (!misfit) {
        ++finished;
        for (int c = 0; c < 3; ++c)
          EXPECT_EQ(got[3 * i + c], want[c]) << "component " << c;
      }
    }
    if (HasFailure()) return;
  }
  EXPECT_GT(finished, points_seen / 3);
  EXPECT_GT(bounded_trials, 20);
}

// The bound at its edges, each against the fabric's adders: truncated terms that are
// subtracted round up in magnitude (129 / 16 is 9 units of the accumulator, not 8), so 14 of
// them fit an 8-bit accumulator (126) and 15 (135) do not; and a term of 2^63 - 1 rounded by a
// bit fits the accumulator but wraps in the lanes' int64 bias, so it too must be checked.
TEST(FixedElementBatch, SumsBoundHoldsExactlyWhereNoAdderSaturates) {
  if (!fixed_element_batch_available()) GTEST_SKIP() << "no AVX-512 F and DQ here";
  // One point that starts `n` elements, each with the term `t` (x component; y, z zero).
  auto check = [&](const FixedFormat& force, const FixedFormat& accumulator, Rounding r, Raw t,
                   std::uint32_t n, bool subtracted) {
    const FixedMode mode{r, Overflow::saturate};
    Raw want = 0;
    bool saturated = false;
    for (std::uint32_t j = 0; j < n; ++j) {
      const FixedResult step = subtracted
                                   ? fixed_sub(want, accumulator, t, force, accumulator, mode)
                                   : fixed_add(want, accumulator, t, force, accumulator, mode);
      saturated |= step.overflowed;
      want = step.raw;
    }
    const FixedPointSums sums = make_fixed_point_sums(force, accumulator, r);
    const std::uint64_t magnitude =
        t < 0 ? 0 - static_cast<std::uint64_t>(t) : static_cast<std::uint64_t>(t);
    const bool bounded = fixed_point_sums_bounded(sums, magnitude, n);
    std::vector<Raw> terms(3 * n + 1, 0);
    std::vector<std::uint32_t> offsets(n);
    for (std::uint32_t j = 0; j < n; ++j)
      terms[3 * j] = t, offsets[j] = 3 * j;
    const std::vector<std::uint32_t> start =
        subtracted ? std::vector<std::uint32_t>{0, 0, n} : std::vector<std::uint32_t>{0, n, n};
    FixedPointSums unchecked = sums;
    unchecked.checked = false;
    Raw got[3] = {-7, -7, -7};
    std::uint32_t misfit = 0;
    fixed_point_sums_avx512(unchecked, start.data(), offsets.data(), terms.data(), 0, 1, got,
                            &misfit);
    return std::make_tuple(bounded, saturated, got[0] == want);
  };
  FixedFormat force, accumulator;
  force.integer_bits = 8, force.fraction_bits = 4;  // terms in 1/16 of the accumulator's unit
  accumulator.integer_bits = 8, accumulator.fraction_bits = 0;
  const auto [fits, fits_saturated, fits_equal] =
      check(force, accumulator, Rounding::truncate, 129, 14, true);
  EXPECT_FALSE(fits_saturated);
  EXPECT_TRUE(fits) << "14 terms of 9 units fit 127";
  EXPECT_TRUE(fits_equal);
  const auto [beyond, beyond_saturated, beyond_equal] =
      check(force, accumulator, Rounding::truncate, 129, 15, true);
  EXPECT_TRUE(beyond_saturated);
  EXPECT_FALSE(beyond) << "15 terms of 9 units do not fit 127";
  (void)beyond_equal;
  FixedFormat wide_force, wide_accumulator;
  wide_force.integer_bits = 63, wide_force.fraction_bits = 1;
  wide_accumulator.integer_bits = 64, wide_accumulator.fraction_bits = 0;
  const auto [top, top_saturated, top_equal] =
      check(wide_force, wide_accumulator, Rounding::nearest, INT64_MAX, 1, false);
  EXPECT_FALSE(top_saturated) << "2^63 - 1 halves into the accumulator";
  EXPECT_FALSE(top && !top_equal) << "a bound that lets the lanes' bias wrap the term";
  EXPECT_FALSE(top);
}

// The view's widening and the fabric's bound: raw values of every size (beyond 2^53 they
// round), counts that leave a partial vector, against the scalar loops they replace.
TEST(FixedElementBatch, WideningAndLargestMagnitudeEqualTheScalarLoops) {
  if (!fixed_element_batch_available()) GTEST_SKIP() << "no AVX-512 F and DQ here";
  std::mt19937_64 rng(11);
  for (std::size_t count : {0, 1, 7, 8, 9, 23, 100}) {
    std::vector<Raw> raw(count);
    for (Raw& r : raw)
      r = static_cast<Raw>(rng()) >> (rng() % 64);
    if (count > 3) raw[3] = INT64_MIN;
    for (int n : {0, 40, 52, 63}) {
      const double resolution = std::ldexp(1.0, -n);
      std::vector<double> got(count + 1, -1.0), want(count + 1, -1.0);
      fixed_widen_avx512(raw.data(), count, resolution, got.data());
      for (std::size_t j = 0; j < count; ++j)
        want[j] = static_cast<double>(raw[j]) * resolution;
      EXPECT_EQ(got, want) << count << " values, 2^-" << n;  // and nothing past the end
    }
    std::uint64_t largest = 0;
    for (Raw r : raw)
      largest = std::max(largest,
                         r < 0 ? 0 - static_cast<std::uint64_t>(r) : static_cast<std::uint64_t>(r));
    EXPECT_EQ(fixed_max_magnitude_avx512(raw.data(), count), largest) << count << " values";
  }
}

TEST(FixedElementBatch, EveryFormatIsPlanned) {
  for (const auto& names : kFormatSets)
    EXPECT_TRUE(make_fixed_element_batch_plan(formats(names, Rounding::nearest)).usable);
  // A destination finer than its operands (I with more fraction bits than P) included.
  EXPECT_TRUE(make_fixed_element_batch_plan(
                  formats({"Q8.30", "Q8.30", "Q8.30", "Q20.44", "Q20.44", "Q24.40", "Q24.40"},
                          Rounding::nearest))
                  .usable);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 1000; ++trial) {
    const FixedPointConfig fx = formats(random_formats(rng), Rounding::truncate);
    EXPECT_TRUE(make_fixed_element_batch_plan(fx).usable);
    EXPECT_TRUE(make_fixed_node_batch_plan(fx).usable);
  }
}

// Random format sets (random_formats) through every build of the batch: unmarked lanes equal
// the general operations, and ordinary elements that the general operations finish cleanly are
// mostly finished by the batch.
// Which of the batch's operators go untested at the 1 um word-length answer, worked out by hand:
// |x|, |v| < 1 (Q1), so |d|, |dv| <= 2, their products <= 4 and sums of three <= 12, l < 4, and
// with D, L < 1 (Q1.36) l - D <= 5 and the stretch <= 6, all far within the intermediate
// format's 512 (Q10.28). k1 (up to 512 in Q10.26) times a stretch of 6 is not, nor is anything
// that takes 1/l (up to the format's 512) or follows it.
TEST(FixedElementBatch, OperatorsThatTheFormatsKeepInRangeAreUntested) {
  const FixedPointConfig fx =
      formats({"Q1.29", "Q1.23", "Q1.36", "Q2.15", "Q3.15", "Q10.26", "Q10.28"}, Rounding::nearest);
  const FixedElementBatchPlan p = make_fixed_element_batch_plan(fx);
  for (const FixedBatchAdder* a :
       {&p.position_difference, &p.velocity_difference, &p.intermediate_sum, &p.d_dot_dv_sum,
        &p.length_difference, &p.stretch_difference})
    EXPECT_TRUE(a->bounded);
  EXPECT_FALSE(p.drive_sum.bounded);
  EXPECT_TRUE(p.d_squared_product.bounded);
  EXPECT_TRUE(p.d_dv_product.bounded);
  for (const FixedBatchMultiplier* m :
       {&p.spring_product, &p.damping_product, &p.length_rate_product, &p.damper_rate_product,
        &p.force_magnitude_product, &p.force_over_length_product, &p.force_output})
    EXPECT_FALSE(m->bounded);
  // 64-bit positions: |d| < 2 fits the default intermediate (Q24.40), but x_end - x_start of
  // two 64-bit words does not fit the lanes' int64, so the difference keeps its tests.
  const FixedPointConfig wide = formats(
      {"Q1.63", "Q8.52", "Q8.52", "Q20.44", "Q20.44", "Q24.40", "Q24.40"}, Rounding::nearest);
  EXPECT_FALSE(make_fixed_element_batch_plan(wide).position_difference.bounded);
  EXPECT_TRUE(make_fixed_element_batch_plan(wide).velocity_difference.bounded);
}

TEST(FixedElementBatch, UnmarkedLanesEqualTheGeneralOperationsInRandomFormats) {
  if (batches().empty()) GTEST_SKIP() << "no AVX-512 F and DQ or AVX2 here";
  std::mt19937_64 rng(2027);
  std::uint64_t seed = 100;
  for (int set = 0; set < 40; ++set) {
    const std::vector<std::string> names = random_formats(rng);
    const Rounding rounding = set % 2 ? Rounding::truncate : Rounding::nearest;
    const FixedPointConfig fx = formats(names, rounding);
    std::string label;
    for (const std::string& n : names)
      label += n + " ";
    for (const BatchKind& kind : batches()) {
      if (!takes(kind, fx)) continue;
      SCOPED_TRACE(std::string(kind.name) + " " + label + to_string(rounding));
      const Counts ordinary = check_batches(kind, fx, 0.02, 1.0, 0.05, 60, seed++);
      const Counts wild = check_batches(kind, fx, 5.0, 6.0, 50.0, 60, seed++);
      if (carries_ordinary(kind, fx)) {
        EXPECT_GE(ordinary.finished, ordinary.clean * 8 / 10);
      }
      EXPECT_GT(wild.lanes, wild.finished);
      if (HasFailure()) return;
    }
  }
}

}  // namespace
}  // namespace rheosim::hw
