#include "sw/model/object.hpp"

#include <cmath>
#include <sstream>

#include "sw/util/format.hpp"

namespace rheosim {

namespace {

bool finite3(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

[[noreturn]] void fail(const std::string& where, const std::string& what, std::size_t index,
                       const std::string& detail) {
  std::ostringstream os;
  os << where << "." << what << "[" << index << "]: " << detail;
  throw ObjectError(os.str());
}

}  // namespace

double Object::initial_length(std::size_t k) const {
  const Element& e = elements[k];
  return (position[e.end] - position[e.start]).norm();
}

void validate(const Object& object, const std::string& where) {
  const std::size_t n = object.node_count();
  if (n == 0) throw ObjectError(where + ": the object has no nodes");
  if (object.velocity.size() != n || object.mass_kg.size() != n)
    throw ObjectError(where + ": node arrays differ in length");
  if (object.damper_length.size() != object.element_count())
    throw ObjectError(where + ": element arrays differ in length");
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite3(object.position[i])) fail(where, "nodes", i, "position is not finite");
    if (!finite3(object.velocity[i])) fail(where, "nodes", i, "velocity is not finite");
    const double m = object.mass_kg[i];
    if (!std::isfinite(m) || m <= 0.0)
      fail(where, "nodes", i, "mass must be > 0 kg, got " + format_double(m));
  }
  for (std::size_t k = 0; k < object.element_count(); ++k) {
    const Element& e = object.elements[k];
    if (e.start >= n)
      fail(where, "elements", k,
           "start node " + std::to_string(e.start) + " does not exist (" + std::to_string(n) +
               " nodes)");
    if (e.end >= n)
      fail(where, "elements", k,
           "end node " + std::to_string(e.end) + " does not exist (" + std::to_string(n) +
               " nodes)");
    if (e.start == e.end)
      fail(where, "elements", k, "joins node " + std::to_string(e.start) + " to itself");
    // The rule is text only a failure needs: built then, not for every valid element.
    auto check = [&](const char* name, double v, bool ok, const char* rule) {
      if (!std::isfinite(v)) fail(where, "elements", k, std::string(name) + " is not finite");
      if (!ok)
        fail(where, "elements", k,
             std::string(name) + " must be " + rule + ", got " + format_double(v));
    };
    check("k1", e.k1, e.k1 > 0.0, "> 0");
    check("c1", e.c1, e.c1 >= 0.0, ">= 0");
    check("c2", e.c2, e.c2 > 0.0, "> 0");
    check("natural_length", e.natural_length, e.natural_length > 0.0, "> 0");
    const double l0 = object.initial_length(k);
    if (!(l0 > 0.0))
      fail(where, "elements", k,
           "zero initial length: nodes " + std::to_string(e.start) + " and " +
               std::to_string(e.end) + " are at the same position");
    const double d = object.damper_length[k];
    if (!std::isfinite(d)) fail(where, "elements", k, "damper length is not finite");
    if (!(d > 0.0 && d < l0))
      fail(where, "elements", k,
           "damper length must be in (0, l(0) = " + format_double(l0) +
               " m): both the damper and the Voigt part need a positive length (0 < a < 1), "
               "got " +
               format_double(d));
  }
}

std::vector<std::uint32_t> node_degrees(const Object& object) {
  std::vector<std::uint32_t> degree(object.node_count(), 0);
  for (const Element& e : object.elements) {
    ++degree[e.start];
    ++degree[e.end];
  }
  return degree;
}

}  // namespace rheosim
