#pragma once

// One accumulator bank (docs/microarchitecture.md, "Accumulator banks"): one port and an
// A-cycle read-modify-write pipeline over the sums of its points (point i in bank i mod B). It
// accepts an offered update unless its port is taken in that cycle or the point's previous
// update is still in its pipeline, and adds an accepted update into the point's sum A cycles
// later, so a point's terms are summed in the order the bank accepted them. When a point's
// last update of the pass (of the step) is in, it tells the node-update unit.

#include <cstdint>
#include <vector>

#include <systemc>

#include "hw/datapath/circuits.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/pass_record.hpp"
#include "hw/structural/ring.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

struct BankUpdate {
  std::uint32_t point = 0;
  Word term[3] = {};
  bool subtract = false;  // the element's start point: - f e
  std::size_t step = 0;
};

enum class Refusal : std::uint8_t { none, port, raw };

class BankPortIf : public virtual sc_core::sc_interface {
 public:
  // Offers an update in `cycle` (the crossbar's phase): accepted, or why not.
  virtual Refusal offer(const BankUpdate& update, std::int64_t cycle) = 0;
};

// The node-update unit as the banks see it.
class SumsIf : public virtual sc_core::sc_interface {
 public:
  // Point p's sum of step `step` is complete: its last update was written in `cycle`.
  virtual void sum_complete(std::uint32_t p, std::size_t step, std::int64_t cycle) = 0;
};

class AccumulatorBank : public sc_core::sc_module, public BankPortIf {
 public:
  sc_core::sc_export<BankPortIf> in;
  sc_core::sc_port<SumsIf> sums;

  AccumulatorBank(const sc_core::sc_module_name& name, AcceleratorClock& clock, std::uint32_t index,
                  std::uint32_t banks, std::uint32_t adder_latency_cycles, PassFaults& faults,
                  StepStalls& stalls);
  const char* kind() const override { return "AccumulatorBank"; }

  // LOAD: the datapath, and each point's number of updates in a pass (its degree).
  void load(DatapathCircuits& circuits, const std::vector<std::uint32_t>& degree);
  // A pass (a RUN with streaming overlap) starts: empty, every sum fresh.
  void begin_pass();
  Refusal offer(const BankUpdate& update, std::int64_t cycle) override;
  bool idle() const { return pipeline_.empty(); }
  std::uint64_t updates() const { return updates_; }
  std::int64_t last_write_cycle() const { return last_write_; }

  // Test hook: a bank held not-ready refuses every update (counted as bank_port).
  void hold(bool not_ready) { held_ = not_ready; }

  // Trace: a read-modify-write is in the pipeline.
  tlmlib::TraceSignal busy{"busy"};
  bool tracing = false;

 private:
  void write_method();
  void write(const BankUpdate& u, std::int64_t cycle);

  struct InAdder {
    std::int64_t writes;  // the cycle its sum is written
    BankUpdate update;
  };

  AcceleratorClock& clock_;
  // The bank's process wakes in the cycles a read-modify-write completes, first in the cycle
  // (before the node-update unit or the crossbar look at the sums).
  PhaseProcess process_;
  std::uint32_t index_, banks_;
  std::int64_t adder_;
  PassFaults& faults_;
  StepStalls& stalls_;
  DatapathCircuits* circuits_ = nullptr;
  // Per point of this bank (local index i / B):
  std::vector<std::uint32_t> degree_, left_;  // updates per pass, and left in this one
  std::vector<std::int64_t> accepted_;        // the cycle of its latest accepted update
  std::vector<std::uint8_t> saturated_;       // a sum of this pass saturated
  Ring<InAdder> pipeline_;
  std::int64_t port_cycle_ = -1;  // the cycle its port last accepted an update
  std::int64_t last_write_ = 0;
  std::uint64_t updates_ = 0;
  bool held_ = false;
};

}  // namespace rheosim::hw::structural
