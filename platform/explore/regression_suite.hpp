#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/explore/baseline.hpp"

namespace rheosim::explore {

// One case of a regression suite: a scenario with settings, run by `rheosim run` (or
// `golden`) as a process of its own.
struct RegressionCase {
  std::string name;
  std::string file_stem;      // the name made safe for a file name: its baseline and directory
  std::string scenario;       // as the suite gives it, relative to the suite's folder
  std::string scenario_path;  // resolved
  std::vector<std::pair<std::string, nlohmann::json>> settings;  // "set", in the file's order
  std::string command = "run";                                   // "run" or "golden"
  // Relative tolerance per timing figure: the suite's, then the case's own on top.
  std::map<std::string, double> timing_tolerance;
  nlohmann::json document;  // the scenario as run, settings applied
};

struct RegressionSuite {
  std::string name;
  std::string file;
  std::vector<RegressionCase> cases;
};

// Reads a suite: {"name", "cases": [{"name", "scenario", "set", "command", "timing_tolerance"}],
// "timing_tolerance"}. Every case's scenario is read and checked with its settings, so that a
// typo fails the suite before anything runs. Throws ConfigError naming the key (cases[2].set)
// or the case and the scenario's key. A case name names the case's folder and baseline file,
// so it holds at most kMaxCaseNameBytes bytes.
inline constexpr std::size_t kMaxCaseNameBytes = 200;
RegressionSuite read_regression_suite(const std::string& file);

// Those of `report`'s figures that it has (baseline_figure_keys), as a JSON object of dotted
// keys.
nlohmann::json baseline_figures(const nlohmann::json& report);

struct RegressOptions {
  std::string out_dir;
  std::optional<std::string> baseline_dir;
  bool update_baseline = false;  // write the baseline instead of comparing with it
  int jobs = 1;
  bool progress = false;
  std::string executable;  // the rheosim binary that runs the cases
};

struct CaseResult {
  const RegressionCase* regression_case = nullptr;
  bool reused = false;  // finished in an earlier invocation on the same inputs
  int exit_code = -1;
  double seconds = 0.0;
  bool passed = false;
  std::string failure_type;  // numerics, timing, baseline, run, input, crash; empty: passed
  std::string message;       // why it failed, every reason
  nlohmann::json figures = nlohmann::json::object();
};

struct RegressSummary {
  std::vector<CaseResult> cases;  // in the suite's order
  std::size_t passed = 0;
  std::size_t failed = 0;
  std::size_t reused = 0;
  double seconds = 0.0;
  std::vector<std::string> baselines_written;
};

// Runs every case as its own process, N at a time (the sweeps' process pool), into
// DIR/cases/<file_stem>/, with DIR locked against a second regress, sweep or search
// (DirectoryLock). A case whose run passed in an earlier invocation on the same command and
// scenario document is not run again (a killed suite resumes); a case that failed then runs
// again, since it may have failed for a reason outside it (a full disk, a kill). A case passes
// when its run exits 0 and, with a baseline, its figures equal the baseline's (or are within
// the tolerance). DIR/summary.csv is rewritten after every case. Throws ConfigError for
// unusable directories and a DIR in use.
RegressSummary run_regression(const RegressionSuite& suite, const RegressOptions& options);

// JUnit XML: one testsuite, one testcase per case, a failure element with the message.
std::string junit_xml(const RegressionSuite& suite, const RegressSummary& summary);

// Text for XML attributes and elements: markup characters as entities, characters XML 1.0
// does not allow (control characters, malformed UTF-8) as U+FFFD.
std::string xml_escape(const std::string& text);

}  // namespace rheosim::explore
