#include "platform/explore/sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "platform/platform_config.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/overrides.hpp"
#include "sw/scenario/scenario_file.hpp"

namespace rheosim::explore {

namespace {

std::vector<std::string> strings(const ConfigObject& c, const std::string& key) {
  const nlohmann::json& v = c.value(key);
  std::vector<std::string> out;
  if (v.is_string()) return {v.get<std::string>()};
  if (!v.is_array()) c.fail(key, "expected a string or a list of strings, got " + describe_json(v));
  for (const auto& s : v) {
    if (!s.is_string()) c.fail(key, "expected strings, got " + describe_json(s));
    out.push_back(s.get<std::string>());
  }
  return out;
}

std::string assignment(const std::string& key, const nlohmann::json& value) {
  return key + "=" + value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// FNV-1a, 64 bits: a short, stable name for a point's settings.
std::string hash_id(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text)
    h = (h ^ c) * 1099511628211ull;
  char buf[24];
  std::snprintf(buf, sizeof buf, "p%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// 4.0 is the same setting as 4: a whole number is written as an integer, so that both give one
// point (one id, one row), as the scenario reader reads them alike.
nlohmann::json canonical_value(const nlohmann::json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) <= 9007199254740992.0)
      return static_cast<std::int64_t>(d);
  }
  return v;
}

}  // namespace

std::uint64_t count_points(const SweepSpec& spec) {
  // Saturating: a product of axes may be far beyond any integer.
  constexpr std::uint64_t kMany = std::uint64_t{1} << 62;
  std::uint64_t n = std::max<std::uint64_t>(1, spec.listed.size());
  for (const Axis& a : spec.axes)
    n = a.values.empty() || n > kMany / a.values.size() ? (a.values.empty() ? 0 : kMany)
                                                        : n * a.values.size();
  return n;
}

SweepSpec read_sweep(const std::string& path) {
  return read_sweep_document(read_json_file(path), path);
}

SweepSpec read_sweep_document(const nlohmann::json& doc, const std::string& path) {
  const ConfigObject root(doc, "");
  SweepSpec spec = read_sweep_parts(root, path);
  if (root.has("plots")) {
    for (const ConfigObject& p : root.objects("plots")) {
      PlotSpec plot;
      plot.name = p.string("name");
      plot.x = p.string("x");
      plot.y = strings(p, "y");
      if (plot.y.empty()) p.fail("y", "give at least one column");
      plot.series = p.has("series") ? strings(p, "series") : std::vector<std::string>{};
      plot.title = p.string("title");
      plot.xlabel = p.string("xlabel", column_label(plot.x));
      plot.ylabel = p.string("ylabel", column_label(plot.y.front()));
      plot.logx = p.boolean("logx", false);
      plot.logy = p.boolean("logy", false);
      plot.pareto = p.boolean("pareto", false);
      plot.transition = p.string("transition", "");
      if (p.has("reference_y")) plot.reference_y = p.number("reference_y");
      plot.reference_label = p.string("reference_label", "");
      p.finish();
      for (char c : plot.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
          p.fail("name", "use letters, digits, '_' and '-' only (it names files)");
      if (plot.name.empty() || plot.name.size() > 200)
        p.fail("name", "must have 1 to 200 characters (it names files), got " +
                           std::to_string(plot.name.size()));
      spec.plots.push_back(std::move(plot));
    }
  }
  root.finish();
  return spec;
}

SweepSpec read_sweep_parts(const ConfigObject& root, const std::string& path) {
  SweepSpec spec;
  spec.source = path;
  root.string("description", "");
  spec.command = root.choice("command", {"run", "golden"}, "run");
  const nlohmann::json& base = root.value("base");
  if (base.is_string()) {
    std::filesystem::path file = base.get<std::string>();
    if (file.is_relative()) file = std::filesystem::path(path).parent_path() / file;
    spec.base = load_scenario_document(file.string(), {});
  } else if (base.is_object()) {
    spec.base = base;
    if (!spec.base.contains("name"))
      spec.base["name"] = std::filesystem::path(path).stem().string();
    resolve_scenario_paths(spec.base, path);
  } else {
    root.fail("base",
              "expected a scenario file name or a scenario object, got " + describe_json(base));
  }
  if (root.has("set")) {
    const nlohmann::json& set = root.value("set");
    if (!set.is_object()) root.fail("set", "expected an object of dotted.key: value");
    for (auto it = set.begin(); it != set.end(); ++it) {
      try {
        apply_override(spec.base, platform::canonical_override(assignment(it.key(), it.value())));
      } catch (const ConfigError& e) {
        throw ConfigError("set." + summarize_text(it.key()) + ": " + e.what());
      }
    }
    // A mesh file named in `set` is beside the sweep file.
    resolve_scenario_paths(spec.base, path);
  }
  if (root.has("axes")) {
    const nlohmann::json& axes = root.value("axes");
    if (axes.is_object()) {  // {"key": [values]}: keys in alphabetical order
      for (auto it = axes.begin(); it != axes.end(); ++it) {
        if (!it.value().is_array() || it.value().empty())
          throw ConfigError("axes." + summarize_text(it.key()) +
                            ": expected a non-empty list of values");
        spec.axes.push_back({it.key(),
                             {it.key()},
                             std::vector<nlohmann::json>(it.value().begin(), it.value().end())});
      }
    } else {
      for (const ConfigObject& a : root.objects("axes")) {
        Axis axis;
        axis.keys = a.has("keys") ? strings(a, "keys") : std::vector<std::string>{a.string("key")};
        if (a.has("key") && a.has("keys")) a.fail("keys", "give key or keys, not both");
        if (axis.keys.empty()) a.fail("keys", "is empty");
        axis.name = a.string("name", axis.keys.front());
        const nlohmann::json& values = a.value("values");
        if (!values.is_array() || values.empty()) a.fail("values", "expected a non-empty list");
        axis.values.assign(values.begin(), values.end());
        a.finish();
        spec.axes.push_back(std::move(axis));
      }
    }
  }
  if (root.has("points")) {
    const nlohmann::json& points = root.value("points");
    if (!points.is_array()) root.fail("points", "expected a list of {\"key\": value} objects");
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].is_object() || points[i].empty())
        throw ConfigError("points[" + std::to_string(i) +
                          "]: expected a non-empty object of dotted.key: value");
      spec.listed.push_back(points[i]);
    }
  }
  if (spec.axes.empty() && spec.listed.empty()) throw ConfigError("give 'axes', 'points' or both");
  return spec;
}

