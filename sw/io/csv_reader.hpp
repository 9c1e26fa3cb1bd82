#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sw/io/input_file.hpp"

namespace rheosim {

// One record of a CSV text: its cells (quotes removed) and the 1-based line of the file it
// starts on, so that a reader can name the line of a bad value.
struct CsvRecord {
  std::size_t line = 0;
  std::vector<std::string> cells;
};

// Splits CSV text into records (RFC 4180, as csv_field writes it: a quoted field may hold
// commas, quotes and newlines; "\r\n" line ends are accepted). Blank lines give no record; a
// UTF-8 byte-order mark at the start is skipped.
std::vector<CsvRecord> parse_csv(const std::string& text);

// The whole of a regular file of at most `max_bytes` as text (read_input_file); throws
// std::runtime_error "PATH: cannot be read: why" otherwise.
std::string read_text_file(const std::string& path, std::uint64_t max_bytes = kMaxDataFileBytes);

}  // namespace rheosim
