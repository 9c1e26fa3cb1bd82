#include "sw/fit/measured_curve.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "sw/io/csv_reader.hpp"
#include "sw/io/text_output.hpp"

namespace rheosim {

namespace {

std::string trimmed(const std::string& s) {
  const std::size_t first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

std::string shortest(double v) {
  std::string s;
  append_double(s, v);
  return s;
}

// A cell as the user wrote it, short and with control characters shown as '?'.
std::string shown(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 40))
    out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? '?' : c;
  return s.size() > 40 ? out + "..." : out;
}

}  // namespace

MeasuredCurve parse_measured_curve(const std::string& text, const std::string& source,
                                   std::size_t min_rows) {
  const std::vector<CsvRecord> records = parse_csv(text);
  auto fail = [&](const std::string& message) { throw CurveError(source + ": " + message); };
  if (records.empty())
    fail(
        "empty file: expected a header row naming the columns t_s, force_N, displacement_m, "
        "then one row per sample");
  const CsvRecord& header = records.front();
  const std::string at_header = "line " + std::to_string(header.line) + " (header): ";
  std::vector<std::string> names;
  for (const std::string& cell : header.cells)
    names.push_back(trimmed(cell));
  auto find = [&](const std::string& name) -> int {
    int found = -1;
    for (std::size_t c = 0; c < names.size(); ++c)
      if (names[c] == name) {
        if (found >= 0) fail(at_header + "column '" + name + "' appears twice");
        found = static_cast<int>(c);
      }
    return found;
  };
  MeasuredCurve curve;
  curve.source = source;
  const int t_col = find("t_s");
  int f_col = find("force_N");
  curve.force_column = "force_N";
  if (const int probe_col = find("reaction_force_N"); probe_col >= 0) {
    if (f_col >= 0) fail(at_header + "give force_N or reaction_force_N, not both");
    f_col = probe_col;
    curve.force_column = "reaction_force_N";
  }
  const int x_col = find("displacement_m");
  if (t_col < 0 || f_col < 0 || x_col < 0) {
    std::string missing, found;
    for (const auto& [col, name] :
         {std::pair{t_col, "t_s"}, std::pair{f_col, "force_N"}, std::pair{x_col, "displacement_m"}})
      if (col < 0) missing += std::string(missing.empty() ? "" : ", ") + name;
    for (const std::string& n : names)
      found += (found.empty() ? "'" : ", '") + shown(n) + "'";
    fail(at_header + "missing column(s) " + missing +
         "; a curve needs the columns t_s, force_N (or reaction_force_N) and displacement_m; "
         "found " +
         found);
  }
  const std::size_t needed_cells = static_cast<std::size_t>(std::max({t_col, f_col, x_col})) + 1;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const CsvRecord& record = records[r];
    const std::string at = "line " + std::to_string(record.line);
    if (record.cells.size() < needed_cells)
      fail(at + ": " + std::to_string(record.cells.size()) + " cell(s), but column '" +
           names[needed_cells - 1] + "' is cell " + std::to_string(needed_cells));
    auto value = [&](int col) {
      const std::string cell = trimmed(record.cells[col]);
      const std::string where = at + ", column '" + names[col] + "': ";
      const char* begin = cell.data() + (!cell.empty() && cell[0] == '+' ? 1 : 0);
      double v = 0;
      const auto result = std::from_chars(begin, cell.data() + cell.size(), v);
      if (cell.empty()) fail(where + "empty cell; a number is needed");
      if (result.ec != std::errc() || result.ptr != cell.data() + cell.size())
        fail(where + "'" + shown(cell) + "' is not a number");
      if (!std::isfinite(v)) fail(where + "'" + shown(cell) + "' is not a finite number");
      return v;
    };
    const double t = value(t_col);
    if (!curve.t_s.empty() && !(t > curve.t_s.back()))
      fail(at + ", column '" + names[t_col] + "': time " + shortest(t) + " s is not after " +
           shortest(curve.t_s.back()) + " s on line " + std::to_string(curve.line.back()) +
           "; time must increase strictly");
    curve.t_s.push_back(t);
    curve.force_N.push_back(value(f_col));
    curve.displacement_m.push_back(value(x_col));
    curve.line.push_back(record.line);
  }
  if (curve.size() < min_rows)
    fail(std::to_string(curve.size()) + " sample row(s) after the header; the fit needs at least " +
         std::to_string(min_rows));
  return curve;
}

MeasuredCurve read_measured_curve(const std::string& path, std::size_t min_rows) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const std::runtime_error& e) {
    throw CurveError(e.what());
  }
  return parse_measured_curve(text, path, min_rows);
}

}  // namespace rheosim
