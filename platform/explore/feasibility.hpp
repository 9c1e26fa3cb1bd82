#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/explore/sweep_spec.hpp"

namespace rheosim::explore {

// What to search: configurations (axes and/or points, as in a sweep) of a lattice scenario,
// haptic deadlines, the range of cubic lattice sizes, and the lattice for which the cheapest
// configuration is wanted.
struct FeasibilitySpec {
  SweepSpec configurations;  // base, set, axes, points
  std::vector<double> deadlines_hz;
  int min_n = 3, max_n = 30;             // cubic lattices n x n x n
  int cheapest_at_n = 0;                 // 0: the base scenario's own size (nx)
  std::string cost = "device_fraction";  // or dsp, lut, ff, block_ram_bits
  double periods = 3;                    // haptic periods simulated per evaluation
  // The base's object is a mesh: its size is fixed, so there is no size to search; only the
  // ranking of configurations (at the mesh) is made.
  bool fixed_object = false;
};

FeasibilitySpec read_feasibility(const std::string& path);

struct FeasibilityOptions {
  std::string out_dir;
  int jobs = 1;
  bool progress = false;
  std::string executable;
  std::uint64_t max_points = 10000;  // configurations, as a sweep's points
  // Checks one run's scenario document as `rheosim run` will (throws ConfigError).
  std::function<void(const nlohmann::json& document)> validate_point;
};

// For each configuration and deadline: the largest n whose haptic period (its steps plus the
// host's exchange) fits the deadline, found by bisection on real co-simulation runs, with
// the run of n + 1 that does not. For the given lattice and each deadline: every
// configuration ranked by cost, the cheapest that meets the deadline and fits the device
// first. Runs are cached in DIR/evaluations, so a second call reuses them. Writes
// DIR/feasibility.csv, DIR/cheapest.csv and DIR/feasibility.json, and returns the latter
// (with "evaluations" and "failed_evaluations": runs that gave no timing verdict). Before any
// run: the configurations are capped and validated and DIR is locked, as for a sweep; those
// refusals throw ConfigError.
nlohmann::json run_feasibility(const FeasibilitySpec& spec, const FeasibilityOptions& options);

}  // namespace rheosim::explore
