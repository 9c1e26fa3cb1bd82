#pragma once

// The lock-step checker's scans: how the values of two arrays differ, every check over both
// models' whole states. They are bound by their instructions, not by memory (at 40^3 the
// points' scan ran at two cycles a value on one thread), so they take AVX2 where the CPU has
// it; either way the result is the same, since it is a maximum and an OR, which do not depend
// on the order the values are taken in.

#include <cstddef>
#include <cstdint>

namespace rheosim::platform {

// How two arrays differ: the largest |a[j] - b[j]| (a NaN is passed over, as a serial std::max
// from 0 passes over it), whether any difference is a NaN, and the OR of a[j] ^ b[j] over the
// bits of every value.
struct ArrayDifference {
  double largest = 0.0;
  bool not_a_number = false;
  std::uint64_t bits = 0;

  void note(double a, double b);
  // The difference of both arrays' values from that of two parts of them.
  void merge(const ArrayDifference& other);
};

// How the points' positions, velocities and forces differ, and the largest golden force
// magnitude (0 for none; a NaN is passed over).
struct PointsDifference {
  ArrayDifference position, velocity, force;
  double largest_golden_force = 0.0;
  void merge(const PointsDifference& other);
};

// allow_avx2 false: the portable path, for the tests that hold both to the same result.
ArrayDifference difference_of(const double* a, const double* b, std::size_t count,
                              bool allow_avx2 = true);
// a[j] against b[at[j]]: the same through a map (where one model holds its values in an order
// of its own); each at[j] must index b.
ArrayDifference mapped_difference_of(const double* a, const double* b, const std::uint32_t* at,
                                     std::size_t count, bool allow_avx2 = true);
// x against gx, v against gv, f against gf, count reals each, in one pass: the six arrays are
// read once (at 40^3 they are 1.5 MB each, beyond the cache).
PointsDifference points_difference_of(const double* x, const double* gx, const double* v,
                                      const double* gv, const double* f, const double* gf,
                                      std::size_t count, bool allow_avx2 = true);

// How many values a round of the widest path takes: shorter arrays, and the last count % 8
// values of longer ones, take the narrower code (the tests try every remainder).
constexpr std::size_t kWidestScanValues = 8;

}  // namespace rheosim::platform
