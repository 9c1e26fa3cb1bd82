// The lattice generator against counts and lengths worked out by hand.

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "sw/golden/force_pass.hpp"
#include "sw/model/lattice.hpp"

namespace rheosim {
namespace {

LatticeSpec spec(int nx, int ny, int nz, Diagonals d) {
  LatticeSpec s;
  s.nx = nx, s.ny = ny, s.nz = nz;
  s.spacing_m = 0.5;  // a power of two: lattice coordinates are exact
  s.diagonals = d;
  s.point_mass_kg = 0.01;
  s.material = {100.0, 1.0, 10.0, 0.25};
  return s;
}

std::size_t hand_count(std::size_t nx, std::size_t ny, std::size_t nz, Diagonals d) {
  std::size_t edges = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
  std::size_t faces =
      2 * ((nx - 1) * (ny - 1) * nz + (nx - 1) * ny * (nz - 1) + nx * (ny - 1) * (nz - 1));
  std::size_t body = 4 * (nx - 1) * (ny - 1) * (nz - 1);
  return edges + (d == Diagonals::none ? 0 : faces) + (d == Diagonals::face_and_body ? body : 0);
}

TEST(Lattice, ElementCountsMatchHandCounts) {
  for (Diagonals d : {Diagonals::none, Diagonals::face, Diagonals::face_and_body})
    for (auto [nx, ny, nz] : {std::array<int, 3>{2, 2, 2}, {3, 4, 5}, {1, 6, 2}, {7, 1, 1}}) {
      const Object obj = generate_lattice(spec(nx, ny, nz, d));
      EXPECT_EQ(obj.element_count(), hand_count(nx, ny, nz, d)) << nx << "x" << ny << "x" << nz;
      EXPECT_EQ(lattice_element_count(nx, ny, nz, d), obj.element_count());
      EXPECT_EQ(obj.node_count(), static_cast<std::size_t>(nx * ny * nz));
    }
  // The benchmark lattice: 20x20x20 with face diagonals, "about 66k elements".
  EXPECT_EQ(lattice_element_count(20, 20, 20, Diagonals::face), 66120u);
}

TEST(Lattice, ElementsAreDistinctEdgesAndDiagonalsOfTheGrid) {
  const Object obj = generate_lattice(spec(4, 3, 3, Diagonals::face_and_body));
  std::set<std::pair<NodeId, NodeId>> pairs;
  for (std::size_t k = 0; k < obj.element_count(); ++k) {
    const Element& e = obj.elements[k];
    EXPECT_TRUE(pairs.insert({std::min(e.start, e.end), std::max(e.start, e.end)}).second)
        << "element " << k << " duplicates a pair";
    const double ratio = obj.initial_length(k) / 0.5;
    const double r2 = ratio * ratio;
    EXPECT_TRUE(std::abs(r2 - 1) < 1e-12 || std::abs(r2 - 2) < 1e-12 || std::abs(r2 - 3) < 1e-12)
        << "element " << k << " has length " << obj.initial_length(k);
  }
}

TEST(Lattice, InteriorPointsHaveTheFullDegree) {
  const Object face = generate_lattice(spec(5, 5, 5, Diagonals::face));
  const Object body = generate_lattice(spec(5, 5, 5, Diagonals::face_and_body));
  const NodeId centre = 2 + 5 * (2 + 5 * 2);
  EXPECT_EQ(node_degrees(face)[centre], 6u + 12u);       // 6 edges, 12 face diagonals
  EXPECT_EQ(node_degrees(body)[centre], 6u + 12u + 8u);  // and 8 body diagonals
  EXPECT_EQ(node_degrees(face)[0], 3u + 3u);             // a corner: 3 edges, 3 face diagonals
}

TEST(Lattice, StartsAtRestWithTheGivenDamperShare) {
  const Object obj = generate_lattice(spec(3, 3, 3, Diagonals::face_and_body));
  for (std::size_t k = 0; k < obj.element_count(); ++k) {
    EXPECT_NEAR(obj.elements[k].natural_length, 0.75 * obj.initial_length(k), 1e-15);
    EXPECT_NEAR(obj.damper_length[k], 0.25 * obj.initial_length(k), 1e-15);
  }
  std::vector<Vec3> force;
  std::vector<double> damper_rate;
  accumulate_internal_forces(make_element_table(obj), obj.position, obj.velocity, obj.damper_length,
                             force, damper_rate);
  for (const Vec3& f : force)
    EXPECT_LT(f.norm(), 1e-12);
}

TEST(Lattice, MassIsSplitOrGivenPerPoint) {
  LatticeSpec s = spec(2, 3, 4, Diagonals::face);
  s.point_mass_kg.reset();
  s.total_mass_kg = 2.4;
  const Object obj = generate_lattice(s);
  for (double m : obj.mass_kg)
    EXPECT_DOUBLE_EQ(m, 0.1);
}

TEST(Lattice, RegionsSetMaterialAndMass) {
  LatticeSpec s = spec(4, 2, 2, Diagonals::none);
  MaterialRegion soft;
  soft.box = {Vec3(-1, -1, -1), Vec3(0.76, 9, 9)};  // midpoints with x <= 0.75: the first cells
  soft.material = Material{10.0, 0.5, 2.0, 0.5};
  soft.point_mass_kg = 0.5;
  s.regions.push_back(soft);
  const Object obj = generate_lattice(s);
  for (std::size_t k = 0; k < obj.element_count(); ++k) {
    const Element& e = obj.elements[k];
    const double mid_x = 0.5 * (obj.position[e.start].x() + obj.position[e.end].x());
    EXPECT_EQ(e.k1, mid_x <= 0.76 ? 10.0 : 100.0) << "element " << k;
  }
  for (std::size_t i = 0; i < obj.node_count(); ++i)
    EXPECT_EQ(obj.mass_kg[i], obj.position[i].x() <= 0.76 ? 0.5 : 0.01) << "point " << i;
}

TEST(Lattice, RandomizationIsReproducibleAndKeepsTheTopology) {
  LatticeSpec s = spec(4, 4, 3, Diagonals::face);
  const Object regular = generate_lattice(s);
  s.randomization = LatticeRandomization{42, 0.2, 0.5, true};
  const Object a = generate_lattice(s), b = generate_lattice(s);
  s.randomization->seed = 43;
  const Object c = generate_lattice(s);
  EXPECT_EQ(a.position, b.position);
  EXPECT_NE(a.position, c.position);
  auto undirected = [](const Object& o) {
    std::multiset<std::pair<NodeId, NodeId>> pairs;
    for (const Element& e : o.elements)
      pairs.insert({std::min(e.start, e.end), std::max(e.start, e.end)});
    return pairs;
  };
  EXPECT_EQ(undirected(a), undirected(regular));
  std::size_t flipped = 0, moved = 0;
  for (std::size_t k = 0; k < a.element_count(); ++k) {
    flipped += a.elements[k].start > a.elements[k].end;
    moved += a.elements[k].start != regular.elements[k].start ||
             a.elements[k].end != regular.elements[k].end;
  }
  EXPECT_GT(flipped, a.element_count() / 4);
  EXPECT_GT(moved, a.element_count() / 2);
  for (std::size_t i = 0; i < a.node_count(); ++i)
    EXPECT_LE((a.position[i] - regular.position[i]).cwiseAbs().maxCoeff(), 0.2 * 0.5);
}

TEST(Lattice, RejectsMeaninglessSpecs) {
  LatticeSpec s = spec(1, 1, 1, Diagonals::face);
  EXPECT_THROW(generate_lattice(s), ObjectError);
  s = spec(2, 2, 2, Diagonals::face);
  s.material.c2 = 0.0;
  EXPECT_THROW(generate_lattice(s), ObjectError);
  s = spec(2, 2, 2, Diagonals::face);
  s.total_mass_kg = 1.0;  // both masses given
  EXPECT_THROW(generate_lattice(s), ObjectError);
}

}  // namespace
}  // namespace rheosim
