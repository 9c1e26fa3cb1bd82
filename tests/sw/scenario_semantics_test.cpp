// The scenario semantics other programs reproduce: step count, load windows, integration
// order, fixed points, the indenter. Expected values are recomputed here from the rules as
// the issue states them.

#include <cmath>

#include <gtest/gtest.h>

#include "sw/golden/golden_model.hpp"
#include "sw/model/stability.hpp"
#include "sw/scenario/overrides.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim {
namespace {

// Two free points and no elements: only loads move them.
nlohmann::json free_points(double dt, double duration) {
  return {{"object",
           {{"nodes", {{{"x", {0, 0, 0}}, {"mass", 0.5}}, {{"x", {1, 0, 0}}, {"mass", 2.0}}}},
            {"elements", nlohmann::json::array()}}},
          {"time", {{"dt_s", dt}, {"duration_s", duration}}}};
}

TEST(ScenarioSemantics, StepCountIsDurationOverDtRounded) {
  for (auto [duration, dt, steps] :
       {std::tuple{1.0, 0.15, 7}, {1.0, 0.3, 3}, {0.01, 1e-3, 10}, {2e-5, 3e-5, 1}}) {
    const Scenario s = testing::scenario_from_json(free_points(dt, duration));
    EXPECT_EQ(s.time.steps(), steps) << duration << " / " << dt;
  }
}

TEST(ScenarioSemantics, ForceActsOnTheStepsItsRoundedWindowCovers) {
  const double dt = 1e-3, F = 0.75;
  nlohmann::json doc = free_points(dt, 0.012);
  doc["loads"] = {{{"type", "force"},
                   {"nodes", {0}},
                   {"force", {F, 0, 0}},
                   {"start_s", 0.0036},
                   {"end_s", 0.0071}}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  // The rule (model.md): the load acts in steps round(3.6) = 4 <= n < round(7.1) = 7; then
  // v += dt F / m, x += dt v. (Comparing the step's start time with the window would also
  // have taken step 7, which starts at 0.007 < 0.0071.)
  double v = 0.0, x = 0.0;
  int active = 0;
  for (std::int64_t n = 0; n < s.time.steps(); ++n) {
    const double f = (4 <= n && n < 7) ? F : 0.0;
    active += f != 0.0;
    v = v + dt * (f / 0.5);
    x = x + dt * v;
    m.step();
    ASSERT_EQ(m.velocities()[0].x(), v) << "step " << n;
    ASSERT_EQ(m.positions()[0].x(), x) << "step " << n;
  }
  EXPECT_EQ(active, 3);  // steps 4, 5, 6
  EXPECT_EQ(m.positions()[1], Vec3(1, 0, 0));
}

TEST(ScenarioSemantics, LoadEndingAtTheIssuesTimeActsForExactlyItsSteps) {
  // A load over [0, 0.2 s) at dt = 2e-6 s covers 100000 steps. In floating point
  // 100000 * 2e-6 < 0.2, so a comparison of times would switch it off one step late.
  const double dt = 2e-6, F = 0.5, mass = 0.5;
  ASSERT_LT(100000 * dt, 0.2) << "the case no longer shows the floating-point trap";
  nlohmann::json doc = free_points(dt, 0.2 + 10 * dt);
  doc["loads"] = {{{"type", "force"}, {"nodes", {0}}, {"force", {F, 0, 0}}, {"end_s", 0.2}}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  double v = 0.0;
  for (std::int64_t n = 0; n < s.time.steps(); ++n) {
    v = v + dt * ((n < 100000 ? F : 0.0) / mass);
    m.step();
  }
  EXPECT_EQ(s.time.steps(), 100010);
  EXPECT_EQ(m.velocities()[0].x(), v);
}

TEST(ScenarioSemantics, IndenterReleasesAtTheRoundedStep) {
  // release_s = 0.0024 s at dt = 1e-3 s: driven in steps n < round(2.4) = 2. (Step 2 starts
  // at 0.002 s < release_s: a comparison of times would still drive it.)
  nlohmann::json doc = free_points(1e-3, 0.006);
  doc["loads"] = {{{"type", "indenter"},
                   {"nodes", {0}},
                   {"direction", {1, 0, 0}},
                   {"path", {{0.0, 0.0}, {0.01, 0.01}}},
                   {"release_s", 0.0024}}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  for (int n = 0; n < 6; ++n) {
    m.step();
    // Driven along the path at 1 m/s, then coasting at the speed it had.
    EXPECT_NEAR(m.positions()[0].x(), 1e-3 * (n + 1), 1e-15) << "after step " << n;
    EXPECT_EQ(m.point_kinds()[0], n < 2 ? PointKind::driven : PointKind::free)
        << "after step " << n;
  }
}

TEST(ScenarioSemantics, GravityActsOnEveryPointInProportionToMass) {
  nlohmann::json doc = free_points(1e-3, 0.01);
  doc["loads"] = {{{"type", "gravity"}, {"acceleration", {0, 0, -9.81}}}};
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  for (int n = 0; n < 10; ++n)
    m.step();
  // Both points fall alike, with v = sum of dt (m g / m).
  double v = 0.0;
  for (int n = 0; n < 10; ++n)
    v = v + 1e-3 * ((0.5 * -9.81) / 0.5);
  EXPECT_DOUBLE_EQ(m.velocities()[0].z(), v);
  EXPECT_NEAR(m.velocities()[1].z(), v, 1e-15);
}

TEST(ScenarioSemantics, FixedPointsKeepPositionAndZeroVelocity) {
  nlohmann::json doc = testing::single_element(100, 10, 50, 1.0, 1.2, 1e-3, 1.0, 1.0, 1e-5, 0.01);
  doc["object"]["nodes"][0]["v"] = {3, 2, 1};  // ignored: a fixed point is at rest
  doc["loads"].push_back({{"type", "force"}, {"nodes", {0}}, {"force", {5, 5, 5}}});
  const Scenario s = testing::scenario_from_json(doc);
  GoldenModel m(s);
  for (int n = 0; n < 1000; ++n)
    m.step();
  EXPECT_EQ(m.positions()[0], Vec3(0, 0, 0));
  EXPECT_EQ(m.velocities()[0], Vec3(0, 0, 0));
  EXPECT_GT(m.positions()[1].x(), 1.2);
}

nlohmann::json pressed_cube() {
  nlohmann::json doc = testing::cube(4, 0.01, 1e-3, 200.0, 2.0, 60.0);
  doc["fixed_nodes"] = {{"face", "z-"}};
  doc["loads"] = {
      {{"type", "indenter"},
       {"nodes",
        {{"face", "z+"}, {"box", {{"min", {0.005, 0.005, 0}}, {"max", {0.025, 0.025, 1}}}}}},
       {"path", {{0.0, 0.0}, {0.01, 0.002}, {0.02, 0.002}}},
       {"release_s", 0.02}}};
  doc["time"] = {{"dt_s", 2e-5}, {"duration_s", 0.1}};
  return doc;
}

TEST(ScenarioSemantics, IndenterFollowsItsPathThenLetsGo) {
  const Scenario s = testing::scenario_from_json(pressed_cube());
  ASSERT_TRUE(s.indenter);
  EXPECT_EQ(s.indenter->nodes.size(), 4u);  // the 2x2 centre of the top face
  GoldenModel m(s);
  double peak_reaction = 0.0;
  while (m.time_s() < 0.1 - 1e-12) {
    const double t = m.time_s();
    m.step();
    const double t1 = m.time_s();
    if (t < s.indenter->release_s) {
      // Driven: on the path at the end of the step, exactly.
      const double d = s.indenter->displacement_at(t1);
      for (NodeId i : s.indenter->nodes)
        ASSERT_EQ(m.positions()[i], Vec3(s.object.position[i] + d * s.indenter->direction))
            << "t = " << t1;
      ASSERT_NEAR(m.indenter_displacement_m(), d, 1e-15);
      peak_reaction = std::max(peak_reaction, m.indenter_reaction_N());
      // While pressing, the object pushes back. (When the press stops, the points' inertia
      // may briefly pull the indenter on.)
      if (t > 0.001 && t < 0.01) {
        ASSERT_GT(m.indenter_reaction_N(), 0.0) << "t = " << t;
      }
    } else {
      ASSERT_EQ(m.indenter_reaction_N(), 0.0);
    }
  }
  EXPECT_GT(peak_reaction, 0.0);
  // Released, the dent springs partly back: less than the press, more than nothing.
  EXPECT_LT(m.indenter_displacement_m(), 0.002 * 0.95);
  EXPECT_GT(m.indenter_displacement_m(), 0.002 * 0.05);
}

TEST(ScenarioSemantics, PathIsPiecewiseLinearAndHeld) {
  Indenter ind;
  ind.path = {{0.1, 0.0}, {0.2, 0.01}, {0.4, 0.01}, {0.5, 0.0}};
  EXPECT_EQ(ind.displacement_at(0.0), 0.0);
  EXPECT_DOUBLE_EQ(ind.displacement_at(0.15), 0.005);
  EXPECT_EQ(ind.displacement_at(0.3), 0.01);
  EXPECT_DOUBLE_EQ(ind.displacement_at(0.45), 0.005);
  EXPECT_EQ(ind.displacement_at(9.0), 0.0);
}

TEST(ScenarioSemantics, OverridesReachAnyValue) {
  nlohmann::json doc = pressed_cube();
  apply_override(doc, "time.dt_s=1e-5");
  apply_override(doc, "time.integrator=rk4");
  apply_override(doc, "loads.0.release_s=0.015");
  apply_override(doc, "output.probe_interval_s=0.002");  // creates the section
  apply_override(doc, "object.lattice.material={\"k1\": 150, \"c1\": 2, \"c2\": 60}");
  const Scenario s = testing::scenario_from_json(doc);
  EXPECT_EQ(s.time.dt_s, 1e-5);
  EXPECT_EQ(s.time.integrator, Integrator::rk4);
  EXPECT_EQ(s.indenter->release_s, 0.015);
  EXPECT_EQ(s.probe_every_steps(), 200);
  EXPECT_EQ(s.object.elements[0].k1, 150.0);
  EXPECT_THROW(apply_override(doc, "loads.3.release_s=1"), ConfigError);
  EXPECT_THROW(apply_override(doc, "time.dt_s.x=1"), ConfigError);
  EXPECT_THROW(apply_override(doc, "noequals"), ConfigError);
  apply_override(doc,
                 "time.dt_s=\xA3"
                 "fast");  // not UTF-8 either: the fuzzer's crash
  EXPECT_NE(testing::scenario_error(doc).find("time.dt_s: expected a number"), std::string::npos);
  apply_override(doc, "time.dt_s=fast");  // not JSON: kept as a string, rejected by the reader
  EXPECT_NE(testing::scenario_error(doc).find("time.dt_s: expected a number"), std::string::npos);
}

TEST(ScenarioSemantics, MissingTimeStepDefaultsBelowTheStabilityEstimate) {
  nlohmann::json doc = pressed_cube();
  doc.erase("time");
  const Scenario s = testing::scenario_from_json(doc);  // would throw if beyond the estimate
  EXPECT_GT(s.time.dt_s, 0.0);
  EXPECT_EQ(s.time.duration_s, 1.0);
  std::vector<bool> integrated(s.object.node_count(), true);
  for (NodeId i : s.fixed_nodes)
    integrated[i] = false;
  const double estimate =
      estimate_stable_dt(s.object, integrated, Integrator::semi_implicit_euler).max_dt_s;
  EXPECT_LE(s.time.dt_s, 0.5 * estimate);
  EXPECT_GT(s.time.dt_s, 0.2 * estimate);  // rounded down to 1, 2 or 5 times a power of ten
  doc["time"] = {{"dt_s", 0.99 * estimate}};
  EXPECT_EQ(testing::scenario_error(doc), "");
  doc["time"] = {{"dt_s", 1.01 * estimate}};
  EXPECT_NE(
      testing::scenario_error(doc).find("is not below the semi-implicit-euler stability bound"),
      std::string::npos);
  doc["time"]["allow_unstable_dt"] = true;
  EXPECT_EQ(testing::scenario_error(doc), "");
}

}  // namespace
}  // namespace rheosim
