#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sw/scenario/config_object.hpp"

namespace rheosim::explore {

// One axis of a sweep: a setting (or several set to the same value, e.g. nx, ny and nz) and
// the values it takes.
struct Axis {
  std::string name;               // column name in results.csv
  std::vector<std::string> keys;  // --set keys
  std::vector<nlohmann::json> values;
};

// A plot of results.csv: y against x, one curve per value of the series columns.
struct PlotSpec {
  std::string name, title, xlabel, ylabel;
  std::string x;
  std::vector<std::string> y;       // one or more figures
  std::vector<std::string> series;  // columns that split the curves
  bool logx = false, logy = false;
  bool pareto = false;                // mark the front: least x for most y
  std::string transition;             // a column whose change along x is marked (e.g. hw.bound)
  std::optional<double> reference_y;  // a horizontal reference line, e.g. 1 for real time
  std::string reference_label;
  std::optional<double> reference_x;  // a vertical reference line, e.g. a device's limit
  std::string reference_x_label;
  bool scatter = false;                              // points only: independent runs, not a curve
  std::vector<std::string> statuses = {"ok"};        // rows drawn, by results.csv's status
  std::map<std::string, std::string> series_titles;  // a series' key -> its title in the key
  // Rows to mark (the chosen answer): those whose `marked_column` holds `marked_value`.
  std::string marked_column, marked_value, marked_label;
};

// An axis label for a results.csv column that a plot gives none: its meaning and unit
// ("timing.step_latency_s" -> "modelled step latency [s]"), or its last part with the unit its
// name ends in ("max_abs_position_error_m" -> "max abs position error [m]").
std::string column_label(const std::string& column);

// A design-space sweep: a base scenario, settings common to all points, and the points
// themselves (a cartesian product of axes, an explicit list, or both: each listed point
// crossed with the product).
struct SweepSpec {
  std::string source;           // the sweep file
  nlohmann::json base;          // the scenario document, common settings applied
  std::string command = "run";  // "run" or "golden"
  std::vector<Axis> axes;
  std::vector<nlohmann::json> listed;  // explicit points: {"key": value, ...}
  std::vector<PlotSpec> plots;
};

// A point: its settings as (key, value) pairs in column order, and its stable identity.
struct SweepPoint {
  std::vector<std::pair<std::string, nlohmann::json>> settings;  // --set key -> value
  std::vector<std::pair<std::string, nlohmann::json>> columns;   // column -> value
  std::string id;  // hash of the settings: the same point keeps its id across runs
};

// Reads a sweep file; errors (ConfigError) name the key. A relative base path is relative
// to the sweep file.
SweepSpec read_sweep(const std::string& path);
// The same for a document already read from `path`.
SweepSpec read_sweep_document(const nlohmann::json& doc, const std::string& path);

// The parts every exploration file shares (description, command, base, set, axes, points),
// read from `root` without rejecting other keys: the caller reads its own and finishes root.
SweepSpec read_sweep_parts(const ConfigObject& root, const std::string& path);

// Every point, in order (listed points crossed with the product, the last axis fastest). A
// whole number given as 4.0 is the setting 4: both name one point.
std::vector<SweepPoint> expand_points(const SweepSpec& spec);

// How many points expand_points() gives (before points with equal settings are merged),
// saturating at 2^62: cheap, so that a huge product is refused before it is expanded.
std::uint64_t count_points(const SweepSpec& spec);

}  // namespace rheosim::explore
