#pragma once

// What tests read back from the files a run wrote: a whole text file, and CSV cells. Kept apart
// from rheosim_cli.hpp so that tests that do not run the executable can use it.

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rheosim::testing {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A CSV file's lines split at commas, the header first (no quoting: the program's CSV files
// quote nothing these tests read).
inline std::vector<std::vector<std::string>> csv_cells(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');)
      cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The same without the header.
inline std::vector<std::vector<std::string>> csv_body(const std::string& path) {
  std::vector<std::vector<std::string>> rows = csv_cells(path);
  if (!rows.empty()) rows.erase(rows.begin());
  return rows;
}

}  // namespace rheosim::testing
