#include "sw/util/progress.hpp"

#include <algorithm>
#include <cstdio>

#include <unistd.h>

namespace rheosim {

ProgressMeter::ProgressMeter(std::string label, std::int64_t total, double dt_s, Mode mode,
                             double interval_s)
    : label_(std::move(label)),
      total_(total),
      dt_s_(dt_s),
      mode_(total > 0 && interval_s > 0 ? mode : Mode::off),
      interval_s_(interval_s),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressMeter::~ProgressMeter() {
  if (drawn_ && mode_ == Mode::terminal) std::fputc('\n', stderr);
}

bool ProgressMeter::stderr_is_terminal() {
  return isatty(STDERR_FILENO) == 1;
}

ProgressMeter::Mode ProgressMeter::mode_for(bool quiet, double interval_s) {
  if (quiet || !(interval_s > 0)) return Mode::off;
  return stderr_is_terminal() ? Mode::terminal : Mode::lines;
}

std::string ProgressMeter::time_left_text(double seconds) {
  // A first estimate can be wild (or not a number): it is shown clamped, never as garbage.
  const double clamped = seconds > 0 ? std::min(seconds, 1e7) : 0.0;
  const long long whole = static_cast<long long>(clamped + 0.5);
  char text[48];
  if (whole <= 99)
    std::snprintf(text, sizeof text, "%lld s", whole);
  else
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", whole / 3600, whole / 60 % 60,
                  whole % 60);
  return text;
}

void ProgressMeter::finish(std::int64_t done) {
  if (mode_ == Mode::terminal) redraw(done, true);
}

void ProgressMeter::redraw(std::int64_t done, bool final) {
  const auto now = std::chrono::steady_clock::now();
  const auto every = mode_ == Mode::terminal ? std::chrono::duration<double>(0.2)
                                             : std::chrono::duration<double>(interval_s_);
  if (!final && now - last_draw_ < every) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = static_cast<double>(done) / static_cast<double>(total_);
  const double left = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  const double simulated = static_cast<double>(done) * dt_s_;
  if (mode_ == Mode::lines) {
    std::fprintf(stderr,
                 "%s: step %lld of %lld (%.1f %%), %.6g s simulated, %.1f s elapsed, about %s "
                 "left\n",
                 label_.c_str(), static_cast<long long>(done), static_cast<long long>(total_),
                 100.0 * fraction, simulated, elapsed, time_left_text(left).c_str());
    std::fflush(stderr);
    return;
  }
  const int width = 30;
  const int filled = static_cast<int>(fraction * width);
  char bar[width + 1];
  for (int i = 0; i < width; ++i)
    bar[i] = i < filled ? '#' : '.';
  bar[width] = '\0';
  std::fprintf(stderr,
               "\r%s [%s] %5.1f%%  step %lld/%lld  %.6g s simulated  %.1f s elapsed, %s left  ",
               label_.c_str(), bar, 100.0 * fraction, static_cast<long long>(done),
               static_cast<long long>(total_), simulated, elapsed, time_left_text(left).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace rheosim
