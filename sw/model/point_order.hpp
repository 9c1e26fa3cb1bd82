#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace rheosim {

// A numbering of points that keeps neighbours close in memory: reverse Cuthill-McKee on the
// graph whose edges are the elements. order[internal] is the original point id. Each connected
// part starts from a point of least degree; ties go to the lower id, so the result depends on
// the topology only. It changes where points are stored, never the order in which any sum is
// formed.
std::vector<std::uint32_t> reverse_cuthill_mckee(
    std::size_t points, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges);

}  // namespace rheosim
