#pragma once

// What a pass leaves for the controller besides its numbers: the compute side's error
// register (the first fault of each kind) and the stall counters of each step, written by the
// blocks where the fault or the refusal happens.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "hw/datapath/datapath.hpp"
#include "hw/timing/step_timing.hpp"

namespace rheosim::hw::structural {

// The first fault of each kind, lowest index first: the order in which the analytic datapath
// reports them (element circuits in table order, then the accumulator's sums by point, then
// the node updates by point, then D + dt Ddot by element), whatever order the blocks found
// them in.
// Each fault comes with the step of the RUN it belongs to (0 without streaming overlap); the
// earliest step with a fault is where a RUN stops.
class PassFaults {
 public:
  void element(const ComputeStatus& s, std::size_t step = 0) { keep(element_, s, step); }
  void sum(const ComputeStatus& s, std::size_t step = 0) { keep(sum_, s, step); }
  void point(const ComputeStatus& s, std::size_t step = 0) { keep(point_, s, step); }
  void damper(const ComputeStatus& s, std::size_t step = 0) { keep(damper_, s, step); }
  std::size_t first_step() const { return first_step_; }
  // The force pass failed: no node update follows.
  bool force_pass_failed() const { return !element_.ok() || !sum_.ok(); }
  bool any() const { return force_pass_failed() || !point_.ok() || !damper_.ok(); }
  ComputeStatus first() const {
    for (const ComputeStatus* s : {&element_, &sum_, &point_, &damper_})
      if (!s->ok()) return *s;
    return {};
  }
  void clear() {
    element_ = sum_ = point_ = damper_ = {};
    first_step_ = kNone;
  }
  static constexpr std::size_t kNone = ~std::size_t{0};

 private:
  void keep(ComputeStatus& kept, const ComputeStatus& s, std::size_t step) {
    if (s.ok()) return;
    first_step_ = std::min(first_step_, step);
    if (kept.ok() || s.index < kept.index) kept = s;
  }
  ComputeStatus element_, sum_, point_, damper_;
  std::size_t first_step_ = kNone;
};

// Stall counters per step of the pass (one step without streaming overlap).
class StepStalls {
 public:
  void reset(std::size_t steps) { by_step_.assign(steps == 0 ? 1 : steps, StallCycles{}); }
  StallCycles& operator[](std::size_t step) {
    return by_step_[step < by_step_.size() ? step : by_step_.size() - 1];
  }
  const StallCycles& at(std::size_t step) const { return by_step_.at(step); }

 private:
  std::vector<StallCycles> by_step_ = std::vector<StallCycles>(1);
};

}  // namespace rheosim::hw::structural
