#pragma once

// The element circuit as RTL simulated by another tool (the emitted Verilog compiled by
// Verilator, hw/verilated): a child module of its element unit, which drives its clock, valid
// and operands through signals and reads its results back (accelerator.element_circuit =
// "verilated"). hw/structural knows only this interface; the program installs the factory.

#include <memory>

#include "hw/datapath/circuits.hpp"

namespace rheosim::hw::structural {

// The circuit's input ports in the emitted module's order: both points' x and v, D, L, the
// material's k1, c1, c2, 1/(c1 + c2), dt and the collapse length, as raw fixed-point words.
inline constexpr int kRtlElementInputs = 20;

// The circuit's input words for an element: its operands as the unit carries them, then its
// material's constants, dt and the collapse length from the datapath.
void rtl_element_inputs(const ElementOperands& operands, const DatapathCircuits& circuits,
                        Word (&words)[kRtlElementInputs]);

struct RtlElementOutputs {
  bool valid = false;
  Word force[3] = {}, damper_rate = 0, damper_next = 0;  // raw words, sign-extended
  ElementCircuitFlags flags;
};

class RtlElementCircuit {
 public:
  virtual ~RtlElementCircuit() = default;
  // Writes in_valid and the operands (sampled by the next rising edge).
  virtual void drive(bool valid, const Word (&inputs)[kRtlElementInputs]) = 0;
  virtual void drive_valid(bool valid) = 0;
  // Writes the clock signal.
  virtual void clock(bool level) = 0;
  // The output ports' values (after the edge has settled).
  virtual void read(RtlElementOutputs& out) const = 0;
};

// Makes a circuit; called while a unit is constructed, so that the circuit is its child
// module.
using RtlElementCircuitFactory = std::unique_ptr<RtlElementCircuit> (*)();
void install_rtl_element_circuit(RtlElementCircuitFactory factory);
RtlElementCircuitFactory rtl_element_circuit_factory();

}  // namespace rheosim::hw::structural
