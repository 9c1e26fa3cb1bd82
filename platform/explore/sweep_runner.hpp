#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "platform/explore/sweep_spec.hpp"

namespace rheosim::explore {

struct SweepOptions {
  std::string out_dir;
  int jobs = 1;
  std::optional<std::string> emit_jobs;  // write one command per pending point instead of running
  bool retry_failed = false;  // run points that failed or stopped in an earlier invocation
  bool progress = false;
  std::string executable;  // the rheosim binary that runs the points
  // More points than this are refused unless raised (--max-points): a sweep file shared by
  // someone else must not fill a disk with folders.
  std::uint64_t max_points = kDefaultMaxPoints;
  // Checks one point's scenario document as its command will (throws ConfigError); every
  // point is checked before any runs.
  std::function<void(const nlohmann::json& document)> validate_point;
  static constexpr std::uint64_t kDefaultMaxPoints = 10000;
};

struct SweepSummary {
  std::size_t points = 0;
  std::size_t already_done = 0;  // skipped: finished in an earlier invocation
  std::size_t ran = 0;
  std::size_t failed = 0;                  // of all points, recorded with their error
  std::vector<std::string> plots;          // image files written
  std::vector<std::string> plot_failures;  // one message per plot not drawn, naming its file
};

// Runs every point of the sweep as its own process (SystemC elaborates once per process), N at
// a time, into DIR/points/<id>/ (created when the point starts). Before anything runs: the
// number of points is held against max_points, every point's settings are validated, and
// DIR is locked (DIR/.lock) against a second sweep, which is refused naming the holder. After each
// point DIR/results.csv is rewritten (through a rename) with one row per finished point: a row
// appears only when its point is complete; a failed point is recorded with its error and the rest
// go on; running the same command again skips finished points. Plots are drawn at the end. Throws
// ConfigError (bad input, exit 2) for all of those refusals, for a plot naming a column that
// results.csv will not have (report_columns), and for an output directory that holds a sweep of
// another base scenario.
SweepSummary run_sweep(const SweepSpec& spec, const SweepOptions& options);

// The report's figures as dotted keys (the inputs, scenario_document and config, and arrays
// left out).
void flatten_report(const nlohmann::json& report, const std::string& prefix,
                    std::vector<std::pair<std::string, nlohmann::json>>& out);

// One CSV field for a report value: empty for null, a string as it is, a double in its
// shortest exact form, anything else as JSON; quoted by csv_field.
std::string csv_cell(const nlohmann::json& value);

// A POSIX sh word that stays on one line: as it is when plainly safe, else single-quoted; a
// word holding control characters (a newline would split the command) is written as
// "$(printf '%b' '...')" with them as octal escapes. Throws ConfigError for a word that ends
// in a newline, which command substitution would drop.
std::string shell_quote(const std::string& word);

// Holds an advisory lock (flock) on DIR/.lock for as long as it lives, with the holder's pid,
// host and command written into the file. A second holder is refused with ConfigError naming
// the first. The lock goes with the process, however it ends.
class DirectoryLock {
 public:
  DirectoryLock(const std::string& dir, const std::string& what);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace rheosim::explore
