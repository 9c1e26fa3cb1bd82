#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sw/scenario/scenario.hpp"

namespace rheosim {

struct GoldenRunOptions {
  std::optional<std::string> out_dir;
  bool progress = false;
  unsigned threads = 1;  // force-pass threads (the results do not depend on it)
};

// Runs the golden model over the whole scenario, writing the outputs as it goes. A run that
// fails part way (collapse, blow-up) still returns a report, with "status": "error" and the
// message, after the outputs produced so far have been flushed.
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
