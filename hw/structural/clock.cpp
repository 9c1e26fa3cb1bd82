#include "hw/structural/clock.hpp"

#include <cmath>

namespace rheosim::hw::structural {

AcceleratorClock::AcceleratorClock(const sc_core::sc_module_name& name, double clock_hz)
    : sc_module(name), period_(sc_core::sc_time(1.0 / clock_hz, sc_core::SC_SEC)) {
  SC_HAS_PROCESS(AcceleratorClock);
  SC_METHOD(tick_method);
  sensitive << step_;
  dont_initialize();
}

void AcceleratorClock::start() {
  origin_ = sc_core::sc_time_stamp();
  running_ = true;
  // A pass may start in the cycle the previous one ended in: what is left of that cycle's
  // phases is dropped (every block is idle by then), and cycle 0 starts a delta later.
  next_phase_ = 0;
  cycle_ = 0;
  first_edge_ = true;
  for (std::vector<PhaseProcess*>& due : calendar_)
    due.clear();
  step_.cancel();
  step_.notify(sc_core::SC_ZERO_TIME);
}

std::int64_t AcceleratorClock::first_cycle_at_or_after(const sc_core::sc_time& t) const {
  if (t <= origin_) return 0;
  const double cycles = (t - origin_) / period_;
  auto n = static_cast<std::int64_t>(std::floor(cycles));
  if (time_of(n) < t) ++n;
  return n;
}

void AcceleratorClock::wake_at(std::int64_t cycle, PhaseProcess& process) {
  if (cycle <= cycle_ || cycle - cycle_ >= kCalendarCycles)
    SC_REPORT_ERROR("rheosim/structural", "AcceleratorClock::wake_at: cycle out of the calendar");
  calendar_[cycle % kCalendarCycles].push_back(&process);
}

void AcceleratorClock::tick_method() {
  // Each phase is notified immediately in a delta of its own, so the processes of one phase
  // have all run before the next phase's start.
  if (next_phase_ == 0) {
    if (!first_edge_) ++cycle_;
    first_edge_ = false;
    std::vector<PhaseProcess*>& due = calendar_[cycle_ % kCalendarCycles];
    for (PhaseProcess* p : due)
      p->wake_now();
    due.clear();
  }
  phase_[next_phase_].notify();
  if (++next_phase_ < kPhases) {
    step_.notify(sc_core::SC_ZERO_TIME);
    return;
  }
  next_phase_ = 0;
  if (running_) step_.notify(period_);
}

}  // namespace rheosim::hw::structural
