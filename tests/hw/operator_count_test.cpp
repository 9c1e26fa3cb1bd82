// The resource model's operator counts against the shared arithmetic itself: the element
// kernel, the point update and the damper-length update run on a number type that counts what
// it is asked to do, so an operator added to or dropped from the datapath shows here.

#include <cmath>

#include <gtest/gtest.h>

#include "hw/resources/resource_model.hpp"
#include "sw/model/force_accumulation.hpp"
#include "sw/model/point_update.hpp"

namespace rheosim {
namespace {

struct Counts {
  unsigned add = 0, mul = 0, div = 0, sqrt = 0, cmp = 0;
};
Counts counted;

// A real that counts its operations. Negation is a sign flip, free in hardware: not counted.
struct CountingReal {
  double value = 0.0;
  CountingReal() = default;
  CountingReal(double v) : value(v) {}  // NOLINT: stands in for a real in the templates
};
CountingReal operator+(CountingReal a, CountingReal b) {
  ++counted.add;
  return a.value + b.value;
}
CountingReal operator-(CountingReal a, CountingReal b) {
  ++counted.add;
  return a.value - b.value;
}
CountingReal operator-(CountingReal a) {
  return -a.value;
}
CountingReal operator*(CountingReal a, CountingReal b) {
  ++counted.mul;
  return a.value * b.value;
}
CountingReal operator/(CountingReal a, CountingReal b) {
  ++counted.div;
  return a.value / b.value;
}
bool operator<(CountingReal a, CountingReal b) {
  ++counted.cmp;
  return a.value < b.value;
}
CountingReal sqrt(CountingReal a) {
  ++counted.sqrt;
  return std::sqrt(a.value);
}

void expect_counts(const Counts& got, const hw::OperatorCounts& model, const char* what) {
  EXPECT_EQ(got.add, model.add) << what << ": adders and subtractors";
  EXPECT_EQ(got.mul, model.mul) << what << ": multipliers";
  EXPECT_EQ(got.div, model.div) << what << ": dividers";
  EXPECT_EQ(got.sqrt, model.sqrt) << what << ": square roots";
  EXPECT_EQ(got.cmp, model.cmp) << what << ": comparators";
}

TEST(OperatorCounts, ElementCircuitIsTheKernelAndItsChecks) {
  using R = CountingReal;
  const R xi[3] = {0.0, 0.0, 0.0}, vi[3] = {0.0, 0.1, 0.0};
  const R xj[3] = {1.0, 0.2, 0.1}, vj[3] = {0.3, 0.0, -0.2};
  const MaterialParamsT<R> p{100.0, 2.0, 30.0, 1.0 / 32.0};
  counted = {};
  const ElementOutputT<R> out = evaluate_element(xi, vi, xj, vj, R(0.4), R(0.5), p);
  // The circuit's validity checks are its share of the pass extremes: l, D and l - D, each
  // against the running minimum (which, in hardware, compares with the limit instead).
  PassExtremesT<R> extremes;
  extremes.note(out, R(0.4));
  expect_counts(counted, hw::element_circuit_operators(), "element circuit");
}

TEST(OperatorCounts, NodeUpdateLaneIsThePointUpdateAndOneDamperUpdate) {
  using R = CountingReal;
  R x[3] = {0.0, 1.0, 2.0}, v[3] = {0.1, 0.2, 0.3};
  const R internal[3] = {1.0, 2.0, 3.0}, external[3] = {0.0, 0.0, -1.0};
  counted = {};
  semi_implicit_euler_point(x, v, internal, external, R(0.5), R(1e-4));
  const R d = advance_damper_length(R(0.3), R(0.01), R(1e-4));
  (void)d;
  // The lane's finiteness check is charged as one adder (the datapath folds each new value
  // into a sum that turns non-finite with any of them).
  ++counted.add;
  expect_counts(counted, hw::node_update_lane_operators(), "node-update lane");
}

}  // namespace
}  // namespace rheosim
