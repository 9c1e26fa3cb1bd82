#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rheosim {

// One record of a CSV text: its cells (quotes removed) and the 1-based line of the file it
// starts on, so that a reader can name the line of a bad value.
struct CsvRecord {
  std::size_t line = 0;
  std::vector<std::string> cells;
};

// Splits CSV text into records (RFC 4180, as csv_field writes it: a quoted field may hold
// commas, quotes and newlines; "\r\n" line ends are accepted). Blank lines give no record.
std::vector<CsvRecord> parse_csv(const std::string& text);

// The whole of a file as text; throws std::runtime_error naming `path` when it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace rheosim
