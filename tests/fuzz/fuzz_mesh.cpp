// libFuzzer harness for the Gmsh .msh reader: every input is parsed as a .msh file (ASCII or
// binary, as its header says) and, when it parses, built into an object with one default
// material, with and without face diagonals, and its physical groups selected. Bad input must
// end in MeshFormatError or ObjectError, never in a crash, a sanitizer report, a hang or
// unbounded memory.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "sw/mesh/gmsh_reader.hpp"
#include "sw/mesh/mesh_object.hpp"
#include "sw/model/point_set.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  rheosim::GmshMesh mesh;
  try {
    mesh = rheosim::parse_gmsh(bytes, "fuzz.msh");
  } catch (const rheosim::MeshFormatError&) {
    return 0;
  }
  for (rheosim::MeshElements elements :
       {rheosim::MeshElements::edges, rheosim::MeshElements::edges_and_diagonals}) {
    rheosim::MeshObjectSpec spec;
    spec.elements = elements;
    spec.density_kg_m3 = 1000.0;
    spec.materials["default"] = rheosim::Material{100.0, 1.0, 10.0, 0.5};
    try {
      const rheosim::MeshObject built = rheosim::build_mesh_object(mesh, spec, "object.mesh");
      rheosim::validate(built.object, "object");
      for (const auto& [name, members] : built.object.point_groups) {
        rheosim::PointSelector selector;
        selector.group = name;
        selector.face = rheosim::Face{2, 1};
        try {
          rheosim::select_points(built.object, selector, "fixed_nodes");
        } catch (const rheosim::ObjectError&) {
        }
      }
    } catch (const rheosim::ObjectError&) {
    }
  }
  return 0;
}
