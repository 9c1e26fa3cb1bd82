#pragma once

#include <exception>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

namespace rheosim::app {

// Exit codes shared by all commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // the simulation stopped (collapse, blow-up, bus error)
inline constexpr int kExitBadInput = 2;   // configuration, file or command-line error
// The accelerator's numbers left check.tolerance_m / check.force_rel_tolerance (or were not
// bit-exact where that is expected).
inline constexpr int kExitOutOfTolerance = 3;

// What a command prints for an exception it did not expect: its message, and for a failed
// allocation that memory ran out (std::bad_alloc says only "std::bad_alloc").
inline std::string error_text(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e))
    return "out of memory: an allocation failed (" + std::string(e.what()) +
           "); the run needs more memory than this process may use: make the object smaller, or "
           "give the process more memory (its ulimit -v or container limit)";
  return e.what();
}

// Each command registers itself on the application and sets a callback that stores its exit
// code in `exit_code`.
void add_golden_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);
void add_sweep_command(CLI::App& app, int& exit_code);
void add_feasibility_command(CLI::App& app, int& exit_code);
void add_resources_command(CLI::App& app, int& exit_code);
void add_regress_command(CLI::App& app, int& exit_code);
void add_wordlength_command(CLI::App& app, int& exit_code);
void add_fit_command(CLI::App& app, int& exit_code);
void add_rtl_command(CLI::App& app, int& exit_code);
void add_synth_command(CLI::App& app, int& exit_code);

}  // namespace rheosim::app
