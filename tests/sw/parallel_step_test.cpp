// The per-point and per-element updates between force passes, split over threads, give exactly
// the bits of the serial updates (StepRules without a pool), in both integrators, with fixed,
// driven and loaded points; a non-finite value in any thread's share still stops the run and
// is named. And the whole golden model (force engine, fused damper-length update) gives the
// bits of the serial definition for 1, 2 and 3 threads, with and without SIMD.

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "sw/golden/force_pass.hpp"
#include "sw/golden/golden_model.hpp"
#include "sw/golden/step_rules.hpp"
#include "sw/model/point_update.hpp"
#include "sw/model/point_update_avx2.hpp"
#include "sw/util/cpu_features.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim {
namespace {

// A jittered, shuffled lattice on a fixed base, pressed by an indenter at the top and pulled
// by gravity and a point force, with random velocities and damper lengths away from rest.
// The sizes are odd so that no thread's share is a round number of points or elements.
Scenario loaded_lattice(int n, std::uint64_t seed, Integrator integrator) {
  nlohmann::json doc = testing::cube(n, 0.01, 1e-3, 100.0, 0.5, 5.0);
  doc["object"]["lattice"]["ny"] = n + 2;
  doc["object"]["lattice"]["nz"] = n + 1;
  doc["object"]["lattice"]["diagonals"] = "face+body";
  doc["object"]["lattice"]["randomize"] = {{"seed", seed},
                                           {"position_jitter", 0.2},
                                           {"flip_probability", 0.5},
                                           {"shuffle_elements", true}};
  doc["fixed_nodes"] = {{"face", "z-"}};
  doc["loads"] = {
      {{"type", "indenter"}, {"nodes", {{"face", "z+"}}}, {"path", {{0, 0}, {1e-3, 1e-5}}}},
      {{"type", "gravity"}, {"acceleration", {0, 0, -9.81}}},
      {{"type", "force"}, {"nodes", {3}}, {"force", {0.01, 0, 0}}}};
  doc["time"] = {{"dt_s", 1e-5},
                 {"duration_s", 1e-3},
                 {"integrator", integrator == Integrator::rk4 ? "rk4" : "semi-implicit-euler"}};
  Scenario s = testing::scenario_from_json(doc);
  testing::stir_state(s, seed);
  return s;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void expect_same_state(const MotionState& got, const MotionState& want, const std::string& what) {
  EXPECT_TRUE(same_bits(got.x, want.x)) << what << ": positions";
  EXPECT_TRUE(same_bits(got.v, want.v)) << what << ": velocities";
  EXPECT_TRUE(same_bits(got.damper_length, want.damper_length)) << what << ": damper lengths";
}

// `steps` steps of StepRules with the serial force pass, the updates on `threads` threads
// (0: no pool at all).
MotionState run_rules(const Scenario& s, unsigned threads, int steps) {
  const ElementTable table = make_element_table(s.object);
  ThreadPool pool(threads ? threads : 1);
  ThreadPool* use = threads ? &pool : nullptr;
  StepRules rules(s);
  MotionState state = rules.initial_state();
  Rates rates;
  auto evaluate = [&](const MotionState& y, Rates& r) {
    accumulate_internal_forces(table, y.x, y.v, y.damper_length, r.force, r.damper_rate);
  };
  for (std::int64_t n = 0; n < steps; ++n) {
    rules.begin_step(n);
    if (s.time.integrator == Integrator::rk4) {
      rules.rk4(state, rates, n, evaluate, use);
    } else {
      evaluate(state, rates);
      rules.semi_implicit_euler(state, rates, n, use);
    }
  }
  return state;
}

TEST(ParallelStep, UpdatesOnAnyNumberOfThreadsEqualTheSerialOnes) {
  for (Integrator integrator : {Integrator::semi_implicit_euler, Integrator::rk4}) {
    const Scenario s = loaded_lattice(5, 11, integrator);
    const std::string name = integrator == Integrator::rk4 ? "rk4" : "euler";
    const MotionState want = run_rules(s, 0, 4);
    // Not a tautology: the steps moved every kind of state.
    const MotionState start = StepRules(s).initial_state();
    ASSERT_FALSE(same_bits(want.x, start.x));
    ASSERT_FALSE(same_bits(want.damper_length, start.damper_length));
    for (unsigned threads : {1u, 2u, 3u, 7u})
      expect_same_state(run_rules(s, threads, 4), want,
                        name + ", " + std::to_string(threads) + " threads");
  }
}

// The rates of the start state with one value replaced by NaN.
Rates poisoned_rates(const Scenario& s, const MotionState& state, std::size_t point,
                     std::size_t element) {
  Rates r;
  accumulate_internal_forces(make_element_table(s.object), state.x, state.v, state.damper_length,
                             r.force, r.damper_rate);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (point < r.force.size()) r.force[point].y() = nan;
  if (element < r.damper_rate.size()) r.damper_rate[element] = nan;
  return r;
}

TEST(ParallelStep, ANonFiniteValueInAnyThreadsShareStopsTheRun) {
  const Scenario s = loaded_lattice(5, 12, Integrator::semi_implicit_euler);
  const std::size_t points = s.object.node_count(), elements = s.object.element_count();
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  StepRules probe(s);
  // A free point near the end, in the last thread's share (point 3 is free and loaded).
  std::size_t point = points - 1;
  while (probe.kinds()[point] != PointKind::free)
    --point;
  ThreadPool pool(3);
  for (std::size_t p : {std::size_t{3}, point}) {
    StepRules rules(s);
    MotionState state = rules.initial_state();
    rules.begin_step(0);
    try {
      rules.semi_implicit_euler(state, poisoned_rates(s, state, p, none), 0, &pool);
      ADD_FAILURE() << "a NaN force on point " << p << " was not noticed";
    } catch (const SimulationError& e) {
      EXPECT_NE(std::string(e.what()).find("point " + std::to_string(p) + " has a non-finite"),
                std::string::npos)
          << e.what();
    }
  }
  for (std::size_t k : {std::size_t{0}, elements / 2, elements - 1}) {
    StepRules rules(s);
    MotionState state = rules.initial_state();
    rules.begin_step(0);
    try {
      rules.semi_implicit_euler(state, poisoned_rates(s, state, none, k), 0, &pool);
      ADD_FAILURE() << "a NaN damper rate of element " << k << " was not noticed";
    } catch (const SimulationError& e) {
      EXPECT_NE(std::string(e.what()).find("element " + std::to_string(k) + " has a non-finite"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(ParallelStep, GoldenModelGivesTheSameBitsOnAnyNumberOfThreads) {
  // 12 x 14 x 13 points with face and body diagonals: about 29k elements, above the engine's
  // threshold for threads, so that the passes and the updates are really split.
  for (Integrator integrator : {Integrator::semi_implicit_euler, Integrator::rk4}) {
    const Scenario s = loaded_lattice(12, 13, integrator);
    ASSERT_GT(s.object.element_count(), ForceEngineOptions{}.min_parallel_elements);
    const std::string name = integrator == Integrator::rk4 ? "rk4" : "euler";
    // The serial definition: StepRules without threads, the serial force pass.
    const MotionState want = run_rules(s, 0, 3);
    ASSERT_FALSE(same_bits(want.v, StepRules(s).initial_state().v));
    for (unsigned threads : {1u, 2u, 3u})
      for (bool simd : {false, true}) {
        GoldenModel model(s, {threads, simd});
        EXPECT_EQ(model.engine().threads(), threads);
        for (int n = 0; n < 3; ++n)
          model.step();
        expect_same_state(
            model.state(), want,
            name + ", " + std::to_string(threads) + " threads" + (simd ? ", simd" : ""));
      }
  }
}

// The point update over a range (four points at a time with AVX2 where the CPU has it, the
// rest in scalar code) against semi_implicit_euler_point() point by point: every bit, on
// ranges that start and end anywhere, with points it must leave alone among the integrated
// ones, and masses that differ from point to point.
TEST(ParallelStep, TheVectorPointUpdateGivesTheScalarUpdatesBits) {
  if (!cpu_has_avx2()) std::cout << "this CPU has no AVX2: only the scalar update is checked\n";
  constexpr std::size_t kPoints = 37;
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(3 * kPoints), v(3 * kPoints), internal(3 * kPoints), external(3 * kPoints);
  std::vector<double> mass(kPoints);
  std::vector<std::uint8_t> kind(kPoints);
  for (std::size_t j = 0; j < 3 * kPoints; ++j)
    x[j] = u(rng), v[j] = u(rng), internal[j] = u(rng), external[j] = 0.1 * u(rng);
  for (std::size_t i = 0; i < kPoints; ++i)
    mass[i] = 1e-3 * (1.5 + u(rng)), kind[i] = static_cast<std::uint8_t>(i % 5 == 2 ? 1 : 0);
  kind[kPoints - 1] = 2;
  constexpr double kDt = 1e-4;
  for (const auto& [begin, end] :
       std::vector<std::pair<std::size_t, std::size_t>>{{0, kPoints}, {3, 30}, {5, 6}, {8, 8}}) {
    std::vector<double> want_x = x, want_v = v, got_x = x, got_v = v;
    for (std::size_t i = begin; i < end; ++i)
      if (kind[i] == 0)
        semi_implicit_euler_point(&want_x[3 * i], &want_v[3 * i], &internal[3 * i],
                                  &external[3 * i], mass[i], kDt);
    const double sum =
        semi_implicit_euler_points_fast(got_x.data(), got_v.data(), internal.data(),
                                        external.data(), mass.data(), kind.data(), kDt, begin, end);
    EXPECT_TRUE(same_bits(got_x, want_x)) << begin << ".." << end;
    EXPECT_TRUE(same_bits(got_v, want_v)) << begin << ".." << end;
    EXPECT_TRUE(std::isfinite(sum));
  }
  // A non-finite result makes the sum non-finite: in the vector lanes and in the tail.
  for (const std::size_t i : {std::size_t{1}, kPoints - 2}) {
    std::vector<double> bad = internal, got_x = x, got_v = v;
    bad[3 * i + 1] = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(std::isfinite(
        semi_implicit_euler_points_fast(got_x.data(), got_v.data(), bad.data(), external.data(),
                                        mass.data(), kind.data(), kDt, 0, kPoints)))
        << "point " << i;
  }
}

TEST(ParallelStep, ASemiImplicitEulerStepKeepsNoStaleDamperRates) {
  // The step forms D + dt Ddot without keeping Ddot: the rates it shows must not be an earlier
  // pass's. evaluate_rates() gives those of the current state, as the serial pass does.
  const Scenario s = loaded_lattice(5, 14, Integrator::semi_implicit_euler);
  GoldenModel model(s);
  model.evaluate_rates();
  ASSERT_EQ(model.damper_rates().size(), s.object.element_count());
  model.step();
  EXPECT_TRUE(model.damper_rates().empty());
  model.evaluate_rates();
  std::vector<Vec3> force;
  std::vector<double> rate;
  accumulate_internal_forces(model.element_table(), model.positions(), model.velocities(),
                             model.damper_lengths(), force, rate);
  EXPECT_TRUE(same_bits(model.damper_rates(), rate));
}

}  // namespace
}  // namespace rheosim
