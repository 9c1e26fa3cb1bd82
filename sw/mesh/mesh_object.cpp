#include "sw/mesh/mesh_object.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <unordered_map>
#include <utility>

#include <Eigen/Geometry>

#include "sw/util/format.hpp"

namespace rheosim {

namespace {

using Edge = std::array<int, 2>;

// Gmsh's corner order (reference manual, "Node ordering"): a tetrahedron 0..3 with
// (x1 - x0, x2 - x0, x3 - x0) right-handed; a hexahedron with the face 0-1-2-3 at w = -1 and
// 4-5-6-7 above it at w = +1.
constexpr std::array<Edge, 6> kTetEdges{{{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}}};
constexpr std::array<Edge, 12> kHexEdges{{{0, 1},
                                          {1, 2},
                                          {2, 3},
                                          {3, 0},
                                          {4, 5},
                                          {5, 6},
                                          {6, 7},
                                          {7, 4},
                                          {0, 4},
                                          {1, 5},
                                          {2, 6},
                                          {3, 7}}};
// Both diagonals of each of the six faces.
constexpr std::array<Edge, 12> kHexFaceDiagonals{{{0, 2},
                                                  {1, 3},
                                                  {4, 6},
                                                  {5, 7},
                                                  {0, 5},
                                                  {1, 4},
                                                  {1, 6},
                                                  {2, 5},
                                                  {2, 7},
                                                  {3, 6},
                                                  {3, 4},
                                                  {0, 7}}};
// Reference coordinates of the hexahedron's corners.
constexpr std::array<std::array<int, 3>, 8> kHexCorners{{{-1, -1, -1},
                                                         {1, -1, -1},
                                                         {1, 1, -1},
                                                         {-1, 1, -1},
                                                         {-1, -1, 1},
                                                         {1, -1, 1},
                                                         {1, 1, 1},
                                                         {-1, 1, 1}}};

double det3(const Vec3& a, const Vec3& b, const Vec3& c) {
  return a.dot(b.cross(c));
}

// det of the trilinear map's Jacobian at reference point (u, v, w).
double hex_jacobian(const std::array<Vec3, 8>& x, double u, double v, double w) {
  Vec3 du = Vec3::Zero(), dv = Vec3::Zero(), dw = Vec3::Zero();
  for (int j = 0; j < 8; ++j) {
    const double a = kHexCorners[j][0], b = kHexCorners[j][1], c = kHexCorners[j][2];
    du += (a * (1 + b * v) * (1 + c * w) / 8.0) * x[j];
    dv += (b * (1 + a * u) * (1 + c * w) / 8.0) * x[j];
    dw += (c * (1 + a * u) * (1 + b * v) / 8.0) * x[j];
  }
  return det3(du, dv, dw);
}

std::string join(const std::vector<std::string>& names) {
  if (names.empty()) return "none";
  std::string out;
  for (const std::string& n : names)
    out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string format_volume(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g m^3", v);
  return buf;
}

std::string cell_name(const GmshElement& e) {
  return std::string(e.type == 4 ? "tetrahedron" : "hexahedron") + " " + std::to_string(e.tag);
}

}  // namespace

MeshObject build_mesh_object(const GmshMesh& mesh, const MeshObjectSpec& spec,
                             const std::string& where) {
  const std::string at = where + ": '" + mesh.file + "'";
  auto fail = [&](const std::string& what) { throw ObjectError(at + ": " + what); };
  if (!(spec.density_kg_m3 > 0.0) || !std::isfinite(spec.density_kg_m3))
    throw ObjectError(where + ".density_kg_m3: must be a finite number > 0");
  if (!(spec.scale_m > 0.0) || !std::isfinite(spec.scale_m))
    throw ObjectError(where + ".scale_m: must be a finite number > 0");

  // Physical group names by (dimension, tag); a group without a name is called by its tag.
  std::map<std::pair<int, int>, std::string> group_name;
  for (const GmshPhysicalName& p : mesh.physical_names)
    group_name[{p.dim, p.tag}] = p.name;
  auto name_of = [&](int dim, int tag) {
    const auto it = group_name.find({dim, tag});
    return it != group_name.end() ? it->second : std::to_string(tag);
  };
  auto groups_of = [&](int dim, int entity) {
    std::vector<std::string> names;
    const auto it = mesh.entity_physical_tags.find({dim, entity});
    if (it != mesh.entity_physical_tags.end())
      for (int tag : it->second)
        names.push_back(name_of(dim, tag));
    return names;
  };
  std::vector<std::string> volume_groups;
  std::map<std::string, int> group_dim;  // the highest dimension a name is used at
  for (const auto& [key, tags] : mesh.entity_physical_tags)
    for (int tag : tags) {
      const std::string name = name_of(key.first, tag);
      group_dim[name] = std::max(group_dim.count(name) ? group_dim[name] : 0, key.first);
    }
  for (const auto& [key, name] : group_name)
    if (!group_dim.count(name)) group_dim[name] = key.first;
  for (const auto& [name, dim] : group_dim)
    if (dim == 3) volume_groups.push_back(name);

  // Every material names a volume group of the file ("default" excepted).
  for (const auto& [name, material] : spec.materials) {
    if (name == "default" && !group_dim.count(name)) continue;
    const auto it = group_dim.find(name);
    if (it == group_dim.end())
      throw ObjectError(where + ".materials." + name + ": '" + mesh.file +
                        "' has no physical group '" + name +
                        "'; its volume groups: " + join(volume_groups));
    if (it->second != 3)
      throw ObjectError(where + ".materials." + name + ": '" + name + "' in '" + mesh.file +
                        "' is a physical group of dimension " + std::to_string(it->second) +
                        ", not a volume; materials go on volume groups: " + join(volume_groups));
  }
  for (const auto& entry : spec.materials) {
    const Material& m = entry.second;
    const std::string key = where + ".materials." + entry.first;
    auto bad = [&key](const char* what) { throw ObjectError(key + ": " + what); };
    if (!(m.k1 > 0.0) || !std::isfinite(m.k1)) bad("k1 must be a finite number > 0");
    if (!(m.c1 >= 0.0) || !std::isfinite(m.c1)) bad("c1 must be a finite number >= 0");
    if (!(m.c2 > 0.0) || !std::isfinite(m.c2)) bad("c2 must be a finite number > 0");
    if (!(m.damper_share > 0.0 && m.damper_share < 1.0)) bad("damper_share must be in (0, 1)");
  }
  // Materials by name order; a cell refers to one by index.
  std::vector<const Material*> materials;
  std::map<std::string, int> material_index;
  for (const auto& [name, material] : spec.materials) {
    material_index[name] = static_cast<int>(materials.size());
    materials.push_back(&material);
  }

  // Points: the nodes, in file order.
  std::unordered_map<std::uint64_t, NodeId> id_of;
  id_of.reserve(mesh.nodes.size());
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
    if (!id_of.emplace(mesh.nodes[i].tag, static_cast<NodeId>(i)).second)
      fail("node tag " + std::to_string(mesh.nodes[i].tag) + " appears twice in $Nodes");
  if (mesh.nodes.size() > 50'000'000)
    fail("more than 5e7 nodes is beyond what this tool is sized for");

  MeshObject result;
  result.stats.file = mesh.file;
  Object& obj = result.object;
  obj.position.resize(mesh.nodes.size());
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
    obj.position[i] = spec.scale_m * mesh.nodes[i].position;
    if (!obj.position[i].allFinite())
      throw ObjectError(where + ".scale_m: " + format_double(spec.scale_m) + " puts node tag " +
                        std::to_string(mesh.nodes[i].tag) +
                        " beyond the range of a double; give the mesh file's unit in metres "
                        "(e.g. 0.001 for millimetres)");
  }
  obj.velocity.assign(mesh.nodes.size(), Vec3::Zero());
  obj.mass_kg.assign(mesh.nodes.size(), 0.0);

