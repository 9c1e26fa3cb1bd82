// The element kernel against model.md's equations, written independently here with Eigen: the
// paper's form in the Voigt fraction a (eqs. 1, 2) and the damper-length form the kernel uses.

#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "sw/model/element_kernel.hpp"
#include "tests/support/vec_compare.hpp"

namespace rheosim {
namespace {

struct Case {
  Vec3 xi, vi, xj, vj;
  double damper_length;  // D
  double natural_length;
  MaterialParams p;
};

Case random_case(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.1, 2.0);
  Case c;
  c.xi = Vec3(u(rng), u(rng), u(rng));
  c.xj = c.xi + Vec3(u(rng), u(rng), u(rng)).normalized() * pos(rng);
  c.vi = Vec3(u(rng), u(rng), u(rng));
  c.vj = Vec3(u(rng), u(rng), u(rng));
  const double a = 0.2 + 0.6 * (u(rng) + 1.0) / 2.0;
  c.damper_length = (1.0 - a) * (c.xj - c.xi).norm();
  c.p = make_material_params(10.0 * pos(rng), pos(rng), pos(rng));
  c.natural_length = pos(rng);
  return c;
}

ElementOutput run(const Case& c) {
  return evaluate_element(c.xi.data(), c.vi.data(), c.xj.data(), c.vj.data(), c.damper_length,
                          c.natural_length, c.p);
}

TEST(ElementKernel, VoigtPartAndDamperCarryTheSameForce) {
  // The kernel computes f = -c2 Ddot; the Voigt part, of length l - D extending at ldot - Ddot,
  // must carry the same force.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const Case c = random_case(rng);
    const ElementOutput out = run(c);
    const Vec3 d = c.xj - c.xi;
    const double l = d.norm();
    const double ldot = d.dot(c.vj - c.vi) / l;
    const double f_voigt =
        -c.p.k1 * (l - c.damper_length - c.natural_length) - c.p.c1 * (ldot - out.damper_rate);
    const double f_damper = -c.p.c2 * out.damper_rate;
    const double scale = std::abs(c.p.k1 * (l - c.damper_length - c.natural_length)) +
                         (c.p.c1 + c.p.c2) * std::abs(ldot) + 1e-300;
    EXPECT_NEAR(f_voigt, f_damper, 1e-13 * scale) << "trial " << trial;
    const Vec3 fe(out.fe_x, out.fe_y, out.fe_z);
    EXPECT_TRUE(testing::vec3_near(fe, f_damper * d / l, 1e-13 * scale)) << "trial " << trial;
    EXPECT_DOUBLE_EQ(out.length, l);
    EXPECT_DOUBLE_EQ(out.voigt_length, l - c.damper_length);
  }
}

TEST(ElementKernel, AgreesWithThePapersEquationsInTheVoigtFraction) {
  // Eqs. (1) and (2) in a = 1 - D / l: the same force, and Ddot = d/dt((1 - a) l) =
  // -adot l + (1 - a) ldot.
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 1000; ++trial) {
    const Case c = random_case(rng);
    const ElementOutput out = run(c);
    const Vec3 d = c.xj - c.xi;
    const double l = d.norm();
    const double ldot = d.dot(c.vj - c.vi) / l;
    const double a = 1.0 - c.damper_length / l;
    const double k1 = c.p.k1, c1 = c.p.c1, c2 = c.p.c2, L = c.natural_length;
    const double adot = (-k1 * (a * l - L) - (c1 * a - c2 * (1.0 - a)) * ldot) / ((c1 + c2) * l);
    const double f = -k1 * (a * l - L) - c1 * (adot * l + a * ldot);
    const double scale = std::abs(k1 * (a * l - L)) + (c1 + c2) * std::abs(ldot) + 1e-300;
    EXPECT_NEAR(f, -c2 * out.damper_rate, 1e-12 * scale) << "trial " << trial;
    EXPECT_NEAR(out.damper_rate, -adot * l + (1.0 - a) * ldot, 1e-12 * scale / (c1 + c2))
        << "trial " << trial;
  }
}

