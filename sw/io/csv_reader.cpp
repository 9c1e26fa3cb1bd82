#include "sw/io/csv_reader.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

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
  for (std::size_t i = 0; i < text.size(); ++i) {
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

std::string read_text_file(const std::string& path) {
  // A directory opens as a stream on Linux and reads as empty: say what it is instead.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(path + ": cannot be read: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read: " + std::strerror(errno));
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read error");
  return buffer.str();
}

}  // namespace rheosim