  // Every element's nodes exist; unsupported cells are named.
  std::vector<std::vector<NodeId>> element_ids(mesh.elements.size());
  for (std::size_t k = 0; k < mesh.elements.size(); ++k) {
    const GmshElement& e = mesh.elements[k];
    if (e.entity_dim == 3 && e.type != 4 && e.type != 5)
      fail("element " + std::to_string(e.tag) + " is a " + gmsh_element_type_name(e.type) +
           " (type " + std::to_string(e.type) +
           "); volume cells must be 4-node tetrahedra (type 4) or 8-node hexahedra (type 5): "
           "mesh with first-order elements and no prisms or pyramids");
    element_ids[k].reserve(e.nodes.size());
    for (std::uint64_t tag : e.nodes) {
      const auto it = id_of.find(tag);
      if (it == id_of.end())
        fail("element " + std::to_string(e.tag) + " uses node tag " + std::to_string(tag) +
             ", which is not in $Nodes");
      element_ids[k].push_back(it->second);
    }
  }

  // Cells: volume, mass, material; their edges with the material of each.
  struct EdgeUse {
    std::uint64_t key;  // start << 32 | end, start < end
    int material;
  };
  std::vector<EdgeUse> uses;
  std::vector<bool> used(mesh.nodes.size(), false);
  for (std::size_t k = 0; k < mesh.elements.size(); ++k) {
    const GmshElement& e = mesh.elements[k];
    if (e.entity_dim != 3) continue;
    const std::vector<NodeId>& ids = element_ids[k];
    for (std::size_t a = 0; a < ids.size(); ++a)
      for (std::size_t b = a + 1; b < ids.size(); ++b)
        if (ids[a] == ids[b])
          fail(cell_name(e) + " is degenerate: it uses node tag " + std::to_string(e.nodes[a]) +
               " twice");
    double volume = 0.0;
    // Round-off allowance relative to the cell's size.
    double longest = 0.0;
    for (std::size_t a = 0; a < ids.size(); ++a)
      for (std::size_t b = a + 1; b < ids.size(); ++b) {
        const Vec3 edge = obj.position[ids[a]] - obj.position[ids[b]];
        double length = edge.norm();
        // Its square under- or overflowed: a scale far off, named below.
        if (!(length > 0.0) || !std::isfinite(length)) length = edge.stableNorm();
        longest = std::max(longest, length);
      }
    const double tiny = 1e-12 * longest * longest * longest;
    // Cells whose volume (a cube of their size) overflows or vanishes in a double are the
    // scale's doing (or the file's unit's), not degenerate cells.
    if (longest > 0 && !(std::isfinite(tiny) && std::isnormal(tiny)))
      throw ObjectError(where + ".scale_m: " + format_double(spec.scale_m) + " makes " +
                        cell_name(e) + " " + format_double(longest) +
                        " m across, so that its volume is beyond the range of a double; give the "
                        "mesh file's unit in metres (e.g. 0.001 for millimetres)");
    if (e.type == 4) {
      const Vec3& x0 = obj.position[ids[0]];
      volume =
          det3(obj.position[ids[1]] - x0, obj.position[ids[2]] - x0, obj.position[ids[3]] - x0) /
          6.0;
      if (std::abs(volume) <= tiny)
        fail(cell_name(e) + " is degenerate: its volume is " + format_volume(volume));
      if (volume < 0.0)
        fail(cell_name(e) + " is inverted: its signed volume is " + format_volume(volume) +
             " (Gmsh's tetrahedra have a positive one)");
      ++result.stats.tetrahedra;
    } else {
      std::array<Vec3, 8> x;
      for (int j = 0; j < 8; ++j)
        x[j] = obj.position[ids[j]];
      for (int j = 0; j < 8; ++j) {
        const double det = hex_jacobian(x, kHexCorners[j][0], kHexCorners[j][1], kHexCorners[j][2]);
        if (std::abs(det) <= tiny / 8.0)
          fail(cell_name(e) + " is degenerate: its Jacobian at corner " + std::to_string(j) +
               " (node tag " + std::to_string(e.nodes[j]) + ") is zero");
        if (det < 0.0)
          fail(cell_name(e) + " is inverted: its Jacobian at corner " + std::to_string(j) +
               " (node tag " + std::to_string(e.nodes[j]) + ") is negative");
      }
      // 2 x 2 x 2 Gauss points: exact, as det J of a trilinear map has degree <= 2 in each
      // reference coordinate.
      const double g = 1.0 / std::sqrt(3.0);
      for (double u : {-g, g})
        for (double v : {-g, g})
          for (double w : {-g, g})
            volume += hex_jacobian(x, u, v, w);
      ++result.stats.hexahedra;
    }
    MeshCell cell;
    cell.vtk_type = e.type == 4 ? kVtkTetra : kVtkHexahedron;
    cell.point_count = static_cast<std::uint8_t>(std::min<std::size_t>(ids.size(), 8));
    std::copy(ids.begin(), ids.begin() + cell.point_count, cell.points.begin());
    result.cells.push_back(cell);
    const double cell_mass = spec.density_kg_m3 * volume;
    result.stats.volume_m3 += volume;
    for (NodeId id : ids) {
      obj.mass_kg[id] += cell_mass / static_cast<double>(ids.size());
      used[id] = true;
    }

    // The cell's material: its volume groups that have one, else "default".
    int material = -1;
    std::string material_group;
    const std::vector<std::string> groups = groups_of(3, e.entity_tag);
    for (const std::string& g : groups) {
      const auto it = material_index.find(g);
      if (it == material_index.end()) continue;
      if (material >= 0 && it->second != material)
        fail(cell_name(e) + " is in two groups with materials, '" + material_group + "' and '" + g +
             "' (volume " + std::to_string(e.entity_tag) + ")");
      material = it->second;
      material_group = g;
    }
    if (material < 0) {
      const auto it = material_index.find("default");
      if (it == material_index.end())
        fail(cell_name(e) + " (volume " + std::to_string(e.entity_tag) +
             ", physical groups: " + join(groups) +
             ") is in no group with a material; give it one in materials, or a \"default\" "
             "material");
      material = it->second;
    }

    auto add = [&](const Edge& edge) {
      NodeId a = ids[edge[0]], b = ids[edge[1]];
      if (a > b) std::swap(a, b);
      uses.push_back({(static_cast<std::uint64_t>(a) << 32) | b, material});
    };
    if (e.type == 4) {
      for (const Edge& edge : kTetEdges)
        add(edge);
    } else {
      for (const Edge& edge : kHexEdges)
        add(edge);
      if (spec.elements == MeshElements::edges_and_diagonals)
        for (const Edge& edge : kHexFaceDiagonals)
          add(edge);
    }
  }
  if (result.stats.tetrahedra + result.stats.hexahedra == 0)
    fail(
        "the mesh has no volume cells (4-node tetrahedra or 8-node hexahedra): mesh it in 3D "
        "(gmsh -3) and put the volumes in a physical group");
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i])
      fail("node tag " + std::to_string(mesh.nodes[i].tag) +
           " is used by no volume cell (a volume outside every physical group? Gmsh then saves "
           "its nodes but not its cells)");
  // A density at the edge of a double's range can leave a point no mass (or an infinite one).
  for (std::size_t i = 0; i < obj.mass_kg.size(); ++i)
    if (!(obj.mass_kg[i] > 0.0) || !std::isfinite(obj.mass_kg[i]))
      throw ObjectError(where + ".density_kg_m3: " + format_double(spec.density_kg_m3) +
                        " kg/m^3 (with scale_m " + format_double(spec.scale_m) +
                        ") gives node tag " + std::to_string(mesh.nodes[i].tag) + " a mass of " +
                        format_double(obj.mass_kg[i]) +
                        " kg; a point's mass must be a finite number > 0");
  result.stats.mass_kg = spec.density_kg_m3 * result.stats.volume_m3;

  // Unique edges in (start, end) order; a shared edge's material is the mean of the distinct
  // materials of the cells around it.
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& p, const EdgeUse& q) {
    return p.key != q.key ? p.key < q.key : p.material < q.material;
  });
  std::vector<double> share;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    Material mean;
    mean.damper_share = 0.0;
    int distinct = 0;
    for (; j < uses.size() && uses[j].key == uses[i].key; ++j) {
      if (j > i && uses[j].material == uses[j - 1].material) continue;
      const Material& m = *materials[static_cast<std::size_t>(uses[j].material)];
      mean.k1 += m.k1;
      mean.c1 += m.c1;
      mean.c2 += m.c2;
      mean.damper_share += m.damper_share;
      ++distinct;
    }
    Element el;
    el.start = static_cast<NodeId>(uses[i].key >> 32);
    el.end = static_cast<NodeId>(uses[i].key & 0xFFFFFFFFu);
    el.k1 = mean.k1 / distinct;
    el.c1 = mean.c1 / distinct;
    el.c2 = mean.c2 / distinct;
    obj.elements.push_back(el);
    share.push_back(mean.damper_share / distinct);
    i = j;
  }
  obj.damper_length.resize(obj.elements.size());
  for (std::size_t k = 0; k < obj.elements.size(); ++k) {
    const double l0 = obj.initial_length(k);
    obj.elements[k].natural_length = (1.0 - share[k]) * l0;
    obj.damper_length[k] = l0 - obj.elements[k].natural_length;
  }

  // Physical groups of every dimension select the nodes of their elements.
  for (const auto& [name, dim] : group_dim)
    obj.point_groups[name];
  for (std::size_t k = 0; k < mesh.elements.size(); ++k) {
    const GmshElement& e = mesh.elements[k];
    for (const std::string& g : groups_of(e.entity_dim, e.entity_tag)) {
      std::vector<NodeId>& members = obj.point_groups[g];
      members.insert(members.end(), element_ids[k].begin(), element_ids[k].end());
    }
  }
  for (auto& [name, members] : obj.point_groups) {
    std::sort(members.begin(), members.end());
    members.erase(std::unique(members.begin(), members.end()), members.end());
  }
  return result;
}

}  // namespace rheosim
