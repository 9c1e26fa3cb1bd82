#include "sw/golden/golden_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sw/golden/force_pass.hpp"  // Vec3 arrays as flat reals
#include "sw/util/format.hpp"

namespace rheosim {

GoldenModel::GoldenModel(const Scenario& scenario, const GoldenModelOptions& options)
    : rules_(scenario),
      elements_(make_element_table(scenario.object)),
      engine_(elements_, scenario.object.node_count(), {options.threads, options.allow_simd}),
      state_(rules_.initial_state()),
      rates_{std::vector<Vec3>(scenario.object.node_count(), Vec3::Zero()),
             std::vector<double>(scenario.object.element_count(), 0.0)} {
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < elements_.size(); ++k)
    shortest = std::min(shortest, scenario.object.initial_length(k));
  min_allowed_length_ =
      elements_.elements.empty() ? 0.0 : scenario.limits.min_length_ratio * shortest;
}

void GoldenModel::evaluate(const MotionState& s, Rates& r, ForceEngine::DamperAdvance* advance) {
  r.force.resize(s.x.size());
  r.damper_rate.resize(elements_.size());
  const PassExtremes seen =
      engine_.evaluate(s.x.front().data(), s.v.front().data(), s.damper_length.data(),
                       r.force.front().data(), r.damper_rate.data(), advance);
  evaluations_ += static_cast<std::int64_t>(elements_.size());
  if (seen.min_length >= min_allowed_length_ && seen.damper_in_range()) return;
  const double t = time_s();
  for (std::size_t k = 0; k < elements_.size(); ++k) {
    const ElementRecord& e = elements_.elements[k];
    const double l = (s.x[e.end] - s.x[e.start]).norm();
    const double d = s.damper_length[k];
    if (l >= min_allowed_length_ && !(d > 0.0 && l - d > 0.0))
      throw SimulationError(
          "element " + std::to_string(k) + " (points " + std::to_string(e.start) + " -> " +
              std::to_string(e.end) + "): damper length D = " + format_double(d) +
              " m left (0, l) with l = " + format_double(l) + " m (" +
              (d > 0.0 ? "the Voigt part has no length left" : "the damper has no length left") +
              ") at step " + std::to_string(step_) + " (t = " + format_double(t) + " s)",
          step_, t);
    if (!(l >= min_allowed_length_))
      throw SimulationError(
          "element " + std::to_string(k) + " (points " + std::to_string(e.start) + " -> " +
              std::to_string(e.end) + ") collapsed: length " + format_double(l) + " m is below " +
              format_double(min_allowed_length_) + " m (limits.min_length_ratio " +
              format_double(rules_.scenario().limits.min_length_ratio) +
              " of the shortest initial element) at step " + std::to_string(step_) +
              " (t = " + format_double(t) + " s)",
          step_, t);
  }
}

void GoldenModel::evaluate_rates() {
  rules_.begin_step(step_);
  evaluate(state_, rates_);
}

namespace {

// Fewer points are updated on the calling thread: their semi-implicit Euler update takes less
// time than handing it to the other threads and waiting for them (the force engine already
// forms the damper lengths in its own parallel sections).
constexpr std::size_t kMinParallelPoints = 16384;

}  // namespace

void GoldenModel::step() {
  rules_.begin_step(step_);
  if (rules_.scenario().time.integrator == Integrator::rk4) {
    rules_.rk4(
        state_, rates_, step_, [this](const MotionState& s, Rates& r) { evaluate(s, r); },
        engine_.pool());
  } else {
    // D + dt Ddot is formed in the force pass, into a second array that becomes the state's
    // once the step is through: a run stopped by the pass keeps the state it saw.
    next_damper_length_.resize(elements_.size());
    ForceEngine::DamperAdvance advance{rules_.scenario().time.dt_s, next_damper_length_.data()};
    evaluate(state_, rates_, &advance);
    ThreadPool* pool = state_.x.size() >= kMinParallelPoints ? engine_.pool() : nullptr;
    rules_.semi_implicit_euler(state_, rates_, step_, pool, &next_damper_length_, advance.sum);
  }
  ++step_;
}

double mechanical_energy(const GoldenModel& model) {
  const auto& x = model.positions();
  const auto& v = model.velocities();
  const auto& d = model.damper_lengths();
  double kinetic = 0.0, elastic = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i)
    kinetic += 0.5 * model.masses()[i] * v[i].squaredNorm();
  const auto& table = model.element_table();
  for (std::size_t k = 0; k < table.size(); ++k) {
    const ElementRecord& e = table.elements[k];
    const double stretch = (x[e.end] - x[e.start]).norm() - d[k] - e.natural_length;
    elastic += 0.5 * table.materials[e.material].k1 * stretch * stretch;
  }
  return kinetic + elastic;
}

Vec3 total_momentum(const GoldenModel& model) {
  Vec3 p = Vec3::Zero();
  for (std::size_t i = 0; i < model.velocities().size(); ++i)
    p += model.masses()[i] * model.velocities()[i];
  return p;
}

}  // namespace rheosim
