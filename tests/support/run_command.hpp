#pragma once

// Runs a program in a test, without a shell, and captures what it prints and its exit status.
// Arguments go to the program as they are: a path with a space or a quote in it stays one
// argument. A test that needs a shell runs {"/bin/sh", "-c", script, "sh", args...} with a
// fixed script that reads its data from "$1", "$2", ...

#include <array>
#include <cerrno>
#include <string>
#include <vector>

#include <fcntl.h>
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
  // Close-on-exec, as popen's pipe is: a child of another thread's run must not hold this
  // pipe's write end open (the reader would wait for that child to end too).
  if (pipe2(fds, O_CLOEXEC) != 0) return result;
  // Said by the child where it cannot start the program (as a shell would say "not found");
  // built before the fork, after which the child calls only async-signal-safe functions.
  const std::string no_directory = "run_argv: cannot enter '" + cwd + "'\n";
  const std::string no_program =
      "run_argv: cannot run '" + (args.empty() ? std::string() : args[0]) + "'\n";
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
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
      (void)!write(STDERR_FILENO, no_directory.data(), no_directory.size());
      _exit(126);
    }
    if (!args.empty()) {
      if (args[0].find('/') == std::string::npos)
        execvp(argv[0], argv.data());
      else
        execv(argv[0], argv.data());
    }
    (void)!write(STDERR_FILENO, no_program.data(), no_program.size());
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
  pid_t waited = -1;
  while ((waited = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  if (waited != pid) return result;  // exit_code -1: the outcome is unknown, not a success
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

// The same, in the current directory.
inline CommandResult run_program(const std::vector<std::string>& argv) {
  return run_argv(argv);
}

}  // namespace rheosim::testing
