#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rheosim::explore {

// The timing figures a baseline holds, as dotted report keys: cycles per step and by phase,
// stall cycles by cause, bus bytes per step, the modelled step latency. A golden-model case
// has none of them.
const std::vector<std::string>& baseline_figure_keys();

// A baseline file that cannot be compared with: missing, unreadable, not JSON, or not an
// object with a "figures" object. The message names the file and what is wrong.
struct BaselineError : std::runtime_error {
  BaselineError(const std::string& message, bool missing_file)
      : std::runtime_error(message), missing(missing_file) {}
  bool missing;  // no file at all: write one with --update-baseline
};

// Relative differences up to this are floating-point noise, not a change: the figures are
// sums and quotients of doubles (per-step means, cycles over a clock) whose last bits can move
// with the compiler or the order of a sum, while any change of the design moves them by far
// more (one cycle of a step is about 1e-3 of it).
constexpr double kFigureNoiseRelative = 1e-12;

// The "figures" of a baseline file's text (read as every JSON file is: nesting and repeated
// keys refused); throws BaselineError naming `file`.
nlohmann::json parse_baseline(const std::string& text, const std::string& file);
// The same for the file itself, read as read_json_file reads (a regular file, 64 MiB at most).
nlohmann::json read_baseline(const std::string& file);

// Differences of `figures` from `baseline` (figures as dotted keys, as baseline_figures and
// parse_baseline give them), one message per figure: its name, the baseline value and the new
// one. Equal within kFigureNoiseRelative of the baseline unless `tolerance` gives the figure
// its own relative tolerance (0: exact). A baseline value that is not a number ("NaN" as text,
// "abc") is named as such; neither argument can make it throw.
std::vector<std::string> compare_figures(const nlohmann::json& figures,
                                         const nlohmann::json& baseline,
                                         const std::map<std::string, double>& tolerance);

}  // namespace rheosim::explore
