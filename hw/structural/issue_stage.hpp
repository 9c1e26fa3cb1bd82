#pragma once

// The issue stage (docs/microarchitecture.md, "Issue stage"): takes elements in stream order,
// each cycle as many as it has free units, read ports and (under scoreboard control) free bank
// cycles and FIFO entries; it reads each element's record into its head register, its D and
// both points in the cycle it issues, and hands it to a unit. It counts the cycles it could not
// issue, by the first rule that failed. Under scoreboard control it holds the scoreboard: when
// each point's latest update leaves its adder, which bank cycles are reserved, and when each
// unit's results leave its FIFO.

#include <cstdint>
#include <deque>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/element_memory.hpp"
#include "hw/structural/element_unit.hpp"
#include "hw/structural/pass_record.hpp"
#include "hw/structural/point_memory.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

// A cycle's stall cause as the trace shows it (stall_cause), in the order the rules are tried.
enum class StallCause : std::uint8_t {
  none = 0,
  memory_port = 1,
  raw_hazard = 2,
  bank_conflict = 3,
  operand_wait = 4,
  backpressure = 5,
  unit_stalled = 6,
};
const char* to_string(StallCause cause);

class IssueStage : public sc_core::sc_module {
 public:
  sc_core::sc_port<ElementSourceIf> elements;
  sc_core::sc_port<PointReadIf> points;
  sc_core::sc_vector<sc_core::sc_port<UnitInputIf>> units;

  IssueStage(const sc_core::sc_module_name& name, AcceleratorClock& clock,
             const AcceleratorConfig& config, StepStalls& stalls);
  const char* kind() const override { return "IssueStage"; }

  void load(std::size_t element_count, std::size_t point_count);
  // A pass (with streaming overlap a RUN of `steps` steps) starts issuing now.
  void begin_pass(std::size_t steps, bool overlap);
  void halt() { halted_ = true; }
  bool done() const { return next_ >= total_; }
  // Per step: the cycles of its first and last issue (first < 0: nothing issued).
  std::int64_t first_issue(std::size_t step = 0) const { return first_issue_[step]; }
  std::int64_t last_issue(std::size_t step = 0) const { return last_issue_[step]; }

  // Trace: elements issued in the cycle, and the cycle's stall cause.
  tlmlib::TraceSignal issued{"issued"}, stall_cause{"stall_cause"};
  bool tracing = false;

 private:
  void end_of_elaboration() override;
  void issue_method();
  // Scoreboard: the bank's port is reserved in `cycle`.
  bool bank_reserved(std::uint32_t bank, std::int64_t cycle) const {
    return bank_last_[bank] == cycle || bank_previous_[bank] == cycle;
  }
  void reserve_bank(std::uint32_t bank, std::int64_t cycle) {
    bank_previous_[bank] = bank_last_[bank];
    bank_last_[bank] = cycle;
  }
  bool fifo_room(std::uint32_t unit, std::int64_t arrives);

  AcceleratorClock& clock_;
  PhaseProcess process_;
  const AcceleratorConfig config_;
  const bool scoreboard_;
  StepStalls& stalls_;
  std::size_t elements_ = 0;
  std::size_t steps_ = 1, next_ = 0, total_ = 0;
  bool overlap_ = false, halted_ = false;
  bool head_valid_ = false;  // the head register holds element next_'s record
  ElementOperands head_;
  std::vector<std::int64_t> first_issue_, last_issue_;
  // The scoreboard (in its own terms: update cycles, not issue cycles).
  std::vector<std::int64_t> point_free_;  // the first cycle a point's next update may start
  std::vector<std::int64_t> bank_last_, bank_previous_;  // each bank's last two reservations
  std::vector<std::deque<std::int64_t>> fifo_pops_;      // per unit: its results' pop cycles
  std::vector<UnitInputIf*> unit_;                       // units[u]'s interface
  std::uint32_t next_unit_ = 0;         // round robin: the unit after the one that took the last
  std::vector<std::uint8_t> eligible_;  // this cycle: the unit is free and can take an element
  bool trace_clear_ = false;
};

}  // namespace rheosim::hw::structural
