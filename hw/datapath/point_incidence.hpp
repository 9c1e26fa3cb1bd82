#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace rheosim::hw {

// The spatial fabric's wiring: for each point, its elements in table order. Entry j of point i
// is entries[start[i] + j] = (table position << 1) | (1 if the point is the element's end).
struct PointIncidence {
  std::vector<std::uint32_t> start;  // points + 1 offsets
  std::vector<std::uint32_t> entries;

  std::uint32_t degree(std::size_t point) const { return start[point + 1] - start[point]; }
  std::uint32_t max_degree() const {
    std::uint32_t best = 0;
    for (std::size_t i = 0; i + 1 < start.size(); ++i)
      best = degree(i) > best ? degree(i) : best;
    return best;
  }
};

// The (start, end) pairs of a table of element records, in table order.
template <class Elements>
std::vector<std::pair<std::uint32_t, std::uint32_t>> element_ends_of(const Elements& elements) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends;
  ends.reserve(elements.size());
  for (const auto& e : elements)
    ends.emplace_back(e.start, e.end);
  return ends;
}

// Empty when an end lies beyond `points` (the device checks the table before it is used).
inline PointIncidence build_point_incidence(
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ends, std::size_t points) {
  PointIncidence in;
  if (points == 0) return in;
  in.start.assign(points + 1, 0);
  for (const auto& [start, end] : ends) {
    if (start >= points || end >= points) return {};
    ++in.start[start + 1];
    ++in.start[end + 1];
  }
  for (std::size_t i = 0; i < points; ++i)
    in.start[i + 1] += in.start[i];
  in.entries.assign(in.start[points], 0);
  std::vector<std::uint32_t> fill(in.start.begin(), in.start.end() - 1);
  for (std::uint32_t k = 0; k < ends.size(); ++k) {
    in.entries[fill[ends[k].first]++] = k << 1;
    in.entries[fill[ends[k].second]++] = (k << 1) | 1;
  }
  return in;
}

}  // namespace rheosim::hw
