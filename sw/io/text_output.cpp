#include "sw/io/text_output.hpp"

#include "sw/util/thread_pool.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

namespace rheosim {

namespace {

std::runtime_error write_error(const std::string& path, int error) {
  return std::runtime_error("cannot write '" + path + "': " + std::strerror(error));
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  // A name of this process and call: two writers of one file never share a temporary file.
  static std::atomic<unsigned> serial{0};
  tmp_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(serial++);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw write_error(path_, errno);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(tmp_.c_str());
}

void AtomicFileWriter::fail(int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  throw write_error(path_, error);
}

void AtomicFileWriter::write(std::string_view piece) {
  for (std::size_t done = 0; done < piece.size();) {
    const ssize_t n = ::write(fd_, piece.data() + done, piece.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(n < 0 ? errno : ENOSPC);
    done += static_cast<std::size_t>(n);
  }
}

void AtomicFileWriter::commit() {
  const int closed = ::close(fd_);  // NFS and quotas report late
  fd_ = -1;
  if (closed != 0) fail(errno);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail(errno);
}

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

void write_file_atomically(const std::string& path, const std::string& content) {
  AtomicFileWriter file(path);
  file.write(content);
  file.commit();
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
    : path_(path), partial_(path + ".partial") {
  file_ = std::fopen(partial_.c_str(), "w");
  if (!file_) throw write_error(path_, errno);
  buffer_ = header + "\n";
  flush();
}

CsvStream::~CsvStream() {
  if (!file_) return;
  try {
    commit();
  } catch (...) {
    // A destructor must not throw; commit() removed the partial file.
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
  if (buffer_.size() > (1u << 16)) flush();
}

void CsvStream::fail(int error) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  ::unlink(partial_.c_str());
  throw write_error(path_, error);
}

void CsvStream::flush() {
  if (!file_) throw std::runtime_error("cannot write '" + path_ + "': an earlier write failed");
  if (buffer_.empty()) return;
  errno = 0;
  const std::size_t written = std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  const bool short_write = written != buffer_.size();
  buffer_.clear();
  if (short_write || std::fflush(file_) != 0) fail(errno ? errno : ENOSPC);
}

void CsvStream::commit() {
  if (!file_) return;
  flush();
  errno = 0;
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) {
    const int error = errno ? errno : EIO;
    ::unlink(partial_.c_str());
    throw write_error(path_, error);
  }
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    ::unlink(partial_.c_str());
    throw write_error(path_, error);
  }
}

}  // namespace rheosim
