#include "platform/explore/wordlength.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>

#include "hw/numerics/operator_graph.hpp"
#include "hw/resources/resource_model.hpp"
#include "platform/explore/evaluation_cache.hpp"
#include "platform/explore/plots.hpp"
#include "platform/explore/sweep_runner.hpp"
#include "platform/platform_config.hpp"
#include "sw/device/device_abi.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/overrides.hpp"
#include "sw/util/format.hpp"

namespace rheosim::explore {

namespace fs = std::filesystem;

int integer_bits_for(double largest, double margin) {
  const double limit = std::abs(largest) * margin;
  int bits = 0;
  while (bits < 64 && std::ldexp(1.0, bits) <= limit)
    ++bits;
  return bits + 1;
}

namespace {

constexpr int kClasses = device::kFixedSignalCount;
constexpr int kMaxWidth = 64;  // m + n of one format

std::string class_name(int c) {
  return device::to_string(static_cast<device::FixedSignal>(c));
}

std::string q_format(int m, int n) {
  return "Q" + std::to_string(m) + "." + std::to_string(n);
}

struct Formats {
  int m[kClasses];
  int n[kClasses];
  // accelerator.fixed_point.operators: element-circuit operations refined ("Qm.n" by name).
  std::map<std::string, std::string> operators;
  int total_bits() const {
    int t = 0;
    for (int c = 0; c < kClasses; ++c)
      t += m[c] + n[c];
    return t;
  }
};

Settings fixed_settings(const Formats& f) {
  Settings s = {{"accelerator.number_format", "fixed"},
                {"accelerator.fixed_point.overflow", "saturate"}};
  for (int c = 0; c < kClasses; ++c)
    s.emplace_back("accelerator.fixed_point." + class_name(c), q_format(f.m[c], f.n[c]));
  for (const auto& [name, q] : f.operators)
    s.emplace_back("accelerator.fixed_point.operators." + name, q);
  return s;
}

hw::FixedPointConfig fixed_config(const Formats& f) {
  hw::FixedPointConfig config;
  for (int c = 0; c < kClasses; ++c)
    config.formats[c] = hw::FixedFormat{f.m[c], f.n[c]};
  for (const auto& [name, q] : f.operators)
    config.operators[name] = hw::FixedFormat::parse(q);
  return config;
}

// Whether `op` of the element circuit's graph `g` is a product taking the value `name` (an
// operation's result) as an operand.
bool product_takes(const hw::OperatorGraph& g, const hw::GraphOp& op, const std::string& name) {
  if (op.kind != hw::GraphOpKind::mul && op.kind != hw::GraphOpKind::mul_negated) return false;
  for (int k = 0; k < 2; ++k)
    if (op.operands[k] >= 0 && !g.is_input(op.operands[k]) && g.op_of(op.operands[k]).name == name)
      return true;
  return false;
}

// The DSP blocks of the element circuit's products that take the value `name` as an operand,
// under `fixed`.
std::uint64_t consumer_tiles(const std::string& name, const hw::FixedPointConfig& fixed,
                             const hw::DspShape& shape) {
  const hw::OperatorGraph& g = hw::element_circuit_graph();
  std::uint64_t tiles = 0;
  for (const hw::GraphOp& op : g.ops) {
    if (!product_takes(g, op, name)) continue;
    const hw::GraphOpWidths w = hw::graph_op_widths(g, op, fixed);
    tiles += hw::dsp_tiles(w.a_bits, w.b_bits, shape);
  }
  return tiles;
}

// The element circuit's refinable values that some product takes as an operand, in graph
// order: those whose width decides DSP blocks.
std::vector<std::string> product_operands() {
  const hw::OperatorGraph& g = hw::element_circuit_graph();
  std::vector<std::string> names;
  for (const hw::GraphOp& op : g.ops) {
    if (!op.refinable || std::find(names.begin(), names.end(), op.name) != names.end()) continue;
    if (std::any_of(g.ops.begin(), g.ops.end(),
                    [&](const hw::GraphOp& user) { return product_takes(g, user, op.name); }))
      names.push_back(op.name);
  }
  return names;
}

// The element circuit's multipliers under `fixed` and the DSP blocks each takes.
nlohmann::json element_multipliers(const hw::FixedPointConfig& fixed, const hw::DspShape& dsp) {
  nlohmann::json multipliers = nlohmann::json::array();
  const hw::OperatorGraph& graph = hw::element_circuit_graph();
  for (const hw::GraphOp& op : graph.ops) {
    if (op.kind != hw::GraphOpKind::mul && op.kind != hw::GraphOpKind::mul_negated) continue;
    if (op.component > 0) continue;  // a vector's components share one format
    const hw::GraphOpWidths w = hw::graph_op_widths(graph, op, fixed);
    multipliers.push_back({{"operation", op.name},
                           {"count", op.component < 0 ? 1 : 3},
                           {"bits", std::to_string(w.a_bits) + "x" + std::to_string(w.b_bits)},
                           {"dsp48e2_each", hw::dsp_tiles(w.a_bits, w.b_bits, dsp)}});
  }
  return multipliers;
}

std::uint64_t multiplier_tiles(const nlohmann::json& multipliers) {
  std::uint64_t t = 0;
  for (const auto& m : multipliers)
    t += m["count"].get<std::uint64_t>() * m["dsp48e2_each"].get<std::uint64_t>();
  return t;
}

// Evaluations run one thread each: N of them at once share the machine's cores.
const std::vector<std::string> kFixedArgs = {"--threads", "1"};
const std::vector<std::string> kRangeArgs = {"--ranges", "--threads", "1"};

const nlohmann::json& at(const nlohmann::json& j, const char* a, const char* b) {
  static const nlohmann::json null;
  if (!j.is_object() || !j.contains(a) || !j[a].is_object() || !j[a].contains(b)) return null;
  return j[a][b];
}

double position_error(const Evaluation& e) {
  const nlohmann::json& v = at(e.report, "numerics", "max_abs_position_error_m");
  return v.is_number() ? v.get<double>() : std::nan("");
}

std::uint64_t overflows(const Evaluation& e) {
  const nlohmann::json& v = at(e.report, "numerics", "overflows");
  return v.is_object() && v["total"].is_number() ? v["total"].get<std::uint64_t>() : 0;
}

// A run meets the budget when it finished, compared with the golden model, saturated nowhere
// and stayed within the budget. A run stopped early (below) did not finish: it missed.
bool meets(const Evaluation& e, double budget_m) {
  const double err = position_error(e);
  return e.ok() && overflows(e) == 0 && err <= budget_m;
}

// The fixed-point candidates stop at the first step that settles their miss: a position
// error beyond the budget, or a saturation. Such a report answers a later search over the
// same scenario too where it settles that search's miss as well: a saturation always, an error
// only where it is beyond that search's budget (a larger budget runs the candidate again).
RunVariant early_stops(double budget_m) {
  RunVariant v;
  v.args = {"--stop-beyond-position-m", nlohmann::json(budget_m).dump(), "--stop-at-saturation"};
  v.reusable = [budget_m](const nlohmann::json& report) {
    if (!report.is_object() || report.value("status", "") != "stopped") return true;
    const nlohmann::json& stop = report["stop"];
    if (!stop.is_object()) return false;
    if (stop.value("reason", "") == "saturation") return true;
    const nlohmann::json& err = stop["max_abs_position_error_m"];
    return err.is_number() && err.get<double>() > budget_m;
  };
  return v;
}

// Why an evaluation missed, for the CSV and messages.
std::string miss_reason(const Evaluation& e, double budget_m) {
  if (e.stopped() && e.report["stop"].is_object())
    return e.report["stop"].value("message", "stopped early");
  if (!e.ok()) return e.error;
  if (overflows(e) > 0) return std::to_string(overflows(e)) + " saturated results";
  const double err = position_error(e);
  if (std::isnan(err)) return "no position error in the report (check.every_steps = 0?)";
  if (err > budget_m) return "position error " + format_double(err) + " m > budget";
  return "";
}

struct Row {
  std::string role;
  Settings settings;
  std::vector<std::string> extra;
  std::optional<Formats> formats;  // none: the float64 range run
};

// One bisection over a class's fraction bits, the others at the start: the fewest that meet.
struct ClassSearch {
  int cls = 0;
  int good = 0;  // fewest known to meet
  int bad = -1;  // most known to miss (-1: none yet; 0 bits is the floor)
  std::optional<int> next() const {
    if (good - bad <= 1) return std::nullopt;
    return bad + (good - bad) / 2;
  }
};

}  // namespace

nlohmann::json run_wordlength(const WordLengthSpec& spec, const WordLengthOptions& o) {
  if (!(spec.budget_m > 0) || !std::isfinite(spec.budget_m))
    throw ConfigError("--budget-m: must be a finite length > 0 m, got " +
                      format_double(spec.budget_m));
  // Every kind of run checked before anything is written: the float64 range run and a fixed one.
  auto document_of = [&](const Settings& settings) {
    nlohmann::json document = spec.base;
    for (const auto& [key, value] : settings)
      apply_override(document, platform::canonical_override(key + "=" + value.dump()));
    return document;
  };
  const Settings range_settings = {{"accelerator.number_format", "float64"}};
  Formats probe{};
  for (int c = 0; c < kClasses; ++c)
    probe.m[c] = 16, probe.n[c] = 16;
  if (o.validate_point) {
    o.validate_point(document_of(range_settings));
    o.validate_point(document_of(fixed_settings(probe)));
  }

  const fs::path out = fs::absolute(o.out_dir);
  std::error_code ec;
  fs::create_directories(out / "evaluations", ec);
  if (ec) throw ConfigError("--out '" + summarize_text(o.out_dir, 4096) + "': " + ec.message());
  const DirectoryLock lock(out.string(), "rheosim wordlength " + summarize_text(spec.source, 300));
  const fs::path base_file = out / "base.json";
  {
    const nlohmann::json previous = read_json_file_or_null(base_file.string());
    if (previous.is_object() && previous != spec.base)
      throw ConfigError("'" + o.out_dir +
                        "' holds a search of a different scenario (or --set): use another --out");
    if (!previous.is_object()) write_file_atomically(base_file.string(), spec.base.dump(2) + "\n");
  }
  EvaluationCache cache((out / "evaluations").string(), {o.executable, "run", base_file.string()},
                        o.jobs, 'w');
  std::vector<Row> rows;  // every evaluation asked for, in order
  const auto start_time = std::chrono::steady_clock::now();
  std::size_t ran = 0;
  cache.on_ran([&](const Evaluation&, double) {
    ++ran;
    if (!o.progress) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    std::fprintf(stderr, "\rwordlength: %zu runs done, %zu running, %zu queued, %.0f s elapsed   ",
                 ran, cache.running(), cache.queued(), elapsed);
    std::fflush(stderr);
  });
  const RunVariant stops = early_stops(spec.budget_m);
  auto ask = [&](const std::string& role, const Formats* f, EvaluationCache::Then then) {
    Row row{role, f ? fixed_settings(*f) : range_settings, f ? kFixedArgs : kRangeArgs, {}};
    if (f) row.formats = *f;
    rows.push_back(row);
    cache.evaluate(row.settings, std::move(then), row.extra, f ? stops : RunVariant{});
  };
  auto result_of = [&](const Formats& f) { return cache.find(fixed_settings(f), kFixedArgs); };

  auto write_results = [&] {
    std::string t = "evaluation,role,status,meets_budget,max_abs_position_error_m,overflows";
    for (int c = 0; c < kClasses; ++c)
      t += "," + class_name(c);
    t += ",total_bits,operators,dsp,lut,note\n";
    std::map<std::string, bool> written;
    for (const Row& r : rows) {
      const Evaluation* e = cache.find(r.settings, r.extra);
      if (!e || written[e->dir]) continue;
      written[e->dir] = true;
      const nlohmann::json& resources = e->report.is_object() && e->report.contains("resources")
                                            ? e->report["resources"]
                                            : nlohmann::json();
      const double err = position_error(*e);
      t += csv_cell(fs::path(e->dir).filename().string()) + "," + csv_cell(r.role) + "," +
           (e->ok()        ? "ok"
            : e->stopped() ? "stopped"
                           : "error") +
           "," + (meets(*e, spec.budget_m) ? "true" : "false") + "," +
           (std::isnan(err) ? "" : csv_cell(err)) + "," + std::to_string(overflows(*e));
      for (int c = 0; c < kClasses; ++c)
        t += "," + (r.formats ? q_format(r.formats->m[c], r.formats->n[c]) : "float64");
      // The float64 run holds every class in a 64-bit word.
      t += "," + std::to_string(r.formats ? r.formats->total_bits() : kClasses * 64);
      std::string refined;
      if (r.formats)
        for (const auto& [name, q] : r.formats->operators)
          refined += (refined.empty() ? "" : " ") + name + "=" + q;
      t += "," + csv_cell(refined);
      t += "," + (resources.is_object() ? csv_cell(resources["dsp"]) : "");
      t += "," + (resources.is_object() ? csv_cell(resources["lut"]) : "");
      t += "," + csv_cell(r.formats ? miss_reason(*e, spec.budget_m) : e->error) + "\n";
    }
    write_file_atomically((out / "results.csv").string(), t);
  };

  // 1. Range analysis.
  nlohmann::json ranges;
  ask("range (float64)", nullptr, [&](const Evaluation& e) {
    if (e.ok()) ranges = at(e.report, "numerics", "ranges");
  });
  cache.run();
  write_results();
  if (!ranges.is_object() || !ranges["max_abs"].is_object()) {
    const Evaluation* e = cache.find(range_settings, kRangeArgs);
    throw std::runtime_error("the float64 range run of " + spec.source +
                             " failed: " + (e ? e->error : std::string("not run")) + " (see " +
                             (e ? e->dir : out.string()) + "/log.txt)");
  }
  Formats start{};
  nlohmann::json integer_bits = nlohmann::json::object();
  for (int c = 0; c < kClasses; ++c) {
    const nlohmann::json& largest = ranges["max_abs"][class_name(c)];
    start.m[c] = std::min(kMaxWidth, integer_bits_for(largest.get<double>(), spec.integer_margin));
    start.n[c] = std::max(0, std::min(spec.start_fraction_bits, kMaxWidth - start.m[c]));
    integer_bits[class_name(c)] = start.m[c];
  }

  // 2. The start must meet the budget, or nothing below it will.
  ask("start", &start, [](const Evaluation&) {});
  cache.run();
  write_results();
  const Evaluation* at_start = result_of(start);
  if (!meets(*at_start, spec.budget_m))
    throw std::runtime_error(
        "even the start formats (" + std::to_string(spec.start_fraction_bits) +
        " fraction bits where they fit) miss the budget of " + format_double(spec.budget_m) +
        " m: " + miss_reason(*at_start, spec.budget_m) + " (see " + at_start->dir + ")");

  // 3. One bisection per class, the others held at the start; they run side by side.
  std::vector<ClassSearch> searches(kClasses);
  std::function<void(ClassSearch&)> advance = [&](ClassSearch& s) {
    const std::optional<int> n = s.next();
    if (!n) return;
    Formats f = start;
    f.n[s.cls] = *n;
    ask("bisect " + class_name(s.cls), &f, [&, n, sp = &s](const Evaluation& e) {
      if (meets(e, spec.budget_m))
        sp->good = *n;
      else
        sp->bad = *n;
      advance(*sp);
    });
  };
  for (int c = 0; c < kClasses; ++c) {
    searches[c].cls = c;
    searches[c].good = start.n[c];
    advance(searches[c]);
  }
  cache.run();
  write_results();

  // 4. The combination, tightened a bit in every class while it misses.
  Formats answer = start;
  nlohmann::json alone = nlohmann::json::object();
  for (int c = 0; c < kClasses; ++c) {
    answer.n[c] = searches[c].good;
    alone[class_name(c)] = searches[c].good;
  }
  int tightened = 0;
  while (true) {
    ask(tightened == 0 ? "joint" : "joint +" + std::to_string(tightened), &answer,
        [](const Evaluation&) {});
    cache.run();
    if (meets(*result_of(answer), spec.budget_m)) break;
    bool widened = false;
    for (int c = 0; c < kClasses; ++c)
      if (answer.n[c] < start.n[c]) ++answer.n[c], widened = true;
    if (!widened) break;  // back at the start, which met: not reached
    ++tightened;
  }
  write_results();
  const hw::DspShape dsp = hw::CostTable::builtin().fixed_point.dsp_shape;
  const Formats class_answer = answer;

  // 5. Per operator (--per-operator), from the class answer: every refinable operation's integer
  // bits from its own range (its class's fraction bits, so nothing rounds differently unless
  // it saturates), one run; then, value by value in graph order, each operand of a product
  // narrowed to the widths that take its products onto fewer DSP blocks (the candidates of a
  // value side by side), the narrowest whose run meets kept. Every step is a run of all that
  // was kept before it: the answer is the last run that met.
  nlohmann::json operator_search = nullptr;
  if (spec.per_operator) {
    operator_search = nlohmann::json::object();
    const nlohmann::json& op_ranges = ranges["operators_max_abs"];
    const hw::OperatorGraph& g = hw::element_circuit_graph();
    Formats ranged = answer;
    nlohmann::json op_integer_bits = nlohmann::json::object();
    for (const std::string& name : hw::refinable_operator_names()) {
      if (!op_ranges.is_object() || !op_ranges.contains(name)) continue;
      const int v = g.find_first(name);
      const int cls = static_cast<int>(g.op_of(v).signal);
      const int m = integer_bits_for(op_ranges[name].get<double>(), spec.integer_margin);
      op_integer_bits[name] = m;
      if (m >= answer.m[cls]) continue;
      ranged.operators[name] = q_format(m, std::max(answer.n[cls], 2 - m));
    }
    operator_search["integer_bits"] = op_integer_bits;
    bool ranged_met = false;
    if (!ranged.operators.empty()) {
      ask("operators: integer bits", &ranged, [](const Evaluation&) {});
      cache.run();
      ranged_met = meets(*result_of(ranged), spec.budget_m);
      if (ranged_met) answer = ranged;
    }
    operator_search["integer_bits_met"] = ranged_met;
    nlohmann::json steps = nlohmann::json::array();
    for (const std::string& name : product_operands()) {
      const int v = g.find_first(name);
      const hw::FixedFormat now = hw::value_format(g, v, fixed_config(answer));
      const std::uint64_t tiles_now = consumer_tiles(name, fixed_config(answer), dsp);
      // The widest width of each smaller tile count, fewest tiles first.
      std::map<std::uint64_t, int> widest;
      for (int width = std::max(2, now.integer_bits); width < now.width(); ++width) {
        Formats f = answer;
        f.operators[name] = q_format(now.integer_bits, width - now.integer_bits);
        const std::uint64_t t = consumer_tiles(name, fixed_config(f), dsp);
        if (t < tiles_now) widest[t] = std::max(widest[t], width);
      }
      nlohmann::json step = {{"value", name},
                             {"format_before", now.to_string()},
                             {"dsp48e2_before", tiles_now},
                             {"candidates", nlohmann::json::array()}};
      std::vector<Formats> candidates;
      for (const auto& [t, width] : widest) {
        Formats f = answer;
        f.operators[name] = q_format(now.integer_bits, width - now.integer_bits);
        candidates.push_back(f);
        ask("operator " + name, &candidates.back(), [](const Evaluation&) {});
      }
      cache.run();
      bool kept = false;
      for (const Formats& f : candidates) {
        const Evaluation* e = result_of(f);
        const bool ok = e && meets(*e, spec.budget_m);
        step["candidates"].push_back({{"format", f.operators.at(name)},
                                      {"dsp48e2", consumer_tiles(name, fixed_config(f), dsp)},
                                      {"meets_budget", ok}});
        if (ok && !kept) answer = f, kept = true;  // the fewest tiles that met
      }
      step["format_after"] = hw::value_format(g, v, fixed_config(answer)).to_string();
      step["dsp48e2_after"] = consumer_tiles(name, fixed_config(answer), dsp);
      steps.push_back(step);
    }
    operator_search["steps"] = steps;
    write_results();
  }
  if (o.progress) std::fputc('\n', stderr);

  const Evaluation* final_run = result_of(answer);
  nlohmann::json formats = nlohmann::json::object(), start_formats = nlohmann::json::object();
  for (int c = 0; c < kClasses; ++c) {
    formats[class_name(c)] = q_format(answer.m[c], answer.n[c]);
    start_formats[class_name(c)] = q_format(start.m[c], start.n[c]);
  }
  const nlohmann::json& format = at(final_run->report, "numerics", "format");
  std::size_t evaluations = 0, reused = 0, stopped = 0;
  for (const auto& [_, e] : cache.evaluations())
    if (e.done) ++evaluations, reused += !e.ran, stopped += e.stopped();
  // The answer's element-circuit multipliers and the DSP blocks (27 x 18) each takes: where a
  // product lands on one or two blocks, and which to refine with
  // accelerator.fixed_point.operators where the error budget allows.
  const nlohmann::json multipliers = element_multipliers(fixed_config(answer), dsp);
  nlohmann::json refined = nlohmann::json::object();
  for (const auto& [name, q] : answer.operators)
    refined[name] = q;
  nlohmann::json result = {
      {"scenario", spec.source},
      {"budget_m", spec.budget_m},
      {"formats", formats},
      {"rounding", format.is_object() ? format["rounding"] : nlohmann::json()},
      {"overflow", "saturate"},
      {"total_bits", answer.total_bits()},
      {"max_abs_position_error_m", position_error(*final_run)},
      {"max_rel_force_error", at(final_run->report, "numerics", "max_rel_force_error")},
      {"overflows", overflows(*final_run)},
      {"resources", final_run->report["resources"]},
      {"operators", refined},
      {"element_multipliers", multipliers},
      {"element_multiplier_dsp48e2", multiplier_tiles(multipliers)},
      {"evaluation", fs::path(final_run->dir).filename().string()},
      {"integer_margin", spec.integer_margin},
      {"integer_bits", integer_bits},
      {"ranges", ranges},
      {"start_fraction_bits", spec.start_fraction_bits},
      {"start_formats", start_formats},
      {"fewest_fraction_bits_alone", alone},
      {"joint_tightening_bits", tightened},
      {"evaluations", evaluations},
      {"runs", cache.runs()},
      {"reused", reused},
      {"stopped_early", stopped}};
  if (spec.per_operator) {
    const nlohmann::json before = element_multipliers(fixed_config(class_answer), dsp);
    operator_search["element_multipliers_class_formats"] = before;
    operator_search["element_multiplier_dsp48e2_class_formats"] = multiplier_tiles(before);
    result["per_operator"] = operator_search;
  }
  write_file_atomically((out / "wordlength.json").string(), result.dump(2) + "\n");

  // Each evaluation is a run of its own: points, not a curve; the misses too (a stopped run's
  // error is where it stopped, at least that far off), and the answer circled.
  std::vector<PlotSpec> plots(2);
  for (PlotSpec& p : plots) {
    p.y = {"max_abs_position_error_m"};
    p.series = {"meets_budget"};
    p.series_titles = {
        {"meets_budget = true", "within the budget"},
        {"meets_budget = false", "beyond the budget (a run stopped at its first miss: at least)"}};
    p.statuses = {"ok", "stopped"};
    p.scatter = true;
    p.logy = true;
    p.ylabel = "largest |x - x_golden| [m]";
    p.reference_y = spec.budget_m;
    p.reference_label = "budget " + engineering_text(spec.budget_m, "m");
    p.marked_column = "evaluation";
    p.marked_value = fs::path(final_run->dir).filename().string();
    p.marked_label = "answer: " + std::to_string(answer.total_bits()) + " bits, " +
                     engineering_text(position_error(*final_run), "m") + " off";
  }
  plots[0].name = "error_vs_total_bits";
  plots[0].title = "Word-length search: position error against total bits";
  plots[0].x = "total_bits";
  plots[0].xlabel = "total bits (sum of the seven signal classes' widths)";
  plots[1].name = "error_vs_dsp";
  plots[1].title = "Word-length search: position error against DSP blocks";
  plots[1].x = "dsp";
  plots[1].xlabel = "DSP blocks (resource estimate)";
  // The device's DSP blocks, as the answer's estimate has it.
  const nlohmann::json fit = at(final_run->report, "resources", "fit");
  if (fit.is_object() && fit.contains("utilization") && fit["utilization"].value("dsp", 0.0) > 0 &&
      final_run->report["resources"].value("dsp", 0.0) > 0) {
    const double limit = std::round(final_run->report["resources"]["dsp"].get<double>() /
                                    fit["utilization"]["dsp"].get<double>());
    plots[1].reference_x = limit;
    plots[1].reference_x_label =
        fit.value("device", std::string("device")) + ": " + format_double(limit) + " DSP blocks";
  }
  const PlotFiles drawn =
      draw_plots(plots, (out / "results.csv").string(), (out / "plots").string());
  result["plots"] = drawn.images;
  write_file_atomically((out / "wordlength.json").string(), result.dump(2) + "\n");
  if (!drawn.failures.empty()) {
    std::string why;
    for (const std::string& f : drawn.failures)
      why += (why.empty() ? "" : "; ") + f;
    throw std::runtime_error("the search is done (" + (out / "wordlength.json").string() +
                             "), but " + why);
  }
  return result;
}

}  // namespace rheosim::explore
