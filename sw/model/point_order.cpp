#include "sw/model/point_order.hpp"

#include <algorithm>

namespace rheosim {

std::vector<std::uint32_t> inverse_permutation(const std::vector<std::uint32_t>& order) {
  std::vector<std::uint32_t> rank(order.size());
  for (std::uint32_t r = 0; r < order.size(); ++r)
    rank[order[r]] = r;
  return rank;
}

std::vector<std::uint32_t> reverse_cuthill_mckee(
    std::size_t points, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
  std::vector<std::uint32_t> start(points + 1, 0);
  for (const auto& [a, b] : edges)
    ++start[a + 1], ++start[b + 1];
  for (std::size_t i = 0; i < points; ++i)
    start[i + 1] += start[i];
  std::vector<std::uint32_t> neighbour(start[points]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& [a, b] : edges)
    neighbour[fill[a]++] = b, neighbour[fill[b]++] = a;
  auto degree = [&](std::uint32_t i) { return start[i + 1] - start[i]; };
  auto by_degree = [&](std::uint32_t a, std::uint32_t b) {
    return degree(a) != degree(b) ? degree(a) < degree(b) : a < b;
  };

  std::vector<std::uint32_t> seeds(points);
  for (std::uint32_t i = 0; i < points; ++i)
    seeds[i] = i;
  std::sort(seeds.begin(), seeds.end(), by_degree);
  std::vector<char> placed(points, 0);
  std::vector<std::uint32_t> order;
  order.reserve(points);
  std::vector<std::uint32_t> next;
  for (std::uint32_t seed : seeds) {
    if (placed[seed]) continue;
    placed[seed] = 1;
    order.push_back(seed);
    // Breadth first; each point's new neighbours in ascending degree.
    for (std::size_t head = order.size() - 1; head < order.size(); ++head) {
      const std::uint32_t p = order[head];
      next.clear();
      for (std::uint32_t j = start[p]; j < start[p + 1]; ++j)
        if (!placed[neighbour[j]]) placed[neighbour[j]] = 1, next.push_back(neighbour[j]);
      std::sort(next.begin(), next.end(), by_degree);
      order.insert(order.end(), next.begin(), next.end());
    }
  }
  std::reverse(order.begin(), order.end());
  return order;
}

}  // namespace rheosim
