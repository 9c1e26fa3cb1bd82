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

// A renumbering as order[new] = old, and its inverse rank[old] = new.
std::vector<std::uint32_t> inverse_permutation(const std::vector<std::uint32_t>& order);

// Values into a renumbering's order, out[new] = in[order[new]] ...
template <class T>
void gather_by(const std::vector<T>& in, const std::vector<std::uint32_t>& order,
               std::vector<T>& out) {
  out.resize(order.size());
  for (std::size_t q = 0; q < order.size(); ++q)
    out[q] = in[order[q]];
}

// ... and back, out[order[new]] = in[new].
template <class T>
void scatter_by(const std::vector<T>& in, const std::vector<std::uint32_t>& order,
                std::vector<T>& out) {
  out.resize(order.size());
  for (std::size_t q = 0; q < order.size(); ++q)
    out[order[q]] = in[q];
}

}  // namespace rheosim
