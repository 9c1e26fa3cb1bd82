#pragma once

// The element circuit's RTL compiled by Verilator (SystemC output) as the datapath of the
// structural model's element units (accelerator.element_circuit = "verilated";
// hw/structural/rtl_element_circuit.hpp). The RTL depends on the formats, rounding, clock,
// operator library and D, so the program carries the circuit of one configuration, built by
// CMake: the default fixed-point one (built_configuration()). Other configurations are refused.

#include <cstdint>
#include <string>

#include "hw/accelerator_config.hpp"

namespace rheosim::hw::verilated {

// Whether this program was built with Verilator (CMake found it).
bool available();
// The configuration the compiled circuit was emitted for: the defaults with fixed point and D
// from the schedule.
AcceleratorConfig built_configuration();
// Empty if `config`'s element circuit is the compiled one; else why not, naming what it was
// built for and how to use it.
std::string refusal(const AcceleratorConfig& config);
// Makes the element units of the structural models built from now on use the compiled circuit.
void install();

// FNV-1a of the emitted text: which circuit the program carries.
std::uint64_t verilog_hash(const std::string& text);

}  // namespace rheosim::hw::verilated
