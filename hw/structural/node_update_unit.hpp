#pragma once

// The node-update unit (docs/microarchitecture.md, "Node-update unit"): Q lanes that each take
// a point whose sum is complete, form its new position and velocity from the sum and write them
// back to the point memory L cycles later. Without overlap it starts when the pass's last sum is
// written and takes the points in index order; with streaming overlap it takes complete points
// as they come, the longest-waiting first, one step after the other.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <queue>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/datapath/circuits.hpp"
#include "hw/structural/accumulator_bank.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/pass_record.hpp"
#include "hw/structural/point_memory.hpp"
#include "hw/structural/ring.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

class NodeUpdateUnit : public sc_core::sc_module, public SumsIf {
 public:
  sc_core::sc_export<SumsIf> sums;
  sc_core::sc_port<PointUpdateIf> points;

  NodeUpdateUnit(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                 const AcceleratorConfig& config, PassFaults& faults);
  const char* kind() const override { return "NodeUpdateUnit"; }

  void load(DatapathCircuits& circuits, const std::vector<std::uint32_t>& degree);

  enum class Mode {
    evaluate,   // EVALUATE: the pass ends with its last sum; nothing is integrated
    step,       // a RUN's step without overlap: every point once the sums are complete
    streaming,  // streaming overlap: `steps` steps, point by point as their sums complete
  };
  struct Pass {
    Mode mode = Mode::step;
    std::size_t steps = 1;
    std::size_t drive_step = 0;  // the drive record of the (first) step
    bool driving = false;
    bool capture_probe = false;  // the RUN's first step: the probe reads before the update
  };
  void begin_pass(const Pass& pass);
  void sum_complete(std::uint32_t p, std::size_t step, std::int64_t cycle) override;

  bool done() const { return done_; }
  const sc_core::sc_event& done_event() const { return done_event_; }
  // The cycle the step's last sum was written (0 without elements), and its last point.
  std::int64_t last_sum_cycle(std::size_t step = 0) const { return last_sum_[step]; }
  std::int64_t step_end(std::size_t step = 0) const { return step_end_[step]; }
  // Stops at the end of the current cycle's work (a fault ended the RUN).
  void halt() { halted_ = true; }

  // Streaming overlap: called in the cycle step s's last point is written, with the words
  // each point was written with in that step and the sums they were formed from.
  struct StepState {
    std::vector<Word> x, v, sum;  // 3 words a point
  };
  std::function<void(std::size_t step, const StepState& state)> on_step_end;

  // Trace: points in the lanes.
  tlmlib::TraceSignal busy{"busy"};
  bool tracing = false;

 private:
  void lanes_method();
  void enter(std::uint32_t p, std::size_t step, std::int64_t cycle);
  void finish(std::int64_t cycle);

  struct InLane {
    std::int64_t writes;
    std::uint32_t point;
    std::size_t step;
    PointUpdate update;
  };
  using Waiting = std::pair<std::int64_t, std::uint32_t>;  // (ready cycle, point)
  using Queue = std::priority_queue<Waiting, std::vector<Waiting>, std::greater<>>;

  AcceleratorClock& clock_;
  PhaseProcess process_;
  std::uint32_t lanes_;
  std::int64_t latency_;
  PassFaults& faults_;
  DatapathCircuits* circuits_ = nullptr;
  std::vector<std::uint32_t> degree_;
  std::size_t summed_points_ = 0;  // points with elements

  Pass pass_;
  bool done_ = true, halted_ = false;
  sc_core::sc_event done_event_;
  Ring<InLane> lanes_in_use_;
  // Without overlap:
  std::size_t complete_ = 0;      // points whose sum is complete
  std::int64_t sums_ready_ = -1;  // the cycle the last one completed (-1: not yet)
  std::uint32_t next_point_ = 0;  // the next to enter
  bool started_ = false;
  // Streaming overlap:
  std::map<std::size_t, Queue> waiting_;  // per step
  std::size_t step_ = 0, entered_ = 0, written_ = 0;
  std::int64_t previous_step_last_entry_ = -1;
  StepState state_[2];  // by step parity
  std::vector<std::int64_t> last_sum_, step_end_;
};

}  // namespace rheosim::hw::structural
