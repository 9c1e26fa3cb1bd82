// Objects built from meshes: edges, lumped masses, materials, physical groups, and the errors
// of bad meshes, with expected values from geometry (analytic volumes, closed-form counts,
// positions) rather than from the builder.

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "sw/golden/golden_run.hpp"
#include "sw/mesh/mesh_object.hpp"
#include "sw/model/lattice.hpp"
#include "sw/model/point_set.hpp"
#include "sw/scenario/scenario_file.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/sw/mesh_fixtures.hpp"

namespace rheosim {
namespace {

using testing::kTwoTets;
using testing::mesh_fixture;

const Material kSoft{100.0, 1.0, 10.0, 0.5};
const Material kHard{300.0, 3.0, 30.0, 0.25};

MeshObjectSpec two_materials(MeshElements elements = MeshElements::edges) {
  MeshObjectSpec spec;
  spec.elements = elements;
  spec.density_kg_m3 = 1200.0;
  spec.materials = {{"soft", kSoft}, {"hard", kHard}};
  return spec;
}

MeshObject build_text(const std::string& text, const MeshObjectSpec& spec) {
  return build_mesh_object(parse_gmsh(text, "t.msh"), spec, "object.mesh");
}

std::string error_of(const std::string& text, const MeshObjectSpec& spec) {
  try {
    build_text(text, spec);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::set<std::pair<NodeId, NodeId>> edge_set(const Object& o) {
  std::set<std::pair<NodeId, NodeId>> edges;
  for (const Element& e : o.elements)
    edges.insert({std::min(e.start, e.end), std::max(e.start, e.end)});
  return edges;
}

TEST(MeshObject, TwoTetrahedraByHand) {
  const MeshObject m = build_text(kTwoTets, two_materials());
  const Object& o = m.object;
  ASSERT_EQ(o.node_count(), 5u);
  // Node tags 1..5 are points 0..4.
  const std::set<std::pair<NodeId, NodeId>> expected{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3},
                                                     {2, 3}, {1, 4}, {2, 4}, {3, 4}};
  EXPECT_EQ(edge_set(o), expected);
  EXPECT_EQ(o.element_count(), 9u);
  // Volumes 1/6 and 1/3: each corner gets a quarter of its cells' mass.
  const double rho = 1200.0;
  EXPECT_NEAR(o.mass_kg[0], rho / 24.0, 1e-12);
  for (int i : {1, 2, 3})
    EXPECT_NEAR(o.mass_kg[i], rho * (1.0 / 6.0 + 1.0 / 3.0) / 4.0, 1e-12) << i;
  EXPECT_NEAR(o.mass_kg[4], rho / 12.0, 1e-12);
  EXPECT_NEAR(m.stats.volume_m3, 0.5, 1e-15);
  EXPECT_EQ(m.stats.tetrahedra, 2u);
  // Materials: edges of one cell take its material; the three shared ones the mean.
  const std::set<std::pair<NodeId, NodeId>> shared{{1, 2}, {1, 3}, {2, 3}};
  for (std::size_t k = 0; k < o.element_count(); ++k) {
    const Element& e = o.elements[k];
    const bool is_shared = shared.count({e.start, e.end}) > 0;
    const bool soft_only = !is_shared && (e.start == 0 || e.end == 0);
    const double k1 = is_shared ? 200.0 : soft_only ? 100.0 : 300.0;
    const double share = is_shared ? 0.375 : soft_only ? 0.5 : 0.25;
    EXPECT_DOUBLE_EQ(e.k1, k1) << e.start << "-" << e.end;
    EXPECT_DOUBLE_EQ(e.c1, k1 / 100.0);
    EXPECT_DOUBLE_EQ(e.c2, k1 / 10.0);
    const double l0 = (o.position[e.end] - o.position[e.start]).norm();
    EXPECT_DOUBLE_EQ(e.natural_length, (1.0 - share) * l0);
    EXPECT_DOUBLE_EQ(o.damper_length[k], l0 - e.natural_length);
  }
  // Groups: the triangle's nodes, and each volume's cell nodes.
  EXPECT_EQ(o.point_groups.at("base"), (std::vector<NodeId>{0, 1, 2}));
  EXPECT_EQ(o.point_groups.at("soft"), (std::vector<NodeId>{0, 1, 2, 3}));
  EXPECT_EQ(o.point_groups.at("hard"), (std::vector<NodeId>{1, 2, 3, 4}));
  validate(o);
}

TEST(MeshObject, ASharedEdgeAveragesEachMaterialOnce) {
  // Three tetrahedra around the edge 1-2 (the z axis), two soft and one hard: the edge's k1 is
  // the mean of soft and hard (200), not weighted by cells (166.7).
  const std::string three = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
3 1 "soft"
3 2 "hard"
$EndPhysicalNames
$Entities
0 0 0 2
1 -1 -1 0 1 1 1 1 1 0
2 -1 -1 0 1 1 1 1 2 0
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
0 0 1
1 0 0
0 1 0
-1 -1 0
$EndNodes
$Elements
2 3 1 3
3 1 4 2
1 1 3 4 2
2 1 4 5 2
3 2 4 1
3 1 5 3 2
$EndElements
)";
  const Object o = build_text(three, two_materials()).object;
  std::map<std::pair<NodeId, NodeId>, double> k1;
  for (const Element& e : o.elements)
    k1[{e.start, e.end}] = e.k1;
  // Points 0..4 are tags 1..5; soft cells {1,3,4,2} {1,4,5,2}, the hard one {1,5,3,2}.
  const std::map<std::pair<NodeId, NodeId>, double> expected{
      {{0, 1}, 200.0}, {{0, 2}, 200.0}, {{0, 3}, 100.0}, {{0, 4}, 200.0}, {{1, 2}, 200.0},
      {{1, 3}, 100.0}, {{1, 4}, 200.0}, {{2, 3}, 100.0}, {{3, 4}, 100.0}, {{2, 4}, 300.0}};
  EXPECT_EQ(k1, expected);
}

TEST(MeshObject, TetraBoxMassAndGroupsFromGeometry) {
  MeshObjectSpec spec = two_materials();
  spec.scale_m = 0.01;  // the file is in centimetres
  for (const char* file : {"box_tet.msh", "box_tet_bin.msh"}) {
    const MeshObject m = build_mesh_object(read_gmsh_file(mesh_fixture(file)), spec, "o");
    const Object& o = m.object;
    // A 2 x 1 x 1 cm box: 2e-6 m^3.
    double total = 0.0;
    for (double mass : o.mass_kg)
      total += mass;
    EXPECT_NEAR(total, 1200.0 * 2e-6, 1e-15) << file;
    EXPECT_NEAR(m.stats.volume_m3, 2e-6, 1e-18);
    // "base" is the face z = 0 and "top" z = 1 cm: exactly the points there.
    for (const auto& [group, z] : {std::pair<const char*, double>{"base", 0.0}, {"top", 0.01}}) {
      std::vector<NodeId> at_z;
      for (std::size_t i = 0; i < o.node_count(); ++i)
        if (std::abs(o.position[i].z() - z) < 1e-12) at_z.push_back(static_cast<NodeId>(i));
      EXPECT_EQ(o.point_groups.at(group), at_z) << file << " " << group;
      EXPECT_GE(at_z.size(), 10u);
    }
    // Each material's edges lie in its half of the box (x <= 1 cm soft, x >= 1 cm hard); those
    // on the interface x = 1 cm are the mean.
    for (const Element& e : o.elements) {
      const double x0 = o.position[e.start].x(), x1 = o.position[e.end].x();
      const double lo = std::min(x0, x1), hi = std::max(x0, x1);
      const double expected = hi <= 0.01 + 1e-12 && lo >= 0.01 - 1e-12 ? 200.0
                              : hi <= 0.01 + 1e-12                     ? 100.0
                                                                       : 300.0;
      EXPECT_DOUBLE_EQ(e.k1, expected) << file << " " << lo << " " << hi;
    }
    // The edge count from Euler's formula for a tetrahedral ball, V - E + F - T = 1, with the
    // faces F counted here from the cells.
    const GmshMesh mesh = read_gmsh_file(mesh_fixture(file));
    std::set<std::array<std::uint64_t, 3>> faces;
    std::size_t cells = 0;
    for (const GmshElement& e : mesh.elements) {
      if (e.type != 4) continue;
      ++cells;
      for (int skip = 0; skip < 4; ++skip) {
        std::vector<std::uint64_t> f;
        for (int j = 0; j < 4; ++j)
          if (j != skip) f.push_back(e.nodes[j]);
        std::sort(f.begin(), f.end());
        faces.insert({f[0], f[1], f[2]});
      }
    }
    EXPECT_EQ(m.stats.tetrahedra, cells);
    EXPECT_EQ(o.element_count(), o.node_count() + faces.size() - cells - 1) << file;
    EXPECT_EQ(m.stats.hexahedra, 0u);
    validate(o);
  }
}

TEST(MeshObject, AsciiAndBinaryGiveTheSameObject) {
  for (const char* name : {"box_tet", "box_hex"}) {
    MeshObjectSpec spec = two_materials(MeshElements::edges_and_diagonals);
    spec.materials = {{"default", kSoft}};
    const Object a =
        build_mesh_object(read_gmsh_file(mesh_fixture(std::string(name) + ".msh")), spec, "o")
            .object;
    const Object b =
        build_mesh_object(read_gmsh_file(mesh_fixture(std::string(name) + "_bin.msh")), spec, "o")
            .object;
    ASSERT_EQ(a.node_count(), b.node_count());
    ASSERT_EQ(a.element_count(), b.element_count());
    for (std::size_t i = 0; i < a.node_count(); ++i) {
      EXPECT_LE((a.position[i] - b.position[i]).norm(), 1e-15);
      EXPECT_NEAR(a.mass_kg[i], b.mass_kg[i], 1e-12 * a.mass_kg[i]);
    }
    for (std::size_t k = 0; k < a.element_count(); ++k) {
      EXPECT_EQ(a.elements[k].start, b.elements[k].start);
      EXPECT_EQ(a.elements[k].end, b.elements[k].end);
      EXPECT_EQ(a.elements[k].k1, b.elements[k].k1);
      EXPECT_NEAR(a.elements[k].natural_length, b.elements[k].natural_length, 1e-15);
    }
    EXPECT_EQ(a.point_groups, b.point_groups);
  }
}

TEST(MeshObject, StructuredHexBoxIsTheLattice) {
  // 3 x 2 x 2 unit hexahedra: the 4 x 3 x 3 lattice of spacing 1.
  const GmshMesh mesh = read_gmsh_file(mesh_fixture("box_hex.msh"));
  MeshObjectSpec spec;
  spec.density_kg_m3 = 10.0;
  spec.materials = {{"body", kSoft}};
  for (MeshElements elements : {MeshElements::edges, MeshElements::edges_and_diagonals}) {
    spec.elements = elements;
    const MeshObject m = build_mesh_object(mesh, spec, "object.mesh");
    const Object& o = m.object;
    const Diagonals diagonals = elements == MeshElements::edges ? Diagonals::none : Diagonals::face;
    EXPECT_EQ(o.node_count(), 36u);
    EXPECT_EQ(m.stats.hexahedra, 12u);
    EXPECT_EQ(o.element_count(), lattice_element_count(4, 3, 3, diagonals));
    // The same edges as the lattice, matched by position.
    LatticeSpec ls;
    ls.nx = 4, ls.ny = 3, ls.nz = 3, ls.spacing_m = 1.0, ls.diagonals = diagonals;
    ls.point_mass_kg = 1.0;
    ls.material = kSoft;
    const Object lattice = generate_lattice(ls);
    auto key = [](const Vec3& a, const Vec3& b) {
      auto id = [](const Vec3& p) {
        return static_cast<int>(std::lround(p.x()) +
                                4 * (std::lround(p.y()) + 3 * std::lround(p.z())));
      };
      return std::make_pair(std::min(id(a), id(b)), std::max(id(a), id(b)));
    };
    std::set<std::pair<int, int>> from_mesh, from_lattice;
    for (const Element& e : o.elements)
      from_mesh.insert(key(o.position[e.start], o.position[e.end]));
    for (const Element& e : lattice.elements)
      from_lattice.insert(key(lattice.position[e.start], lattice.position[e.end]));
    EXPECT_EQ(from_mesh, from_lattice);
    // Each point gets 1/8 of each of its cells' mass (rho x 1 m^3): cells = product over the
    // axes of 1 on the box's boundary and 2 inside.
    for (std::size_t i = 0; i < o.node_count(); ++i) {
      const Vec3& p = o.position[i];
      int cells = 1;
      for (int ax = 0; ax < 3; ++ax) {
        const double extent = ax == 0 ? 3.0 : 2.0;
        cells *= (p[ax] > 0.5 && p[ax] < extent - 0.5) ? 2 : 1;
      }
      EXPECT_NEAR(o.mass_kg[i], 10.0 * cells / 8.0, 1e-12) << p.transpose();
    }
    EXPECT_NEAR(m.stats.volume_m3, 12.0, 1e-12);
    EXPECT_EQ(o.point_groups.at("base").size(), 12u);
    EXPECT_EQ(o.point_groups.at("top").size(), 12u);
  }
}

TEST(MeshObject, SkewedHexahedronVolumeIsExact) {
  // One hexahedron, a frustum: the unit square at z = 0 below the square [0, 2]^2 at z = 1.
  // Volume = integral over z of (1 + z)^2 = 7/3; one Gauss point would give 9/4.
  const std::string hex = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
0 0 0 1
1 0 0 0 1 1 3 0 0
$EndEntities
$Nodes
1 8 1 8
3 1 0 8
1
2
3
4
5
6
7
8
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
2 0 1
2 2 1
0 2 1
$EndNodes
$Elements
1 1 1 1
3 1 5 1
1 1 2 3 4 5 6 7 8
$EndElements
)";
  MeshObjectSpec spec;
  spec.density_kg_m3 = 3.0;
  spec.materials = {{"default", kSoft}};
  const MeshObject m = build_text(hex, spec);
  EXPECT_NEAR(m.stats.volume_m3, 7.0 / 3.0, 1e-14);
  double mass = 0.0;
  for (double x : m.object.mass_kg)
    mass += x;
  EXPECT_NEAR(mass, 7.0, 1e-13);
  EXPECT_EQ(m.object.element_count(), 12u);
  // Inverted: the top and bottom faces swapped.
  const std::string inverted = replaced(hex, "1 1 2 3 4 5 6 7 8", "1 5 6 7 8 1 2 3 4");
  EXPECT_NE(error_of(inverted, spec)
                .find("hexahedron 1 is inverted: its Jacobian at corner 0 "
                      "(node tag 5) is negative"),
            std::string::npos)
      << error_of(inverted, spec);
  // Degenerate: corner 4 moved onto corner 0.
  const std::string flat = replaced(hex, "0 0 1\n2 0 1", "0 0 0\n2 0 1");
  EXPECT_NE(error_of(flat, spec).find("hexahedron 1 is degenerate"), std::string::npos)
      << error_of(flat, spec);
}

TEST(MeshObject, BadMeshesAreNamed) {
  const MeshObjectSpec spec = two_materials();
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases{
      {"1 1 2 3 4\n", "1 1 3 2 4\n",
       "object.mesh: 't.msh': tetrahedron 1 is inverted: its signed volume is -0.166667 m^3"},
      {"0 0 1\n1 1 1\n$EndNodes", "0.5 0.5 0\n1 1 1\n$EndNodes",
       "tetrahedron 1 is degenerate: its volume is 0 m^3"},
      {"1 1 2 3 4\n", "1 1 2 3 3\n", "tetrahedron 1 is degenerate: it uses node tag 3 twice"},
      {"3 2 4 1\n2 2 3 4 5\n", "3 2 11 1\n2 2 3 4 5 1 1 1 1 1 1\n",
       "element 2 is a 10-node tetrahedron (type 11); volume cells must be 4-node tetrahedra"},
      {"3 2 4 1\n2 2 3 4 5\n", "3 2 6 1\n2 2 3 4 5 1 2\n", "element 2 is a 6-node prism (type 6)"},
      {"1 5 1 5\n3 1 0 5\n1\n2\n3\n4\n5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n",
       "1 6 1 6\n3 1 0 6\n1\n2\n3\n4\n5\n6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n2 2 2\n",
       "node tag 6 is used by no volume cell"},
      {"2 2 3 4 5\n", "2 2 3 4 9\n", "element 2 uses node tag 9, which is not in $Nodes"},
      {"1\n2\n3\n4\n5\n", "1\n2\n3\n2\n5\n", "node tag 2 appears twice in $Nodes"},
  };
  for (const Case& c : cases) {
    const std::string text = replaced(kTwoTets, c.from, c.to);
    const std::string e = error_of(text, spec);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "got: " << e << "\nwant: " << c.expected;
  }
  // No volume cells: only the triangle.
  std::string surface_only =
      replaced(kTwoTets, "3 3 1 3\n3 1 4 1\n1 1 2 3 4\n3 2 4 1\n2 2 3 4 5\n", "1 1 3 3\n");
  EXPECT_NE(error_of(surface_only, spec).find("the mesh has no volume cells"), std::string::npos)
      << error_of(surface_only, spec);
}

TEST(MeshObject, MaterialGroupsMustExistAndBeVolumes) {
  MeshObjectSpec spec = two_materials();
  spec.materials["sofft"] = kSoft;
  std::string e = error_of(kTwoTets, spec);
  EXPECT_NE(e.find("object.mesh.materials.sofft: 't.msh' has no physical group 'sofft'; its "
                   "volume groups: hard, soft"),
            std::string::npos)
      << e;
  spec = two_materials();
  spec.materials["base"] = kSoft;
  e = error_of(kTwoTets, spec);
  EXPECT_NE(e.find("object.mesh.materials.base: 'base' in 't.msh' is a physical group of "
                   "dimension 2, not a volume"),
            std::string::npos)
      << e;
  // A cell whose groups have no material, unless there is a default.
  spec = two_materials();
  spec.materials.erase("hard");
  e = error_of(kTwoTets, spec);
  EXPECT_NE(e.find("tetrahedron 2 (volume 2, physical groups: hard) is in no group with a "
                   "material"),
            std::string::npos)
      << e;
  spec.materials["default"] = kHard;
  const Object o = build_text(kTwoTets, spec).object;
  for (const Element& el : o.elements)
    EXPECT_DOUBLE_EQ(el.k1, el.start == 0 ? 100.0 : (el.end == 4 ? 300.0 : 200.0));
}

TEST(MeshObject, TetrahedraHaveNoDiagonals) {
  // Every pair of a tetrahedron's corners is an edge: "edges+diagonals" adds nothing.
  EXPECT_EQ(
      build_text(kTwoTets, two_materials(MeshElements::edges_and_diagonals)).object.element_count(),
      9u);
}

// --- through the scenario reader ---

nlohmann::json mesh_scenario(const std::string& file) {
  return nlohmann::json::parse(R"({
    "object": {"mesh": {"file": ")" +
                               file + R"(", "density_kg_m3": 1000,
               "materials": {"soft": {"k1": 100, "c1": 1, "c2": 10},
                             "hard": {"k1": 300, "c1": 3, "c2": 30, "damper_share": 0.25}}}},
    "fixed_nodes": {"group": "base"},
    "loads": [{"type": "force", "nodes": {"group": "hard", "face": "z+"}, "force": [0, 0, -0.01]}],
    "time": {"dt_s": 1e-5, "duration_s": 1e-3}})");
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::test_temp_dir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(MeshScenario, GroupsSelectPoints) {
  const std::string file = write_temp("two.msh", kTwoTets);
  const Scenario s = testing::scenario_from_json(mesh_scenario(file));
  EXPECT_EQ(s.fixed_nodes, (std::vector<NodeId>{0, 1, 2}));
  ASSERT_EQ(s.loads.size(), 1u);
  // "hard" narrowed to the top face z = 1: nodes 4 (0,0,1) and 5 (1,1,1).
  EXPECT_EQ(s.loads[0].nodes, (std::vector<NodeId>{3, 4}));
  ASSERT_TRUE(s.mesh.has_value());
  EXPECT_EQ(s.mesh->tetrahedra, 2u);
  EXPECT_NEAR(s.mesh->mass_kg, 500.0, 1e-9);
}

TEST(MeshScenario, ErrorsNameTheKeyAndTheGroups) {
  const std::string file = write_temp("two.msh", kTwoTets);
  nlohmann::json doc = mesh_scenario(file);
  doc["fixed_nodes"] = {{"group", "bse"}};
  std::string e = testing::scenario_error(doc);
  EXPECT_NE(e.find("fixed_nodes: there is no physical group 'bse'; the mesh's groups: base, "
                   "hard, soft"),
            std::string::npos)
      << e;
  // A lattice has no groups.
  doc = nlohmann::json::parse(R"({"object": {"lattice": {"nx": 2, "ny": 2, "nz": 2,
    "spacing_m": 0.01, "total_mass_kg": 0.01, "material": {"k1": 10, "c1": 1, "c2": 5}}},
    "fixed_nodes": {"group": "base"}})");
  e = testing::scenario_error(doc);
  EXPECT_NE(e.find("fixed_nodes: there is no physical group 'base'; this object has none"),
            std::string::npos)
      << e;
  // A missing file, a cut one, and a bad key.
  doc = mesh_scenario(testing::test_temp_dir() + "/missing.msh");
  e = testing::scenario_error(doc);
  EXPECT_NE(e.find("object.mesh.file: '" + testing::test_temp_dir() + "/missing.msh': cannot open"),
            std::string::npos)
      << e;
  doc = mesh_scenario(mesh_fixture("box_tet_truncated.msh"));
  e = testing::scenario_error(doc);
  EXPECT_NE(
      e.find("object.mesh.file: '" + mesh_fixture("box_tet_truncated.msh") + "': byte offset"),
      std::string::npos)
      << e;
  doc = mesh_scenario(file);
  doc["object"]["mesh"]["elements"] = "faces";
  e = testing::scenario_error(doc);
  EXPECT_NE(e.find("object.mesh.elements"), std::string::npos) << e;
  doc = mesh_scenario(file);
  doc["object"]["lattice"] = doc["object"]["mesh"];
  e = testing::scenario_error(doc);
  EXPECT_NE(e.find("not several"), std::string::npos) << e;
  doc = mesh_scenario(file);
  doc["object"]["mesh"]["materials"]["soft"]["k1"] = -1;
  e = testing::scenario_error(doc);
  EXPECT_NE(e.find("object.mesh.materials.soft: k1 must be a finite number > 0"), std::string::npos)
      << e;
}

