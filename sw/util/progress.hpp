#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace rheosim {

// Progress of a long run on standard error: steps done, simulated time, time elapsed and an
// estimate of the time left. On a terminal a line redrawn in place a few times a second;
// otherwise (a log file, CI) a full line every `interval_s` seconds. Cheap to call every step:
// it looks at the clock only every few dozen calls.
class ProgressMeter {
 public:
  enum class Mode { off, terminal, lines };
  // `dt_s`: the step, to show simulated time.
  ProgressMeter(std::string label, std::int64_t total, double dt_s, Mode mode,
                double interval_s = 5.0);
  ~ProgressMeter();

  void update(std::int64_t done) {
    if (mode_ != Mode::off && ++calls_ % 64 == 0) redraw(done, false);
  }
  // The last state: redrawn on a terminal (and the line ended), nothing in lines mode.
  void finish(std::int64_t done);

  // A time left as people read it: whole seconds up to 99 s ("42 s"), h:mm:ss above
  // ("0:20:34").
  static std::string time_left_text(double seconds);
  // True when standard error is a terminal.
  static bool stderr_is_terminal();
  // The mode for a command: off when quiet or interval_s is 0, else by what stderr is.
  static Mode mode_for(bool quiet, double interval_s);

 private:
  void redraw(std::int64_t done, bool final);

  std::string label_;
  std::int64_t total_;
  double dt_s_;
  Mode mode_;
  double interval_s_;
  bool drawn_ = false;
  std::uint64_t calls_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace rheosim
