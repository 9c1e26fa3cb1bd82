#pragma once

// One element circuit, time-multiplexed (docs/microarchitecture.md, "Element units"): a
// D-stage pipeline that takes an element every II cycles. Its stage registers hold the
// elements in flight (the operands the issue stage read); in the cycle an element completes its
// D-th advancing cycle, the circuit's result (f e, Ddot, D + dt Ddot) is written into the unit's
// result FIFO and its state back to the element memory. A unit whose due result finds its FIFO
// full freezes: nothing in it moves and it takes nothing, so the refusal travels back.
//
// With an RTL circuit (accelerator.element_circuit = "verilated") the unit's datapath is that
// circuit, a child module: the unit writes an element's operands and in_valid in the cycle it
// takes it and gives the circuit a rising clock edge at the end of every advancing cycle in
// which it holds or takes an element (a frozen unit gates the clock: its circuit holds still;
// an empty one needs no edge, as no register holds a valid element). The D-th edge after an
// element's own puts its result on the outputs, in the cycle the unit writes it to its FIFO: the
// unit writes the entry in its phase and fills its numbers from the outputs after the edge,
// before the crossbar can see it.

#include <cstdint>
#include <memory>

#include <systemc>

#include "hw/datapath/circuits.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/element_memory.hpp"
#include "hw/structural/pass_record.hpp"
#include "hw/structural/result_fifo.hpp"
#include "hw/structural/ring.hpp"
#include "hw/structural/rtl_element_circuit.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

// An element as the issue stage hands it to a unit.
struct IssuedElement {
  ElementOperands operands;
  std::uint64_t sequence = 0;  // its place in the issue stream (its age)
  std::size_t step = 0;
  std::int64_t reserved_start = -1, reserved_end = -1;  // scoreboard: its update cycles
};

// What the issue stage sees of a unit in the cycle it issues (phase 5: the unit has already
// decided whether it advances in this cycle).
class UnitInputIf : public virtual sc_core::sc_interface {
 public:
  // It has advanced II cycles since it last took an element.
  virtual bool free(std::int64_t cycle) const = 0;
  // Free, not frozen in this cycle, and with D = 1 room in its FIFO for the result.
  virtual bool can_take(std::int64_t cycle) const = 0;
  virtual void take(const IssuedElement& element, std::int64_t cycle) = 0;
};

class ElementUnit : public sc_core::sc_module, public UnitInputIf {
 public:
  sc_core::sc_export<UnitInputIf> in;
  sc_core::sc_port<ResultFifoWriteIf> out;
  sc_core::sc_port<ElementStateIf> state;

  ElementUnit(const sc_core::sc_module_name& name, AcceleratorClock& clock,
              std::uint32_t depth_cycles, std::uint32_t initiation_interval, StepStalls& stalls,
              bool rtl_circuit = false);
  const char* kind() const override { return "ElementUnit"; }

  // LOAD: the circuit's arithmetic in the datapath's format.
  void load(DatapathCircuits& circuits) { circuits_ = &circuits; }
  // A pass starts (cycle 0): empty; `advance` in a RUN's steps (D + dt Ddot is formed).
  void begin_pass(bool advance);

  bool free(std::int64_t cycle) const override;
  bool can_take(std::int64_t cycle) const override;
  void take(const IssuedElement& element, std::int64_t cycle) override;

  bool empty() const { return pipeline_.empty(); }
  std::uint64_t taken() const { return taken_; }
  // The cycle after the last result this pass left (0: none).
  std::int64_t last_result_cycle(std::size_t step = 0) const;

  // Trace: a result leaves (valid), the unit can take an element (ready), it is frozen
  // (stalled), elements in its pipeline.
  tlmlib::TraceSignal valid{"valid"}, ready{"ready"}, stalled{"stalled"}, in_flight{"in_flight"};
  bool tracing = false;

 private:
  void advance_method();
  // RTL circuit: the clock edge that ends the cycle.
  void clock_edge_method();
  // Advancing cycles completed before `cycle` (frozen cycles do not count).
  std::int64_t advances(std::int64_t cycle) const {
    return cycle - frozen_cycles_ + (frozen_in_ == cycle ? 1 : 0);
  }
  void emit(std::int64_t cycle);
  UnitResult result_of(const IssuedElement& element, std::int64_t cycle) const;
  void retire(const UnitResult& r);

  struct InFlight {
    IssuedElement element;
    std::int64_t due;  // the advance count of its last stage
  };

  AcceleratorClock& clock_;
  PhaseProcess process_;
  std::int64_t depth_, ii_;
  StepStalls& stalls_;
  DatapathCircuits* circuits_ = nullptr;
  bool advance_ = false;
  Ring<InFlight> pipeline_;
  std::int64_t frozen_cycles_ = 0;  // frozen cycles so far this pass
  std::int64_t frozen_in_ = -1;     // the last cycle it froze in
  std::int64_t last_take_ = -1;     // advance count when it last took an element (-1: none)
  std::uint64_t taken_ = 0;
  std::vector<std::int64_t> last_result_;  // per step: the cycle after its last result left
  bool trace_clear_ = false;               // one more cycle to clear the traced signals

  std::unique_ptr<RtlElementCircuit> rtl_;
  // The edge: its process runs a delta after the unit's phase or after a take (in the issue
  // phase, whose signal writes the edge then samples), writes the rising clock, lets the
  // circuit evaluate and reads its outputs two deltas later, all before the next cycle.
  void schedule_edge(std::int64_t cycle);
  sc_core::sc_event edge_event_;
  std::int64_t edge_cycle_ = -1;  // the cycle whose edge is scheduled
  int edge_delta_ = 0;            // 0: rise, 1: the circuit evaluates, 2: outputs settled
  bool result_due_ = false;       // the edge brings the result of the FIFO's newest entry
};

}  // namespace rheosim::hw::structural
