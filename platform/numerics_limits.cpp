#include "platform/numerics_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rheosim::platform {

namespace {

std::string brief(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

}  // namespace

bool golden_summation_order(const PlatformConfig& config) {
  const hw::AcceleratorConfig& a = config.accelerator;
  if (a.fabric == hw::Fabric::spatial)
    return config.order == ElementOrder::input && a.adder_tree == hw::AdderTree::chain;
  return config.order == ElementOrder::input && !banks_sum_in_arrival_order(config);
}

bool banks_sum_in_arrival_order(const PlatformConfig& config) {
  const hw::AcceleratorConfig& a = config.accelerator;
  return a.fabric == hw::Fabric::banked && a.model == hw::TimingModel::structural &&
         a.hazard_control == hw::HazardControl::elastic;
}

std::string summation_order(const PlatformConfig& config) {
  const hw::AcceleratorConfig& a = config.accelerator;
  if (a.fabric == hw::Fabric::spatial)
    return a.adder_tree == hw::AdderTree::chain ? "table order (a chain of adders from +0)"
                                                : "balanced pairwise trees over the table order";
  if (banks_sum_in_arrival_order(config))
    return "the order the banks accepted the updates (elastic control), not the table order";
  if (a.hazard_control == hw::HazardControl::elastic)
    return "table order, from +0 (the analytic model's; an elastic design's banks sum in the "
           "order they accept the updates, which only the structural model has)";
  return "table order, from +0";
}

bool expects_bit_exact(const PlatformConfig& config) {
  return golden_summation_order(config) &&
         config.accelerator.number_format == hw::NumberFormat::float64;
}

double unit_roundoff(hw::NumberFormat format) {
  if (format == hw::NumberFormat::fixed) return 0.0;  // not relative: see numerics_limits
  return format == hw::NumberFormat::float32 ? std::numeric_limits<float>::epsilon() / 2.0
                                             : std::numeric_limits<double>::epsilon() / 2.0;
}

double largest_coordinate_m(const Scenario& scenario) {
  double largest = 0.0;
  for (const Vec3& p : scenario.object.position)
    for (int c = 0; c < 3; ++c)
      largest = std::max(largest, std::abs(p[c]));
  return largest;
}

std::size_t largest_point_degree(const Scenario& scenario) {
  std::vector<std::size_t> degree(scenario.object.node_count(), 0);
  for (const Element& e : scenario.object.elements) {
    ++degree[e.start];
    ++degree[e.end];
  }
  return degree.empty() ? 0 : *std::max_element(degree.begin(), degree.end());
}

NumericsLimits numerics_limits(const Scenario& scenario, const PlatformConfig& config) {
  NumericsLimits limits;
  const CheckSettings& check = config.check;
  if (!check.tolerance_m && !check.force_rel_tolerance && expects_bit_exact(config)) {
    limits.bit_exact = true;
    limits.basis = "bit-exact (the golden summation order in float64)";
    return limits;
  }
  const hw::NumberFormat format = config.accelerator.number_format;
  if (format == hw::NumberFormat::fixed && !check.tolerance_m && !check.force_rel_tolerance) {
    // A fixed-point format's error is whatever its fraction bits make it: there is no unit
    // roundoff to derive a default from, so only a budget the user gives is a verdict.
    limits.position_m = limits.force_rel = std::numeric_limits<double>::infinity();
    limits.basis =
        "none for fixed point: give check.tolerance_m (rheosim wordlength finds formats for it)";
    return limits;
  }
  const double u = unit_roundoff(format);
  const double steps = static_cast<double>(std::max<std::int64_t>(1, scenario.time.steps()));
  const double degree =
      static_cast<double>(std::max<std::size_t>(1, largest_point_degree(scenario)));
  // Fixed point has no default for the limit the user left out (u is 0 there): no limit.
  const double unlimited = std::numeric_limits<double>::infinity();
  const bool fixed = format == hw::NumberFormat::fixed;
  limits.position_m = check.tolerance_m ? *check.tolerance_m
                      : fixed           ? unlimited
                                        : 2.0 * steps * u * largest_coordinate_m(scenario);
  limits.force_rel = check.force_rel_tolerance ? *check.force_rel_tolerance
                     : fixed                   ? unlimited
                                               : steps * degree * u;
  const std::string format_name = hw::to_string(format);
  limits.basis = (check.tolerance_m ? "check.tolerance_m " + brief(limits.position_m)
                  : fixed           ? std::string("no position limit")
                                    : "tolerance_m 2 N u |x|max = " + brief(limits.position_m)) +
                 " m, " +
                 (check.force_rel_tolerance ? "check.force_rel_tolerance " + brief(limits.force_rel)
                  : fixed                   ? std::string("no force limit")
                                            : "force_rel N d u = " + brief(limits.force_rel)) +
                 " (N " + std::to_string(static_cast<std::int64_t>(steps)) + " steps, d " +
                 std::to_string(static_cast<std::int64_t>(degree)) + ", u of " + format_name + ")";
  return limits;
}

}  // namespace rheosim::platform
