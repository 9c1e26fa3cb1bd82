#include "sw/io/input_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace rheosim {

namespace {

std::string reason_of(InputFileError::Problem problem, int error, std::uint64_t size,
                      std::uint64_t max_bytes) {
  using Problem = InputFileError::Problem;
  switch (problem) {
    case Problem::cannot_open:
    case Problem::cannot_read:
      return std::strerror(error);
    case Problem::directory:
      return "it is a directory";
    case Problem::not_regular:
      return "it is not a regular file (a FIFO, device or socket)";
    case Problem::too_large:
      return "it is " + std::to_string(size) + " bytes, more than " + byte_size_text(max_bytes);
  }
  return "?";
}

}  // namespace

InputFileError::InputFileError(const std::string& file, Problem p, int err, std::uint64_t bytes,
                               std::uint64_t max)
    : std::runtime_error("'" + file + "': " + reason_of(p, err, bytes, max)),
      path(file),
      problem(p),
      error(err),
      size(bytes),
      max_bytes(max) {}

std::string InputFileError::reason() const {
  return reason_of(problem, error, size, max_bytes);
}

std::string byte_size_text(std::uint64_t bytes) {
  if (bytes >= (1ull << 30) && bytes % (1ull << 30) == 0)
    return std::to_string(bytes >> 30) + " GiB";
  if (bytes >= (1ull << 20) && bytes % (1ull << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

std::string read_input_file(const std::string& path, std::uint64_t max_bytes) {
  using Problem = InputFileError::Problem;
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the checks below refuse it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputFileError(path, Problem::cannot_open, errno, 0, max_bytes);
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputFileError(path, Problem::cannot_open, errno, 0, max_bytes);
  if (S_ISDIR(st.st_mode)) throw InputFileError(path, Problem::directory, 0, 0, max_bytes);
  if (!S_ISREG(st.st_mode)) throw InputFileError(path, Problem::not_regular, 0, 0, max_bytes);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) throw InputFileError(path, Problem::too_large, 0, size, max_bytes);
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputFileError(path, Problem::cannot_read, errno, 0, max_bytes);
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > max_bytes)
      throw InputFileError(path, Problem::too_large, 0, text.size(), max_bytes);
  }
  return text;
}

}  // namespace rheosim