TEST(ElementKernel, StretchedElementPullsItsEndBackTowardItsStart) {
  // The sign model.md corrects: f e acts on the END point and f < 0 when stretched.
  const Vec3 xi(0, 0, 0), xj(0, 0, 2.0), zero(0, 0, 0);
  const MaterialParams p = make_material_params(5.0, 1.0, 3.0);
  // D = 0.8: the Voigt part is 1.2 long, stretched 0.2 beyond L = 1.
  const ElementOutput out =
      evaluate_element(xi.data(), zero.data(), xj.data(), zero.data(), 0.8, 1.0, p);
  // At rest the Voigt part relaxes by shrinking while the damper lengthens.
  EXPECT_LT(out.fe_z, 0.0);
  EXPECT_EQ(out.fe_x, 0.0);
  EXPECT_GT(out.damper_rate, 0.0);
  // Ddot = k1 (l - D - L) / (c1 + c2) and f = -c2 Ddot.
  const double damper_rate = 5.0 * 0.2 / 4.0;
  EXPECT_NEAR(out.damper_rate, damper_rate, 1e-15);
  EXPECT_NEAR(out.fe_z, -3.0 * damper_rate, 1e-14);
}

TEST(ElementKernel, RestAtNaturalLengthGivesExactlyNoForce) {
  const Vec3 xi(0.1, 0.2, 0.3), xj(0.1, 0.2, 0.8), zero(0, 0, 0);
  const MaterialParams p = make_material_params(7.0, 2.0, 3.0);
  const ElementOutput out =
      evaluate_element(xi.data(), zero.data(), xj.data(), zero.data(), 0.25, 0.25, p);
  EXPECT_EQ(out.fe_x, 0.0);
  EXPECT_EQ(out.fe_y, 0.0);
  EXPECT_EQ(out.fe_z, 0.0);
  EXPECT_EQ(out.damper_rate, 0.0);
}

TEST(ElementKernel, RotatingTheElementRotatesItsForce) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Case c = random_case(rng);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.1 + trial * 0.07, Vec3(1.0, trial % 3, 2.0).normalized())
            .toRotationMatrix();
    Case r = c;
    r.xi = R * c.xi, r.xj = R * c.xj, r.vi = R * c.vi, r.vj = R * c.vj;
    const ElementOutput o1 = run(c), o2 = run(r);
    const Vec3 f1(o1.fe_x, o1.fe_y, o1.fe_z), f2(o2.fe_x, o2.fe_y, o2.fe_z);
    const double scale = f1.norm() + 1e-12;
    EXPECT_TRUE(testing::vec3_near(f2, R * f1, 1e-12 * scale)) << "trial " << trial;
    EXPECT_NEAR(o2.damper_rate, o1.damper_rate, 1e-12 * (std::abs(o1.damper_rate) + 1e-12))
        << "trial " << trial;
  }
}

TEST(ElementKernel, SinglePrecisionTracksDoubleWithinItsRoundOff) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Case c = random_case(rng);
    const ElementOutput d = run(c);
    auto f3 = [](const Vec3& v) { return Eigen::Vector3f(v.cast<float>()); };
    const Eigen::Vector3f xi = f3(c.xi), vi = f3(c.vi), xj = f3(c.xj), vj = f3(c.vj);
    const MaterialParamsT<float> p =
        make_material_params<float>(float(c.p.k1), float(c.p.c1), float(c.p.c2));
    const auto s = evaluate_element(xi.data(), vi.data(), xj.data(), vj.data(),
                                    float(c.damper_length), float(c.natural_length), p);
    // The spring term subtracts lengths, so the error is relative to the larger of the
    // terms, not to the result.
    const double scale =
        c.p.k1 * (d.length + c.damper_length + c.natural_length) + (c.p.c1 + c.p.c2) * 4.0;
    EXPECT_NEAR(s.fe_x, d.fe_x, 1e-5 * scale);
    EXPECT_NEAR(s.damper_rate, d.damper_rate, 1e-5 * scale / (c.p.c1 + c.p.c2));
  }
}

}  // namespace
}  // namespace rheosim
