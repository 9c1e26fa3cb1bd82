#include "sw/golden/golden_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sw/golden/force_pass.hpp"  // Vec3 arrays as flat reals
#include "sw/model/point_order.hpp"
#include "sw/util/format.hpp"

namespace rheosim {

namespace {

// The scenario with point r of the engine's numbering being the caller's order.point[r] and
// element q the caller's order.visit[q]. Node lists keep their order (the indenter's sums run
// over them as listed) with their ids renumbered.
Scenario permuted(const Scenario& given, const EngineOrder& order,
                  const std::vector<std::uint32_t>& point_rank) {
  Scenario s = given;
  Object& o = s.object;
  const Object& g = given.object;
  gather_by(g.position, order.point, o.position);
  gather_by(g.velocity, order.point, o.velocity);
  gather_by(g.mass_kg, order.point, o.mass_kg);
  gather_by(g.elements, order.visit, o.elements);
  for (Element& e : o.elements)
    e.start = point_rank[e.start], e.end = point_rank[e.end];
  gather_by(g.damper_length, order.visit, o.damper_length);
  auto renumber = [&](std::vector<NodeId>& nodes) {
    for (NodeId& i : nodes)
      i = point_rank[i];
  };
  for (auto& [name, nodes] : o.point_groups)
    renumber(nodes);
  renumber(s.fixed_nodes);
  for (Load& load : s.loads)
    renumber(load.nodes);
  if (s.indenter) renumber(s.indenter->nodes);
  return s;
}

// The caller's element table in the engine's numbering, as make_element_table would build it
// from the permuted scenario (up to the numbering of its materials).
ElementTable permuted(const ElementTable& given, const EngineOrder& order,
                      const std::vector<std::uint32_t>& point_rank) {
  ElementTable t;
  t.materials = given.materials;
  gather_by(given.elements, order.visit, t.elements);
  for (ElementRecord& e : t.elements)
    e.start = point_rank[e.start], e.end = point_rank[e.end];
  return t;
}

}  // namespace

GoldenModel::GoldenModel(const Scenario& scenario, const GoldenModelOptions& options)
    : scenario_(&scenario),
      elements_(make_element_table(scenario.object)),
      order_(choose_engine_order(elements_, scenario.object.node_count())),
      point_rank_(inverse_permutation(order_.point)),
      element_rank_(inverse_permutation(order_.visit)),
      internal_(permuted(scenario, order_, point_rank_)),
      rules_(internal_),
      engine_(permuted(elements_, order_, point_rank_), scenario.object.node_count(),
              {options.threads, options.allow_simd, PointSumOrder::ascending,
               ForceEngineOptions{}.min_parallel_elements, &order_.visit,
               /*points_in_engine_order=*/true}),
      state_(rules_.initial_state()),
      rates_{std::vector<Vec3>(scenario.object.node_count(), Vec3::Zero()),
             std::vector<double>(scenario.object.element_count(), 0.0)} {
  rules_.set_caller_numbering(point_rank_, element_rank_);
  for (std::uint32_t r = 0; r < order_.point.size(); ++r)
    points_in_caller_order_ = points_in_caller_order_ && order_.point[r] == r;
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < elements_.size(); ++k)
    shortest = std::min(shortest, scenario.object.initial_length(k));
  min_allowed_length_ =
      elements_.elements.empty() ? 0.0 : scenario.limits.min_length_ratio * shortest;
}

void GoldenModel::to_caller(const MotionState& s, MotionState& c) const {
  scatter_by(s.x, order_.point, c.x);
  scatter_by(s.v, order_.point, c.v);
  scatter_by(s.damper_length, order_.visit, c.damper_length);
}

const MotionState& GoldenModel::state() const {
  if (state_view_stamp_ != stamp_) to_caller(state_, state_view_);
  state_view_stamp_ = stamp_;
  return state_view_;
}

const Rates& GoldenModel::rates() const {
  if (rates_view_stamp_ != stamp_) {
    scatter_by(rates_.force, order_.point, rates_view_.force);
    if (damper_rates_kept_)
      scatter_by(rates_.damper_rate, order_.visit, rates_view_.damper_rate);
    else
      rates_view_.damper_rate.clear();
    rates_view_stamp_ = stamp_;
  }
  return rates_view_;
}

const std::vector<PointKind>& GoldenModel::point_kinds() const {
  if (kinds_view_stamp_ != stamp_) scatter_by(rules_.kinds(), order_.point, kinds_view_);
  kinds_view_stamp_ = stamp_;
  return kinds_view_;
}

const std::vector<Vec3>& GoldenModel::external_forces() const {
  if (external_view_stamp_ != stamp_)
    scatter_by(rules_.external_forces(), order_.point, external_view_);
  external_view_stamp_ = stamp_;
  return external_view_;
}

void GoldenModel::evaluate(const MotionState& internal, Rates& r,
                           ForceEngine::DamperAdvance* advance) {
  ++stamp_;
  r.force.resize(internal.x.size());
  r.damper_rate.resize(elements_.size());
  damper_rates_kept_ = !advance;
  const PassExtremes seen = engine_.evaluate(internal.x.front().data(), internal.v.front().data(),
                                             internal.damper_length.data(), r.force.front().data(),
                                             advance ? nullptr : r.damper_rate.data(), advance);
  evaluations_ += static_cast<std::int64_t>(elements_.size());
  if (seen.min_length >= min_allowed_length_ && seen.damper_in_range()) return;
  const double t = time_s();
  // The culprit as the caller numbers it: the first in the caller's table order.
  MotionState s;
  to_caller(internal, s);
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
// forms the damper lengths in its own parallel sections). Not many more: while the caller
// updates points alone, the engine's threads stop spinning and block, and waking them for the
// next pass costs more than the update (a 20^3 run on 2 threads went from 178 to 280 M element
// evaluations/s when its 8000 points were split).
constexpr std::size_t kMinParallelPoints = 4096;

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
  ++stamp_;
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
