#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "sw/model/element_kernel.hpp"
#include "sw/model/vec3.hpp"

namespace rheosim {

using NodeId = std::uint32_t;

// One three-element model between two mass points, as a scenario describes it.
struct Element {
  NodeId start = 0;
  NodeId end = 0;
  double k1 = 0.0;              // [N/m]
  double c1 = 0.0;              // [N s/m]
  double c2 = 0.0;              // [N s/m]
  double natural_length = 0.0;  // L of the Voigt part [m]
};

// A lattice object before simulation: topology, parameters and initial state.
struct Object {
  std::vector<Vec3> position;   // x_i(0) [m]
  std::vector<Vec3> velocity;   // v_i(0) [m/s]
  std::vector<double> mass_kg;  // m_i
  std::vector<Element> elements;
  std::vector<double> damper_length;  // D_k(0) = (1 - a_k(0)) l_k(0) [m]
  // A mesh's physical groups: name -> sorted node ids (empty for lattices and node lists).
  std::map<std::string, std::vector<NodeId>> point_groups;

  std::size_t node_count() const { return position.size(); }
  std::size_t element_count() const { return elements.size(); }
  double initial_length(std::size_t k) const;
};

// Thrown for a physically meaningless object; the message names the node or element.
struct ObjectError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks every precondition of model.md: finite values, m > 0, k1 > 0, c1 >= 0, c2 > 0, L > 0,
// both ends exist and differ, non-zero initial length, 0 < D < l(0). `where` prefixes messages,
// e.g. "object".
void validate(const Object& object, const std::string& where = "object");

// Number of elements incident on each node.
std::vector<std::uint32_t> node_degrees(const Object& object);

}  // namespace rheosim
