#include "platform/explore/process_pool.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace rheosim::explore {

namespace {

pid_t spawn(const std::vector<std::string>& args, const std::string& log,
            const std::string& cwd = "") {
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(127);  // the parent died before prctl
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
    const char* why = std::strerror(errno);
    (void)!write(STDERR_FILENO, "cannot enter the directory: ", 28);
    (void)!write(STDERR_FILENO, why, std::strlen(why));
    _exit(127);
  }
  if (std::strchr(argv[0], '/'))
    execv(argv[0], argv.data());
  else
    execvp(argv[0], argv.data());
  // Say why (e.g. "Argument list too long" for a huge setting), never a bare "cannot start".
  const char* why = std::strerror(errno);
  (void)!write(STDERR_FILENO, "cannot start ", 13);
  (void)!write(STDERR_FILENO, argv[0], std::strlen(argv[0]));
  (void)!write(STDERR_FILENO, ": ", 2);
  (void)!write(STDERR_FILENO, why, std::strlen(why));
  (void)!write(STDERR_FILENO, "\n", 1);
  _exit(127);
}

}  // namespace

void ProcessPool::submit(std::vector<std::string> args, std::string log, Done done,
                         std::function<void()> start) {
  queue_.push_back({std::move(args), std::move(log), std::move(done), std::move(start), {}});
}

void ProcessPool::run() {
  std::size_t next = 0;
  while (next < queue_.size() || !running_.empty()) {
    while (next < queue_.size() && static_cast<int>(running_.size()) < jobs_) {
      Job job = std::move(queue_[next++]);
      if (job.start) job.start();
      job.started = std::chrono::steady_clock::now();
      const pid_t pid = spawn(job.args, job.log);
      if (pid < 0) throw std::runtime_error("cannot fork a process for " + job.args.front());
      running_.emplace(pid, std::move(job));
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    auto it = running_.find(pid);
    if (it == running_.end()) continue;
    Job job = std::move(it->second);
    running_.erase(it);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - job.started).count();
    job.done(WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), seconds);
  }
  queue_.clear();
}

int run_process(const std::vector<std::string>& args, const std::string& cwd,
                const std::string& log) {
  const pid_t pid = spawn(args, log, cwd);
  if (pid < 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string log_tail(const std::string& log, int count) {
  // Only the end is read: a run that printed gigabytes still gives a message in moments.
  std::ifstream in(log, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size > 65536) {
    in.seekg(size - 65536);
    in.ignore(65536, '\n');  // from the first whole line
  } else {
    in.seekg(0);
  }
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  std::string tail;
  const std::size_t from =
      lines.size() > static_cast<std::size_t>(count) ? lines.size() - count : 0;
  for (std::size_t i = from; i < lines.size(); ++i)
    tail += (tail.empty() ? "" : " | ") + lines[i];
  return tail;
}

}  // namespace rheosim::explore
