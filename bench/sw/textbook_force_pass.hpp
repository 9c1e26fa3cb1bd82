#pragma once

// The baseline the golden model's speed is measured against: the force pass as anyone would
// first write it. Structure-of-arrays positions and velocities, one scatter pass over the
// element table, compiled with -O3 -march=native and FMA allowed (textbook_force_pass.cpp).

#include <cstdint>
#include <vector>

namespace rheosim::bench {

struct TextbookLattice {
  std::vector<double> x, y, z, vx, vy, vz;  // per point
  std::vector<double> fx, fy, fz;           // per point, written by the pass
  struct Element {
    std::uint32_t start, end, material;
    double natural_length;
  };
  std::vector<Element> elements;
  std::vector<double> damper_length, damper_rate;  // per element
  struct Material {
    double k1, c1, c2, inv_c1_plus_c2;
  };
  std::vector<Material> materials;
};

// An n^3 cube with face diagonals in generator order (ordered), at rest with D = l - L, the
// points moved a little so that forces are not zero.
TextbookLattice make_textbook_lattice(int n);

// One force pass: zero the forces, then for every element f e to its end and -f e to its start.
void textbook_force_pass(TextbookLattice& lattice);

}  // namespace rheosim::bench
