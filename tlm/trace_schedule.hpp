#pragma once

// Waveform traces of real signals (sc_trace, VCD for GTKWave) from models that know their
// changes ahead of simulated time.
//
// A loosely timed model often decides now what happens later: an element unit that takes an
// element in cycle c is busy until c + II, a bus transfer of an initiator that runs ahead of
// the kernel (temporal decoupling) occupies the bus from t0 to t1. Such a model announces the
// change instead of waking for it; a TraceSchedule writes the signal at that time from its one
// process, so SystemC's trace writer sees the signal change when it does. Nothing of this
// exists unless a trace is asked for: the models hold a null schedule and pay one comparison.

#include <cstdint>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include <systemc>

namespace rheosim::tlmlib {

// A traced signal. With `Shows::value` it holds what set() and add() make it; with
// `Shows::any` it is 1 while at least one pulse() covers the time (overlapping pulses of a
// pipeline count once).
// A block's code may run in another block's process (a bank's port is offered an update by the
// crossbar's), so a signal may have more than one writing process, never two in one delta.
class TraceSignal : public sc_core::sc_signal<sc_dt::uint64, sc_core::SC_MANY_WRITERS> {
 public:
  enum class Shows { value, any };
  explicit TraceSignal(const char* name, Shows shows = Shows::value)
      : sc_signal(name), shows_(shows) {}
  const char* kind() const override { return "TraceSignal"; }

 private:
  friend class TraceSchedule;
  Shows shows_;
  std::int64_t level_ = 0;  // the value being built, or the pulses covering the time
};

class TraceSchedule : public sc_core::sc_module {
 public:
  // The trace goes to `path` (written as the simulation runs, under a temporary name renamed
  // to `path` by close()); changes before `from` or at or after `until` are not recorded, and
  // the file is
  // closed at the first one, so the rest of the run costs nothing. Throws std::runtime_error
  // naming the file if it cannot be created.
  TraceSchedule(const sc_core::sc_module_name& name, const std::string& path,
                sc_core::sc_time until, sc_core::sc_time from = sc_core::SC_ZERO_TIME);
  ~TraceSchedule() override;
  const char* kind() const override { return "TraceSchedule"; }

  // Keeps only the signals whose dotted name matches one of `patterns` (fnmatch globs, e.g.
  // "soc.accelerator.*"); empty keeps all. Applies to the signals declared after it.
  void keep_only(std::vector<std::string> patterns) { patterns_ = std::move(patterns); }
  // The names of the signals declared, kept or not.
  const std::vector<std::string>& declared() const { return declared_; }

  // Declares a signal under its dotted hierarchical name, `width` bits wide (before the
  // simulation starts).
  void trace(const TraceSignal& signal, const std::string& name, unsigned width);
  // A signal someone else writes (an interrupt line), traced as it is.
  void trace(const sc_core::sc_signal_in_if<bool>& signal, const std::string& name);

  // Changes at time `at` (now or later; of changes for one time, the last announced is the
  // final value).
  void set(TraceSignal& signal, const sc_core::sc_time& at, std::uint64_t value);
  void add(TraceSignal& signal, const sc_core::sc_time& at, std::int64_t delta);
  void pulse(TraceSignal& signal, const sc_core::sc_time& from, const sc_core::sc_time& to) {
    add(signal, from, 1);
    add(signal, to, -1);
  }
  const sc_core::sc_time& until() const { return until_; }
  const sc_core::sc_time& from() const { return from_; }
  // A model that writes its traced signals itself, as it runs, does so while `flag` is set:
  // the schedule sets it for the window [from, until) and clears it after, so a long run pays
  // for the window only.
  void gate(bool& flag);
  // Closes the file once the window is over. A model that writes a traced signal itself (an
  // interrupt line) calls it when the signal changes, so no change after the window is kept.
  void end_if_past_window();

  // Ends the trace: closes the file and gives it its name. Throws std::runtime_error naming
  // the file if the rename fails. Called again, does nothing. A schedule destroyed before
  // close() removes its partial file and leaves `path` as it was.
  void close();

 private:
  struct Change {
    sc_core::sc_time at;
    std::uint64_t order;
    TraceSignal* signal;
    std::int64_t value;
    bool relative;
    bool operator>(const Change& o) const { return at != o.at ? at > o.at : order > o.order; }
  };
  void schedule(TraceSignal& signal, const sc_core::sc_time& at, std::int64_t value, bool relative);
  void apply_method();
  void window_method();

  bool kept(const std::string& name);

  std::vector<std::string> patterns_, declared_;
  std::string path_, partial_;  // partial_ + ".vcd" is the file SystemC writes
  sc_core::sc_time until_, from_;
  std::vector<bool*> gated_;
  sc_core::sc_event window_;
  sc_core::sc_trace_file* file_ = nullptr;
  std::priority_queue<Change, std::vector<Change>, std::greater<>> changes_;
  std::uint64_t order_ = 0;
  sc_core::sc_event wake_;
};

}  // namespace rheosim::tlmlib
