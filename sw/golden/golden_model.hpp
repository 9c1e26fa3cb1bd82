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

  const MotionState& state() const { return state_; }
  const std::vector<Vec3>& positions() const { return state_.x; }
  const std::vector<Vec3>& velocities() const { return state_.v; }
  const std::vector<double>& damper_lengths() const { return state_.damper_length; }
  // a = 1 - D / l, derived from the state.
  std::vector<double> voigt_fractions() const {
    return rheosim::voigt_fractions(elements_.elements, state_.x, state_.damper_length);
  }
  const std::vector<Vec3>& initial_positions() const { return rules_.scenario().object.position; }
  const std::vector<PointKind>& point_kinds() const { return rules_.kinds(); }
  const ElementTable& element_table() const { return elements_; }
  const std::vector<double>& masses() const { return rules_.masses(); }

  // The rates of the last evaluation: the start of the last step, or evaluate_rates().
  const Rates& rates() const { return rates_; }
  const std::vector<Vec3>& internal_forces() const { return rates_.force; }
  const std::vector<double>& damper_rates() const { return rates_.damper_rate; }
  const std::vector<Vec3>& external_forces() const { return rules_.external_forces(); }

  // Evaluates forces and damper rates at the current state without stepping (e.g. for a final
  // probe); like every force pass, it stops a run whose state has left the model's domain.
  void evaluate_rates();

  bool has_indenter() const { return rules_.scenario().indenter.has_value(); }
  double indenter_displacement_m() const { return rules_.displacement_m(state_); }
  double indenter_reaction_N() const { return rules_.reaction_N(rates_); }  // of rates()

  std::int64_t element_evaluations() const { return evaluations_; }
  const ForceEngine& engine() const { return engine_; }

 private:
  void evaluate(const MotionState& state, Rates& rates,
                ForceEngine::DamperAdvance* advance = nullptr);

  StepRules rules_;
  ElementTable elements_;
  ForceEngine engine_;
  double min_allowed_length_ = 0.0;
  MotionState state_;
  Rates rates_;
  std::vector<double> next_damper_length_;  // the fused update's output, swapped into state_
  std::int64_t step_ = 0;
  std::int64_t evaluations_ = 0;
};

// Mechanical energy: kinetic plus the springs' 1/2 k1 (l - D - L)^2 [J]. The dampers only
// take energy out, so without loads it can only fall.
double mechanical_energy(const GoldenModel& model);

// Total momentum sum m v [kg m/s].
Vec3 total_momentum(const GoldenModel& model);

}  // namespace rheosim
