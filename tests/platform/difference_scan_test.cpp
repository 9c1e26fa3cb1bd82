// The lock-step checker's scans, portable and AVX2, against a plain loop written here: every
// length up to a few vector widths (so that every tail shape occurs), a difference or a NaN at
// every position, and random arrays with many differences.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "platform/difference_scan.hpp"
#include "sw/util/cpu_features.hpp"

namespace rheosim::platform {
namespace {

std::uint64_t bits_of(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// What a scan must find, value by value: the largest difference that is not a NaN, whether one
// is, and the OR of the bits that differ.
ArrayDifference reference(const std::vector<double>& a, const std::vector<double>& b) {
  ArrayDifference d;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double difference = std::fabs(a[j] - b[j]);
    if (std::isnan(difference))
      d.not_a_number = true;
    else if (difference > d.largest)
      d.largest = difference;
    d.bits |= bits_of(a[j]) ^ bits_of(b[j]);
  }
  return d;
}

void expect_same(const ArrayDifference& found, const ArrayDifference& expected,
                 const std::string& where) {
  EXPECT_EQ(bits_of(found.largest), bits_of(expected.largest)) << where;
  EXPECT_EQ(found.not_a_number, expected.not_a_number) << where;
  EXPECT_EQ(found.bits, expected.bits) << where;
}

std::vector<double> random_values(std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v)
    x = value(rng);
  return v;
}

constexpr bool kPaths[] = {false, true};  // allow_avx2

// Each test compares both paths; without AVX2 both would be the portable one.
#define SKIP_WITHOUT_AVX2() \
  if (!cpu_has_avx2()) GTEST_SKIP() << "the CPU has no AVX2: only one path to compare"

TEST(DifferenceScan, ADifferenceOrANaNAtAnyPositionOfAnyLengthIsFound) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(7);
  for (std::size_t n = 0; n <= 3 * kWidestScanValues + 3; ++n) {
    const std::vector<double> golden = random_values(n, rng);
    for (std::size_t p = 0; p < n; ++p)
      for (const bool nan : {false, true}) {
        std::vector<double> device = golden;
        device[p] = nan ? std::nan("") : golden[p] + 0.25 * static_cast<double>(p + 1);
        // A second, smaller difference elsewhere: a NaN must not hide it.
        if (n > 1) device[(p + 1) % n] += 1e-9;
        const ArrayDifference expected = reference(device, golden);
        for (const bool avx2 : kPaths)
          expect_same(difference_of(device.data(), golden.data(), n, avx2), expected,
                      "n " + std::to_string(n) + ", at " + std::to_string(p) +
                          (nan ? ", NaN" : "") + (avx2 ? ", AVX2" : ", portable"));
      }
    for (const bool avx2 : kPaths)
      expect_same(difference_of(golden.data(), golden.data(), n, avx2), ArrayDifference{},
                  "equal arrays, n " + std::to_string(n));
  }
}

// Also with a NaN among them near the end, where it is the last value of its lane: a lane
// that kept the NaN would lose the differences before it.
TEST(DifferenceScan, ManyDifferencesGiveTheLargestAndEveryBit) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(11);
  for (const std::size_t n : {std::size_t{1000}, std::size_t{4099}, std::size_t{65543}}) {
    const std::vector<double> a = random_values(n, rng), b = random_values(n, rng);
    for (std::size_t nan_at = n - 2 * kWidestScanValues; nan_at <= n; ++nan_at) {
      std::vector<double> device = a;
      if (nan_at < n) device[nan_at] = std::nan("");
      for (const bool avx2 : kPaths)
        expect_same(difference_of(device.data(), b.data(), n, avx2), reference(device, b),
                    std::to_string(n) + ", NaN at " + std::to_string(nan_at) +
                        (avx2 ? ", AVX2" : ", portable"));
    }
  }
}

// Through a map (the device's D in table order against the golden model's in its own): the
// golden values are those the map names, so a scan against the golden array permuted here by
// hand must agree with the plain loop, and a difference at any position is found where the
// map takes it.
TEST(DifferenceScan, AMappedScanComparesEachValueWithTheOneItsIndexNames) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(13);
  for (const std::size_t n :
       {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{19}, std::size_t{4099}}) {
    std::vector<std::uint32_t> at(n);
    for (std::size_t j = 0; j < n; ++j)
      at[j] = static_cast<std::uint32_t>(j);
    std::shuffle(at.begin(), at.end(), rng);
    const std::vector<double> golden = random_values(n, rng);
    std::vector<double> in_device_order(n);
    for (std::size_t j = 0; j < n; ++j)
      in_device_order[j] = golden[at[j]];
    for (std::size_t p = 0; p < n; p += 1 + n / 7)
      for (const bool nan : {false, true}) {
        std::vector<double> device = in_device_order;
        device[p] = nan ? std::nan("") : device[p] + 0.5;
        if (n > 1) device[(p + 1) % n] += 1e-9;
        for (const bool avx2 : kPaths)
          expect_same(mapped_difference_of(device.data(), golden.data(), at.data(), n, avx2),
                      reference(device, in_device_order),
                      "n " + std::to_string(n) + ", at " + std::to_string(p) +
                          (nan ? ", NaN" : "") + (avx2 ? ", AVX2" : ", portable"));
      }
    for (const bool avx2 : kPaths)
      expect_same(mapped_difference_of(in_device_order.data(), golden.data(), at.data(), n, avx2),
                  ArrayDifference{}, "equal through the map, n " + std::to_string(n));
  }
}

// Positions, velocities and forces in one pass: a difference in one array shows in that
// array's figures alone, and the largest golden force is the largest |gf| (a NaN passed over).
TEST(DifferenceScan, PointsFindEachArraysDifferenceAndTheLargestGoldenForce) {
  SKIP_WITHOUT_AVX2();
  std::mt19937_64 rng(5);
  for (std::size_t n = 2; n <= 3 * kWidestScanValues + 3; ++n) {
    const std::vector<double> gx = random_values(n, rng), gv = random_values(n, rng);
    const std::vector<double> random_force = random_values(n, rng);
    for (std::size_t p = 0; p < n; ++p) {
      std::vector<double> gf = random_force;
      gf[p] = -4.0;                    // the largest magnitude, negative
      gf[(p + 1) % n] = std::nan("");  // passed over
      // And in p's lane after it on either path, where a lane that kept the NaN would lose -4.
      for (const std::size_t after : {p + 4, p + kWidestScanValues})
        if (after < n) gf[after] = std::nan("");
      for (int array = 0; array < 3; ++array) {
        std::vector<double> x = gx, v = gv, f = gf;
        std::vector<double>& changed = array == 0 ? x : array == 1 ? v : f;
        changed[p] += 0.5;
        for (const bool avx2 : kPaths) {
          const std::string where = "n " + std::to_string(n) + ", array " + std::to_string(array) +
                                    " at " + std::to_string(p) + (avx2 ? ", AVX2" : ", portable");
          const PointsDifference d = points_difference_of(x.data(), gx.data(), v.data(), gv.data(),
                                                          f.data(), gf.data(), n, avx2);
          expect_same(d.position, reference(x, gx), where + ", position");
          expect_same(d.velocity, reference(v, gv), where + ", velocity");
          expect_same(d.force, reference(f, gf), where + ", force");
          EXPECT_EQ(d.position.bits != 0, array == 0) << where;
          EXPECT_EQ(d.velocity.bits != 0, array == 1) << where;
          EXPECT_EQ(d.largest_golden_force, 4.0) << where;
        }
      }
    }
  }
}

}  // namespace
}  // namespace rheosim::platform
