#pragma once

#include <cstdint>
#include <vector>

#include "sw/golden/element_table.hpp"
#include "sw/golden/step_rules.hpp"
#include "sw/model/force_engine.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim {

struct GoldenModelOptions {
  unsigned threads = 1;    // force-pass threads; the results are the same bits for any number
  bool allow_simd = true;  // AVX2 where the CPU has it; the same bits either way
};

// The reference simulator: double precision, the oracle for everything else. One step as
// model.md and the scenario semantics define it (see StepRules); the rates come from this
// class's own force pass (ForceEngine: the documented summation order, bit for bit, on any
// number of threads), which also stops a run whose element collapses.
class GoldenModel {
 public:
  explicit GoldenModel(const Scenario& scenario, const GoldenModelOptions& options = {});

  void step();

  std::int64_t step_index() const { return step_; }  // steps done
  double time_s() const { return rules_.time_of_step(step_); }

  // Everything below is in the caller's numbering (the scenario's points and table order),
  // translated from the engine's when first asked for after a step.
  const MotionState& state() const;
  const std::vector<Vec3>& positions() const { return state().x; }
  const std::vector<Vec3>& velocities() const { return state().v; }
  const std::vector<double>& damper_lengths() const { return state().damper_length; }
  // a = 1 - D / l, derived from the state.
  std::vector<double> voigt_fractions() const {
    return rheosim::voigt_fractions(elements_.elements, positions(), damper_lengths());
  }
  const std::vector<Vec3>& initial_positions() const { return scenario_->object.position; }
  const std::vector<PointKind>& point_kinds() const;
  const ElementTable& element_table() const { return elements_; }
  const std::vector<double>& masses() const { return scenario_->object.mass_kg; }

  // The rates of the last evaluation: the start of the last step, or evaluate_rates(). A step
  // of semi-implicit Euler forms D + dt Ddot in its force pass and does not keep Ddot: after
  // one, damper_rate is empty (evaluate_rates() gives it).
  const Rates& rates() const;
  const std::vector<Vec3>& internal_forces() const { return rates().force; }
  const std::vector<double>& damper_rates() const { return rates().damper_rate; }
  const std::vector<Vec3>& external_forces() const;

  // Evaluates forces and damper rates at the current state without stepping (e.g. for a final
  // probe); like every force pass, it stops a run whose state has left the model's domain.
  void evaluate_rates();

  bool has_indenter() const { return rules_.scenario().indenter.has_value(); }
  double indenter_displacement_m() const { return rules_.displacement_m(state_); }
  double indenter_reaction_N() const { return rules_.reaction_N(rates_); }  // of rates()

  // The state and rates in the engine's numbering, for a comparison every step that would
  // otherwise translate them every step: point r is the caller's engine_order().point[r]
  // (the identity where points_in_caller_order()), and the caller's element k is at
  // element_rank()[k].
  const MotionState& engine_state() const { return state_; }
  const Rates& engine_rates() const { return rates_; }  // damper_rate as in rates()
  const EngineOrder& engine_order() const { return order_; }
  const std::vector<std::uint32_t>& element_rank() const { return element_rank_; }
  bool points_in_caller_order() const { return points_in_caller_order_; }

  std::int64_t element_evaluations() const { return evaluations_; }
  const ForceEngine& engine() const { return engine_; }

 private:
  // Where `advance` is given, the pass forms D + dt Ddot and keeps no Ddot.
  void evaluate(const MotionState& state, Rates& rates,
                ForceEngine::DamperAdvance* advance = nullptr);
  // A state of the engine's numbering in the caller's.
  void to_caller(const MotionState& state, MotionState& caller) const;

  // The state, the step rules and the engine all work in the engine's numbering
  // (choose_engine_order): the scenario is permuted once here, so that no force pass copies
  // positions in and forces out, and every per-element array is read in visit order. Each
  // point's forces are still summed in ascending caller's element index, so the bits are
  // those of the caller's numbering.
  const Scenario* scenario_;  // the caller's
  ElementTable elements_;     // in the caller's order
  EngineOrder order_;         // engine's index -> caller's, for points and elements
  std::vector<std::uint32_t> point_rank_, element_rank_;  // caller's -> engine's
  bool points_in_caller_order_ = true;
  Scenario internal_;
  StepRules rules_;
  ForceEngine engine_;
  double min_allowed_length_ = 0.0;
  MotionState state_;
  Rates rates_;
  bool damper_rates_kept_ = true;           // whether rates_.damper_rate is the last evaluation's
  std::vector<double> next_damper_length_;  // the fused update's output, swapped into state_
  std::int64_t step_ = 0;
  std::int64_t evaluations_ = 0;
  // Caller's-numbering views, each valid while its stamp equals stamp_ (which every step and
  // evaluation advances).
  std::int64_t stamp_ = 0;
  mutable MotionState state_view_;
  mutable Rates rates_view_;
  mutable std::vector<PointKind> kinds_view_;
  mutable std::vector<Vec3> external_view_;
  mutable std::int64_t state_view_stamp_ = -1, rates_view_stamp_ = -1;
  mutable std::int64_t kinds_view_stamp_ = -1, external_view_stamp_ = -1;
};

// Mechanical energy: kinetic plus the springs' 1/2 k1 (l - D - L)^2 [J]. The dampers only
// take energy out, so without loads it can only fall.
double mechanical_energy(const GoldenModel& model);

// Total momentum sum m v [kg m/s].
Vec3 total_momentum(const GoldenModel& model);

}  // namespace rheosim
