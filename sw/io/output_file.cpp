#include "sw/io/output_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace rheosim {

namespace {

std::runtime_error write_error(const std::string& path, int error) {
  return std::runtime_error("cannot write '" + path + "': " + std::strerror(error));
}

std::string parent_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// The path a chain of symbolic links starting at `path` ends at: an existing non-link, or the
// missing name a dangling link points to.
std::string follow_links(const std::string& path) {
  std::string current = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(current.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return current;
    std::string link(4096, '\0');
    const ssize_t n = ::readlink(current.c_str(), link.data(), link.size() - 1);
    if (n < 0) throw OutputPathError(path, std::strerror(errno));
    link.resize(static_cast<std::size_t>(n));
    current = link.front() == '/' ? link : parent_of(current) + "/" + link;
  }
  throw OutputPathError(path, std::strerror(ELOOP));
}

}  // namespace

OutputPathError::OutputPathError(const std::string& p, const std::string& r)
    : std::runtime_error("'" + p + "': " + r), path(p), reason(r) {}

OutputTarget resolve_output_target(const std::string& path) {
  if (path.empty()) throw OutputPathError(path, "an empty path");
  struct stat st {};
  // What the path names, links followed by the kernel (which also follows /proc/self/fd's
  // links to pipes, which have no name to follow by hand).
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))
      return {path, OutputTarget::Mode::write_through};
    if (S_ISDIR(st.st_mode)) throw OutputPathError(path, "it is a directory; give a file name");
    if (!S_ISREG(st.st_mode))
      throw OutputPathError(path, "it is a block device or a socket, which is never written");
    return {follow_links(path), OutputTarget::Mode::replace};
  }
  if (errno != ENOENT) throw OutputPathError(path, std::strerror(errno));
  // Missing, or a link to a missing name: that name is created.
  return {follow_links(path), OutputTarget::Mode::replace};
}

void check_output_file(const std::string& path) {
  const OutputTarget t = resolve_output_target(path);
  if (t.mode == OutputTarget::Mode::write_through) {
    if (::access(path.c_str(), W_OK) != 0) throw OutputPathError(path, std::strerror(errno));
    return;
  }
  std::string probe = parent_of(t.target) + "/.rheosim-write-check-XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0)
    throw OutputPathError(path, std::string("cannot create a file there: ") + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  OutputTarget t;
  try {
    t = resolve_output_target(path_);
  } catch (const OutputPathError& e) {
    throw std::runtime_error("cannot write '" + path_ + "': " + e.reason);
  }
  if (t.mode == OutputTarget::Mode::write_through) {
    // A FIFO waits here for its reader, as any writer of one does.
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) throw write_error(path_, errno);
    return;
  }
  target_ = t.target;
  // A name of this process and call: two writers of one file never share a temporary file.
  static std::atomic<unsigned> serial{0};
  tmp_ = target_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(serial++);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw write_error(path_, errno);
}

AtomicFileWriter::AtomicFileWriter(std::string path, InStagingFolder)
    : path_(path), target_(path), tmp_(std::move(path)) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw write_error(path_, errno);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFileWriter::fail(int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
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
  if (!tmp_.empty() && tmp_ != target_ && std::rename(tmp_.c_str(), target_.c_str()) != 0)
    fail(errno);
}

void write_file_atomically(const std::string& path, const std::string& content) {
  AtomicFileWriter file(path);
  file.write(content);
  file.commit();
}

void copy_to_output(const std::string& from, const std::string& path) {
  const int fd = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot read '" + from + "': " + std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  AtomicFileWriter out(path);
  std::string buffer(1 << 20, '\0');
  while (true) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error("cannot read '" + from + "': " + std::strerror(errno));
    if (n == 0) break;
    out.write(std::string_view(buffer.data(), static_cast<std::size_t>(n)));
  }
  out.commit();
}

}  // namespace rheosim
