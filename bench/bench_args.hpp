#pragma once

// The benches' command-line numbers, read strictly: a bench that took "x" repeats as 1 would
// print figures for a run nobody asked for.

#include <cstdlib>
#include <optional>

namespace rheosim::bench {

// `text` as a whole number in [low, high]; nothing if it is anything else.
inline std::optional<long> whole_number(const char* text, long low, long high) {
  char* end = nullptr;
  const long n = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || n < low || n > high) return std::nullopt;
  return n;
}

// `text` as a number above 0; nothing if it is anything else.
inline std::optional<double> positive_number(const char* text) {
  char* end = nullptr;
  const double d = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(d > 0.0)) return std::nullopt;
  return d;
}

}  // namespace rheosim::bench
