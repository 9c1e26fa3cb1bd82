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

void rtl_element_inputs(const ElementOperands& op, const DatapathCircuits& circuits,
                        Word (&words)[kRtlElementInputs]) {
  for (int c = 0; c < 3; ++c) {
    words[c] = op.x_start[c];
    words[3 + c] = op.v_start[c];
    words[6 + c] = op.x_end[c];
    words[9 + c] = op.v_end[c];
  }
  words[12] = op.damper_length;
  words[13] = op.natural_length;
  circuits.element_constants(op.material, words + 14);
}

}  // namespace rheosim::hw::structural
