// Convergence order of the integrators when dt halves, on a smooth free vibration.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sw/golden/golden_model.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim {
namespace {

constexpr double kDuration = 0.02;

Scenario vibrating_cube(double dt, const char* integrator) {
  nlohmann::json doc = testing::cube(3, 0.01, 1e-3, 100.0, 0.5, 5.0);
  doc["fixed_nodes"] = {{"face", "z-"}};
  doc["time"] = {{"dt_s", dt}, {"duration_s", kDuration}, {"integrator", integrator}};
  Scenario s = testing::scenario_from_json(doc);
  // Smooth initial data: a deterministic velocity field of the free points.
  for (std::size_t i = 0; i < s.object.node_count(); ++i) {
    const Vec3& p = s.object.position[i];
    if (p.z() > 0.0)
      s.object.velocity[i] = Vec3(std::sin(300 * p.y()), std::cos(200 * p.x()), 0.5) * 0.1;
  }
  return s;
}

std::vector<double> final_state(double dt, const char* integrator) {
  const Scenario s = vibrating_cube(dt, integrator);
  GoldenModel m(s);
  for (std::int64_t n = 0; n < s.time.steps(); ++n)
    m.step();
  std::vector<double> y;
  for (const Vec3& p : m.positions())
    y.insert(y.end(), p.data(), p.data() + 3);
  for (const Vec3& v : m.velocities())
    y.insert(y.end(), v.data(), v.data() + 3);
  y.insert(y.end(), m.damper_lengths().begin(), m.damper_lengths().end());
  return y;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// Observed order from three step sizes, without needing the exact solution:
// (y_h - y_{h/2}) / (y_{h/2} - y_{h/4}) -> 2^p.
double observed_order(const char* integrator, double dt) {
  const auto y1 = final_state(dt, integrator);
  const auto y2 = final_state(dt / 2, integrator);
  const auto y4 = final_state(dt / 4, integrator);
  return std::log2(max_difference(y1, y2) / max_difference(y2, y4));
}

TEST(Convergence, SemiImplicitEulerIsFirstOrder) {
  EXPECT_NEAR(observed_order("semi-implicit-euler", 4e-5), 1.0, 0.15);
}

TEST(Convergence, RungeKuttaIsFourthOrder) {
  EXPECT_NEAR(observed_order("rk4", 1e-4), 4.0, 0.3);
}

TEST(Convergence, BothIntegratorsApproachTheSameSolution) {
  // RK4 at a small step is the accuracy reference; Euler's error must shrink toward it.
  const auto reference = final_state(1.25e-5, "rk4");
  const double e1 = max_difference(final_state(4e-5, "semi-implicit-euler"), reference);
  const double e2 = max_difference(final_state(2e-5, "semi-implicit-euler"), reference);
  EXPECT_NEAR(e1 / e2, 2.0, 0.3);
}

}  // namespace
}  // namespace rheosim
