// The program was built without Verilator: the verilated element circuit is refused.

#include "hw/verilated/verilated_element_circuit.hpp"

namespace rheosim::hw::verilated {

bool available() {
  return false;
}

std::string refusal(const AcceleratorConfig&) {
  return "\"verilated\" needs the element circuit compiled by Verilator, and this rheosim was "
         "built without it (CMake found no `verilator`): install it (scripts/setup.sh) and "
         "configure the build again, or use element_circuit = \"model\"";
}

void install() {}

}  // namespace rheosim::hw::verilated
