#include "sw/driver/element_schedule.hpp"

#include <algorithm>
#include <numeric>

#include "sw/driver/issue_rules.hpp"

namespace rheosim {

namespace {

// Colour of each element: the smallest colour not yet used at either of its points.
std::vector<std::uint32_t> greedy_colors(const std::vector<ElementRecord>& elements,
                                         std::size_t points, std::uint32_t& color_count) {
  std::vector<std::vector<std::uint32_t>> used(points);  // colours taken at each point
  std::vector<std::uint32_t> color(elements.size());
  color_count = 0;
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const auto& a = used[elements[k].start];
    const auto& b = used[elements[k].end];
    std::uint32_t c = 0;
    while (std::find(a.begin(), a.end(), c) != a.end() ||
           std::find(b.begin(), b.end(), c) != b.end())
      ++c;
    color[k] = c;
    used[elements[k].start].push_back(c);
    used[elements[k].end].push_back(c);
    color_count = std::max(color_count, c + 1);
  }
  return color;
}

}  // namespace

std::uint32_t greedy_edge_colors(const std::vector<ElementRecord>& elements, std::size_t points) {
  std::uint32_t count = 0;
  greedy_colors(elements, points, count);
  return count;
}

std::vector<std::uint32_t> colored_element_order(const std::vector<ElementRecord>& elements,
                                                 std::size_t points, const HazardModel& h) {
  const std::size_t count = elements.size();
  std::uint32_t colors = 0;
  const std::vector<std::uint32_t> color = greedy_colors(elements, points, colors);
  std::vector<std::uint32_t> pending(count);
  std::iota(pending.begin(), pending.end(), 0u);
  std::stable_sort(pending.begin(), pending.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return color[a] < color[b]; });

  constexpr std::size_t kLookahead = 4096;

  // The accelerator's own issue rules (issue_rules.hpp); times are issue cycles, as the
  // constant pipeline depth D cancels out of every rule.
  issue::UnitPool units(h.units, h.initiation_interval);
  issue::HazardScoreboard hazards(points, h.adder_latency_cycles, h.banks);

  std::vector<char> taken(count, 0);
  std::vector<std::uint32_t> order;
  order.reserve(count);
  std::size_t front = 0;  // first pending position not yet taken
  for (std::int64_t cycle = 0; order.size() < count;) {
    std::uint32_t free_units = units.free_units(cycle);
    std::size_t scanned = 0;
    for (std::size_t p = front; p < count && free_units > 0 && scanned < kLookahead; ++p) {
      if (taken[p]) continue;
      ++scanned;
      const ElementRecord& e = elements[pending[p]];
      if (hazards.check(e.start, e.end, cycle) != issue::Block::none) continue;
      taken[p] = 1;
      order.push_back(pending[p]);
      hazards.claim(e.start, e.end, cycle);
      units.take(cycle);
      --free_units;
    }
    while (front < count && taken[front])
      ++front;
    // Next cycle in which a unit is free.
    std::int64_t next = cycle + 1;
    if (free_units == 0) next = units.next_free();
    cycle = std::max(next, cycle + 1);
  }
  return order;
}

}  // namespace rheosim
