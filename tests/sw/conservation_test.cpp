// Conservation laws and symmetries that the golden model must respect.

#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "sw/golden/force_pass.hpp"
#include "sw/golden/golden_model.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/vec_compare.hpp"

namespace rheosim {
namespace {

// An irregular lattice: jittered points, random element directions and order, random
// velocities and Voigt fractions away from rest, so every force is non-trivial.
Scenario irregular_lattice(std::uint64_t seed, int n = 5) {
  nlohmann::json doc = testing::cube(n, 0.01, 1e-3, 100.0, 0.5, 5.0);
  doc["object"]["lattice"]["diagonals"] = "face+body";
  doc["object"]["lattice"]["randomize"] = {{"seed", seed},
                                           {"position_jitter", 0.2},
                                           {"flip_probability", 0.5},
                                           {"shuffle_elements", true}};
  doc["time"] = {{"dt_s", 1e-5}, {"duration_s", 0.02}};
  Scenario s = testing::scenario_from_json(doc);
  testing::stir_state(s, seed);
  return s;
}

TEST(Conservation, InternalForcesCancelToRoundOff) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Scenario s = irregular_lattice(seed);
    std::vector<Vec3> force;
    std::vector<double> damper_rate;
    accumulate_internal_forces(make_element_table(s.object), s.object.position, s.object.velocity,
                               s.object.damper_length, force, damper_rate);
    Vec3 total = Vec3::Zero();
    double magnitude = 0.0;
    for (const Vec3& f : force)
      total += f, magnitude += f.cwiseAbs().sum();
    ASSERT_GT(magnitude, 1e-3) << "the test needs non-trivial forces";
    // Each element adds +fe and -fe: the sum is zero up to the rounding of the point sums.
    EXPECT_LT(total.cwiseAbs().maxCoeff(), 1e-14 * magnitude) << "seed " << seed;
  }
}

TEST(Conservation, MomentumIsConservedWithNothingFixed) {
  const Scenario s = irregular_lattice(7);
  GoldenModel m(s);
  const Vec3 p0 = total_momentum(m);
  double scale = 0.0;
  for (std::size_t i = 0; i < s.object.node_count(); ++i)
    scale += s.object.mass_kg[i] * s.object.velocity[i].norm();
  ASSERT_GT(p0.norm(), 1e-3 * scale) << "the test needs a net momentum";
  for (int n = 0; n < 2000; ++n)
    m.step();
  EXPECT_TRUE(testing::vec3_near(total_momentum(m), p0, 1e-12 * scale));
}

TEST(Conservation, CentreOfMassDriftsAtConstantVelocity) {
  const Scenario s = irregular_lattice(8);
  GoldenModel m(s);
  double mass = 0.0;
  Vec3 c0 = Vec3::Zero();
  for (std::size_t i = 0; i < s.object.node_count(); ++i)
    mass += s.object.mass_kg[i], c0 += s.object.mass_kg[i] * s.object.position[i];
  c0 /= mass;
  const Vec3 velocity = total_momentum(m) / mass;
  for (int n = 0; n < 2000; ++n)
    m.step();
  Vec3 c = Vec3::Zero();
  for (std::size_t i = 0; i < s.object.node_count(); ++i)
    c += s.object.mass_kg[i] * m.positions()[i];
  c /= mass;
  EXPECT_TRUE(testing::vec3_near(c, c0 + m.time_s() * velocity, 1e-13));
}

TEST(Conservation, UnloadedObjectLosesEnergyAsItRelaxes) {
  const Scenario s = irregular_lattice(9);
  GoldenModel m(s);
  double previous = mechanical_energy(m);
  const double initial = previous;
  ASSERT_GT(initial, 0.0);
  for (int sample = 0; sample < 40; ++sample) {
    for (int n = 0; n < 50; ++n)
      m.step();
    const double e = mechanical_energy(m);
    // Dampers only dissipate (dE/dt = -c1 (d(a l)/dt)^2 - c2 (d((1-a) l)/dt)^2); the discrete
    // energy of the explicit step may wobble by far less than this margin.
    EXPECT_LE(e, previous * (1.0 + 1e-6)) << "energy rose at sample " << sample;
    previous = e;
  }
  EXPECT_LT(previous, 0.5 * initial);
}

TEST(Conservation, RotatingTheWholeObjectRotatesItsForces) {
  const Scenario s = irregular_lattice(4);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<Vec3> x_rot, v_rot;
  for (const Vec3& p : s.object.position)
    x_rot.push_back(R * p);
  for (const Vec3& v : s.object.velocity)
    v_rot.push_back(R * v);
  const auto table = make_element_table(s.object);
  std::vector<Vec3> f1, f2;
  std::vector<double> damper_rate1, damper_rate2;
  accumulate_internal_forces(table, s.object.position, s.object.velocity, s.object.damper_length,
                             f1, damper_rate1);
  accumulate_internal_forces(table, x_rot, v_rot, s.object.damper_length, f2, damper_rate2);
  double scale = 0.0;
  for (const Vec3& f : f1)
    scale = std::max(scale, f.norm());
  for (std::size_t i = 0; i < f1.size(); ++i)
    ASSERT_TRUE(testing::vec3_near(f2[i], R * f1[i], 1e-12 * scale)) << "point " << i;
  for (std::size_t k = 0; k < damper_rate1.size(); ++k)
    ASSERT_NEAR(damper_rate2[k], damper_rate1[k], 1e-12 * (std::abs(damper_rate1[k]) + 1.0))
        << "element " << k;
}

TEST(Conservation, TranslatingTheObjectChangesNothing) {
  // Forces depend on differences only; a shift by a power of two is exact in binary.
  const Scenario s = irregular_lattice(5);
  std::vector<Vec3> shifted;
  for (const Vec3& p : s.object.position)
    shifted.push_back(p + Vec3(0.25, -0.5, 1.0));
  const auto table = make_element_table(s.object);
  std::vector<Vec3> f1, f2;
  std::vector<double> damper_rate1, damper_rate2;
  accumulate_internal_forces(table, s.object.position, s.object.velocity, s.object.damper_length,
                             f1, damper_rate1);
  accumulate_internal_forces(table, shifted, s.object.velocity, s.object.damper_length, f2,
                             damper_rate2);
  double scale = 0.0;
  for (const Vec3& f : f1)
    scale = std::max(scale, f.norm());
  for (std::size_t i = 0; i < f1.size(); ++i)
    ASSERT_TRUE(testing::vec3_near(f2[i], f1[i], 1e-9 * scale)) << "point " << i;
}

}  // namespace
}  // namespace rheosim
