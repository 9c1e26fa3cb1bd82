#include "sw/io/output_set.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include <fcntl.h>
#include <fnmatch.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sw/io/output_file.hpp"

namespace rheosim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kStagingPrefix = ".rheosim-staging-";

std::string host_name() {
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  host[sizeof host - 1] = '\0';
  std::string h = host;
  std::replace(h.begin(), h.end(), '/', '_');
  return h;
}

bool is_pattern(const std::string& member) {
  return member.find('*') != std::string::npos;
}

std::string folder_of(const std::string& member) {
  const auto slash = member.rfind('/');
  return slash == std::string::npos ? "" : member.substr(0, slash);
}

// The paths (relative to `root`) of the entries of `root` a member names: itself, when it is
// there (a dangling link too), or for a pattern every entry of its folder that matches.
std::vector<std::string> entries_of(const std::string& root, const std::string& member) {
  std::vector<std::string> found;
  if (!is_pattern(member)) {
    struct stat st {};
    if (::lstat((root + "/" + member).c_str(), &st) == 0) found.push_back(member);
    return found;
  }
  const std::string folder = folder_of(member);
  const std::string pattern = member.substr(folder.empty() ? 0 : folder.size() + 1);
  std::error_code ec;
  const fs::path where = folder.empty() ? fs::path(root) : fs::path(root) / folder;
  if (!fs::is_directory(where, ec)) return found;
  for (const auto& entry : fs::directory_iterator(where, ec)) {
    const std::string name = entry.path().filename().string();
    if (::fnmatch(pattern.c_str(), name.c_str(), FNM_PERIOD) == 0)
      found.push_back(folder.empty() ? name : folder + "/" + name);
  }
  std::sort(found.begin(), found.end());
  return found;
}

// A staging folder "PREFIX HOST-PID-N" of a process that has ended on this host.
bool abandoned(const std::string& name, const std::string& host) {
  if (name.rfind(kStagingPrefix, 0) != 0) return false;
  const std::string rest = name.substr(std::strlen(kStagingPrefix));
  const auto last = rest.rfind('-');
  if (last == std::string::npos || last == 0) return false;
  const auto before = rest.rfind('-', last - 1);
  if (before == std::string::npos) return false;
  if (rest.substr(0, before) != host) return false;
  const std::string pid_text = rest.substr(before + 1, last - before - 1);
  if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
  return pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Renames `from` over `to` (links in `to` followed, as for any output); where they are on
// different file systems (a member that is a link to elsewhere), copies instead.
void move_into_place(const std::string& from, const std::string& to) {
  const OutputTarget target = resolve_output_target(to);
  if (target.mode != OutputTarget::Mode::replace)
    throw OutputPathError(to, "it is a character device or FIFO, not replaced by a run's file");
  if (std::rename(from.c_str(), target.target.c_str()) == 0) return;
  if (errno != EXDEV) throw OutputPathError(to, std::strerror(errno));
  copy_to_output(from, to);
  ::unlink(from.c_str());
}

}  // namespace

OutputSet::OutputSet(std::string dir, std::vector<std::string> members, std::string marker)
    : dir_(std::move(dir)), marker_(std::move(marker)), members_(std::move(members)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec)
    throw std::runtime_error("cannot create output directory '" + dir_ + "': " + ec.message());
  const std::string host = host_name();
  for (const auto& entry : fs::directory_iterator(dir_, ec))
    if (abandoned(entry.path().filename().string(), host)) fs::remove_all(entry.path(), ec);
  static std::atomic<unsigned> serial{0};
  const std::string base =
      dir_ + "/" + kStagingPrefix + host + "-" + std::to_string(::getpid()) + "-";
  while (true) {
    staging_ = base + std::to_string(serial++);
    if (::mkdir(staging_.c_str(), 0755) == 0) break;
    if (errno != EEXIST)
      throw std::runtime_error("cannot write in output directory '" + dir_ +
                               "': " + std::strerror(errno));
  }
}

OutputSet::~OutputSet() {
  if (!done_) discard();
}

void OutputSet::check(const std::string& dir, const std::vector<std::string>& members) {
  for (const std::string& member : members) {
    const std::string folder = folder_of(member);
    if (!folder.empty()) {
      struct stat st {};
      const std::string path = dir + "/" + folder;
      if (::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
        throw OutputPathError(path, "it is not a folder, and the run writes its " + folder +
                                        " there: remove it or use another --out");
    }
    for (const std::string& name : entries_of(dir, member)) {
      const std::string path = dir + "/" + name;
      const OutputTarget t = resolve_output_target(path);  // refuses a directory
      if (t.mode != OutputTarget::Mode::replace)
        throw OutputPathError(path,
                              "it is a character device or FIFO; the files of a run are replaced "
                              "together, and this one would not be: remove it or use another "
                              "--out");
    }
  }
}

std::string OutputSet::path(const std::string& member) const {
  const std::string folder = folder_of(member);
  if (!folder.empty()) {
    std::error_code ec;
    fs::create_directories(staging_ + "/" + folder, ec);
  }
  return staging_ + "/" + member;
}

bool OutputSet::staged(const std::string& member) const {
  return !entries_of(staging_, member).empty();
}

std::vector<std::string> OutputSet::missing() const {
  std::vector<std::string> out;
  for (const std::string& member : members_)
    if (!is_pattern(member) && member != marker_ && !staged(member)) out.push_back(member);
  return out;
}

std::string OutputSet::in_final_terms(std::string message) const {
  for (std::size_t at = message.find(staging_); at != std::string::npos;
       at = message.find(staging_, at + dir_.size()))
    message.replace(at, staging_.size(), dir_);
  return message;
}

void OutputSet::publish() {
  // The members, the marker first: removed in this order, moved in the reverse of it.
  std::vector<std::string> order;
  if (!marker_.empty()) order.push_back(marker_);
  for (const std::string& m : members_)
    if (m != marker_) order.push_back(m);
  for (const std::string& member : order)
    for (const std::string& name : entries_of(dir_, member)) {
      const std::string path = dir_ + "/" + name;
      const OutputTarget t = resolve_output_target(path);
      if (t.mode != OutputTarget::Mode::replace)
        throw OutputPathError(path, "it is a character device or FIFO, not replaced by a run");
      if (::unlink(t.target.c_str()) != 0 && errno != ENOENT)
        throw std::runtime_error("cannot remove the earlier run's '" + path +
                                 "': " + std::strerror(errno));
    }
  std::vector<std::string> staged_files;
  for (auto m = order.rbegin(); m != order.rend(); ++m)
    for (const std::string& name : entries_of(staging_, *m))
      staged_files.push_back(name);
  for (const std::string& name : staged_files) {
    const std::string folder = folder_of(name);
    if (!folder.empty()) {
      std::error_code ec;
      fs::create_directories(dir_ + "/" + folder, ec);
      if (ec)
        throw std::runtime_error("cannot create '" + dir_ + "/" + folder + "': " + ec.message());
    }
    move_into_place(staging_ + "/" + name, dir_ + "/" + name);
  }
  // A folder of members that this run left empty (no frames this time) goes with them.
  for (const std::string& member : members_) {
    const std::string folder = folder_of(member);
    if (folder.empty()) continue;
    struct stat st {};
    const std::string path = dir_ + "/" + folder;
    if (::lstat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) ::rmdir(path.c_str());
  }
  discard();
}

void OutputSet::discard() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  done_ = true;
}

}  // namespace rheosim
