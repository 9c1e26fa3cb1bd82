#include "sw/golden/step_rules.hpp"

#include <cmath>

#include "sw/golden/force_pass.hpp"
#include "sw/model/point_update_avx2.hpp"
#include "sw/util/format.hpp"
#include "sw/util/thread_pool.hpp"

namespace rheosim {

namespace {

std::string at_step(std::int64_t step, double t_s) {
  return " at step " + std::to_string(step) + " (t = " + format_double(t_s) + " s)";
}

// The damper-length update of elements [begin, end) and a sum that turns non-finite with any
// of its values, in four partial sums: one chain of dependent adds would take longer than the
// update itself.
double advance_damper_lengths(double* damper_length, const double* damper_rate, double dt,
                              std::size_t begin, std::size_t end) {
  double sums[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t k = begin; k < end; ++k) {
    damper_length[k] = advance_damper_length(damper_length[k], damper_rate[k], dt);
    sums[k % 4] += damper_length[k];
  }
  return (sums[0] + sums[1]) + (sums[2] + sums[3]);
}

// Runs body(chunk, points [p0, p1), elements [k0, k1)) over the pool's threads, one chunk
// each (or once on the caller without a pool), and returns the sum of the chunks' results.
// The updates it is used for treat every point and element on its own, so the split changes
// no bit of them; only the finite-check sums are added in another order, and those are only
// asked whether they are finite.
template <class Body>
double in_chunks(ThreadPool* pool, std::size_t points, std::size_t elements, const Body& body) {
  const std::size_t chunks = pool ? pool->threads() : 1;
  if (chunks == 1) return body(std::size_t{0}, points, std::size_t{0}, elements);
  // Plain doubles apart by a cache line, so that the chunks' results share none.
  constexpr std::size_t kStride = 8;
  std::vector<double> result(chunks * kStride, 0.0);
  pool->for_each(chunks, [&](std::size_t c) {
    // Element chunks start on multiples of 4, where the partial sums' lanes start.
    result[c * kStride] =
        body(points * c / chunks, points * (c + 1) / chunks, elements * c / chunks / 4 * 4,
             c + 1 == chunks ? elements : elements * (c + 1) / chunks / 4 * 4);
  });
  double sum = 0.0;
  for (std::size_t c = 0; c < chunks; ++c)
    sum += result[c * kStride];
  return sum;
}

bool finite(const Vec3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

}  // namespace

StepRules::StepRules(const Scenario& scenario)
    : scenario_(&scenario),
      kind_(scenario.object.node_count(), PointKind::free),
      external_(scenario.loads, scenario.object.mass_kg, scenario.time) {
  for (NodeId i : scenario.fixed_nodes)
    kind_[i] = PointKind::fixed;
  if (scenario.indenter)
    for (NodeId i : scenario.indenter->nodes)
      kind_[i] = PointKind::driven;
}

MotionState StepRules::initial_state() const {
  MotionState s{scenario_->object.position, scenario_->object.velocity,
                scenario_->object.damper_length};
  // The scenario's own positions for driven points, on the path if it starts displaced.
  if (driving() && scenario_->indenter->driven_in_step(0, scenario_->time)) {
    constrain(s, 0.0, false);
  } else {
    for (std::size_t i = 0; i < kind_.size(); ++i)
      if (kind_[i] == PointKind::fixed) s.v[i] = Vec3::Zero();
  }
  return s;
}

bool StepRules::begin_step(std::int64_t n) {
  if (driving() && !scenario_->indenter->driven_in_step(n, scenario_->time)) {
    for (NodeId i : scenario_->indenter->nodes)
      kind_[i] = PointKind::free;
    released_ = true;
  }
  return external_.update(n);
}

bool StepRules::same_conditions(std::int64_t n, std::int64_t m) const {
  const TimeSettings& time = scenario_->time;
  for (const Load& load : scenario_->loads)
    if (load.active_in_step(n, time) != load.active_in_step(m, time)) return false;
  return !scenario_->indenter || scenario_->indenter->driven_in_step(n, time) ==
                                     scenario_->indenter->driven_in_step(m, time);
}

DrivenMotion StepRules::driven_motion(std::int64_t n) const {
  if (!driving()) return {};
  const Indenter& ind = *scenario_->indenter;
  const double t1 = time_of_step(n + 1);
  return {ind.displacement_at(t1), ind.speed_at(t1, false)};
}

void StepRules::constrain(MotionState& s, double t_s, bool from_left) const {
  const bool drive = driving();
  const double d = drive ? scenario_->indenter->displacement_at(t_s) : 0.0;
  const double speed = drive ? scenario_->indenter->speed_at(t_s, from_left) : 0.0;
  const Vec3 dir = drive ? scenario_->indenter->direction : Vec3::Zero();
  const std::vector<Vec3>& x0 = scenario_->object.position;
  for (std::size_t i = 0; i < kind_.size(); ++i) {
    if (kind_[i] == PointKind::fixed) {
      s.x[i] = x0[i];
      s.v[i] = Vec3::Zero();
    } else if (kind_[i] == PointKind::driven) {
      s.x[i] = x0[i] + d * dir;
      s.v[i] = speed * dir;
    }
  }
}

void StepRules::check_finite(const MotionState& s, double finite_check, std::int64_t n) const {
  if (std::isfinite(finite_check)) return;
  const double t = time_of_step(n);
  // In the caller's numbering, so that the first culprit named is the same in any.
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const std::size_t r = point_rank_.empty() ? i : point_rank_[i];
    if (!finite(s.x[r]) || !finite(s.v[r]))
      throw SimulationError("point " + std::to_string(i) + " has a non-finite " +
                                (finite(s.v[r]) ? "position" : "velocity") + at_step(n, t) +
                                ": the run is unstable (reduce time.dt_s)",
                            n, t);
  }
  for (std::size_t k = 0; k < s.damper_length.size(); ++k)
    if (!std::isfinite(s.damper_length[element_rank_.empty() ? k : element_rank_[k]]))
      throw SimulationError("element " + std::to_string(k) + " has a non-finite damper length" +
                                at_step(n, t) + ": the run is unstable (reduce time.dt_s)",
                            n, t);
}

void StepRules::semi_implicit_euler(MotionState& s, const Rates& r, std::int64_t n,
                                    ThreadPool* pool, std::vector<double>* advanced,
                                    double advanced_sum) const {
  const double dt = scenario_->time.dt_s;
  const Vec3* ext = external_.forces().data();
  const double* mass = masses().data();
  const PointKind* kind = kind_.data();
  Vec3* x = s.x.data();
  Vec3* v = s.v.data();
  const Vec3* force = r.force.data();
  double* damper_length = s.damper_length.data();
  const double* damper_rate = r.damper_rate.data();
  const std::size_t elements = advanced ? 0 : s.damper_length.size();
  // Four points at a time where the CPU has AVX2: the same bits (point_update_avx2.hpp). A free
  // point's kind is 0, the update's mark for the points it integrates.
  static_assert(static_cast<std::uint8_t>(PointKind::free) == 0, "free points are integrated");
  const auto* integrated = reinterpret_cast<const std::uint8_t*>(kind);
  double finite_check = in_chunks(
      pool, s.x.size(), elements,
      [&](std::size_t p0, std::size_t p1, std::size_t k0, std::size_t k1) {
        return semi_implicit_euler_points_fast(x->data(), v->data(), force->data(), ext->data(),
                                               mass, integrated, dt, p0, p1) +
               advance_damper_lengths(damper_length, damper_rate, dt, k0, k1);
      });
  if (driving()) constrain(s, time_of_step(n + 1), false);
  if (advanced) {
    s.damper_length.swap(*advanced);
    finite_check += advanced_sum;
  }
  check_finite(s, finite_check, n);
}

void StepRules::rk4(MotionState& s, Rates& start, std::int64_t n, const Evaluate& evaluate,
                    ThreadPool* pool) {
  const double dt = scenario_->time.dt_s;
  const double t = time_of_step(n), t1 = time_of_step(n + 1);
  const Vec3* ext = external_.forces().data();
  const double* mass = masses().data();
  const PointKind* kind = kind_.data();
  const std::size_t points = s.x.size(), elements = s.damper_length.size();
  if (stage_state_.empty()) {
    stage_state_.resize(3, s);
    stage_rates_.resize(3, Rates{std::vector<Vec3>(points), std::vector<double>(elements)});
  }
  auto accel = [&](const Rates& r, std::size_t i) -> Vec3 {
    return kind[i] == PointKind::free ? Vec3((r.force[i] + ext[i]) / mass[i]) : Vec3::Zero();
  };
  evaluate(s, start);
  // Stage j + 2 starts from y + h_j k_{j+1}; k_1 are the start rates. Driven points take the
  // path at each stage's own time; the last stage, at the end of the step, the slope of the
  // segment that ends there.
  const double half = 0.5 * dt;
  const double stage_t[3] = {t + half, t + half, t1};
  const double stage_h[3] = {half, half, dt};
  for (int j = 0; j < 3; ++j) {
    MotionState& y = stage_state_[j];
    const std::vector<Vec3>& kx = j == 0 ? s.v : stage_state_[j - 1].v;
    const Rates& kr = j == 0 ? start : stage_rates_[j - 1];
    const double h = stage_h[j];
    in_chunks(pool, points, elements,
              [&](std::size_t p0, std::size_t p1, std::size_t k0, std::size_t k1) {
                for (std::size_t i = p0; i < p1; ++i) {
                  y.x[i] = s.x[i] + h * kx[i];
                  y.v[i] = s.v[i] + h * accel(kr, i);
                }
                for (std::size_t k = k0; k < k1; ++k)
                  y.damper_length[k] = s.damper_length[k] + h * kr.damper_rate[k];
                return 0.0;
              });
    constrain(y, stage_t[j], j == 2);
    evaluate(y, stage_rates_[j]);
  }
  const double sixth = dt / 6.0;
  const double finite_check = in_chunks(
      pool, points, elements, [&](std::size_t p0, std::size_t p1, std::size_t k0, std::size_t k1) {
        double sum = 0.0;
        for (std::size_t i = p0; i < p1; ++i) {
          const Vec3 dx = s.v[i] + 2.0 * stage_state_[0].v[i] + 2.0 * stage_state_[1].v[i] +
                          stage_state_[2].v[i];
          const Vec3 dv = accel(start, i) + 2.0 * accel(stage_rates_[0], i) +
                          2.0 * accel(stage_rates_[1], i) + accel(stage_rates_[2], i);
          s.x[i] += sixth * dx;
          s.v[i] += sixth * dv;
          // Infinity or NaN anywhere makes the sum non-finite; positions can overflow alone.
          sum +=
              ((s.v[i].x() + s.v[i].y()) + s.v[i].z()) + ((s.x[i].x() + s.x[i].y()) + s.x[i].z());
        }
        double sums[4] = {0.0, 0.0, 0.0, 0.0};  // as in advance_damper_lengths
        for (std::size_t k = k0; k < k1; ++k) {
          const double dd = start.damper_rate[k] + 2.0 * stage_rates_[0].damper_rate[k] +
                            2.0 * stage_rates_[1].damper_rate[k] + stage_rates_[2].damper_rate[k];
          s.damper_length[k] += sixth * dd;
          sums[k % 4] += s.damper_length[k];
        }
        return sum + ((sums[0] + sums[1]) + (sums[2] + sums[3]));
      });
  constrain(s, t1, false);
  check_finite(s, finite_check, n);
}

double StepRules::reaction_N(const Rates& rates) const {
  if (!driving()) return 0.0;
  return indenter_reaction(*scenario_->indenter, rates.force);
}

double StepRules::displacement_m(const MotionState& state) const {
  if (!scenario_->indenter) return 0.0;
  return indenter_displacement(*scenario_->indenter, state.x, scenario_->object.position);
}

}  // namespace rheosim
