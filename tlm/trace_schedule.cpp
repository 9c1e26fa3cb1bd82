#include "tlm/trace_schedule.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <fnmatch.h>

#include <sysc/tracing/sc_tracing_ids.h>

#include "tlm/log.hpp"

namespace rheosim::tlmlib {

namespace {

constexpr const char* kMsgType = "rheosim/trace";

}  // namespace

TraceSchedule::TraceSchedule(const sc_core::sc_module_name& name, const std::string& path,
                             sc_core::sc_time until, sc_core::sc_time from)
    : sc_module(name),
      path_(path),
      partial_(path + ".partial-" + std::to_string(::getpid())),
      until_(until),
      from_(from) {
  // SystemC opens the file only when the simulation starts, and stops it with an error then;
  // a file that cannot be written is refused here, before anything runs.
  const std::string written = partial_ + ".vcd";
  if (std::FILE* probe = std::fopen(written.c_str(), "w")) {
    std::fclose(probe);
  } else {
    throw std::runtime_error(path + ": cannot write the trace: " + std::strerror(errno));
  }
  file_ = sc_core::sc_create_vcd_trace_file(partial_.c_str());
  // Picoseconds, as the analytic model's trace; setting them is not news worth a line.
  sc_core::sc_report_handler::set_actions(sc_core::SC_ID_TRACING_TIMESCALE_UNIT_,
                                          sc_core::SC_DO_NOTHING);
  file_->set_time_unit(1, sc_core::SC_PS);
  SC_HAS_PROCESS(TraceSchedule);
  SC_METHOD(apply_method);
  sensitive << wake_;
  dont_initialize();
  SC_METHOD(window_method);
  sensitive << window_;
}

void TraceSchedule::gate(bool& flag) {
  gated_.push_back(&flag);
}

// At the start of the simulation, at `from` and at `until`: the gated models trace while the
// window is open.
void TraceSchedule::window_method() {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  const bool open = file_ && now >= from_ && now < until_;
  for (bool* flag : gated_)
    *flag = open;
  if (file_ && (now == from_ || now >= until_))
    log(*this, sc_core::SC_MEDIUM, [&] {
      return std::string(open ? "the trace window opens" : "the trace window closes") + " (" +
             from_.to_string() + " to " + until_.to_string() + ")";
    });
  if (now < from_) {
    window_.notify(from_ - now);
  } else if (now < until_) {
    window_.notify(until_ - now);
  } else {
    end_if_past_window();
  }
}

// A schedule destroyed without close() belongs to a run that failed or was refused: its partial
// file is discarded, so it never replaces the file the user named.
TraceSchedule::~TraceSchedule() {
  if (file_) sc_core::sc_close_vcd_trace_file(file_);
  if (!partial_.empty()) std::remove((partial_ + ".vcd").c_str());
}

bool TraceSchedule::kept(const std::string& name) {
  declared_.push_back(name);
  if (patterns_.empty()) return true;
  for (const std::string& p : patterns_)
    if (::fnmatch(p.c_str(), name.c_str(), 0) == 0) return true;
  return false;
}

void TraceSchedule::trace(const TraceSignal& signal, const std::string& name, unsigned width) {
  if (file_ && kept(name)) sc_core::sc_trace(file_, signal.read(), name, static_cast<int>(width));
}

void TraceSchedule::trace(const sc_core::sc_signal_in_if<bool>& signal, const std::string& name) {
  if (file_ && kept(name)) sc_core::sc_trace(file_, signal, name);
}

void TraceSchedule::set(TraceSignal& signal, const sc_core::sc_time& at, std::uint64_t value) {
  schedule(signal, at, static_cast<std::int64_t>(value), false);
}

void TraceSchedule::add(TraceSignal& signal, const sc_core::sc_time& at, std::int64_t delta) {
  schedule(signal, at, delta, true);
}

void TraceSchedule::schedule(TraceSignal& signal, const sc_core::sc_time& at, std::int64_t value,
                             bool relative) {
  end_if_past_window();
  if (!file_ || at >= until_) return;
  if (at < from_) {
    // A change before the window: it still sets the signal's level for later changes.
    if (relative)
      signal.level_ += value;
    else
      signal.level_ = value;
    return;
  }
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (at < now) {
    SC_REPORT_ERROR(kMsgType, (std::string(signal.name()) + ": a change announced for " +
                               at.to_string() + ", in the past at " + now.to_string())
                                  .c_str());
    return;
  }
  changes_.push({at, order_++, &signal, value, relative});
  wake_.notify(at - now);  // an sc_event keeps the earliest pending notification
}

void TraceSchedule::end_if_past_window() {
  // The file is complete, and closing it stops SystemC sampling it at every time step.
  if (file_ && sc_core::sc_time_stamp() >= until_) {
    sc_core::sc_close_vcd_trace_file(file_);
    file_ = nullptr;
  }
}

void TraceSchedule::apply_method() {
  if (!file_) return;
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  while (!changes_.empty() && changes_.top().at <= now) {
    const Change c = changes_.top();
    changes_.pop();
    TraceSignal& s = *c.signal;
    s.level_ = c.relative ? s.level_ + c.value : c.value;
    // Several changes in one cycle: the last write is the signal's value.
    s.write(
        static_cast<sc_dt::uint64>(s.shows_ == TraceSignal::Shows::any ? s.level_ > 0 : s.level_));
  }
  if (!changes_.empty()) wake_.notify(changes_.top().at - now);
}

void TraceSchedule::close() {
  if (file_) {
    sc_core::sc_close_vcd_trace_file(file_);
    file_ = nullptr;
  }
  if (partial_.empty()) return;
  const std::string written = partial_ + ".vcd";
  partial_.clear();
  if (std::rename(written.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    std::remove(written.c_str());
    throw std::runtime_error(path_ + ": cannot write the trace: " + std::strerror(error));
  }
}

}  // namespace rheosim::tlmlib
