#pragma once

#include <charconv>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "sw/io/output_file.hpp"

namespace rheosim {

class ThreadPool;

// Appends the shortest decimal text that reads back to exactly `v`.
inline void append_double(std::string& out, double v) {
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, result.ptr);
}

// Appends the decimal text of `n` (no temporary string, unlike std::to_string).
inline void append_index(std::string& out, std::size_t n) {
  char buf[24];
  const auto result = std::to_chars(buf, buf + sizeof buf, n);
  out.append(buf, result.ptr);
}

// Writes rows [0, rows) to `file` in pieces of rows_per_piece rows, each formatted by
// format(begin, end, text), which appends rows [begin, end) to text. With a pool, its threads
// format a round of pieces at once, one each, and the round is written in order: the bytes are
// the same for any number of threads, and formatting (not the write) is what takes the time.
void write_rows(AtomicFileWriter& file, std::size_t rows, ThreadPool* pool,
                const std::function<void(std::size_t, std::size_t, std::string&)>& format,
                std::size_t rows_per_piece = 8192);

// One CSV field: as it is when it holds no comma, quote, newline or carriage return; else
// double-quoted with quotes doubled (RFC 4180). Every CSV file the program writes goes
// through this.
std::string csv_field(const std::string& text);

// A CSV file written row by row through an AtomicFileWriter (so by the output rule), in pieces
// of about 64 KB; commit() gives it its name. A write that fails removes the temporary file and
// throws, naming PATH; a stream destroyed without a failure commits the complete rows it has (a
// run that stopped early keeps its samples).
class CsvStream {
 public:
  CsvStream(const std::string& path, const std::string& header);
  // The same written in an OutputSet's staging folder under its own name, where it can be
  // followed as it grows (AtomicFileWriter::InStagingFolder); flushed at least every
  // `flush_every_s` seconds of wall time (and by flush()).
  CsvStream(const std::string& path, const std::string& header, AtomicFileWriter::InStagingFolder,
            double flush_every_s = 1.0);
  ~CsvStream();
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;

  void row(std::initializer_list<double> values);
  void flush();
  void commit();

 private:
  std::string path_;
  std::unique_ptr<AtomicFileWriter> file_;  // null once committed or failed
  bool failed_ = false;
  std::string buffer_;
  double flush_every_s_ = 0;  // 0: when the buffer is full
  std::chrono::steady_clock::time_point last_flush_ = std::chrono::steady_clock::now();
};

}  // namespace rheosim
