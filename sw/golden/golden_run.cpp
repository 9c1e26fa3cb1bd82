#include "sw/golden/golden_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>

#include "sw/golden/golden_model.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/util/interrupt.hpp"
#include "sw/util/progress.hpp"
#include "sw/util/version.hpp"

namespace rheosim {

nlohmann::json lattice_summary(const Scenario& scenario) {
  const std::vector<std::uint32_t> degree = node_degrees(scenario.object);
  return {{"nodes", scenario.object.node_count()},
          {"elements", scenario.object.element_count()},
          {"max_degree", degree.empty() ? 0u : *std::max_element(degree.begin(), degree.end())},
          {"fixed_nodes", scenario.fixed_nodes.size()}};
}

nlohmann::json object_summary(const Scenario& scenario) {
  std::map<std::uint32_t, std::size_t> counts;
  for (std::uint32_t d : node_degrees(scenario.object))
    ++counts[d];
  nlohmann::json histogram = nlohmann::json::object();
  for (const auto& [degree, count] : counts)
    histogram[std::to_string(degree)] = count;
  nlohmann::json summary = {{"kind", scenario.object_kind}, {"degree_histogram", histogram}};
  if (scenario.mesh) {
    nlohmann::json groups = nlohmann::json::object();
    for (const auto& [name, members] : scenario.object.point_groups)
      groups[name] = members.size();
    summary["mesh"] = {
        {"file", scenario.mesh->file},           {"tetrahedra", scenario.mesh->tetrahedra},
        {"hexahedra", scenario.mesh->hexahedra}, {"volume_m3", scenario.mesh->volume_m3},
        {"mass_kg", scenario.mesh->mass_kg},     {"group_points", groups}};
  }
  return summary;
}

std::string degree_histogram_text(const nlohmann::json& histogram) {
  std::vector<std::pair<long, std::string>> rows;
  if (histogram.is_object())
    for (auto it = histogram.begin(); it != histogram.end(); ++it)
      rows.emplace_back(std::strtol(it.key().c_str(), nullptr, 10),
                        it.key() + ": " + it.value().dump());
  std::sort(rows.begin(), rows.end());
  std::string text;
  for (const auto& [degree, row] : rows)
    text += (text.empty() ? "" : ", ") + row;
  return text;
}

nlohmann::json run_golden(const Scenario& scenario, const GoldenRunOptions& options,
                          const nlohmann::json& scenario_document) {
  GoldenModel model(scenario, {options.threads});
  RunRecorder recorder(options.out_dir, scenario);
  const std::int64_t steps = scenario.time.steps();
  const std::int64_t probe_every = scenario.probe_every_steps();
  const std::int64_t frames_every = scenario.output.frames_every_steps;
  ProgressMeter progress("golden", steps, scenario.time.dt_s, options.progress,
                         options.progress_interval_s);

  nlohmann::json report = {{"tool", "rheosim golden"},
                           {"version", version()},
                           {"source_commit", source_commit()},
                           {"scenario", scenario.name},
                           {"lattice", lattice_summary(scenario)},
                           {"object", object_summary(scenario)},
                           {"steps", steps},
                           {"time",
                            {{"dt_s", scenario.time.dt_s},
                             {"duration_s", scenario.time.duration_s},
                             {"integrator", to_string(scenario.time.integrator)}}}};
  const auto start = std::chrono::steady_clock::now();
  int stopped_by = 0;
  try {
    for (std::int64_t n = 0; n < steps; ++n) {
      if (options.stop_signal && (stopped_by = options.stop_signal()) != 0) break;
      if (frames_every > 0 && n % frames_every == 0)
        recorder.frame(model.time_s(), model.element_table().elements, model.positions(),
                       model.velocities(), model.damper_lengths());
      const bool probe = n % probe_every == 0;
      const double displacement = probe ? model.indenter_displacement_m() : 0.0;
      const double t = model.time_s();
      model.step();
      if (probe) recorder.probe(t, displacement, model.indenter_reaction_N());
      progress.update(n + 1);
    }
    progress.finish(model.step_index());
    // A last sample at the end of the run: the residual is what remains here.
    model.evaluate_rates();
    recorder.probe(model.time_s(), model.indenter_displacement_m(), model.indenter_reaction_N());
    if (frames_every > 0)
      recorder.frame(model.time_s(), model.element_table().elements, model.positions(),
                     model.velocities(), model.damper_lengths());
    recorder.final_state(model.element_table().elements, model.positions(), model.velocities(),
                         model.damper_lengths(), model.engine().pool());
    report["status"] = stopped_by ? "interrupted" : "ok";
    if (stopped_by) report["interrupted_by"] = signal_name(stopped_by);
  } catch (const SimulationError& e) {
    report["status"] = "error";
    report["error"] = e.what();
    report["error_step"] = e.step;
    report["error_time_s"] = e.t_s;
  } catch (const OutputError& e) {  // a full disk: the run stops, its report says which file
    report["status"] = "error";
    report["error"] = e.what();
    report["error_step"] = model.step_index();
    report["error_time_s"] = model.time_s();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double done = static_cast<double>(model.step_index());
  report["steps_done"] = model.step_index();
  report["wall"] = {{"seconds", wall},
                    {"threads", model.engine().threads()},
                    {"threads_requested", options.threads},
                    {"simd", model.engine().uses_simd() ? "avx2" : "scalar"},
                    {"steps_per_s", wall > 0 ? done / wall : 0.0},
                    {"element_evaluations_per_s",
                     wall > 0 ? static_cast<double>(model.element_evaluations()) / wall : 0.0}};
  if (scenario.indenter) report["indenter"] = recorder.indenter_summary();
  report["config"] = options.config;
  report["scenario_document"] = scenario_document;
  recorder.report(report);
  const std::string status = report.value("status", "");
  if (!recorder.output_error().empty() && (status == "ok" || status == "interrupted")) {
    report["status"] = "error";  // as report.json says
    report["error"] = recorder.output_error();
  }
  return report;
}

}  // namespace rheosim
