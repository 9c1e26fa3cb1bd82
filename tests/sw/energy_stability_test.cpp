// Energy and the stability bounds of model.md ("Time integration"): no integrator may pump
// energy into the element state, and a dt just inside a bound runs stably while one just
// outside is refused (and, forced, does blow up: the bound is not merely conservative).

#include <cmath>

#include <gtest/gtest.h>

#include "sw/golden/golden_model.hpp"
#include "sw/model/stability.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim {
namespace {

// One element from a fixed point to a free one of mass m, the Voigt part stretched by
// `stretch` (D = 0.5 m, L = 0.5 m, l(0) = 1 + stretch).
nlohmann::json stretched_element(double k1, double c1, double c2, double mass, double stretch) {
  return {{"object",
           {{"nodes",
             {{{"x", {0, 0, 0}}, {"mass", 1.0}}, {{"x", {1.0 + stretch, 0, 0}}, {"mass", mass}}}},
            {"elements",
             {{{"nodes", {0, 1}},
               {"k1", k1},
               {"c1", c1},
               {"c2", c2},
               {"natural_length", 0.5},
               {"damper_length", 0.5}}}}}},
          {"fixed_nodes", {0}}};
}

struct EnergyTrace {
  double initial = 0.0, min = 0.0, max = 0.0, last = 0.0;
  double largest_rise = 0.0;  // over one step, relative to the initial energy
};

EnergyTrace trace_energy(const Scenario& s) {
  GoldenModel m(s);
  EnergyTrace e;
  e.initial = e.min = e.max = e.last = mechanical_energy(m);
  for (std::int64_t n = 0; n < s.time.steps(); ++n) {
    m.step();
    const double now = mechanical_energy(m);
    e.largest_rise = std::max(e.largest_rise, (now - e.last) / e.initial);
    e.min = std::min(e.min, now), e.max = std::max(e.max, now), e.last = now;
  }
  return e;
}

// Semi-implicit Euler on an oscillator of angular frequency omega keeps the modified energy
// H = E - (m / 2) dt omega^2 x v exactly (without damping; damping only lowers it), and
// |H - E| <= (omega dt / 2) E. So E stays within a factor (1 + w) / (1 - w), w = omega dt / 2,
// of its start: the symplectic band.
double symplectic_band(double omega, double dt) {
  const double w = 0.5 * omega * dt;
  return (1.0 + w) / (1.0 - w);
}

TEST(Energy, LockedUndampedElementStaysInTheSymplecticBand) {
  // The case: k1 = 100, c1 = 0, c2 = 1e9, m = 0.01, stretched 5 cm, dt = 1e-4, 1 s.
  // Stepping the Voigt fraction gained 65 %. With D the element is a Voigt solid (omega =
  // sqrt(k1 / m) = 100 /s) whose energy stays within the band, about 1 %, and does not drift.
  nlohmann::json doc = stretched_element(100.0, 0.0, 1e9, 0.01, 0.05);
  doc["time"] = {{"dt_s", 1e-4}, {"duration_s", 1.0}};
  const EnergyTrace e = trace_energy(testing::scenario_from_json(doc));
  EXPECT_NEAR(e.initial, 0.5 * 100.0 * 0.05 * 0.05, 1e-12);
  const double band = symplectic_band(100.0, 1e-4);
  EXPECT_LT(e.max, band * e.initial);
  EXPECT_GT(e.min, e.initial / band);
}

TEST(Energy, LockedDampedElementAtTheDefaultStepLosesEnergy) {
  // With c1 = 0.01 and the program's own default dt the old state update ended with 1e6
  // times its energy. The Voigt damper takes energy out: E decays like exp(-c1 t / m).
  nlohmann::json doc = stretched_element(100.0, 0.01, 1e9, 0.01, 0.05);
  doc["time"] = {{"duration_s", 1.0}};
  const Scenario s = testing::scenario_from_json(doc);
  const EnergyTrace e = trace_energy(s);
  EXPECT_LT(e.max, symplectic_band(100.0, s.time.dt_s) * e.initial) << "dt " << s.time.dt_s;
  EXPECT_LT(e.last, std::exp(-0.5) * e.initial) << "dt " << s.time.dt_s;
}

TEST(Energy, DampedLatticeNeverGainsEnergyUnderRk4) {
  // dE/dt = -c1 (ldot - Ddot)^2 - c2 Ddot^2 <= 0 for every element; RK4 at a small step
  // follows it to far better than the per-step margin below.
  nlohmann::json doc = testing::cube(3, 0.01, 1e-3, 100.0, 0.5, 5.0);
  doc["object"]["lattice"]["randomize"] = {{"seed", 4}, {"position_jitter", 0.1}};
  doc["time"] = {{"dt_s", 2e-5}, {"duration_s", 0.04}, {"integrator", "rk4"}};
  Scenario s = testing::scenario_from_json(doc);
  for (std::size_t i = 0; i < s.object.node_count(); ++i)  // a smooth field, nothing fixed
    s.object.velocity[i] = 0.05 * Vec3(std::sin(400.0 * s.object.position[i].y()),
                                       std::cos(300.0 * s.object.position[i].z()), 0.3);
  const EnergyTrace e = trace_energy(s);
  ASSERT_GT(e.initial, 0.0);
  EXPECT_LT(e.largest_rise, 1e-9);
  EXPECT_LT(e.last, 0.5 * e.initial);
}

// The growth of the state's largest excursion over `steps`, with the bound's check lifted.
double excursion_growth(nlohmann::json doc, double dt, const char* integrator, int steps) {
  doc["time"] = {{"dt_s", dt},
                 {"duration_s", steps * dt},
                 {"integrator", integrator},
                 {"allow_unstable_dt", true}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  const double x_rest = 1.0;  // D + L: where the Voigt part has its natural length
  const double first = std::abs(m.positions()[1].x() - x_rest);
  double last = first;
  try {
    for (int n = 0; n < steps; ++n)
      m.step();
    last = std::abs(m.positions()[1].x() - x_rest);
  } catch (const SimulationError&) {
    return std::numeric_limits<double>::infinity();
  }
  return last / first;
}

double bound_of(const nlohmann::json& doc, Integrator integrator) {
  const Scenario s = testing::scenario_from_json(doc);
  return estimate_stable_dt(s.object, {false, true}, integrator).max_dt_s;
}

TEST(StabilityBound, JuryBoundIsWhereSemiImplicitEulerTurnsUnstable) {
  // A nearly locked damper: the point sees k_eff ~ k1 and c_eff ~ c1, so Jury's test on the
  // point's own mode is the whole story. a = k1 / m = 1e4, b = 2 c1 / m = 20:
  // dt < 8 / (20 + sqrt(400 + 16e4)) = 0.019045 s.
  const nlohmann::json doc = stretched_element(100.0, 0.1, 1e9, 0.01, 0.05);
  const double bound = bound_of(doc, Integrator::semi_implicit_euler);
  EXPECT_NEAR(bound, 8.0 / (20.0 + std::sqrt(400.0 + 16e4)), 1e-9);
  EXPECT_LT(excursion_growth(doc, 0.99 * bound, "semi-implicit-euler", 2000), 1.0);
  EXPECT_GT(excursion_growth(doc, 1.01 * bound, "semi-implicit-euler", 2000), 1e3);
  nlohmann::json refused = doc;
  refused["time"] = {{"dt_s", 1.01 * bound}};
  const std::string message = testing::scenario_error(refused);
  EXPECT_NE(message.find("time.dt_s"), std::string::npos) << message;
  EXPECT_NE(message.find("point 1"), std::string::npos) << message;
  EXPECT_NE(message.find("stability bound 0.0190"), std::string::npos) << message;
  refused["time"] = {{"dt_s", 0.99 * bound}};
  EXPECT_EQ(testing::scenario_error(refused), "");
}

TEST(StabilityBound, Rk4BoundIsWhereRk4TurnsUnstable) {
  // Undamped (c1 = 0): the point's roots are +-i omega with omega = sqrt(k1 / m) = 100 /s, and
  // RK4's region reaches 2 sqrt(2) along the imaginary axis: dt < 0.028284 s.
  const nlohmann::json doc = stretched_element(100.0, 0.0, 1e9, 0.01, 0.05);
  const double bound = bound_of(doc, Integrator::rk4);
  EXPECT_NEAR(bound, 2.0 * std::sqrt(2.0) / 100.0, 1e-8);
  EXPECT_LT(excursion_growth(doc, 0.99 * bound, "rk4", 2000), 1.0);
  EXPECT_GT(excursion_growth(doc, 1.01 * bound, "rk4", 2000), 1e2);
}

TEST(StabilityBound, DamperModeBoundsTheStepOfAStiffSpringOnASoftDamper) {
  // A heavy point (its own mode is slow) on an element whose damper relaxes at
  // k1 / (c1 + c2) = 1e4 /s: semi-implicit Euler needs dt < 2e-4 s, RK4 dt < 2.785e-4 s.
  const nlohmann::json doc = stretched_element(1e4, 0.5, 0.5, 1e6, 0.05);
  EXPECT_NEAR(bound_of(doc, Integrator::semi_implicit_euler), 2e-4, 1e-15);
  EXPECT_NEAR(bound_of(doc, Integrator::rk4), 2.785293563405282e-4, 1e-12);
  nlohmann::json refused = doc;
  refused["time"] = {{"dt_s", 2.02e-4}};
  const std::string message = testing::scenario_error(refused);
  EXPECT_NE(message.find("the damper mode of element 0"), std::string::npos) << message;
  EXPECT_NE(message.find("0.000202 s"), std::string::npos) << message;
  // Forced just past the bound, the damper length oscillates with growing amplitude and leaves
  // (0, l): the run stops naming the element.
  refused["time"] = {{"dt_s", 2.02e-4}, {"duration_s", 0.5}, {"allow_unstable_dt", true}};
  const Scenario s = testing::scenario_from_json(refused);
  GoldenModel m(s);
  try {
    while (m.step_index() < s.time.steps())
      m.step();
    ADD_FAILURE() << "the unstable damper mode went unnoticed";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("element 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rheosim
