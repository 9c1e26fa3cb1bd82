// The integrators' observed order against exact solutions (model.md, "Time integration"):
// semi-implicit Euler is first order and RK4 fourth order, for a free point under a load that
// switches off and for a point driven along a ramp that then holds. One element along the x
// axis from a fixed point at the origin stays on the axis, where l = x and the equations of
// motion in (x, v, D) are linear, so the exact solution is a matrix exponential.

#include <cmath>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "sw/golden/golden_model.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim {
namespace {

struct Material {
  double k1, c1, c2, L;
};

// z = (x, v, D, 1) for the free end point of mass m under a constant force F:
//   Ddot = (k1 (x - D - L) + c1 v) / (c1 + c2),  v' = (-c2 Ddot + F) / m,  x' = v.
Eigen::Matrix4d creep_generator(const Material& p, double mass, double force) {
  const double s = 1.0 / (p.c1 + p.c2);
  const Eigen::RowVector4d damper_rate(p.k1 * s, p.c1 * s, -p.k1 * s, -p.k1 * p.L * s);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A(0, 1) = 1.0;
  A.row(1) = -p.c2 / mass * damper_rate;
  A(1, 3) += force / mass;
  A.row(2) = damper_rate;
  return A;
}

constexpr double kLength0 = 1.2, kMass = 0.1, kForce = 1.0, kRelease = 0.5, kEnd = 1.0;
constexpr Material kCreepMaterial{100.0, 10.0, 50.0, 1.0};

// The state at kEnd: loaded until kRelease, then free; starting at rest with D = l(0) - L.
Eigen::Vector4d exact_creep() {
  const Eigen::Vector4d z0(kLength0, 0.0, kLength0 - kCreepMaterial.L, 1.0);
  const Eigen::Matrix4d loaded = creep_generator(kCreepMaterial, kMass, kForce);
  const Eigen::Matrix4d free = creep_generator(kCreepMaterial, kMass, 0.0);
  const Eigen::Vector4d at_release = (loaded * kRelease).exp() * z0;
  return (free * (kEnd - kRelease)).exp() * at_release;
}

double creep_error(const char* integrator, double dt) {
  nlohmann::json doc =
      testing::single_element(kCreepMaterial.k1, kCreepMaterial.c1, kCreepMaterial.c2,
                              kCreepMaterial.L, kLength0, kMass, kForce, kRelease, dt, kEnd);
  doc["time"]["integrator"] = integrator;
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  while (m.step_index() < s.time.steps())
    m.step();
  const Eigen::Vector4d exact = exact_creep();
  return std::max({std::abs(m.positions()[1].x() - exact(0)),
                   std::abs(m.velocities()[1].x() - exact(1)) * 0.01,  // 1 m/s ~ 1 cm over 10 ms
                   std::abs(m.damper_lengths()[0] - exact(2))});
}

// Stress relaxation: the end is driven from l(0) at speed r until t_h, then held. With
// u(t) = x(t) - L and alpha = k1 / (c1 + c2), beta = c1 / (c1 + c2):
//   D' + alpha D = alpha u + beta u'.
constexpr Material kRelaxMaterial{1000.0, 1.0, 4.0, 1.0};
constexpr double kRelaxLength0 = 1.2, kRamp = 0.25, kHold = 0.04, kRelaxEnd = 0.1;

double exact_relaxed_damper(double t) {
  const double alpha = kRelaxMaterial.k1 / (kRelaxMaterial.c1 + kRelaxMaterial.c2);
  const double beta = kRelaxMaterial.c1 / (kRelaxMaterial.c1 + kRelaxMaterial.c2);
  const double u0 = kRelaxLength0 - kRelaxMaterial.L, d0 = kRelaxLength0 - kRelaxMaterial.L;
  // During the ramp u = u0 + r t: D = u - r (1 - beta) / alpha + C exp(-alpha t).
  auto ramp = [&](double s) {
    const double lag = kRamp * (1.0 - beta) / alpha;
    return u0 + kRamp * s - lag + (d0 - u0 + lag) * std::exp(-alpha * s);
  };
  if (t <= kHold) return ramp(t);
  const double uh = u0 + kRamp * kHold;
  return uh + (ramp(kHold) - uh) * std::exp(-alpha * (t - kHold));
}

double relaxation_error(const char* integrator, double dt) {
  const nlohmann::json doc = {
      {"object",
       {{"nodes",
         {{{"x", {0, 0, 0}}, {"mass", 1.0}}, {{"x", {kRelaxLength0, 0, 0}}, {"mass", 1.0}}}},
        {"elements",
         {{{"nodes", {0, 1}},
           {"k1", kRelaxMaterial.k1},
           {"c1", kRelaxMaterial.c1},
           {"c2", kRelaxMaterial.c2},
           {"natural_length", kRelaxMaterial.L}}}}}},
      {"fixed_nodes", {0}},
      {"loads",
       {{{"type", "indenter"},
         {"nodes", {1}},
         {"direction", {1, 0, 0}},
         {"path", {{0.0, 0.0}, {kHold, kRamp * kHold}}},
         {"release_s", 1.0}}}},
      {"time", {{"dt_s", dt}, {"duration_s", kRelaxEnd}, {"integrator", integrator}}}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  double error = 0.0;
  // At the corner of the path and at the end.
  for (double t : {kHold, kRelaxEnd}) {
    while (m.step_index() < s.time.step_at(t))
      m.step();
    error = std::max(error, std::abs(m.damper_lengths()[0] - exact_relaxed_damper(t)));
  }
  return error;
}

double order(double (*error)(const char*, double), const char* integrator, double dt) {
  return std::log2(error(integrator, dt) / error(integrator, dt / 2));
}

TEST(IntegrationOrder, CreepSemiImplicitEulerIsFirstOrder) {
  EXPECT_NEAR(order(creep_error, "semi-implicit-euler", 1e-3), 1.0, 0.1);
  EXPECT_NEAR(order(creep_error, "semi-implicit-euler", 5e-4), 1.0, 0.05);
}

TEST(IntegrationOrder, CreepRungeKuttaIsFourthOrder) {
  EXPECT_NEAR(order(creep_error, "rk4", 1e-2), 4.0, 0.2);
  EXPECT_NEAR(order(creep_error, "rk4", 5e-3), 4.0, 0.1);
  EXPECT_LT(creep_error("rk4", 2.5e-3), 1e-7);
}

TEST(IntegrationOrder, DrivenRelaxationSemiImplicitEulerIsFirstOrder) {
  // D relaxes at alpha = 200 /s: first order shows once alpha dt is well below 1.
  EXPECT_NEAR(order(relaxation_error, "semi-implicit-euler", 2.5e-4), 1.0, 0.1);
  EXPECT_NEAR(order(relaxation_error, "semi-implicit-euler", 1.25e-4), 1.0, 0.05);
}

TEST(IntegrationOrder, DrivenRelaxationRungeKuttaIsFourthOrder) {
  // Every RK4 stage must see the drive at its own time; the previous step's speed in stage 1
  // makes this first order.
  EXPECT_NEAR(order(relaxation_error, "rk4", 1e-3), 4.0, 0.2);
  EXPECT_NEAR(order(relaxation_error, "rk4", 5e-4), 4.0, 0.1);
  EXPECT_LT(relaxation_error("rk4", 5e-4), 1e-11);
}

}  // namespace
}  // namespace rheosim
