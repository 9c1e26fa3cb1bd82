#include "platform/explore/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>

#include "platform/explore/evaluation_cache.hpp"
#include "platform/explore/process_pool.hpp"
#include "platform/explore/sweep_runner.hpp"
#include "platform/platform_config.hpp"
#include "sw/io/text_output.hpp"
#include "sw/model/lattice.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"
#include "sw/scenario/overrides.hpp"

namespace rheosim::explore {

namespace fs = std::filesystem;

namespace {
constexpr std::int64_t kMaxLatticeN = 200;  // the largest cubic lattice searched
}  // namespace

FeasibilitySpec read_feasibility(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  const ConfigObject root(doc, "");
  FeasibilitySpec spec;
  spec.configurations = read_sweep_parts(root, path);
  if (spec.configurations.command != "run")
    root.fail("command", "feasibility runs the co-simulation ('run')");
  for (double f : root.numbers("deadlines_hz")) {
    if (!(f > 0)) root.fail("deadlines_hz", "every deadline must be a rate > 0 Hz");
    spec.deadlines_hz.push_back(f);
  }
  if (spec.deadlines_hz.empty()) root.fail("deadlines_hz", "give at least one rate");
  if (auto n = root.optional_object("lattice_n")) {
    const std::int64_t min_n = n->integer("min", spec.min_n);
    const std::int64_t max_n = n->integer("max", spec.max_n);
    n->finish();
    if (min_n < 2 || max_n < min_n || max_n > kMaxLatticeN)
      root.fail("lattice_n", "needs 2 <= min <= max <= 200");
    spec.min_n = static_cast<int>(min_n);
    spec.max_n = static_cast<int>(max_n);
  }
  // 0: the base's own size, checked below like a given one.
  const std::int64_t cheapest_at_n = root.integer("cheapest_at_n", 0);
  if (cheapest_at_n != 0 && (cheapest_at_n < 2 || cheapest_at_n > kMaxLatticeN))
    root.fail("cheapest_at_n", "must be in [2, 200] (a cubic lattice n x n x n), got " +
                                   std::to_string(cheapest_at_n));
  spec.cheapest_at_n = static_cast<int>(cheapest_at_n);
  spec.cost =
      root.choice("cost", {"device_fraction", "dsp", "lut", "ff", "block_ram_bits"}, spec.cost);
  spec.periods = root.positive("periods", spec.periods);
  root.finish();
  nlohmann::json& base = spec.configurations.base;
  // A mesh cannot grow: the configurations are ranked at the mesh itself.
  if (base.contains("object") && base["object"].is_object() && base["object"].contains("mesh")) {
    if (root.has("lattice_n") || cheapest_at_n != 0)
      root.fail(root.has("lattice_n") ? "lattice_n" : "cheapest_at_n",
                "the base's object is a mesh, whose size is fixed: leave lattice sizes out");
    spec.fixed_object = true;
    return spec;
  }
  // The lattice must stay a lattice of the same material and point mass as it grows.
  if (!base.contains("object") || !base["object"].contains("lattice"))
    throw ConfigError("base: feasibility needs a scenario whose object is a lattice or a mesh");
  nlohmann::json& lattice = base["object"]["lattice"];
  for (const char* key : {"nx", "ny", "nz", "total_mass_kg"})
    if (lattice.contains(key) && !lattice[key].is_number())
      throw ConfigError(std::string("base: object.lattice.") + key + ": expected a number, got " +
                        describe_json(lattice[key]));
  if (lattice.contains("total_mass_kg")) {
    const double points =
        lattice.value("nx", 1.0) * lattice.value("ny", 1.0) * lattice.value("nz", 1.0);
    lattice["point_mass_kg"] = lattice["total_mass_kg"].get<double>() / points;
    lattice.erase("total_mass_kg");
  }
  if (spec.cheapest_at_n == 0) {
    const double nx = lattice.value("nx", 10.0);
    if (!(nx >= 2 && nx <= kMaxLatticeN && nx == std::floor(nx)))
      throw ConfigError("cheapest_at_n: not given, and the base's object.lattice.nx (" +
                        format_double(nx) + ") is not a size in [2, 200]");
    spec.cheapest_at_n = static_cast<int>(nx);
  }
  return spec;
}

namespace {

// The model behind a report's timing figures: "analytic", "structural", or the analytic
// model's prediction of a design it cannot time exactly (elastic control, a streamed table).
std::string timing_model_of(const nlohmann::json& report) {
  const nlohmann::json& timing = report["timing"];
  if (!timing.contains("model")) return "analytic";
  const std::string model = timing["model"].get<std::string>();
  return timing.value("exact", true) ? model : model + " (prediction)";
}

// An evaluation's timing verdict.
struct Verdict {
  bool meets = false;
  std::string note;  // why a run failed
  const nlohmann::json* report = nullptr;
};

// Met only when the run says so and the rate is within the report's own maximum.
Verdict verdict_of(const Evaluation& e, double f) {
  Verdict v;
  v.report = &e.report;
  if (e.ok()) {
    const nlohmann::json& timing = e.report["timing"];
    v.meets = timing["meets_haptic_rate"].get<bool>() &&
              f <= timing["max_haptic_rate_hz"].get<double>() * (1.0 + 1e-9);
  } else {
    v.note = e.error;
  }
  return v;
}

// One bisection: the largest n in [min, max] that meets, assuming larger lattices are slower.
struct Search {
  const SweepPoint* config = nullptr;
  double deadline = 0;
  int min_n = 0, max_n = 0;
  std::optional<int> good, bad;  // largest known to meet, smallest known to miss
  bool finished = false;

