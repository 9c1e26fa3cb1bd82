#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sw/model/object.hpp"

namespace rheosim {

// An axis-aligned box in the initial configuration, bounds inclusive [m].
struct Box {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
};

// A face of the object's bounding box: axis 0..2 (x, y, z) and side (-1 low, +1 high).
struct Face {
  int axis = 2;
  int side = 1;
};

// Which points a load or constraint applies to: an explicit id list, or every point of a mesh's
// physical group, on a face and/or inside a box (all given: the intersection), always by
// initial position. A relative box is given in fractions of the object's bounding box, so it
// scales with the object.
struct PointSelector {
  std::vector<NodeId> ids;
  bool all = false;                  // every point (when no ids, group, face or box narrow it)
  std::optional<std::string> group;  // a physical group of a mesh (Object::point_groups)
  std::optional<Face> face;
  std::optional<Box> box;
  std::optional<Box> relative_box;
};

// Resolves a selector to sorted, unique node ids. Throws ObjectError naming `where` when the
// selection names a missing node or group (listing the groups there are) or selects nothing.
std::vector<NodeId> select_points(const Object& object, const PointSelector& selector,
                                  const std::string& where);

// "x-", "z+", ... Returns nullopt for anything else.
std::optional<Face> parse_face(const std::string& name);

}  // namespace rheosim
