#include "platform/resource_report.hpp"

#include <algorithm>
#include <stdexcept>

#include "sw/golden/element_table.hpp"
#include "sw/scenario/config_object.hpp"

namespace rheosim::platform {

hw::ObjectSize object_size(const Scenario& scenario, hw::AdderTree tree) {
  hw::ObjectSize size;
  size.points = scenario.object.node_count();
  size.elements = scenario.object.element_count();
  size.materials = std::max<std::size_t>(1, make_element_table(scenario.object).materials.size());
  for (std::uint32_t d : node_degrees(scenario.object)) {
    size.max_degree = std::max(size.max_degree, d);
    if (d > 0) size.adder_tree_adders += tree == hw::AdderTree::chain ? d : d - 1;
  }
  return size;
}

hw::Resources synthesized_resources(const SynthCounts& counts) {
  hw::Resources r;
  r.dsp = static_cast<double>(counts.dsp);
  r.lut = static_cast<double>(counts.lut + counts.srl);
  r.ff = static_cast<double>(counts.ff);
  auto cells = [&](const char* type) {
    const auto it = counts.cells.find(type);
    return it == counts.cells.end() ? 0.0 : static_cast<double>(it->second);
  };
  r.block_ram_bits = 18432.0 * cells("RAMB18E2") + 36864.0 * cells("RAMB36E2");
  return r;
}

nlohmann::json ResourceFigures::to_json() const {
  nlohmann::json report = estimate.to_json();
  report["fit"] = fit.to_json();
  if (synthesized) {
    report["basis"] = "synthesized";
    const nlohmann::json table = cost_table.to_json();
    for (const auto& [block, figures] : table["breakdown"].items())
      report["breakdown"][block]["cost_table"] = figures;
    report["cost_table"] = {{"dsp", table["dsp"]},
                            {"lut", table["lut"]},
                            {"ff", table["ff"]},
                            {"block_ram_bits", table["block_ram_bits"]},
                            {"fit", cost_table_fit.to_json()}};
    report["synthesis"] = synthesis;
  }
  return report;
}

ResourceFigures resource_figures(const Scenario& scenario, const PlatformConfig& config,
                                 const SynthesizedCircuits* synthesized) {
  try {
    const hw::CostTable costs = config.resources.cost_table.empty()
                                    ? hw::CostTable::builtin()
                                    : hw::CostTable::from_file(config.resources.cost_table);
    ResourceFigures figures;
    figures.estimate = estimate_resources(
        config.accelerator, object_size(scenario, config.accelerator.adder_tree), costs);
    figures.fit = fit_device(figures.estimate.total, costs, config.resources.device);
    if (synthesized) {
      figures.synthesized = true;
      figures.cost_table = figures.estimate;
      figures.cost_table_fit = figures.fit;
      figures.synthesis = synthesized->details;
      hw::ResourceEstimate& e = figures.estimate;
      e.element_circuits =
          synthesized->element_circuit * static_cast<double>(e.element_circuit_count);
      e.accumulation = synthesized->bank_adder * static_cast<double>(e.accumulator_adders);
      e.node_update = synthesized->node_update_lane * static_cast<double>(e.node_update_lanes);
      e.sum_parts();
      figures.fit = fit_device(e.total, costs, config.resources.device);
    }
    return figures;
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace rheosim::platform
