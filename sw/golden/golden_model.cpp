#include "sw/golden/golden_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sw/golden/force_pass.hpp"  // Vec3 arrays as flat reals
#include "sw/util/format.hpp"

namespace rheosim {

namespace {

// The caller's -> engine's index, from the engine's -> caller's.
std::vector<std::uint32_t> ranks(const std::vector<std::uint32_t>& order) {
  std::vector<std::uint32_t> rank(order.size());
  for (std::uint32_t r = 0; r < order.size(); ++r)
    rank[order[r]] = r;
  return rank;
}

// The scenario with point r of the engine's numbering being the caller's order.point[r] and
// element q the caller's order.visit[q]. Node lists keep their order (the indenter's sums run
// over them as listed) with their ids renumbered.
Scenario permuted(const Scenario& given, const EngineOrder& order,
                  const std::vector<std::uint32_t>& point_rank) {
  Scenario s = given;
  Object& o = s.object;
  const Object& g = given.object;
  for (std::size_t r = 0; r < order.point.size(); ++r) {
    o.position[r] = g.position[order.point[r]];
    o.velocity[r] = g.velocity[order.point[r]];
    o.mass_kg[r] = g.mass_kg[order.point[r]];
  }
  for (std::size_t q = 0; q < order.visit.size(); ++q) {
    Element e = g.elements[order.visit[q]];
    e.start = point_rank[e.start], e.end = point_rank[e.end];
    o.elements[q] = e;
    o.damper_length[q] = g.damper_length[order.visit[q]];
  }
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

}  // namespace

GoldenModel::GoldenModel(const Scenario& scenario, const GoldenModelOptions& options)
    : scenario_(&scenario),
      elements_(make_element_table(scenario.object)),
      order_(choose_engine_order(elements_, scenario.object.node_count())),
      point_rank_(ranks(order_.point)),
      element_rank_(ranks(order_.visit)),
      internal_(permuted(scenario, order_, point_rank_)),
      rules_(internal_),
      engine_(
          [this] {
            // The caller's table permuted as the scenario is, materials and all.
            internal_table_.materials = elements_.materials;
            for (std::uint32_t k : order_.visit) {
              ElementRecord e = elements_.elements[k];
              e.start = point_rank_[e.start], e.end = point_rank_[e.end];
              internal_table_.elements.push_back(e);
            }
            return internal_table_;
          }(),
          scenario.object.node_count(),
          {options.threads, options.allow_simd, PointSumOrder::ascending,
           ForceEngineOptions{}.min_parallel_elements, &order_.visit}),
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

template <class T>
void GoldenModel::points_to_caller(const std::vector<T>& internal, std::vector<T>& caller) const {
  caller.resize(internal.size());
  for (std::size_t r = 0; r < internal.size(); ++r)
    caller[order_.point[r]] = internal[r];
}

void GoldenModel::to_caller(const MotionState& s, MotionState& c) const {
  points_to_caller(s.x, c.x);
  points_to_caller(s.v, c.v);
  c.damper_length.resize(s.damper_length.size());
  for (std::size_t q = 0; q < s.damper_length.size(); ++q)
    c.damper_length[order_.visit[q]] = s.damper_length[q];
}

const MotionState& GoldenModel::state() const {
  if (state_view_stamp_ != stamp_) to_caller(state_, state_view_);
  state_view_stamp_ = stamp_;
  return state_view_;
}

const Rates& GoldenModel::rates() const {
  if (rates_view_stamp_ != stamp_) {
    points_to_caller(rates_.force, rates_view_.force);
    rates_view_.damper_rate.resize(rates_.damper_rate.size());
    for (std::size_t q = 0; q < rates_.damper_rate.size(); ++q)
      rates_view_.damper_rate[order_.visit[q]] = rates_.damper_rate[q];
    rates_view_stamp_ = stamp_;
  }
  return rates_view_;
}

const std::vector<PointKind>& GoldenModel::point_kinds() const {
  if (kinds_view_stamp_ != stamp_) points_to_caller(rules_.kinds(), kinds_view_);
  kinds_view_stamp_ = stamp_;
  return kinds_view_;
}

const std::vector<Vec3>& GoldenModel::external_forces() const {
  if (external_view_stamp_ != stamp_) points_to_caller(rules_.external_forces(), external_view_);
  external_view_stamp_ = stamp_;
  return external_view_;
}

void GoldenModel::evaluate(const MotionState& internal, Rates& r,
                           ForceEngine::DamperAdvance* advance) {
  ++stamp_;
  r.force.resize(internal.x.size());
  r.damper_rate.resize(elements_.size());
  const PassExtremes seen = engine_.evaluate(internal.x.front().data(), internal.v.front().data(),
                                             internal.damper_length.data(), r.force.front().data(),
                                             r.damper_rate.data(), advance);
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
