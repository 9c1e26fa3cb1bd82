#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "platform/platform_config.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::platform {

struct CosimOptions {
  std::optional<std::string> out_dir;   // golden-model style outputs plus report.json
  std::optional<std::string> vcd_path;  // GTKWave trace
  bool progress = false;
  unsigned threads = 1;  // threads of the golden model and the datapath's force pass
  // numerics.ranges: the largest magnitude per fixed-point signal class (RangeTracker), for
  // `rheosim wordlength`. Off by default: it re-evaluates every element after every step.
  bool ranges = false;
};

// Elaborates the SoC, runs the scenario's host program on it with the golden model in lock
// step, and returns the report (also written to out_dir). SystemC elaborates once per
// process: call this once. A run that fails part way returns "status": "error" and keeps the
// outputs produced so far.
nlohmann::json run_cosim(const Scenario& scenario, const PlatformConfig& config,
                         const CosimOptions& options, const nlohmann::json& scenario_document);

}  // namespace rheosim::platform