  std::optional<int> next() const {
    if (finished) return std::nullopt;
    if (!good && !bad) return min_n;
    if (!good) return std::nullopt;  // even the smallest misses
    if (*good == max_n) return std::nullopt;
    if (!bad) return max_n;
    if (*bad - *good <= 1) return std::nullopt;
    return *good + (*bad - *good) / 2;
  }
  void record(int n, bool meets) {
    if (meets)
      good = std::max(good.value_or(n), n);
    else
      bad = std::min(bad.value_or(n), n);
  }
};

double cost_of(const nlohmann::json& report, const std::string& cost) {
  const nlohmann::json& r = report["resources"];
  if (cost == "device_fraction") return r["fit"]["worst_utilization"].get<double>();
  return r[cost].get<double>();
}

}  // namespace

nlohmann::json run_feasibility(const FeasibilitySpec& spec, const FeasibilityOptions& o) {
  const std::uint64_t count = count_points(spec.configurations);
  if (count > o.max_points)
    throw ConfigError("the search has " + std::to_string(count) + " configurations, more than " +
                      std::to_string(o.max_points) +
                      " (raise the cap with --max-points if that is meant)");
  const fs::path out = fs::absolute(o.out_dir);
  std::error_code ec;
  fs::create_directories(out / "evaluations", ec);
  if (ec) throw ConfigError("--out '" + summarize_text(o.out_dir, 4096) + "': " + ec.message());
  const DirectoryLock lock(
      out.string(), "rheosim feasibility " + summarize_text(spec.configurations.source, 300));
  const fs::path base_file = out / "base.json";
  {
    const nlohmann::json previous = read_json_file_or_null(base_file.string());
    if (previous.is_object() && previous != spec.configurations.base)
      throw ConfigError("'" + o.out_dir +
                        "' holds a search of a different base scenario: use another --out");
    if (!previous.is_object())
      write_file_atomically(base_file.string(), spec.configurations.base.dump(2) + "\n");
  }
  const std::vector<SweepPoint> configs = expand_points(spec.configurations);

  EvaluationCache cache((out / "evaluations").string(), {o.executable, "run", base_file.string()},
                        o.jobs);
  // The settings of `config` at lattice n and rate f.
  auto settings_of = [&](const SweepPoint& config, int n, double f) {
    Settings settings = config.settings;
    if (!spec.fixed_object)
      for (const char* axis : {"object.lattice.nx", "object.lattice.ny", "object.lattice.nz"})
        settings.emplace_back(axis, n);
    settings.emplace_back("host.haptic_rate_hz", f);
    settings.emplace_back("time.duration_s", spec.periods / f);
    settings.emplace_back("check.every_steps", 0);
    return settings;
  };
  // Runs (or reuses) the evaluation of `config` at lattice n and rate f; then calls `then`.
  auto evaluate = [&](const SweepPoint& config, int n, double f,
                      std::function<void(const Verdict&)> then) {
    cache.evaluate(settings_of(config, n, f),
                   [f, then](const Evaluation& e) { then(verdict_of(e, f)); });
  };

  // Every configuration checked before anything runs, at the smallest size and every deadline
  // (a typo is one refusal, not a table of failed runs), and the largest size against memory.
  for (const SweepPoint& c : configs) {
    std::string shown;
    for (const auto& [key, value] : c.columns)
      shown += (shown.empty() ? "" : ", ") + key + "=" + value.dump();
    const std::string where = "configuration (" + summarize_text(shown) + ")";
    try {
      for (double f : spec.deadlines_hz) {
        nlohmann::json document = spec.configurations.base;
        for (const auto& [key, value] : settings_of(c, spec.min_n, f))
          apply_override(document, platform::canonical_override(key + "=" + value.dump()));
        if (o.validate_point) o.validate_point(document);
      }
    } catch (const ConfigError& e) {
      throw ConfigError(where + ": " + e.what());
    }
  }
  if (!spec.fixed_object) {
    const nlohmann::json& lattice = spec.configurations.base["object"]["lattice"];
    const std::string diagonals = lattice.value("diagonals", "face");
    const int n = std::max(spec.max_n, spec.cheapest_at_n);
    check_memory(static_cast<double>(n) * n * n,
                 static_cast<double>(lattice_element_count(n, n, n,
                                                           diagonals == "none" ? Diagonals::none
                                                           : diagonals == "face"
                                                               ? Diagonals::face
                                                               : Diagonals::face_and_body)),
                 "lattice_n.max (n = " + std::to_string(n) + ")");
  }

  // Searches for the largest lattice, one per configuration and deadline.
  std::vector<Search> searches;
  if (!spec.fixed_object)
    for (const SweepPoint& c : configs)
      for (double f : spec.deadlines_hz)
        searches.push_back({&c, f, spec.min_n, spec.max_n, {}, {}, false});
  std::function<void(Search&)> advance = [&](Search& s) {
    const std::optional<int> n = s.next();
    if (!n) {
      s.finished = true;
      // Make sure the first size that misses was run too (it is, unless the range ended).
      return;
    }
    evaluate(*s.config, *n, s.deadline, [&, n, sp = &s](const Verdict& e) {
      sp->record(*n, e.meets);
      advance(*sp);
    });
  };
  for (Search& s : searches)
    advance(s);
  // The cheapest configuration at the given lattice, per deadline.
  std::vector<std::pair<const SweepPoint*, double>> cheapest_jobs;
  for (const SweepPoint& c : configs)
    for (double f : spec.deadlines_hz) {
      cheapest_jobs.emplace_back(&c, f);
      evaluate(c, spec.cheapest_at_n, f, [](const Verdict&) {});
    }
  cache.run();

  static const nlohmann::json no_report;
  // Verdicts are kept by value; a search asks for each at most a few times.
  std::vector<std::unique_ptr<Verdict>> verdicts;
  auto lookup = [&](const SweepPoint& c, int n, double f) -> const Verdict* {
    const Evaluation* e = cache.find(settings_of(c, n, f));
    verdicts.push_back(std::make_unique<Verdict>(e ? verdict_of(*e, f)
                                                   : Verdict{false, "not evaluated", &no_report}));
    return verdicts.back().get();
  };
  auto columns = [](const SweepPoint& c) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : c.columns)
      j[k] = v;
    return j;
  };

  nlohmann::json largest = nlohmann::json::array();
  for (const Search& s : searches) {
    nlohmann::json row = {{"configuration", columns(*s.config)}, {"deadline_hz", s.deadline}};
    if (s.good) {
      const Verdict* e = lookup(*s.config, *s.good, s.deadline);
      row["largest_n"] = *s.good;
      row["largest_points"] = (*e->report)["lattice"]["nodes"];
      row["largest_elements"] = (*e->report)["lattice"]["elements"];
      row["step_latency_s"] = (*e->report)["timing"]["step_latency_s"];
      row["max_haptic_rate_hz"] = (*e->report)["timing"]["max_haptic_rate_hz"];
      row["timing_model"] = timing_model_of(*e->report);
    } else {
      row["largest_n"] = nullptr;
      row["note"] = "even n = " + std::to_string(spec.min_n) + " misses the deadline";
      const Verdict* e = lookup(*s.config, spec.min_n, s.deadline);
      if (e && !e->note.empty()) row["note"] = e->note;
    }
    if (s.bad) {
      row["next_n"] = *s.bad;
      row["next_meets"] = false;
      const Verdict* e = lookup(*s.config, *s.bad, s.deadline);
      if (e->report->is_object() && e->report->contains("timing"))
        row["next_max_haptic_rate_hz"] = (*e->report)["timing"]["max_haptic_rate_hz"];
      // A run that failed is no timing verdict: say why it failed.
      if (!e->note.empty()) row["note"] = "n = " + std::to_string(*s.bad) + ": " + e->note;
    } else if (s.good) {
      row["note"] =
          "the largest size searched (" + std::to_string(spec.max_n) + ") still meets the deadline";
    }
    largest.push_back(row);
  }

  nlohmann::json cheapest = nlohmann::json::array();
  for (double f : spec.deadlines_hz) {
    std::vector<nlohmann::json> ranked;
    for (const SweepPoint& c : configs) {
      const Verdict* e = lookup(c, spec.cheapest_at_n, f);
      nlohmann::json row = {{"deadline_hz", f}, {"configuration", columns(c)}, {"meets", e->meets}};
      if (e->report->is_object() && e->report->contains("resources")) {
        row["fits"] = (*e->report)["resources"]["fit"]["fits"];
        row["cost"] = cost_of(*e->report, spec.cost);
        row["step_latency_s"] = (*e->report)["timing"]["step_latency_s"];
        row["max_haptic_rate_hz"] = (*e->report)["timing"]["max_haptic_rate_hz"];
        row["timing_model"] = timing_model_of(*e->report);
        row["points"] = (*e->report)["lattice"]["nodes"];
      } else {
        row["fits"] = false;
        row["cost"] = nullptr;
        row["note"] = e->note;
      }
      ranked.push_back(row);
    }
    // Feasible ones first (meets and fits), cheapest first; the rest after, cheapest first.
    std::stable_sort(
        ranked.begin(), ranked.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
          const bool fa = a["meets"].get<bool>() && a["fits"].get<bool>();
          const bool fb = b["meets"].get<bool>() && b["fits"].get<bool>();
          if (fa != fb) return fa;
          const double ca = a["cost"].is_number() ? a["cost"].get<double>()
                                                  : std::numeric_limits<double>::infinity();
          const double cb = b["cost"].is_number() ? b["cost"].get<double>()
                                                  : std::numeric_limits<double>::infinity();
          return ca < cb;
        });
    for (std::size_t i = 0; i < ranked.size(); ++i) {
      ranked[i]["rank"] = i + 1;
      cheapest.push_back(ranked[i]);
    }
  }

  std::size_t evaluations = 0, failed = 0;
  for (const auto& [_, e] : cache.evaluations())
    if (e.done) ++evaluations, failed += !e.ok();
  nlohmann::json result = {
      {"deadlines_hz", spec.deadlines_hz},
      {"evaluations", evaluations},
      {"failed_evaluations", failed},
      {"object", spec.fixed_object ? "mesh" : "lattice"},
      {"lattice_n", spec.fixed_object ? nlohmann::json()
                                      : nlohmann::json{{"min", spec.min_n}, {"max", spec.max_n}}},
      {"cheapest_at_n", spec.fixed_object ? nlohmann::json() : nlohmann::json(spec.cheapest_at_n)},
      {"cost", spec.cost},
      {"runs", cache.runs()},
      {"largest", largest},
      {"cheapest", cheapest}};
  write_file_atomically((out / "feasibility.json").string(), result.dump(2) + "\n");

  // The same as CSV tables.
  // Columns: every setting any configuration has (listed points may differ in their keys).
  std::vector<std::string> keys;
  for (const SweepPoint& c : configs)
    for (const auto& [k, _] : c.columns)
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  std::string t = "";
  for (const auto& k : keys)
    t += csv_field(k) + ",";
  t += "deadline_hz,largest_n,largest_points,largest_elements,step_latency_s,max_haptic_rate_hz,"
       "timing_model,next_n,next_meets,note\n";
  for (const auto& row : largest) {
    for (const auto& k : keys)
      t += csv_cell(row["configuration"].value(k, nlohmann::json())) + ",";
    for (const char* f :
         {"deadline_hz", "largest_n", "largest_points", "largest_elements", "step_latency_s",
          "max_haptic_rate_hz", "timing_model", "next_n", "next_meets", "note"})
      t += csv_cell(row.value(f, nlohmann::json())) + (std::string(f) == "note" ? "\n" : ",");
  }
  write_file_atomically((out / "feasibility.csv").string(), t);
  t = "deadline_hz,rank,";
  for (const auto& k : keys)
    t += csv_field(k) + ",";
  t += "meets,fits,cost,step_latency_s,max_haptic_rate_hz,timing_model,note\n";
  for (const auto& row : cheapest) {
    t += csv_cell(row["deadline_hz"]) + "," + csv_cell(row["rank"]) + ",";
    for (const auto& k : keys)
      t += csv_cell(row["configuration"].value(k, nlohmann::json())) + ",";
    for (const char* f :
         {"meets", "fits", "cost", "step_latency_s", "max_haptic_rate_hz", "timing_model", "note"})
      t += csv_cell(row.value(f, nlohmann::json())) + (std::string(f) == "note" ? "\n" : ",");
  }
  write_file_atomically((out / "cheapest.csv").string(), t);
  return result;
}

}  // namespace rheosim::explore
