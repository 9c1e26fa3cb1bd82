#pragma once

// Runs a program in a test, without a shell, and captures what it prints and its exit status.
// Arguments go to the program as they are: a path with a space or a quote in it stays one
// argument. A test that needs a shell runs {"/bin/sh", "-c", script, "sh", args...} with a
// fixed script that reads its data from "$1", "$2", ...

#include <array>
#include <cerrno>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace rheosim::testing {

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // standard output and standard error, interleaved
};

// The arguments joined by spaces, for a test's failure messages only: never run as a command.
inline std::string command_text(const std::vector<std::string>& args) {
  std::string text;
  for (const std::string& a : args)
    text += (text.empty() ? "" : " ") + a;
  return text;
}

// Runs argv without a shell, with standard output and error captured, and optionally in a
// directory of its own. args[0] is a path, or, without a '/', a name looked up on PATH (as for
// "timeout" or "sed"). A child killed by a signal reports 128 + the signal, as a shell would.
inline CommandResult run_argv(const std::vector<std::string>& args, const std::string& cwd = "") {
  CommandResult result;
  int fds[2];
  if (pipe(fds) != 0) return result;
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return result;
  }
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(126);
    if (args.empty()) _exit(127);
    if (args[0].find('/') == std::string::npos)
      execvp(argv[0], argv.data());
    else
      execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  std::array<char, 4096> buffer{};
  ssize_t n = 0;
  while ((n = read(fds[0], buffer.data(), buffer.size())) != 0) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    result.output.append(buffer.data(), static_cast<std::size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

// The same, in the current directory.
inline CommandResult run_program(const std::vector<std::string>& argv) {
  return run_argv(argv);
}

}  // namespace rheosim::testing
