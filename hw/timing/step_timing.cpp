#include "hw/timing/step_timing.hpp"

#include <algorithm>

#include "sw/driver/issue_rules.hpp"

namespace rheosim::hw {

std::uint64_t node_update_cycles(std::size_t points, const AcceleratorConfig& config) {
  if (points == 0) return 0;
  const std::uint64_t lanes = config.node_update_lanes;
  return (points + lanes - 1) / lanes - 1 + config.node_update_latency_cycles;
}

std::uint32_t adder_tree_depth(std::uint32_t degree, AdderTree tree) {
  if (tree == AdderTree::chain) return degree;  // from +0, one adder per term
  std::uint32_t depth = 0;
  while ((1u << depth) < degree)
    ++depth;  // ceil(log2(degree))
  return depth;
}

StepTiming spatial_step_timing(std::size_t elements, std::size_t points, std::uint32_t max_degree,
                               const AcceleratorConfig& config) {
  StepTiming t;
  if (elements > 0) {
    t.elements_cycles = config.pipeline_depth_cycles;
    t.accumulate_cycles = std::uint64_t{adder_tree_depth(max_degree, config.adder_tree)} *
                          config.adder_latency_cycles;
    t.issue_span_cycles = config.initiation_interval;
    t.unit_utilization = 1.0;  // every circuit takes its one element per step
  }
  t.node_update_cycles = node_update_cycles(points, config);
  return t;
}

StepTiming banked_step_timing(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ends,
                              std::size_t points, const AcceleratorConfig& config,
                              std::vector<IssueTraceEvent>* trace) {
  StepTiming t;
  t.node_update_cycles = node_update_cycles(points, config);
  const std::size_t count = ends.size();
  if (count == 0) return t;
  const std::int64_t D = config.pipeline_depth_cycles;
  const std::uint64_t II = config.initiation_interval;
  const std::uint32_t P = config.element_units;

  // The shared issue rules (sw/driver/issue_rules.hpp), stepped cycle by cycle in order.
  issue::UnitPool units(P, config.initiation_interval);
  issue::ReadPorts ports(config.effective_node_read_ports());
  issue::HazardScoreboard hazards(points, config.adder_latency_cycles, config.banks);

  std::size_t next = 0;
  std::int64_t cycle = 0, last_issue = 0, last_write = 0;
  IssueTraceEvent previous{~0ull, ~0u, ~0u};
  while (next < count) {
    std::uint32_t free_units = units.free_units(cycle);
    ports.begin_cycle();
    std::uint32_t issued = 0;
    issue::Block stall = issue::Block::none;
    while (next < count && free_units > 0) {
      const auto [s, e] = ends[next];
      const std::int64_t u = cycle + D;  // start-point update cycle
      stall = ports.fits(2) ? hazards.check(s, e, u) : issue::Block::memory_port;
      if (stall != issue::Block::none) break;
      last_write = std::max(last_write, hazards.claim(s, e, u));
      ports.take(2);
      units.take(cycle);
      --free_units;
      ++issued;
      ++next;
      last_issue = cycle;
    }
    // A cycle with a free unit and a blocked head is a stall of the in-order stream.
    if (stall == issue::Block::memory_port) ++t.stalls.memory_port;
    if (stall == issue::Block::raw_hazard) ++t.stalls.raw_hazard;
    if (stall == issue::Block::bank_conflict) ++t.stalls.bank_conflict;
    const auto code = static_cast<std::uint32_t>(stall);
    if (trace && (issued != previous.issued || code != previous.stall)) {
      previous = {static_cast<std::uint64_t>(cycle), issued, code};
      trace->push_back(previous);
    }
    if (stall == issue::Block::none && free_units == 0 && next < count) {
      // Every unit busy: no stall, skip to the cycle the first one frees up.
      const std::int64_t soonest = units.next_free();
      if (trace && soonest > cycle + 1) {
        previous = {static_cast<std::uint64_t>(cycle + 1), 0, 0};
        trace->push_back(previous);
      }
      cycle = std::max(cycle + 1, soonest);
    } else {
      ++cycle;
    }
  }
  if (trace) trace->push_back({static_cast<std::uint64_t>(cycle), 0, 0});
  t.elements_cycles = static_cast<std::uint64_t>(last_issue + D);
  t.accumulate_cycles =
      last_write > last_issue + D ? static_cast<std::uint64_t>(last_write) - t.elements_cycles : 0;
  t.issue_span_cycles = static_cast<std::uint64_t>(last_issue) + II;
  t.unit_utilization = static_cast<double>(count) * static_cast<double>(II) /
                       (static_cast<double>(P) * static_cast<double>(t.issue_span_cycles));
  return t;
}

}  // namespace rheosim::hw
