#include "sw/io/text_output.hpp"

#include "sw/util/thread_pool.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace rheosim {

void write_rows(AtomicFileWriter& file, std::size_t rows, ThreadPool* pool,
                const std::function<void(std::size_t, std::size_t, std::string&)>& format,
                std::size_t rows_per_piece) {
  const std::size_t per_round = pool ? pool->threads() : 1;
  std::vector<std::string> pieces(per_round);
  for (std::size_t first = 0; first < rows; first += per_round * rows_per_piece) {
    auto piece = [&](std::size_t p) {
      const std::size_t begin = std::min(rows, first + p * rows_per_piece);
      const std::size_t end = std::min(rows, begin + rows_per_piece);
      pieces[p].clear();
      format(begin, end, pieces[p]);
    };
    if (pool)
      pool->for_each(per_round, piece);
    else
      piece(0);
    for (const std::string& text : pieces)
      file.write(text);
  }
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

CsvStream::CsvStream(const std::string& path, const std::string& header)
    : path_(path), file_(std::make_unique<AtomicFileWriter>(path)) {
  buffer_ = header + "\n";
  flush();
}

CsvStream::CsvStream(const std::string& path, const std::string& header,
                     AtomicFileWriter::InStagingFolder staged, double flush_every_s)
    : path_(path),
      file_(std::make_unique<AtomicFileWriter>(path, staged)),
      flush_every_s_(flush_every_s) {
  buffer_ = header + "\n";
  flush();
}

CsvStream::~CsvStream() {
  if (!file_) return;
  try {
    commit();
  } catch (...) {
    // A destructor must not throw; the writer removed its temporary file.
  }
}

void CsvStream::row(std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) buffer_ += ',';
    append_double(buffer_, v);
    first = false;
  }
  buffer_ += '\n';
  if (buffer_.size() > (1u << 16) ||
      (flush_every_s_ > 0 &&
       std::chrono::duration<double>(std::chrono::steady_clock::now() - last_flush_).count() >=
           flush_every_s_))
    flush();
}

void CsvStream::flush() {
  if (failed_) throw std::runtime_error("cannot write '" + path_ + "': an earlier write failed");
  if (!file_ || buffer_.empty()) return;
  try {
    file_->write(buffer_);
  } catch (...) {
    failed_ = true;
    file_.reset();
    throw;
  }
  buffer_.clear();
  last_flush_ = std::chrono::steady_clock::now();
}

void CsvStream::commit() {
  if (!file_) return;
  flush();
  std::unique_ptr<AtomicFileWriter> file = std::move(file_);
  file->commit();
}

}  // namespace rheosim
