#include "hw/timing/format_timing.hpp"
#include "hw/verilated/verilated_element_circuit.hpp"

namespace rheosim::hw::verilated {

AcceleratorConfig built_configuration() {
  AcceleratorConfig a;
  a.model = TimingModel::structural;
  a.number_format = NumberFormat::fixed;
  a.element_circuit = ElementCircuit::verilated;
  a.pipeline_depth_cycles =
      default_format_timing(NumberFormat::fixed, a.fixed_point, a.clock_hz, a.operator_library)
          .pipeline_depth_cycles;
  return a;
}

std::uint64_t verilog_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace rheosim::hw::verilated
