#pragma once

// Helpers for tests that build scenarios from JSON text, the way users write them.

#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {

// `doc` as NAME.json in the test's temporary directory, for the program to read; its path.
inline std::string write_scenario(const std::string& name, const nlohmann::json& doc) {
  const std::string path = test_temp_dir() + "/" + name + ".json";
  std::ofstream(path) << doc.dump(2);
  return path;
}

inline Scenario scenario_from_json(const nlohmann::json& document) {
  const ConfigObject root(document, "");
  Scenario s = read_scenario(root);
  root.finish();
  return s;
}

// The error message read_scenario gives for `document`, or "" if it is accepted.
// Random velocities of up to 0.05 m/s and damper lengths within 5 % of their rest values: a
// state away from rest, so that every term of a step is exercised.
inline void stir_state(Scenario& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Vec3& v : s.object.velocity)
    v = 0.05 * Vec3(u(rng), u(rng), u(rng));
  for (double& d : s.object.damper_length)
    d *= 1.0 + 0.05 * u(rng);
}

inline std::string scenario_error(const nlohmann::json& document) {
  try {
    scenario_from_json(document);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// One fixed point at the origin and one free point on the x axis, joined by one element: the
// creep-and-recovery set-up of model.md.
inline nlohmann::json single_element(double k1, double c1, double c2, double natural_length,
                                     double length0, double mass, double force, double release_s,
                                     double dt, double duration) {
  return {
      {"object",
       {{"nodes", {{{"x", {0, 0, 0}}, {"mass", 1.0}}, {{"x", {length0, 0, 0}}, {"mass", mass}}}},
        {"elements",
         {{{"nodes", {0, 1}},
           {"k1", k1},
           {"c1", c1},
           {"c2", c2},
           {"natural_length", natural_length}}}}}},
      {"fixed_nodes", {0}},
      {"loads",
       {{{"type", "force"},
         {"nodes", {1}},
         {"force", {force, 0, 0}},
         {"start_s", 0},
         {"end_s", release_s}}}},
      {"time", {{"dt_s", dt}, {"duration_s", duration}}}};
}

// Two points flying at each other at 1 m/s each, joined by a weak element 0.1 m long: the
// element collapses (shorter than half its initial length) after about 0.025 s, while its
// damper and Voigt part, each shrinking at about 1 m/s from 0.05 m, still have length left.
inline nlohmann::json head_on() {
  return {
      {"object",
       {{"nodes",
         {{{"x", {0, 0, 0}}, {"v", {1, 0, 0}}, {"mass", 1.0}},
          {{"x", {0.1, 0, 0}}, {"v", {-1, 0, 0}}, {"mass", 1.0}}}},
        {"elements",
         {{{"nodes", {0, 1}}, {"k1", 1e-3}, {"c1", 1e-3}, {"c2", 1e-3}, {"damper_share", 0.5}}}}}},
      {"time", {{"dt_s", 1e-4}, {"duration_s", 1.0}}},
      {"limits", {{"min_length_ratio", 0.5}}},
      {"output", {{"probe_interval_s", 1e-3}}}};
}

// A cube lattice with a uniform material, for conservation and convergence tests.
inline nlohmann::json cube(int n, double spacing, double point_mass, double k1, double c1,
                           double c2) {
  return {{"object",
           {{"lattice",
             {{"nx", n},
              {"ny", n},
              {"nz", n},
              {"spacing_m", spacing},
              {"point_mass_kg", point_mass},
              {"material", {{"k1", k1}, {"c1", c1}, {"c2", c2}, {"damper_share", 0.4}}}}}}}};
}

// A 4x4x4 cube on a fixed base, pressed at the top by 0.5 mm over press_s: a whole-program
// run of a fraction of a second.
inline nlohmann::json small_pressed_cube(double press_s, double duration_s) {
  return {{"object",
           {{"lattice",
             {{"nx", 4},
              {"ny", 4},
              {"nz", 4},
              {"spacing_m", 0.011},
              {"point_mass_kg", 1e-3},
              {"material", {{"k1", 200.0}, {"c1", 2.0}, {"c2", 60.0}}}}}}},
          {"fixed_nodes", {{"face", "z-"}}},
          {"loads",
           {{{"type", "indenter"},
             {"nodes", {{"face", "z+"}}},
             {"path", {{0, 0}, {press_s, 0.0005}}}}}},
          {"time", {{"dt_s", 2e-5}, {"duration_s", duration_s}}}};
}

}  // namespace rheosim::testing
