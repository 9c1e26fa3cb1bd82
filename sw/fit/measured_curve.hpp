#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace rheosim {

// A curve that cannot be fitted as given: the message starts with the file, and names the
// line (1-based, as an editor shows it) and the column of the culprit where there is one.
struct CurveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A force/displacement/time curve from a compression tester or an indenter. Force and
// displacement are positive in the same sense (both compressive, or both tensile).
struct MeasuredCurve {
  std::string source;        // the file, for messages
  std::string force_column;  // "force_N", or "reaction_force_N" (a golden probe.csv)
  std::vector<double> t_s;   // strictly increasing
  std::vector<double> force_N;
  std::vector<double> displacement_m;
  std::vector<std::size_t> line;  // the file line of each sample

  std::size_t size() const { return t_s.size(); }
};

// Reads CSV text with a header row naming the columns t_s, force_N (or reaction_force_N) and
// displacement_m, in any order, other columns ignored. Refuses, naming line and column:
// missing or repeated columns, rows with too few cells, values that are not finite numbers,
// time that does not increase strictly, and fewer than `min_rows` samples.
MeasuredCurve parse_measured_curve(const std::string& text, const std::string& source,
                                   std::size_t min_rows);
MeasuredCurve read_measured_curve(const std::string& path, std::size_t min_rows);

}  // namespace rheosim
