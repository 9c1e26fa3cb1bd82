#include "sw/model/point_set.hpp"

#include <algorithm>
#include <cmath>

namespace rheosim {

std::optional<Face> parse_face(const std::string& name) {
  if (name.size() != 2) return std::nullopt;
  const int axis = name[0] - 'x';
  if (axis < 0 || axis > 2) return std::nullopt;
  if (name[1] == '-') return Face{axis, -1};
  if (name[1] == '+') return Face{axis, 1};
  return std::nullopt;
}

std::vector<NodeId> select_points(const Object& object, const PointSelector& selector,
                                  const std::string& where) {
  const std::size_t n = object.node_count();
  std::vector<NodeId> chosen;
  std::vector<bool> in_group;
  if (selector.group) {
    const auto it = object.point_groups.find(*selector.group);
    if (it == object.point_groups.end()) {
      std::string known;
      for (const auto& [name, members] : object.point_groups)
        known += (known.empty() ? "" : ", ") + name;
      throw ObjectError(where + ": there is no physical group '" + *selector.group + "'; " +
                        (known.empty() ? "this object has none (only a mesh object has groups)"
                                       : "the mesh's groups: " + known));
    }
    in_group.assign(n, false);
    for (NodeId id : it->second)
      if (id < n) in_group[id] = true;
  }
  if (!selector.ids.empty()) {
    for (NodeId id : selector.ids) {
      if (id >= n)
        throw ObjectError(where + ": node " + std::to_string(id) + " does not exist (" +
                          std::to_string(n) + " nodes)");
    }
    chosen = selector.ids;
  } else if (selector.all || selector.group || selector.face || selector.box ||
             selector.relative_box) {
    Vec3 bb_min = object.position[0], bb_max = object.position[0];
    for (const Vec3& p : object.position)
      bb_min = bb_min.cwiseMin(p), bb_max = bb_max.cwiseMax(p);
    std::optional<Box> scaled;
    if (selector.relative_box) {
      // Fractions of the bounding box, widened by a hair so that points exactly on a
      // fractional boundary are not lost to round-off.
      const Vec3 extent = bb_max - bb_min;
      const Vec3 slack = 1e-9 * extent + Vec3::Constant(1e-15);
      scaled = Box{bb_min + extent.cwiseProduct(selector.relative_box->min) - slack,
                   bb_min + extent.cwiseProduct(selector.relative_box->max) + slack};
    }
    // A face is found from the initial bounding box, with a tolerance scaled to the object so
    // that lattice points on the face are caught despite round-off in their coordinates.
    double lo = 0.0, hi = 0.0, tol = 0.0;
    if (selector.face) {
      const int ax = selector.face->axis;
      lo = hi = object.position[0][ax];
      for (const Vec3& p : object.position) {
        lo = std::min(lo, p[ax]);
        hi = std::max(hi, p[ax]);
      }
      tol = 1e-9 * std::max(hi - lo, 1e-300) + 1e-15;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = object.position[i];
      bool in = in_group.empty() || in_group[i];
      if (in && selector.face) {
        const double target = selector.face->side < 0 ? lo : hi;
        in = std::abs(p[selector.face->axis] - target) <= tol;
      }
      for (const std::optional<Box>& box : {selector.box, scaled}) {
        if (!in || !box) continue;
        for (int ax = 0; ax < 3; ++ax)
          in = in && p[ax] >= box->min[ax] && p[ax] <= box->max[ax];
      }
      if (in) chosen.push_back(static_cast<NodeId>(i));
    }
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  if (chosen.empty()) throw ObjectError(where + ": selects no points");
  return chosen;
}

}  // namespace rheosim
