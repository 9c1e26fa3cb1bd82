// libFuzzer harness: every input is given to the readers a user's text reaches, as a scenario
// document, as a sweep document, line by line as --set assignments on a small valid scenario,
// as a measured curve for `rheosim fit`, as CSV (results.csv, read back by sweeps and plots),
// and as a regression baseline compared with figures. Bad input must end in ConfigError (or
// ObjectError, CurveError for the curve, BaselineError for the baseline), never in a crash, a
// sanitizer report, a hang or unbounded memory.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "platform/explore/baseline.hpp"
#include "platform/explore/sweep_spec.hpp"
#include "platform/platform_config.hpp"
#include "sw/fit/measured_curve.hpp"
#include "sw/io/csv_reader.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/scenario/overrides.hpp"
#include "sw/scenario/scenario.hpp"

namespace {

using rheosim::ConfigError;
using rheosim::ObjectError;

// What `rheosim golden` or `run` checks of a scenario document.
void read_scenario_document(const nlohmann::json& document) {
  const rheosim::ConfigObject root(document, "");
  rheosim::read_scenario(root);
  rheosim::platform::read_platform_config(root);
  root.finish();
}

void as_scenario(const std::string& text) {
  try {
    read_scenario_document(rheosim::parse_json_text(text, "fuzz input"));
  } catch (const ConfigError&) {
  } catch (const ObjectError&) {
  }
}

void as_sweep(const std::string& text) {
  try {
    // A base given as a file name is looked up beside this path, where nothing is.
    const rheosim::explore::SweepSpec spec = rheosim::explore::read_sweep_document(
        rheosim::parse_json_text(text, "fuzz input"), "/nonexistent/fuzz_sweep.json");
    if (rheosim::explore::count_points(spec) > 16) return;  // the sweep command caps these
    for (const auto& point : rheosim::explore::expand_points(spec)) {
      nlohmann::json document = spec.base;
      for (const auto& [key, value] : point.settings)
        rheosim::apply_override(document, key + "=" + value.dump());
      read_scenario_document(document);
    }
  } catch (const ConfigError&) {
  } catch (const ObjectError&) {
  }
}

void as_overrides(const std::string& text) {
  nlohmann::json document = {
      {"object",
       {{"lattice",
         {{"nx", 3},
          {"ny", 3},
          {"nz", 3},
          {"spacing_m", 0.01},
          {"point_mass_kg", 1e-3},
          {"material", {{"k1", 200.0}, {"c1", 2.0}, {"c2", 60.0}}}}}}},
      {"fixed_nodes", {{"face", "z-"}}},
      {"loads",
       {{{"type", "indenter"}, {"nodes", {{"face", "z+"}}}, {"path", {{0, 0}, {0.01, 0.001}}}}}},
      {"time", {{"dt_s", 1e-5}, {"duration_s", 0.01}}}};
  try {
    std::size_t begin = 0;
    while (begin <= text.size()) {
      const std::size_t end = std::min(text.find('\n', begin), text.size());
      rheosim::apply_override(document, text.substr(begin, end - begin));
      begin = end + 1;
    }
    read_scenario_document(document);
  } catch (const ConfigError&) {
  } catch (const ObjectError&) {
  }
}

// A measured curve must end in CurveError, naming the line, or be read.
void as_measured_curve(const std::string& text) {
  try {
    rheosim::parse_measured_curve(text, "fuzz input", 6);
  } catch (const rheosim::CurveError&) {
  }
}

// Any text is CSV of some records; each record's cells are parts of the text, and a record
// starts on a line that exists.
void as_csv(const std::string& text) {
  const std::vector<rheosim::CsvRecord> records = rheosim::parse_csv(text);
  const std::size_t lines =
      1 + static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  std::size_t cells = 0;
  for (const rheosim::CsvRecord& r : records) {
    if (r.line < 1 || r.line > lines || r.cells.empty()) __builtin_trap();
    for (const std::string& cell : r.cells)
      cells += cell.size();
  }
  if (cells > text.size()) __builtin_trap();
}

// A baseline is refused with BaselineError or read, and comparing anything with what was read
// never throws (figures of every shape, as a damaged report could give them).
void as_baseline(const std::string& text) {
  nlohmann::json figures;
  try {
    figures = rheosim::explore::parse_baseline(text, "fuzz input");
  } catch (const rheosim::explore::BaselineError&) {
    return;
  }
  const nlohmann::json run = {{"hw.cycles_per_step", 1000.0}, {"timing.step_latency_s", "x"}};
  std::map<std::string, double> tolerance;
  for (const std::string& key : rheosim::explore::baseline_figure_keys())
    tolerance[key] = 0.01;
  rheosim::explore::compare_figures(figures, figures, {});
  rheosim::explore::compare_figures(run, figures, tolerance);
  rheosim::explore::compare_figures(figures, run, {});
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // As a user would with --max-memory-mb: lattices stay small enough for the fuzzer's memory.
  rheosim::set_memory_budget(rheosim::make_memory_budget(rheosim::kGoldenMemoryCost, 64.0));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  as_scenario(text);
  as_sweep(text);
  as_overrides(text);
  as_measured_curve(text);
  as_csv(text);
  as_baseline(text);
  return 0;
}
