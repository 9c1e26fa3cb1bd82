#include "platform/lockstep_checker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "sw/util/format.hpp"

namespace rheosim::platform {

nlohmann::json NumericsSummary::to_json() const {
  nlohmann::json j = {{"checks", checks},
                      {"bit_exact", checks > 0 && bit_exact},
                      {"first_difference_step", first_difference_step},
                      {"max_abs_position_error_m", max_abs_position_error_m},
                      {"max_abs_velocity_error_m_per_s", max_abs_velocity_error_m_per_s},
                      {"max_abs_damper_length_error_m", max_abs_damper_length_error_m},
                      {"max_abs_force_error_N", max_abs_force_error_N},
                      {"max_rel_force_error", max_rel_force_error}};
  if (!golden_error.empty()) j["golden_error"] = golden_error;
  j["tolerance"] = {{"bit_exact", limits.bit_exact},
                    {"position_m", limits.position_m},
                    {"force_rel", limits.force_rel},
                    {"basis", limits.basis}};
  // Nothing compared: nothing to judge.
  j["within_tolerance"] = checks > 0 ? nlohmann::json(within_tolerance) : nlohmann::json();
  if (!tolerance_failure.empty()) j["tolerance_failure"] = tolerance_failure;
  return j;
}

LockstepChecker::LockstepChecker(const Scenario& scenario, std::int64_t every_steps,
                                 unsigned threads, const NumericsLimits& limits)
    : golden_(scenario, {threads}), every_(every_steps) {
  summary_.limits = limits;
}

bool LockstepChecker::advance(std::int64_t steps_done) {
  if (!summary_.golden_error.empty()) return false;
  const auto start = std::chrono::steady_clock::now();
  try {
    while (golden_.step_index() < steps_done)
      golden_.step();
  } catch (const SimulationError& e) {
    summary_.golden_error = e.what();
  }
  golden_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary_.golden_error.empty() && every_ > 0 && steps_done % every_ == 0;
}

void LockstepChecker::compare(const double* x, const double* v, const double* force,
                              const std::vector<double>& damper_length, std::int64_t step) {
  const std::size_t n3 = 3 * golden_.positions().size();
  const double* gx = golden_.positions().front().data();
  const double* gv = golden_.velocities().front().data();
  const double* gf = golden_.internal_forces().front().data();
  const std::vector<double>& gd = golden_.damper_lengths();
  // Vec3 arrays are contiguous triples of doubles, as the device's flat arrays are.
  const bool same = std::memcmp(x, gx, n3 * sizeof(double)) == 0 &&
                    std::memcmp(v, gv, n3 * sizeof(double)) == 0 &&
                    std::memcmp(force, gf, n3 * sizeof(double)) == 0 &&
                    std::memcmp(damper_length.data(), gd.data(), gd.size() * sizeof(double)) == 0;
  ++summary_.checks;
  if (!same && summary_.bit_exact) {
    summary_.bit_exact = false;
    summary_.first_difference_step = step;
  }
  for (std::size_t j = 0; j < n3; ++j)
    force_scale_N_ = std::max(force_scale_N_, std::abs(gf[j]));
  if (same) return;
  double force_error = 0.0;
  for (std::size_t j = 0; j < n3; ++j) {
    summary_.max_abs_position_error_m =
        std::max(summary_.max_abs_position_error_m, std::abs(x[j] - gx[j]));
    summary_.max_abs_velocity_error_m_per_s =
        std::max(summary_.max_abs_velocity_error_m_per_s, std::abs(v[j] - gv[j]));
    force_error = std::max(force_error, std::abs(force[j] - gf[j]));
  }
  for (std::size_t k = 0; k < gd.size(); ++k)
    summary_.max_abs_damper_length_error_m =
        std::max(summary_.max_abs_damper_length_error_m, std::abs(damper_length[k] - gd[k]));
  summary_.max_abs_force_error_N = std::max(summary_.max_abs_force_error_N, force_error);
  if (force_scale_N_ > 0.0)
    summary_.max_rel_force_error =
        std::max(summary_.max_rel_force_error, force_error / force_scale_N_);
  if (summary_.within_tolerance) check_limits(x, v, force, damper_length, step);
}

namespace {

const char* const kAxis[3] = {"x", "y", "z"};

std::string full(double v) {
  return format_double(v);
}

// "step 12, point 40 position.z: accelerator 0.0123 m, golden model 0.0124 m"
std::string point_value(std::int64_t step, std::size_t j, const char* figure, const char* unit,
                        double device, double golden) {
  return "step " + std::to_string(step) + ", point " + std::to_string(j / 3) + " " + figure + "." +
         kAxis[j % 3] + ": accelerator " + full(device) + " " + unit + ", golden model " +
         full(golden) + " " + unit;
}

bool same_bits(double p, double q) {
  return std::memcmp(&p, &q, sizeof p) == 0;
}

}  // namespace

void LockstepChecker::check_limits(const double* x, const double* v, const double* force,
                                   const std::vector<double>& damper_length, std::int64_t step) {
  const NumericsLimits& limits = summary_.limits;
  const std::size_t n3 = 3 * golden_.positions().size();
  const double* gx = golden_.positions().front().data();
  const double* gv = golden_.velocities().front().data();
  const double* gf = golden_.internal_forces().front().data();
  const std::vector<double>& gd = golden_.damper_lengths();
  std::string& failure = summary_.tolerance_failure;
  if (limits.bit_exact) {
    // Point by point, then element by element: the first value whose bits differ.
    for (std::size_t j = 0; j < n3 && failure.empty(); ++j) {
      if (!same_bits(x[j], gx[j]))
        failure = point_value(step, j, "position", "m", x[j], gx[j]);
      else if (!same_bits(v[j], gv[j]))
        failure = point_value(step, j, "velocity", "m/s", v[j], gv[j]);
      else if (!same_bits(force[j], gf[j]))
        failure = point_value(step, j, "force", "N", force[j], gf[j]);
    }
    for (std::size_t k = 0; k < damper_length.size() && failure.empty(); ++k)
      if (!same_bits(damper_length[k], gd[k]))
        failure = "step " + std::to_string(step) + ", element " + std::to_string(k) +
                  " damper_length: accelerator " + full(damper_length[k]) + " m, golden model " +
                  full(gd[k]) + " m";
    if (!failure.empty()) failure += "; bit-exact expected (the golden summation order in float64)";
  } else {
    for (std::size_t j = 0; j < n3 && failure.empty(); ++j) {
      const double position_error = std::abs(x[j] - gx[j]);
      const double force_rel_error =
          force_scale_N_ > 0.0 ? std::abs(force[j] - gf[j]) / force_scale_N_ : 0.0;
      if (!(position_error <= limits.position_m))
        failure = point_value(step, j, "position", "m", x[j], gx[j]) + ", difference " +
                  full(position_error) + " m > tolerance_m " + full(limits.position_m) + " m";
      else if (!(force_rel_error <= limits.force_rel))
        failure = point_value(step, j, "force", "N", force[j], gf[j]) + ", difference " +
                  full(force_rel_error) + " of the largest golden force " + full(force_scale_N_) +
                  " N > force_rel_tolerance " + full(limits.force_rel);
    }
  }
  if (!failure.empty()) summary_.within_tolerance = false;
}

void LockstepChecker::after_device_step(std::int64_t steps_done, const hw::DatapathView& view,
                                        const std::vector<std::uint32_t>& order) {
  if (!advance(steps_done)) return;
  damper_scenario_order_.resize(order.size());
  for (std::size_t pos = 0; pos < order.size(); ++pos)
    damper_scenario_order_[order[pos]] = (*view.damper_length)[pos];
  compare(view.x->data(), view.v->data(), view.force->data(), damper_scenario_order_, steps_done);
}

void LockstepChecker::after_host_step(std::int64_t steps_done, const MotionState& state,
                                      const Rates& rates) {
  if (!advance(steps_done)) return;
  compare(state.x.front().data(), state.v.front().data(), rates.force.front().data(),
          state.damper_length, steps_done);
}

double measure_golden_seconds_per_step(const Scenario& scenario, std::int64_t max_steps,
                                       unsigned threads) {
  GoldenModel golden(scenario, {threads});
  const std::int64_t steps = std::max<std::int64_t>(1, std::min(max_steps, scenario.time.steps()));
  const auto start = std::chrono::steady_clock::now();
  try {
    for (std::int64_t n = 0; n < steps; ++n)
      golden.step();
  } catch (const SimulationError&) {
    // Timing only: a run that fails part way still measured some steps.
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return seconds / static_cast<double>(std::max<std::int64_t>(1, golden.step_index()));
}

}  // namespace rheosim::platform
