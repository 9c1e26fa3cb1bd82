#pragma once

#include <cstdint>
#include <vector>

#include "sw/model/element_kernel.hpp"
#include "sw/model/object.hpp"

namespace rheosim {

// One element as a force pass streams it: its two ends, its material and the natural length
// of its Voigt part. The accelerator's element memory holds the same fields.
struct ElementRecord {
  NodeId start;
  NodeId end;
  std::uint32_t material;  // index into ElementTable::materials
  double natural_length;   // L [m]
};

// The elements and the distinct materials they use: a lattice of one material streams 24
// bytes per element instead of repeating its parameters.
struct ElementTable {
  std::vector<ElementRecord> elements;
  std::vector<MaterialParams> materials;

  std::size_t size() const { return elements.size(); }
  const MaterialParams& material_of(std::size_t k) const { return materials[elements[k].material]; }
};

}  // namespace rheosim
