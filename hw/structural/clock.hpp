#pragma once

// The accelerator clock of the structural model, and how its blocks' processes use it.
//
// A cycle has five phases, one event each, in the order of docs/microarchitecture.md ("Cycles
// and the order within a cycle"): banks, node-update unit, crossbar, element units, issue
// stage. The phases are successive delta cycles of the cycle's time, so a block's decision may
// use what the blocks of earlier phases did in the same cycle (a ready that travels backwards)
// and never depends on the order SystemC happens to run processes in. The clock ticks only while
// a pass runs: between passes nothing wakes.

#include <cstdint>
#include <vector>

#include <systemc>

namespace rheosim::hw::structural {

class PhaseProcess;

class AcceleratorClock : public sc_core::sc_module {
 public:
  enum Phase : int { banks = 0, node_update, crossbar, units, issue };
  static constexpr int kPhases = 5;

  AcceleratorClock(const sc_core::sc_module_name& name, double clock_hz);
  const char* kind() const override { return "AcceleratorClock"; }

  sc_core::sc_time period() const { return period_; }
  // Cycle 0 of a pass is now (called from a thread); the clock ticks until stop().
  void start();
  void stop() { running_ = false; }
  bool running() const { return running_; }

  // The cycle under way: whole cycles since the pass started (kept by the clock, as every
  // block reads it in every phase).
  std::int64_t cycle() const { return cycle_; }
  sc_core::sc_time time_of(std::int64_t cycle) const {
    return origin_ + static_cast<double>(cycle) * period_;
  }
  // The first cycle that starts at or after `t`.
  std::int64_t first_cycle_at_or_after(const sc_core::sc_time& t) const;
  const sc_core::sc_event& phase(Phase p) const { return phase_[p]; }
  // A process of the first phase that has work in a later cycle only (a bank's write-back A
  // cycles on) sleeps until then: the clock wakes it at the start of that cycle, at most
  // kCalendarCycles ahead.
  void wake_at(std::int64_t cycle, PhaseProcess& process);
  static constexpr std::int64_t kCalendarCycles = 2048;

 private:
  void tick_method();
  std::vector<PhaseProcess*> calendar_[kCalendarCycles];

  sc_core::sc_time period_, origin_;
  sc_core::sc_event phase_[kPhases];
  sc_core::sc_event step_;  // the next phase (a delta later) or the next cycle's first
  int next_phase_ = 0;
  bool running_ = false;
  std::int64_t cycle_ = 0;
  bool first_edge_ = true;  // the next edge is the pass's cycle 0
};

// A block's process on one phase of the clock that sleeps while the block has no work: the
// process (an SC_METHOD statically sensitive to wake_event(), not initialized) calls again()
// when it has work in the next cycle and sleep() when it has none; any other block that gives
// it work calls wake(), and it runs in its phase of the current cycle if that is still to come,
// else of the next.
class PhaseProcess {
 public:
  PhaseProcess(const AcceleratorClock& clock, AcceleratorClock::Phase phase)
      : clock_(clock), phase_(phase) {}

  // At the top of the process: true when this run is only the wake-up (it then waits for its
  // phase and must return).
  bool woken() {
    if (!woken_) return false;
    woken_ = false;
    again();
    return true;
  }
  void again() { sc_core::next_trigger(clock_.phase(phase_)); }
  void sleep() { asleep_ = true; }  // back to the static sensitivity: wake_event()
  const sc_core::sc_event& wake_event() const { return wake_; }
  void wake() {
    if (!asleep_) return;
    asleep_ = false;
    woken_ = true;
    wake_.notify();
  }
  // Runs it now, in the current delta (the clock's calendar, at the start of a cycle).
  void wake_now() {
    asleep_ = false;
    woken_ = false;
    wake_.notify();
  }
  bool asleep() const { return asleep_; }

 private:
  const AcceleratorClock& clock_;
  AcceleratorClock::Phase phase_;
  sc_core::sc_event wake_;
  bool asleep_ = true;  // processes start asleep (dont_initialize)
  bool woken_ = false;
};

}  // namespace rheosim::hw::structural
