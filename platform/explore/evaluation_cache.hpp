#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/explore/process_pool.hpp"

namespace rheosim::explore {

// A run's --set overrides, in order.
using Settings = std::vector<std::pair<std::string, nlohmann::json>>;

// One co-simulation run of a search, kept in its own directory.
struct Evaluation {
  bool done = false;
  bool ran = false;  // run by this process, not reused from an earlier one
  std::string dir;
  nlohmann::json report;  // report.json, null when the run left none
  std::string error;      // why there is no "ok" report (the report's error or the log's tail)
  bool ok() const { return report.is_object() && report.value("status", "") == "ok"; }
  // Ended by an early stop it was asked for (`rheosim run --stop-...`): report["stop"] says why.
  bool stopped() const { return report.is_object() && report.value("status", "") == "stopped"; }
};

// Arguments of a run that do not join its identity, and whether a report an earlier
// invocation left answers this one's question (otherwise the evaluation runs again): for runs
// that may stop early at a limit that differs from one search to the next.
struct RunVariant {
  std::vector<std::string> args;
  std::function<bool(const nlohmann::json& report)> reusable;
};

// The runs of an adaptive search (feasibility, word length): each evaluation is one process
// (`command` followed by -q, --out DIR/<id> and the --set overrides), N at a time through a
// ProcessPool, never through a shell. The id hashes the settings (and the extra arguments),
// so an evaluation that left a report.json in an earlier invocation is reused, not run again;
// one without a report (a crash, a kill) runs again. Asking for an evaluation that is queued
// or running waits for that same run.
class EvaluationCache {
 public:
  using Then = std::function<void(const Evaluation&)>;

  // `dir`: where the evaluations go (created); `command`: argv up to the scenario file, e.g.
  // {rheosim, "run", base.json}; `prefix`: the first letter of the ids.
  EvaluationCache(std::string dir, std::vector<std::string> command, int jobs, char prefix = 'e');

  // Runs (or reuses) the evaluation of `settings`; `then` is called when it is done, from run()
  // or, when it was already done, at once.
  void evaluate(const Settings& settings, Then then, const std::vector<std::string>& extra = {},
                const RunVariant& variant = {});
  // Runs until every evaluation asked for, including those asked for by callbacks, is done.
  void run() { pool_.run(); }

  // The directory of the evaluation of `settings` (whether or not it ran).
  std::string dir_of(const Settings& settings, const std::vector<std::string>& extra = {}) const;
  // A done evaluation, or nullptr.
  const Evaluation* find(const Settings& settings,
                         const std::vector<std::string>& extra = {}) const;

  std::size_t runs() const { return runs_; }  // processes started
  std::size_t running() const { return pool_.running(); }
  std::size_t queued() const { return pool_.queued(); }
  const std::map<std::string, Evaluation>& evaluations() const { return cache_; }
  // Called after each evaluation this process ran, before its waiters (e.g. a progress line).
  void on_ran(std::function<void(const Evaluation&, double seconds)> f) { on_ran_ = std::move(f); }

 private:
  std::string dir_;
  std::vector<std::string> command_;
  char prefix_;
  ProcessPool pool_;
  std::size_t runs_ = 0;
  std::map<std::string, Evaluation> cache_;  // by directory
  std::map<std::string, std::vector<Then>> waiting_;
  std::function<void(const Evaluation&, double)> on_ran_;
};

}  // namespace rheosim::explore
