#pragma once

// What both datapaths (float and fixed point) need of their tables alike: the element ends,
// the spatial fabric's wiring and the probe capture.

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

// The probe capture of a datapath, in its own number type: the positions and internal forces
// of the probe points, three components each.
template <class Value>
void capture_probe_points(const std::vector<std::uint32_t>& probe_points,
                          const std::vector<Value>& x, const std::vector<Value>& force,
                          std::vector<Value>& probe_x, std::vector<Value>& probe_force) {
  for (std::size_t j = 0; j < probe_points.size(); ++j)
    for (int c = 0; c < 3; ++c) {
      probe_x[3 * j + c] = x[3 * probe_points[j] + c];
      probe_force[3 * j + c] = force[3 * probe_points[j] + c];
    }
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
