#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rheosim::explore {

// The fewest fixed-point bits per signal class that keep a scenario's position error within a
// budget (`rheosim wordlength`).
struct WordLengthSpec {
  std::string source;   // the scenario file, for messages and the lock
  nlohmann::json base;  // the scenario document with the command line's --set applied
  double budget_m = 0;  // largest |x - x_golden| allowed [m]
  // Integer bits hold the largest magnitude seen in the float64 run times this margin (2: one
  // bit more than the range needs), plus the sign.
  double integer_margin = 2.0;
  // Where the search starts: every class this many fraction bits, or fewer where its integer
  // bits leave less of the 64.
  int start_fraction_bits = 56;
  // After the class search, narrow the element circuit's operations one by one
  // (accelerator.fixed_point.operators) where that takes products onto fewer DSP blocks.
  bool per_operator = false;
};

struct WordLengthOptions {
  std::string out_dir;
  int jobs = 1;
  bool progress = false;
  std::string executable;
  // Checks a run's scenario document as `rheosim run` will (throws ConfigError).
  std::function<void(const nlohmann::json& document)> validate_point;
};

// Range analysis (one float64 run with --ranges) chooses each class's integer bits; then, on
// fixed-point co-simulation runs with overflow = saturate, a bisection per class (the others
// held at the start) finds the fewest fraction bits whose run meets the budget with no
// saturation; a joint run checks the combination and, while it misses, adds a fraction bit to
// every class. Evaluations are cached in DIR/evaluations (a rerun reuses them). Writes
// DIR/wordlength.json (returned), DIR/results.csv with every evaluation and DIR/plots/. Throws
// ConfigError for bad input (before any run) and std::runtime_error when there is no answer
// (the range run failed, or even the start formats miss the budget).
nlohmann::json run_wordlength(const WordLengthSpec& spec, const WordLengthOptions& options);

// Integer bits m (sign included, >= 1) of a format that holds magnitudes up to
// `largest * margin`: the fewest b >= 0 with 2^b > largest * margin, plus one.
int integer_bits_for(double largest, double margin);

}  // namespace rheosim::explore
