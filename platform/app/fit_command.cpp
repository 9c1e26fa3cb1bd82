#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/app/commands.hpp"
#include "platform/app/scenario_inputs.hpp"
#include "platform/explore/plots.hpp"
#include "sw/fit/indentation_fit.hpp"
#include "sw/fit/three_element_fit.hpp"
#include "sw/golden/step_rules.hpp"
#include "sw/io/output_set.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/memory_budget.hpp"

namespace rheosim::app {

namespace {

struct FitArgs {
  std::string data;
  std::string model;
  std::string test;  // "" : inferred
  std::string scenario;
  std::string material_group;  // a mesh scenario's material fitted (indentation)
  std::vector<std::string> overrides;
  std::string out_dir;
  bool quiet = false;
  std::optional<double> max_memory_mb;
};

// A finite number, or null where the value is unbounded (JSON has no infinity).
nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nullptr;
}

nlohmann::json parameters_json(const FitResult& fit) {
  nlohmann::json out = nlohmann::json::object();
  for (const ParameterEstimate& e : fit.parameters) {
    nlohmann::json p = {{"value", e.value},
                        {"unit", e.unit},
                        {"sigma_log", finite_or_null(e.sigma_log)},
                        {"ci95", {finite_or_null(e.ci_low), finite_or_null(e.ci_high)}},
                        {"identifiable", e.identifiable},
                        {"at_bound", e.at_bound}};
    if (!e.note.empty()) p["note"] = e.note;
    out[e.name] = p;
  }
  return out;
}

nlohmann::json range_json(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

void print_summary(const FitArgs& args, CurveTest test, const FitResult& fit,
                   const std::string& unit) {
  std::printf("rheosim fit: %s (%s, %zu samples): %s\n", args.data.c_str(), to_string(test),
              fit.samples, fit.poor_fit ? "POOR FIT" : "good fit");
  for (const std::string& why : fit.poor_reasons)
    std::printf("  poor: %s\n", why.c_str());
  for (const ParameterEstimate& e : fit.parameters) {
    if (e.identifiable)
      std::printf("  %-3s = %-12.6g %-6s 95%% CI [%.6g, %.6g]\n", e.name.c_str(), e.value,
                  e.unit.c_str(), e.ci_low, e.ci_high);
    else
      std::printf("  %-3s   not identifiable (estimate %.3g %s): %s\n", e.name.c_str(), e.value,
                  e.unit.c_str(), e.note.c_str());
  }
  std::printf("  RMS residual %.3g %s (%.2f %% of the range), R^2 %.6f, runs z %.2f%s\n", fit.rms,
              unit.c_str(), 100 * fit.normalized_rms, fit.r_squared, fit.runs_z,
              fit.structured ? " (structured)" : "");
  // An optimizer that stopped short may still be near the optimum; the user should know.
  if (fit.optimizer_status.rfind("stopped", 0) == 0)
    std::printf("  optimizer %s\n", fit.optimizer_status.c_str());
}

// The files of a fit in --out; fit.json, written last, says the set is complete.
const std::vector<std::string>& fit_files() {
  static const std::vector<std::string> files = {"fit.json", "fit.csv", "material.json", "fit.dat",
                                                 "fit.gp",   "fit.log", "fit.png",       "fit.svg"};
  return files;
}

int run(const FitArgs& args) {
  const bool has_scenario = !args.scenario.empty();
  CurveTest test = args.test == "relaxation" ? CurveTest::relaxation : CurveTest::creep;
  bool inferred = false;
  if (args.test == "indentation" || (args.test.empty() && has_scenario)) {
    test = CurveTest::indentation;
    if (!has_scenario) {
      std::cerr << "rheosim fit: --test indentation: needs --scenario S.json (the indenter and "
                   "the object the curve was measured on)\n";
      return kExitBadInput;
    }
  } else if (has_scenario) {
    std::cerr << "rheosim fit: --scenario: only an indentation curve is fitted on a scenario; "
                 "--test "
              << args.test << " fits one element\n";
    return kExitBadInput;
  } else if (!args.material_group.empty()) {
    std::cerr << "rheosim fit: --material-group: names a material of a --scenario's mesh, and "
                 "no scenario is given\n";
    return kExitBadInput;
  } else if (!args.overrides.empty()) {
    std::cerr << "rheosim fit: --set: overrides apply to a --scenario, and none is given\n";
    return kExitBadInput;
  }
  std::optional<ScenarioInputs> in;
  if (test == CurveTest::indentation) {
    set_memory_budget(make_memory_budget(kGoldenMemoryCost, args.max_memory_mb));
    in = read_scenario_inputs("fit", args.scenario, args.overrides);
    if (!in) return kExitBadInput;
  }
  MeasuredCurve curve;
  try {
    // Two samples per parameter at least: n - p degrees of freedom for the residual variance.
    curve = read_measured_curve(args.data, 6);
  } catch (const CurveError& e) {
    std::cerr << "rheosim fit: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (test != CurveTest::indentation && args.test.empty()) {
    test = guess_test(curve);
    inferred = true;
  }
  if (!prepare_output_dir("fit", args.out_dir, fit_files())) return kExitBadInput;

  FitResult fit;
  std::vector<double> t_used, measured;
  nlohmann::json material;
  // Where the snippet goes: a lattice's material for creep and relaxation fits too.
  std::string material_key = "object.lattice.material";
  nlohmann::json report = {{"tool", "rheosim fit"},
                           {"model", args.model},
                           {"test", to_string(test)},
                           {"test_inferred", inferred}};
  try {
    if (test == CurveTest::indentation) {
      const IndentationFit r = fit_indentation(in->document, curve, args.material_group);
      material_key = r.material_key;
      fit = r.fit;
      for (std::size_t i = 0; i < curve.size() && t_used.size() < r.samples_used; ++i)
        t_used.push_back(curve.t_s[i]), measured.push_back(curve.force_N[i]);
      report["indentation"] = {{"scenario", args.scenario},
                               {"overrides", args.overrides},
                               {"material_key", r.material_key},
                               {"samples_used", r.samples_used},
                               {"samples_after_duration", r.samples_beyond},
                               {"max_displacement_mismatch_m", r.max_displacement_mismatch_m},
                               {"path_max_displacement_m", r.path_max_m},
                               {"simulations", r.simulations}};
      if (r.samples_beyond > 0)
        std::cerr << "rheosim fit: " << r.samples_beyond
                  << " sample(s) after the scenario's time.duration_s are left out\n";
      if (r.max_displacement_mismatch_m > 0.05 * r.path_max_m)
        std::cerr << "rheosim fit: warning: the curve's displacement_m differs from the "
                     "scenario's indenter path by up to "
                  << r.max_displacement_mismatch_m
                  << " m (more than 5 % of the path): was it measured on this scenario?\n";
      const ThreeElementParams p = three_element_params(fit);
      material = {{"k1", p.k1}, {"c1", p.c1}, {"c2", p.c2}, {"damper_share", r.damper_share}};
    } else {
      fit = fit_three_element(test, curve);
      t_used = curve.t_s;
      measured = fitted_values(test, curve);
      const ThreeElementParams p = three_element_params(fit);
      material = {{"k1", p.k1}, {"c1", p.c1}, {"c2", p.c2}};
    }
  } catch (const ConfigError& e) {
    std::cerr << "rheosim fit: " << args.scenario << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const CurveError& e) {
    std::cerr << "rheosim fit: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const SimulationError& e) {
    std::cerr << "rheosim fit: " << args.scenario
              << ": the scenario's own material fails: " << e.what() << "\n";
    return kExitRunFailed;
  }

  const std::string column = fitted_column(test, curve);
  const std::string unit = test == CurveTest::creep ? "m" : "N";
  report["data"] = {{"file", args.data},
                    {"samples", curve.size()},
                    {"t_s", {curve.t_s.front(), curve.t_s.back()}},
                    {"force_column", curve.force_column},
                    {"force_range_N", range_json(curve.force_N)},
                    {"displacement_range_m", range_json(curve.displacement_m)},
                    {"fitted_column", column}};
  report["parameters"] = parameters_json(fit);
  report["residual"] = {{"unit", unit},
                        {"rms", fit.rms},
                        {"normalized_rms", fit.normalized_rms},
                        {"r_squared", fit.r_squared},
                        {"rss", fit.rss},
                        {"data_range", fit.data_range},
                        {"runs", fit.runs},
                        {"runs_expected", fit.runs_expected},
                        {"runs_z", finite_or_null(fit.runs_z)},
                        {"structured", fit.structured}};
  report["verdict"] = fit.poor_fit ? "poor fit" : "good fit";
  report["poor_fit_reasons"] = fit.poor_reasons;
  report["criterion"] =
      "poor fit when R^2 < 0.99, or RMS residual > 5 % of the data range, or the residual signs "
      "are structured (runs test z < -3) with RMS > 1 % of the range";
  report["optimizer"] = {{"method", "Levenberg-Marquardt (Eigen) in log parameters"},
                         {"starts", fit.starts_tried},
                         {"best_start", fit.best_start},
                         {"evaluations", fit.evaluations},
                         {"status", fit.optimizer_status}};
  report["material"] = material;

  // A fit's files appear together or not at all (OutputSet): written in a staging folder,
  // moved into --out with fit.json last, after an earlier fit's are gone.
  try {
    OutputSet set(args.out_dir, fit_files(), "fit.json");
    try {
      {
        CsvStream csv(set.path("fit.csv"), "t_s," + csv_field("measured_" + column) + "," +
                                               csv_field("fitted_" + column) + ",residual");
        for (Eigen::Index i = 0; i < fit.fitted.size(); ++i)
          csv.row({t_used[static_cast<std::size_t>(i)], measured[static_cast<std::size_t>(i)],
                   fit.fitted[i], fit.residual[i]});
        csv.commit();
      }
      write_file_atomically(set.path("material.json"), material.dump(2) + "\n");
      std::vector<double> fitted(fit.fitted.data(), fit.fitted.data() + fit.fitted.size());
      const explore::PlotFiles plots =
          explore::draw_fit_plot(set.staging(), "fit",
                                 std::string("three-element ") + to_string(test) + " fit of " +
                                     args.data + (fit.poor_fit ? " (POOR FIT)" : ""),
                                 column, t_used, measured, fitted);
      if (!plots.failures.empty()) throw std::runtime_error(plots.failures.front());
      report["files"] = {"fit.json", "fit.csv", "material.json"};
      for (const std::string& p : plots.images)
        report["files"].push_back(p.substr(p.rfind('/') + 1));
      write_file_atomically(set.path("fit.json"), report.dump(2) + "\n");
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(set.in_final_terms(e.what()) +
                               "; no file of this fit was written, --out keeps what it held");
    }
    set.publish();
  } catch (const std::runtime_error& e) {
    std::cerr << "rheosim fit: " << e.what() << "\n";
    return kExitRunFailed;
  }
  if (!args.quiet) {
    print_summary(args, test, fit, unit);
    if (inferred)
      std::printf("  (test inferred from the curve: the %s is held; give --test to choose)\n",
                  test == CurveTest::creep ? "force" : "displacement");
    std::printf("  scenario snippet for %s: %s/material.json\n", material_key.c_str(),
                args.out_dir.c_str());
    std::printf("  results in %s/fit.json, fit.csv and fit.png\n", args.out_dir.c_str());
  }
  return kExitOk;
}

}  // namespace

void add_fit_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit", "Fit a material (k1, c1, c2) to a measured force/displacement/time curve");
  cmd->add_option("data", args->data, "CSV with columns t_s, force_N, displacement_m")->required();
  cmd->add_option("--model", args->model, "The element model fitted")
      ->required()
      ->check(CLI::IsMember({"three-element"}));
  cmd->add_option("--test", args->test,
                  "creep (force held, displacement fitted), relaxation (displacement imposed, "
                  "force fitted) or indentation (a scenario's indenter force fitted); default: "
                  "indentation with --scenario, else inferred from which column is held")
      ->check(CLI::IsMember({"creep", "relaxation", "indentation"}));
  cmd->add_option("--scenario", args->scenario,
                  "Scenario the indentation curve was measured on; its object.lattice.material "
                  "is fitted");
  cmd->add_option("--material-group", args->material_group,
                  "The mesh material group an indentation fit fits (object.mesh.materials."
                  "<group>); needed when the mesh has several");
  cmd->add_option("--set", args->overrides,
                  "Override a value of the --scenario: dotted.key=value (e.g. time.duration_s)")
      ->type_name("KEY=VALUE");
  cmd->add_option("--out", args->out_dir,
                  "Directory for fit.json, fit.csv, fit.png/.svg and material.json")
      ->required();
  add_memory_option(cmd, args->max_memory_mb);
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing but errors");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace rheosim::app
