#pragma once

// Meshes for the reader and object tests: Gmsh's files in tests/sw/meshes, and a hand-written
// file of two tetrahedra sharing a face, small enough to check by hand:
//   nodes 1 (0,0,0), 2 (1,0,0), 3 (0,1,0), 4 (0,0,1), 5 (1,1,1);
//   tetrahedron 1 = 1 2 3 4 (volume 1/6) in volume 1, group "soft";
//   tetrahedron 2 = 2 3 4 5 (volume 1/3) in volume 2, group "hard";
//   triangle 3 = 1 2 3 (the face z = 0) in surface 1, group "base".
// Unique edges: 1-2 1-3 1-4 2-3 2-4 3-4 (tetrahedron 1) and 2-5 3-5 4-5: nine, of which 2-3,
// 2-4, 3-4 are shared by both materials.

#include <fstream>
#include <sstream>
#include <string>

namespace rheosim::testing {

inline const char* const kTwoTets = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
2 3 "base"
3 1 "soft"
3 2 "hard"
$EndPhysicalNames
$Entities
0 0 1 2
1 0 0 0 1 1 0 1 3 0
1 0 0 0 1 1 1 1 1 0
2 0 0 0 1 1 1 1 2 0
$EndEntities
$Nodes
1 5 1 5
3 1 0 5
1
2
3
4
5
0 0 0
1 0 0
0 1 0
0 0 1
1 1 1
$EndNodes
$Elements
3 3 1 3
3 1 4 1
1 1 2 3 4
3 2 4 1
2 2 3 4 5
2 1 2 1
3 1 2 3
$EndElements
)";

inline std::string mesh_fixture(const std::string& name) {
  return std::string(RHEOSIM_SOURCE_DIR) + "/tests/sw/meshes/" + name;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rheosim::testing
