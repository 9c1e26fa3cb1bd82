#pragma once

// Log lines from the models, through SystemC's report handler: each line is an SC_INFO report
// whose message type is the hierarchical name of the module that writes it and whose verbosity
// is its level, so that a handler can keep or drop it per module. install_log_handler() prints
// the kept ones on standard error with the simulated time and the module's name:
//
//   [0.000123456000 s] debug   soc.accelerator.dma: read 24000 bytes at 0x80001000 ...
//
// A line that no one wants costs one comparison with the global verbosity: its text is built
// only when it is printed.

#include <string>
#include <utility>
#include <vector>

#include <systemc>

namespace rheosim::tlmlib {

// The levels, least to most talkative. Errors and warnings are SystemC's own severities; the
// others are SC_INFO verbosities.
enum class LogLevel { error, warning, info, verbose, debug };
int verbosity_of(LogLevel level);  // SC_MEDIUM, SC_HIGH, SC_DEBUG (SC_NONE below info)
const char* to_string(LogLevel level);

// A default level and levels for modules by hierarchical name; a module's level applies to the
// modules inside it, the longest name that matches wins.
struct LogSettings {
  LogLevel level = LogLevel::warning;
  std::vector<std::pair<std::string, LogLevel>> modules;
  LogLevel level_of(const std::string& module) const;
  LogLevel most_talkative() const;
};

// Reads "--log" values: "LEVEL" or "MODULE=LEVEL" (soc.accelerator.dma=debug); later ones win.
// Throws std::invalid_argument naming the value and the levels.
LogSettings parse_log_settings(const std::vector<std::string>& specs);

// Installs the handler for the rest of the process: the settings' lines on standard error;
// errors and fatals go on to SystemC's default handler (which throws), after being printed if
// wanted.
void install_log_handler(const LogSettings& settings);

// After elaboration: the module names of the installed settings that are neither an object of
// the hierarchy nor a dotted prefix of one (a misspelt "soc.acclerator"), in the order given.
std::vector<std::string> unknown_log_modules();

inline bool log_wanted(int verbosity) {
  return sc_core::sc_report_handler::get_verbosity_level() >= verbosity;
}

// A line of `module` at `verbosity` (SC_MEDIUM: info, SC_HIGH: verbose, SC_DEBUG: debug);
// `text()` makes the message, only when the line may be printed.
template <class Text>
void log(const sc_core::sc_object& module, int verbosity, Text&& text) {
  if (!log_wanted(verbosity)) return;
  const std::string message = std::forward<Text>(text)();
  sc_core::sc_report_handler::report(sc_core::SC_INFO, module.name(), message.c_str(), verbosity,
                                     __FILE__, __LINE__);
}

}  // namespace rheosim::tlmlib
