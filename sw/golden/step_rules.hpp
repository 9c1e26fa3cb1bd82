#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sw/golden/external_forces.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim {

class ThreadPool;

// A run that cannot go on: an element collapsed or the state stopped being finite. The
// message names the element or point, the step and the time.
struct SimulationError : std::runtime_error {
  SimulationError(const std::string& message, std::int64_t step_, double t_s_)
      : std::runtime_error(message), step(step_), t_s(t_s_) {}
  std::int64_t step;
  double t_s;
};

enum class PointKind : std::uint8_t { free, fixed, driven };

// The state the integrators advance (model.md, "Time integration"): positions [m],
// velocities [m/s] and each element's damper length D [m]. The Voigt fraction a = 1 - D / l
// is derived where it is shown.
struct MotionState {
  std::vector<Vec3> x, v;
  std::vector<double> damper_length;
};

// What a force pass produces from a state: internal force per point [N] and dD/dt per
// element [m/s].
struct Rates {
  std::vector<Vec3> force;
  std::vector<double> damper_rate;
};

// a = 1 - D / l for every element, from positions and damper lengths (outputs and reports).
template <class Record>
std::vector<double> voigt_fractions(const std::vector<Record>& elements, const std::vector<Vec3>& x,
                                    const std::vector<double>& damper_length) {
  std::vector<double> a(elements.size());
  for (std::size_t k = 0; k < elements.size(); ++k)
    a[k] = 1.0 - damper_length[k] / (x[elements[k].end] - x[elements[k].start]).norm();
  return a;
}

// Where driven points are at the end of a step and how fast they move then (the path's slope
// from that instant on, which the next step starts with).
struct DrivenMotion {
  double displacement_end_m = 0.0;
  double speed_m_per_s = 0.0;
};

// The scenario's rules for advancing one time step, whoever computes the rates: the golden
// model's own force pass, or the accelerator when the host integrates. Sharing this code is
// what makes the two bit-identical.
//
// Step n starts at t = n dt. begin_step(n) releases the indenter when due and brings the
// external forces up to date; the caller then evaluates the rates at the start-of-step state
// and hands them to semi_implicit_euler() (or lets rk4() evaluate its stages). Loads and the
// release switch on step indices (Load, Indenter). A driven point's state at t is the path's
// position and slope at t, in the initial state, after every step and in every RK4 stage.
class StepRules {
 public:
  explicit StepRules(const Scenario& scenario);

  MotionState initial_state() const;
  const Scenario& scenario() const { return *scenario_; }

  // True when the external forces changed.
  bool begin_step(std::int64_t n);
  double time_of_step(std::int64_t n) const { return scenario_->time.time_of_step(n); }

  const std::vector<Vec3>& external_forces() const { return external_.forces(); }
  const std::vector<PointKind>& kinds() const { return kind_; }
  const std::vector<double>& masses() const { return scenario_->object.mass_kg; }
  bool driving() const { return scenario_->indenter.has_value() && !released_; }
  // True when steps n and m see the same active loads and the same driven points, so that a
  // device can run from one to the other without new inputs.
  bool same_conditions(std::int64_t n, std::int64_t m) const;
  DrivenMotion driven_motion(std::int64_t n) const;

  // v += dt (F / m), x += dt v for free points; prescribed motion for the others;
  // D += dt Ddot. Throws SimulationError if the result is not finite. (Whether D stays in
  // (0, l) is checked by the force pass that next sees the state, which knows l.)
  // With a pool, points and elements are split over its threads: every point and element is
  // updated on its own, so the result is the same bits for any number of threads.
  // `advanced`: the new damper lengths, already computed by the caller (the force engine's
  // fused update, the same operation), swapped into the state instead of computing them here;
  // `advanced_sum` their sum, which must be non-finite when one of them is.
  void semi_implicit_euler(MotionState& state, const Rates& rates, std::int64_t n,
                           ThreadPool* pool = nullptr, std::vector<double>* advanced = nullptr,
                           double advanced_sum = 0.0) const;

  // Classical RK4. `evaluate(state, rates)` computes the rates of a stage state; `start` gets
  // the rates at the start of the step (the ones probes report). A pool splits the stage and
  // final updates as in semi_implicit_euler, with the same bits.
  using Evaluate = std::function<void(const MotionState&, Rates&)>;
  void rk4(MotionState& state, Rates& start, std::int64_t n, const Evaluate& evaluate,
           ThreadPool* pool = nullptr);

  // For rules run on a scenario whose points and elements were renumbered (the golden model
  // runs in its force engine's order): caller's point id -> index here, and caller's element
  // index -> index here, so that messages name points and elements as the caller knows them.
  void set_caller_numbering(std::vector<std::uint32_t> point_rank,
                            std::vector<std::uint32_t> element_rank) {
    point_rank_ = std::move(point_rank), element_rank_ = std::move(element_rank);
  }

  // Indenter probe: reaction from start-of-step internal forces (0 once released), and the
  // mean displacement along the press direction.
  double reaction_N(const Rates& rates) const;
  double displacement_m(const MotionState& state) const;

 private:
  // Fixed points at rest where they started; driven points on the path at t_s with its slope
  // (`from_left`: the slope of the segment ending at t_s, see Indenter::speed_at).
  void constrain(MotionState& state, double t_s, bool from_left) const;
  void check_finite(const MotionState& state, double finite_check, std::int64_t n) const;

  const Scenario* scenario_;
  std::vector<PointKind> kind_;
  ExternalForces external_;
  bool released_ = false;
  std::vector<std::uint32_t> point_rank_, element_rank_;  // empty: the caller's numbering
  std::vector<MotionState> stage_state_;                  // RK4 scratch, allocated on first use
  std::vector<Rates> stage_rates_;
};

}  // namespace rheosim
