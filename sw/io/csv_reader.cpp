#include "sw/io/csv_reader.hpp"

#include <stdexcept>

#include "sw/io/input_file.hpp"

namespace rheosim {

std::vector<CsvRecord> parse_csv(const std::string& text) {
  std::vector<CsvRecord> records;
  CsvRecord record{1, {std::string()}};
  std::size_t line = 1;
  bool quoted = false, any = false;
  auto end_record = [&] {
    if (any) records.push_back(std::move(record));
    record = CsvRecord{line, {std::string()}};
    any = false;
  };
  // A UTF-8 byte-order mark, which spreadsheets write first, is not part of the first cell.
  const std::size_t first = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  for (std::size_t i = first; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      any = true;
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
        record.cells.back() += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        record.cells.back() += c;
      if (c == '\n') ++line;
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      record.cells.emplace_back();
      any = true;
    } else if (c == '\n') {
      ++line;
      end_record();
    } else if (c != '\r') {
      record.cells.back() += c;
      any = true;
    }
  }
  end_record();
  return records;
}

std::string read_text_file(const std::string& path, std::uint64_t max_bytes) {
  try {
    return read_input_file(path, max_bytes);
  } catch (const InputFileError& e) {
    throw std::runtime_error(path + ": cannot be read: " + e.reason());
  }
}

}  // namespace rheosim
