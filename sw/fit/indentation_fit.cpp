#include "sw/fit/indentation_fit.hpp"

#include <algorithm>
#include <cmath>

#include "sw/golden/golden_model.hpp"
#include "sw/model/lattice.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim {

namespace {

const nlohmann::json* child(const nlohmann::json& node, const std::string& key) {
  return node.is_object() && node.contains(key) ? &node[key] : nullptr;
}

std::string dotted(const std::vector<std::string>& path) {
  std::string s;
  for (const std::string& key : path)
    s += (s.empty() ? "" : ".") + key;
  return s;
}

const nlohmann::json& at(const nlohmann::json& document, const std::vector<std::string>& path) {
  const nlohmann::json* node = &document;
  for (const std::string& key : path)
    node = &(*node)[key];
  return *node;
}

}  // namespace

std::vector<std::string> fitted_material_path(const nlohmann::json& document,
                                              const std::string& group) {
  const nlohmann::json* object = child(document, "object");
  const nlohmann::json* lattice = object ? child(*object, "lattice") : nullptr;
  const nlohmann::json* mesh = object ? child(*object, "mesh") : nullptr;
  if (lattice) {
    if (!group.empty())
      throw ConfigError("--material-group '" + group +
                        "': the scenario's object is a lattice, whose one material is fitted");
    const nlohmann::json* material = child(*lattice, "material");
    if (!material || !material->is_object())
      throw ConfigError("object.lattice.material: missing or not an object");
    return {"object", "lattice", "material"};
  }
  const nlohmann::json* materials = mesh ? child(*mesh, "materials") : nullptr;
  if (!materials || !materials->is_object() || materials->empty())
    throw ConfigError(
        "object: an indentation fit fits object.lattice.material or one entry of "
        "object.mesh.materials; the scenario has neither");
  std::string names;
  for (const auto& [name, value] : materials->items())
    names += (names.empty() ? "" : ", ") + name;
  if (group.empty()) {
    if (materials->size() > 1)
      throw ConfigError("object.mesh.materials: the mesh has " + std::to_string(materials->size()) +
                        " materials (" + names +
                        "); an indentation fit fits one: choose it with --material-group");
    return {"object", "mesh", "materials", materials->begin().key()};
  }
  if (!materials->contains(group))
    throw ConfigError("--material-group '" + group + "': not in object.mesh.materials (" + names +
                      ")");
  return {"object", "mesh", "materials", group};
}

namespace {

Scenario scenario_with(const nlohmann::json& document, const std::vector<std::string>& path,
                       const ThreeElementParams& p) {
  nlohmann::json trial = document;
  nlohmann::json* node = &trial;
  for (const std::string& key : path)
    node = &(*node)[key];
  nlohmann::json& material = *node;
  material["k1"] = p.k1;
  material["c1"] = p.c1;
  material["c2"] = p.c2;
  // Only the physical sections matter here; the caller has checked the whole document.
  return read_scenario(ConfigObject(trial, ""));
}

}  // namespace

std::vector<double> simulate_indenter_force(const nlohmann::json& document,
                                            const ThreeElementParams& p,
                                            const std::vector<double>& t_s,
                                            const std::string& material_group) {
  const Scenario scenario =
      scenario_with(document, fitted_material_path(document, material_group), p);
  GoldenModel model(scenario);
  const std::int64_t steps = scenario.time.steps();
  std::vector<double> times, forces;
  times.reserve(static_cast<std::size_t>(steps) + 1);
  forces.reserve(static_cast<std::size_t>(steps) + 1);
  for (std::int64_t n = 0; n < steps; ++n) {
    times.push_back(model.time_s());
    model.step();  // its rates are those at the step's start, as a probe reports them
    forces.push_back(model.indenter_reaction_N());
  }
  model.evaluate_rates();
  times.push_back(model.time_s());
  forces.push_back(model.indenter_reaction_N());
  std::vector<double> out;
  out.reserve(t_s.size());
  for (double t : t_s) {
    const auto it = std::upper_bound(times.begin(), times.end(), t);
    if (it == times.begin()) {
      out.push_back(forces.front());
    } else if (it == times.end()) {
      out.push_back(forces.back());
    } else {
      const std::size_t j = static_cast<std::size_t>(it - times.begin());
      const double w = (t - times[j - 1]) / (times[j] - times[j - 1]);
      out.push_back(forces[j - 1] + w * (forces[j] - forces[j - 1]));
    }
  }
  return out;
}

