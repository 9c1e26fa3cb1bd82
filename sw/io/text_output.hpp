#pragma once

#include <charconv>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>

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

// Writes `content` to `path` through a temporary file of its own (PATH.tmp.PID.N in the same
// directory) and a rename, so that a reader never sees a half-written file and an earlier
// complete one survives a failed write. Every write, the flush and the close are checked; on
// failure the temporary file is removed and std::runtime_error names `path` and the reason
// (e.g. "No space left on device").
void write_file_atomically(const std::string& path, const std::string& content);

// The same for a file written in pieces, so that a large one is never held whole in memory
// (an output of a million elements is tens of megabytes, and every page of it first touched
// costs a fault): write() appends a piece, commit() closes, checks and renames. A writer
// destroyed before commit() (a failure on the way) removes its temporary file.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view piece);
  void commit();

 private:
  [[noreturn]] void fail(int error);

  std::string path_, tmp_;
  int fd_ = -1;
};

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

// A CSV file written row by row into PATH.partial, flushed now and then and checked; commit()
// renames it to PATH. A write that fails removes the partial file and throws, naming PATH;
// a stream that is destroyed without a failure commits the complete rows it has (a run that
// stopped early keeps its samples).
class CsvStream {
 public:
  CsvStream(const std::string& path, const std::string& header);
  ~CsvStream();
  CsvStream(const CsvStream&) = delete;
  CsvStream& operator=(const CsvStream&) = delete;

  void row(std::initializer_list<double> values);
  void flush();
  void commit();

 private:
  void fail(int error);

  std::string path_, partial_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
};

}  // namespace rheosim
