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

nlohmann::json ResourceFigures::to_json() const {
  nlohmann::json report = estimate.to_json();
  report["fit"] = fit.to_json();
  return report;
}

ResourceFigures resource_figures(const Scenario& scenario, const PlatformConfig& config) {
  try {
    const hw::CostTable costs = config.resources.cost_table.empty()
                                    ? hw::CostTable::builtin()
                                    : hw::CostTable::from_file(config.resources.cost_table);
    ResourceFigures figures;
    figures.estimate = estimate_resources(
        config.accelerator, object_size(scenario, config.accelerator.adder_tree), costs);
    figures.fit = fit_device(figures.estimate.total, costs, config.resources.device);
    return figures;
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace rheosim::platform
