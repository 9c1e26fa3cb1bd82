#include "hw/structural/rtl_element_circuit.hpp"

namespace rheosim::hw::structural {

namespace {
RtlElementCircuitFactory installed = nullptr;
}

void install_rtl_element_circuit(RtlElementCircuitFactory factory) {
  installed = factory;
}
RtlElementCircuitFactory rtl_element_circuit_factory() {
  return installed;
}

}  // namespace rheosim::hw::structural
