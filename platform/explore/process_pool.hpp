#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <sys/types.h>

namespace rheosim::explore {

// Runs commands as child processes, at most N at once. Children die with the pool's process
// (PR_SET_PDEATHSIG), so a killed sweep leaves no half-run points behind.
class ProcessPool {
 public:
  // Called when a job ends, with the exit code (or 128 + signal) and its wall time [s].
  using Done = std::function<void(int exit_code, double seconds)>;

  explicit ProcessPool(int jobs) : jobs_(jobs < 1 ? 1 : jobs) {}

  // Queues `args` (argv, args[0] the program) with output to `log`; `start`, if given, runs
  // just before the process starts (e.g. to create the directory of its log).
  void submit(std::vector<std::string> args, std::string log, Done done,
              std::function<void()> start = {});
  // Runs until every job, including those submitted by callbacks, has ended.
  void run();
  std::size_t running() const { return running_.size(); }
  std::size_t queued() const { return queue_.size(); }

 private:
  struct Job {
    std::vector<std::string> args;
    std::string log;
    Done done;
    std::function<void()> start;
    std::chrono::steady_clock::time_point started;
  };
  int jobs_;
  std::vector<Job> queue_;
  std::map<pid_t, Job> running_;
};

// Runs `args` (argv; args[0] looked up in PATH when it has no '/') in directory `cwd` with its
// output to `log`, never through a shell, and waits for it. Returns its exit code, 128 +
// signal, or 127 when it could not be started (the reason then in the log).
int run_process(const std::vector<std::string>& args, const std::string& cwd,
                const std::string& log);

// The last lines of a log file, joined, for error messages.
std::string log_tail(const std::string& log, int lines = 3);

}  // namespace rheosim::explore