TEST(MeshScenario, TheFileIsFoundBesideTheScenario) {
  // A scenario naming "part.msh" finds it in its own directory, whatever the working
  // directory; the loaded document holds the absolute path, so a copy elsewhere works too.
  const std::string dir = testing::test_temp_dir() + "/beside";
  std::filesystem::create_directories(dir);
  write_temp("beside/part.msh", kTwoTets);
  std::ofstream(dir + "/scenario.json") << mesh_scenario("part.msh").dump();
  const nlohmann::json doc = load_scenario_document(dir + "/scenario.json", {});
  EXPECT_EQ(doc["object"]["mesh"]["file"], std::filesystem::absolute(dir + "/part.msh").string());
  EXPECT_EQ(testing::scenario_from_json(doc).object.node_count(), 5u);
  // An override naming another file is taken beside the scenario as well.
  write_temp("beside/other.msh", kTwoTets);
  const nlohmann::json other =
      load_scenario_document(dir + "/scenario.json", {"object.mesh.file=\"other.msh\""});
  EXPECT_EQ(other["object"]["mesh"]["file"],
            std::filesystem::absolute(dir + "/other.msh").string());
}

}  // namespace
}  // namespace rheosim

namespace rheosim {
namespace {

TEST(ObjectSummary, DegreeHistogramsOfALatticeAndAMesh) {
  // A 3 x 3 x 3 lattice with face diagonals: 8 corners of degree 3 + 3, 12 edge midpoints of
  // 4 + 5, 6 face centres of 5 + 8, and the centre of 6 + 12.
  const Scenario lattice = testing::scenario_from_json(nlohmann::json::parse(R"({
    "object": {"lattice": {"nx": 3, "ny": 3, "nz": 3, "spacing_m": 0.01, "total_mass_kg": 0.027,
               "material": {"k1": 10, "c1": 1, "c2": 5}}}, "time": {"dt_s": 1e-5}})"));
  const nlohmann::json l = object_summary(lattice);
  EXPECT_EQ(l["kind"], "lattice");
  EXPECT_EQ(l["degree_histogram"], nlohmann::json({{"6", 8}, {"9", 12}, {"13", 6}, {"18", 1}}));
  EXPECT_FALSE(l.contains("mesh"));
  EXPECT_EQ(degree_histogram_text(l["degree_histogram"]), "6: 8, 9: 12, 13: 6, 18: 1");
  // The two tetrahedra: tags 1 and 5 meet 3 edges, tags 2, 3, 4 meet 4.
  const std::string file = write_temp("two.msh", kTwoTets);
  const Scenario mesh = testing::scenario_from_json(mesh_scenario(file));
  const nlohmann::json m = object_summary(mesh);
  EXPECT_EQ(m["kind"], "mesh");
  EXPECT_EQ(m["degree_histogram"], nlohmann::json({{"3", 2}, {"4", 3}}));
  EXPECT_EQ(m["mesh"]["tetrahedra"], 2);
  EXPECT_NEAR(m["mesh"]["volume_m3"].get<double>(), 0.5, 1e-15);
  EXPECT_EQ(m["mesh"]["group_points"], nlohmann::json({{"base", 3}, {"hard", 4}, {"soft", 4}}));
}

TEST(MeshScenario, TheShippedBean) {
  // scenarios/press_bean.json: the ellipsoid x^2/15^2 + y^2/10^2 + z^2/8^2 <= 1 mm cut to
  // |z| <= 5 mm has volume pi 15 10 (10 - 2 5^3 / (3 8^2)) mm^3 = 4.099e-6 m^3; the mesh's
  // flat-faced cells lie inside the curved surface, a little less.
  const nlohmann::json doc =
      load_scenario_document(std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/press_bean.json", {});
  const Scenario s = testing::scenario_from_json(doc);
  const double pi = std::acos(-1.0);
  const double exact = pi * 15.0 * 10.0 * (10.0 - 2.0 * 125.0 / (3.0 * 64.0)) * 1e-9;
  ASSERT_TRUE(s.mesh);
  EXPECT_LT(s.mesh->volume_m3, exact);
  EXPECT_GT(s.mesh->volume_m3, 0.97 * exact);
  double mass = 0.0;
  for (double m : s.object.mass_kg)
    mass += m;
  EXPECT_NEAR(mass, 1100.0 * s.mesh->volume_m3, 1e-12 * mass);
  // Fixed: the flat base at z = -5 mm; driven: the flat top at z = +5 mm; every point there.
  std::size_t on_base = 0, on_top = 0;
  for (const Vec3& p : s.object.position) {
    on_base += std::abs(p.z() + 0.005) < 1e-9;
    on_top += std::abs(p.z() - 0.005) < 1e-9;
  }
  EXPECT_EQ(s.fixed_nodes.size(), on_base);
  ASSERT_TRUE(s.indenter);
  EXPECT_EQ(s.indenter->nodes.size(), on_top);
  EXPECT_GT(on_top, 20u);
  for (NodeId i : s.fixed_nodes)
    EXPECT_NEAR(s.object.position[i].z(), -0.005, 1e-9);
  for (NodeId i : s.indenter->nodes)
    EXPECT_NEAR(s.object.position[i].z(), 0.005, 1e-9);
  EXPECT_GE(s.object.node_count(), 300u);
  EXPECT_LE(s.object.node_count(), 2000u);
}

}  // namespace
}  // namespace rheosim
