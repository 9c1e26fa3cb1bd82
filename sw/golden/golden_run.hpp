#pragma once

#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sw/scenario/scenario.hpp"
#include "sw/util/progress.hpp"

namespace rheosim {

struct GoldenRunOptions {
  std::optional<std::string> out_dir;
  ProgressMeter::Mode progress = ProgressMeter::Mode::off;
  double progress_interval_s = 5.0;  // between progress lines off a terminal
  unsigned threads = 1;              // force-pass threads (the results do not depend on it)
  // Asked before every step: a signal number (SIGINT, SIGTERM) stops the run there; its report
  // then says "status": "interrupted" and "interrupted_by", and its outputs are those of a run
  // that ended at that step. 0: go on.
  std::function<int()> stop_signal;
  // The effective configuration, for report.json's "config".
  nlohmann::json config = nlohmann::json::object();
};

// Runs the golden model over the whole scenario, writing the outputs as it goes. A run that
// fails part way (collapse, blow-up) still returns a report, with "status": "error" and the
// message, after the outputs produced so far have been flushed. Every report carries the
// program's version and source commit.
nlohmann::json run_golden(const Scenario& scenario, const GoldenRunOptions& options,
                          const nlohmann::json& scenario_document);

// The sizes of an object for reports: nodes, elements, largest point degree.
nlohmann::json lattice_summary(const Scenario& scenario);

// What the object is, for reports: "kind" (lattice, mesh or lists), "degree_histogram" (point
// degree -> number of points of that degree; degrees as decimal strings, JSON keys being
// strings), and for a mesh "mesh" (file, cells, volume, mass, physical groups' sizes).
nlohmann::json object_summary(const Scenario& scenario);

// "3: 8, 4: 12, ..." in increasing degree, from object_summary's histogram.
std::string degree_histogram_text(const nlohmann::json& histogram);

}  // namespace rheosim
