#pragma once

// A reader of Gmsh's .msh 4.1 format, ASCII and binary: the sections a volume mesh needs
// ($MeshFormat, $PhysicalNames, $Entities, $Nodes, $Elements); others are skipped. It parses
// and bounds-checks; what the mesh means (cells, groups, volumes) is mesh_object's business.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sw/model/vec3.hpp"

namespace rheosim {

// A file Gmsh's format does not describe, or one cut short. The message names the file, the
// line (ASCII) or byte offset (binary), and what was expected there.
struct MeshFormatError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct GmshNode {
  std::uint64_t tag = 0;
  Vec3 position = Vec3::Zero();
  int entity_dim = 0;
  int entity_tag = 0;
};

struct GmshElement {
  std::uint64_t tag = 0;
  int type = 0;  // Gmsh's element type number: 4 = 4-node tetrahedron, 5 = 8-node hexahedron
  int entity_dim = 0;
  int entity_tag = 0;
  std::vector<std::uint64_t> nodes;  // node tags, in Gmsh's corner order
};

struct GmshPhysicalName {
  int dim = 0;
  int tag = 0;
  std::string name;
};

struct GmshMesh {
  std::string file;  // for messages
  bool binary = false;
  std::vector<GmshPhysicalName> physical_names;
  // (entity dimension, entity tag) -> the physical tags of that entity, from $Entities.
  std::map<std::pair<int, int>, std::vector<int>> entity_physical_tags;
  std::vector<GmshNode> nodes;        // in file order
  std::vector<GmshElement> elements;  // in file order
};

// Number of nodes of a Gmsh element type, 0 for a type this reader does not know.
int gmsh_element_node_count(int type);
// "4-node tetrahedron" etc.; "unknown element type" for types not in the table.
std::string gmsh_element_type_name(int type);
// Dimension of a Gmsh element type (0 point .. 3 volume), -1 if unknown.
int gmsh_element_dimension(int type);

// Parses the bytes of a .msh file; `file` names it in messages. Throws MeshFormatError.
GmshMesh parse_gmsh(std::string_view bytes, const std::string& file);

// Reads and parses a file of at most `max_bytes`. Throws MeshFormatError (naming the file)
// when it cannot be read, is larger, or is not a valid .msh 4.1 file.
GmshMesh read_gmsh_file(const std::string& path, std::uint64_t max_bytes = 1ull << 30);

}  // namespace rheosim