IndentationFit fit_indentation(const nlohmann::json& document, const MeasuredCurve& curve,
                               const std::string& material_group) {
  const std::vector<std::string> path = fitted_material_path(document, material_group);
  const nlohmann::json& material = at(document, path);
  const Scenario base = read_scenario(ConfigObject(document, ""));
  if (!base.indenter)
    throw ConfigError(
        "loads: the scenario has no indenter; an indentation curve is the force "
        "on one");
  IndentationFit result;
  result.material_key = dotted(path);
  result.damper_share = material.value("damper_share", Material{}.damper_share);
  // The run's last sample is at steps * dt, which may differ from duration_s in the last bits.
  const double end_s = base.time.time_of_step(base.time.steps()) + 0.5 * base.time.dt_s;
  MeasuredCurve used = curve;
  used.t_s.clear(), used.force_N.clear(), used.displacement_m.clear(), used.line.clear();
  for (std::size_t i = 0; i < curve.size(); ++i) {
    if (curve.t_s[i] > end_s) {
      ++result.samples_beyond;
      continue;
    }
    used.t_s.push_back(curve.t_s[i]);
    used.force_N.push_back(curve.force_N[i]);
    used.displacement_m.push_back(curve.displacement_m[i]);
    used.line.push_back(curve.line[i]);
    if (curve.t_s[i] < base.indenter->release_s)
      result.max_displacement_mismatch_m = std::max(
          result.max_displacement_mismatch_m,
          std::abs(curve.displacement_m[i] - base.indenter->displacement_at(curve.t_s[i])));
  }
  for (const PathPoint& point : base.indenter->path)
    result.path_max_m = std::max(result.path_max_m, std::abs(point.displacement_m));
  result.samples_used = used.size();
  if (used.size() < 6)
    throw CurveError(curve.source + ": " + std::to_string(used.size()) +
                     " sample(s) lie within the scenario's time.duration_s = " +
                     format_double(base.time.duration_s) +
                     " s; the fit needs at least 6 (lengthen the run "
                     "with --set time.duration_s=...)");

  const ThreeElementParams start{material.value("k1", 1.0), material.value("c1", 1.0),
                                 material.value("c2", 1.0)};
  PositiveFitProblem problem;
  problem.names = {"k1", "c1", "c2"};
  problem.units = {"N/m", "N s/m", "N s/m"};
  problem.measured = Eigen::Map<const Eigen::VectorXd>(used.force_N.data(),
                                                       static_cast<Eigen::Index>(used.size()));
  std::size_t simulations = 0;
  problem.model = [&](const Eigen::VectorXd& p) {
    ++simulations;
    const std::vector<double> f =
        simulate_indenter_force(document, {p[0], p[1], p[2]}, used.t_s, material_group);
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(f.data(), static_cast<Eigen::Index>(f.size())));
  };
  // Every golden run costs a whole simulation: two starts, and a modest evaluation limit.
  problem.max_evaluations = 120;
  problem.difference_step = 1e-4;
  Eigen::VectorXd s0(3);
  s0 << start.k1, start.c1, start.c2;
  problem.starts.push_back(s0);
  // Forces scale with the material when the motion is imposed: scaling k1, c1, c2 together by
  // the ratio of the peaks is a second start close to the right magnitude.
  const Eigen::VectorXd simulated = problem.model(s0);
  const double measured_peak = problem.measured.cwiseAbs().maxCoeff();
  const double simulated_peak = simulated.cwiseAbs().maxCoeff();
  if (measured_peak > 0 && simulated_peak > 0) {
    const double ratio = measured_peak / simulated_peak;
    if (std::abs(std::log(ratio)) > 0.05) problem.starts.push_back(s0 * ratio);
  }
  result.fit = fit_positive_parameters(problem);
  result.simulations = simulations;
  return result;
}

}  // namespace rheosim
