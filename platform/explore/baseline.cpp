#include "platform/explore/baseline.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <set>

#include "sw/io/input_file.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/util/format.hpp"

namespace rheosim::explore {

const std::vector<std::string>& baseline_figure_keys() {
  static const std::vector<std::string> keys = {
      "hw.cycles_per_step",
      "hw.cycles_by_phase.dma_in",
      "hw.cycles_by_phase.elements",
      "hw.cycles_by_phase.accumulate",
      "hw.cycles_by_phase.node_update",
      "hw.cycles_by_phase.dma_out",
      "hw.cycles_by_phase.host",
      "hw.stall_cycles.raw_hazard",
      "hw.stall_cycles.bank_conflict",
      "hw.stall_cycles.memory_port",
      "hw.stall_cycles.bus",
      "bus.bytes_per_step",
      "timing.step_latency_s",
  };
  return keys;
}

nlohmann::json parse_baseline(const std::string& text, const std::string& file) {
  nlohmann::json baseline;
  try {
    baseline = parse_json_text(text, "baseline '" + file + "'");
  } catch (const ConfigError& e) {
    throw BaselineError(e.what(), false);
  }
  if (!baseline.is_object())
    throw BaselineError("baseline '" + file + "': expected a JSON object with \"figures\", got " +
                            describe_json(baseline),
                        false);
  const auto figures = baseline.find("figures");
  if (figures == baseline.end() || !figures->is_object())
    throw BaselineError("baseline '" + file + "': has no \"figures\" object" +
                            (figures == baseline.end() ? "" : ", got " + describe_json(*figures)),
                        false);
  return *figures;
}

nlohmann::json read_baseline(const std::string& file) {
  std::string text;
  try {
    text = read_input_file(file, kMaxConfigFileBytes);
  } catch (const InputFileError& e) {
    if (e.problem == InputFileError::Problem::cannot_open && e.error == ENOENT)
      throw BaselineError("no baseline " + file + " (write one with --update-baseline)", true);
    throw BaselineError("baseline '" + file + "': cannot be read: " + e.reason(), false);
  }
  return parse_baseline(text, file);
}

std::vector<std::string> compare_figures(const nlohmann::json& figures,
                                         const nlohmann::json& baseline,
                                         const std::map<std::string, double>& tolerance) {
  std::vector<std::string> differences;
  if (!figures.is_object() || !baseline.is_object()) return {"the figures are not a JSON object"};
  std::set<std::string> keys;
  for (auto it = baseline.begin(); it != baseline.end(); ++it)
    keys.insert(it.key());
  for (auto it = figures.begin(); it != figures.end(); ++it)
    keys.insert(it.key());
  // In the order of baseline_figure_keys, which reads like the report; others after.
  std::vector<std::string> ordered;
  for (const std::string& k : baseline_figure_keys())
    if (keys.erase(k)) ordered.push_back(k);
  ordered.insert(ordered.end(), keys.begin(), keys.end());
  for (const std::string& key : ordered) {
    const auto b = baseline.find(key);
    const auto f = figures.find(key);
    const std::string name = summarize_text(key);
    if (b != baseline.end() && !b->is_number()) {
      differences.push_back(name + ": the baseline's value " + summarize_text(b->dump()) +
                            " is not a number");
      continue;
    }
    if (f != figures.end() && !f->is_number()) {
      differences.push_back(name + ": this run's value " + summarize_text(f->dump()) +
                            " is not a number");
      continue;
    }
    if (f == figures.end()) {  // then the baseline has it, as a number
      differences.push_back(name + ": baseline " + format_double(b->get<double>()) +
                            ", missing in this run");
      continue;
    }
    const double now = f->get<double>();
    if (b == baseline.end()) {
      differences.push_back(name + ": not in the baseline, now " + format_double(now));
      continue;
    }
    const double base = b->get<double>();
    const auto tol = tolerance.find(key);
    const double allowed =
        (tol == tolerance.end() ? kFigureNoiseRelative : tol->second) * std::abs(base);
    if (std::abs(now - base) <= allowed) continue;
    std::string message =
        name + ": baseline " + format_double(base) + ", now " + format_double(now);
    if (base != 0.0 && std::isfinite(base)) {
      char change[48];
      std::snprintf(change, sizeof change, " (%+.3g %%)", 100.0 * (now - base) / std::abs(base));
      message += change;
    }
    if (tol != tolerance.end()) message += ", tolerance " + format_double(tol->second);
    differences.push_back(message);
  }
  return differences;
}

}  // namespace rheosim::explore
