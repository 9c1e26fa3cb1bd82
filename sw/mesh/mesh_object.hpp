#pragma once

// A rheological object from a Gmsh volume mesh: points at the mesh nodes, one three-element
// model per unique edge of the volume cells (4-node tetrahedra, 8-node hexahedra; hexahedra
// optionally with both diagonals of every face, as the lattice's "face" diagonals), point
// masses lumped from density and cell volumes, materials from the cells' volume physical
// groups, and every physical group's nodes kept to select fixed points, loads and indenter
// contact. The rules are documented in docs/objects.md ("Meshes").

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sw/mesh/gmsh_reader.hpp"
#include "sw/model/lattice.hpp"
#include "sw/model/object.hpp"

namespace rheosim {

enum class MeshElements { edges, edges_and_diagonals };

struct MeshObjectSpec {
  MeshElements elements = MeshElements::edges;
  double density_kg_m3 = 0.0;
  double scale_m = 1.0;  // metres per mesh unit
  // Volume physical group name -> material. The key "default" is for cells in no group that
  // has a material.
  std::map<std::string, Material> materials;
};

struct MeshStats {
  std::string file;
  std::size_t tetrahedra = 0;
  std::size_t hexahedra = 0;
  double volume_m3 = 0.0;  // sum of the cell volumes
  double mass_kg = 0.0;    // density x volume, the sum of the lumped point masses
};

// A volume cell as frames draw it: VTK's cell type (10 tetrahedron, 12 hexahedron) and its
// points in VTK's order, which for these first-order cells is Gmsh's.
struct MeshCell {
  std::uint8_t vtk_type = 0;
  std::uint8_t point_count = 0;
  std::array<NodeId, 8> points{};
};
inline constexpr std::uint8_t kVtkTetra = 10, kVtkHexahedron = 12;

struct MeshObject {
  Object object;
  MeshStats stats;
  std::vector<MeshCell> cells;  // in file order
};

// Builds the object. Throws ObjectError naming `where` (e.g. "object.mesh"), the file, and the
// culprit: the Gmsh element tag of an inverted, degenerate or unsupported cell, the node tag of
// a point no cell uses, a material group that is missing or not a volume group, a cell without
// a material. An edge shared by cells of different materials gets the mean of those materials'
// parameters (each distinct material counted once).
MeshObject build_mesh_object(const GmshMesh& mesh, const MeshObjectSpec& spec,
                             const std::string& where);

}  // namespace rheosim
