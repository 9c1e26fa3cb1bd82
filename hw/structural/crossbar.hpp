#pragma once

// The crossbar from the units' result FIFOs to the accumulator banks (docs/microarchitecture.md,
// "Result FIFOs and crossbar"). Each cycle it offers the FIFOs' results oldest first (by their
// place in the issue stream), up to two of each FIFO, each one's updates in order (start point,
// then end point); a FIFO's first refused update ends its offers for the cycle; a result whose
// last update a bank accepted is popped. Under scoreboard control it also checks, where the updates
// meet the banks, that each one goes in the cycle the issue stage reserved: a scoreboard that let a
// hazard through is a SystemC error, not a wrong count.

#include <cstdint>
#include <queue>
#include <utility>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/structural/accumulator_bank.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/result_fifo.hpp"

namespace rheosim::hw::structural {

class Crossbar : public sc_core::sc_module {
 public:
  sc_core::sc_vector<sc_core::sc_port<ResultFifoReadIf>> fifo;  // one per unit
  sc_core::sc_vector<sc_core::sc_port<BankPortIf>> bank;        // one per bank

  Crossbar(const sc_core::sc_module_name& name, AcceleratorClock& clock,
           const AcceleratorConfig& config);
  const char* kind() const override { return "Crossbar"; }
  PhaseProcess& process() { return process_; }
  // Results routed so far.
  std::uint64_t results() const { return results_; }

 private:
  void end_of_elaboration() override;
  void route_method();
  // Offers one update of `r` (its start point's or end point's); true when accepted.
  bool offer(UnitResult& r, bool end_point, std::int64_t cycle);

  AcceleratorClock& clock_;
  PhaseProcess process_;
  std::uint32_t units_, banks_;
  bool scoreboard_;
  std::uint64_t results_ = 0;
  std::vector<ResultFifoReadIf*> fifo_;  // the ports' interfaces
  std::vector<BankPortIf*> bank_;
  // The FIFOs to serve this cycle by the age of their oldest result, youngest on top last.
  using Head = std::pair<std::uint64_t, std::uint32_t>;  // (sequence, unit)
  std::priority_queue<Head, std::vector<Head>, std::greater<>> oldest_;
  std::vector<int> served_;
};

}  // namespace rheosim::hw::structural