std::vector<SweepPoint> expand_points(const SweepSpec& spec) {
  std::vector<nlohmann::json> listed = spec.listed;
  if (listed.empty()) listed.push_back(nlohmann::json::object());
  std::vector<SweepPoint> points;
  for (const nlohmann::json& item : listed) {
    std::vector<std::size_t> index(spec.axes.size(), 0);
    while (true) {
      SweepPoint p;
      for (auto it = item.begin(); it != item.end(); ++it) {
        p.settings.emplace_back(it.key(), canonical_value(it.value()));
        p.columns.emplace_back(it.key(), canonical_value(it.value()));
      }
      for (std::size_t a = 0; a < spec.axes.size(); ++a) {
        const nlohmann::json v = canonical_value(spec.axes[a].values[index[a]]);
        for (const std::string& key : spec.axes[a].keys)
          p.settings.emplace_back(key, v);
        p.columns.emplace_back(spec.axes[a].name, v);
      }
      nlohmann::json canonical = nlohmann::json::object();
      for (const auto& [k, v] : p.settings)
        canonical[k] = v;
      p.id = hash_id(spec.command +
                     canonical.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
      points.push_back(std::move(p));
      // Odometer over the axes, the last one fastest.
      std::size_t a = spec.axes.size();
      while (a > 0 && ++index[a - 1] == spec.axes[a - 1].values.size())
        index[--a] = 0;
      if (a == 0) break;
    }
  }
  return points;
}

std::string column_label(const std::string& column) {
  static const std::map<std::string, std::string> kLabels = {
      {"timing.steps_per_s", "modelled steps per second [1/s]"},
      {"timing.step_latency_s", "modelled step latency [s]"},
      {"timing.realtime_factor", "real-time factor dt / step latency"},
      {"timing.max_haptic_rate_hz", "highest haptic rate [Hz]"},
      {"timing.speedup_vs_golden_cpu", "speed-up over the golden model on this CPU"},
      {"hw.cycles_per_step", "accelerator cycles per step"},
      {"hw.compute_cycles_per_step", "compute cycles per step"},
      {"hw.data_movement_cycles_per_step", "data-movement cycles per step"},
      {"hw.element_unit_utilization", "element-unit utilisation"},
      {"bus.bytes_per_step", "bus traffic [bytes per step]"},
      {"bus.utilization", "bus utilisation"},
      {"bus.width_bytes", "bus width [bytes per beat]"},
      {"resources.dsp", "DSP blocks (estimate)"},
      {"resources.lut", "LUTs (estimate)"},
      {"resources.ff", "flip-flops (estimate)"},
      {"resources.block_ram_bits", "block RAM [bits] (estimate)"},
      {"accelerator.element_units", "element units P"},
      {"lattice.elements", "elements K"},
      {"lattice.nodes", "points N"},
      {"wall.seconds", "wall time [s]"},
  };
  if (const auto it = kLabels.find(column); it != kLabels.end()) return it->second;
  std::string name = column.substr(column.rfind('.') + 1);
  static const std::pair<const char*, const char*> kUnits[] = {
      {"_s", "s"},         {"_hz", "Hz"},     {"_m", "m"},  {"_N", "N"},
      {"_bytes", "bytes"}, {"_bits", "bits"}, {"_kg", "kg"}};
  std::string unit;
  for (const auto& [suffix, u] : kUnits) {
    const std::string t = suffix;
    if (name.size() > t.size() && name.compare(name.size() - t.size(), t.size(), t) == 0) {
      name.erase(name.size() - t.size());
      unit = u;
      break;
    }
  }
  std::replace(name.begin(), name.end(), '_', ' ');
  return unit.empty() ? name : name + " [" + unit + "]";
}

}  // namespace rheosim::explore
