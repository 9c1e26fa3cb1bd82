#pragma once

// The structural timing model (accelerator.model = structural): the accelerator's compute
// side as SystemC modules that block each other cycle by cycle.
//
//   IssueStage ──reads──> PointMemory (R read ports)
//       │  asks ─────────> AccumulationFabric scoreboard (RAW per point, one port per bank)
//       └─ dispatches ───> ElementUnit[P] (D-deep pipelines, one element every II cycles)
//                             └─ results ──> AccumulationFabric: ResultFifo (F entries or
//                                            unbounded), AccumulatorBank[B] (A-cycle
//                                            read-modify-write pipelines, one port each)
//   NodeUpdateUnit (Q lanes, its latency), after the last sum retires.
//
// Time is the accelerator clock (ClockDomain): every process waits whole cycles, and only a
// module with work wakes (a process per unit per clock edge would be a thousand times
// slower). Each module's signals for the trace (--vcd) are sc_signals whose changes it
// announces to a TraceSchedule when a trace is asked for (tlm/trace_schedule.hpp); without
// one they are never written. Stalls are counted by the issue stage, with the cause named by
// the module that refused: the point memory (ports) or the fabric (RAW, bank, result FIFO).
// The arithmetic is not here: the accelerator's functional datapath computes the numbers, so
// they are the same whichever model keeps time. The decisions use the shared issue rules
// (sw/driver/issue_rules.hpp); the banks, the adders and the result FIFO additionally check,
// where the work happens, that no two updates ever collide and no result overflows, so a
// scoreboard that let a hazard through is reported as a SystemC error.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/timing/step_timing.hpp"
#include "hw/timing/streaming_timing.hpp"
#include "sw/driver/issue_rules.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

using ElementEnds = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

// The accelerator clock: cycles counted from the start of the current pass, and waits of whole
// cycles. There is no toggling signal: nothing would be sensitive to it but idle processes.
class ClockDomain : public sc_core::sc_module {
 public:
  ClockDomain(const sc_core::sc_module_name& name, double clock_hz);
  const char* kind() const override { return "ClockDomain"; }

  sc_core::sc_time period() const { return period_; }
  void set_origin() { origin_ = sc_core::sc_time_stamp(); }
  // Whole cycles since the origin.
  std::int64_t cycle() const;
  sc_core::sc_time cycles(std::int64_t n) const { return static_cast<double>(n) * period_; }
  // The time of cycle `n` of the current pass.
  sc_core::sc_time time_of(std::int64_t n) const { return origin_ + cycles(n); }
  // The time of cycle `n` of the current pass counted from now (equal to time_of() but for
  // the rounding of a period that is not a whole number of time resolution units).
  sc_core::sc_time from_now(std::int64_t n) const {
    return sc_core::sc_time_stamp() + cycles(n - cycle());
  }

 private:
  sc_core::sc_time period_;
  sc_core::sc_time origin_;
};

// Point memory as the issue stage sees it: R read ports a cycle.
class PointReadIf : public virtual sc_core::sc_interface {
 public:
  virtual void begin_cycle() = 0;
  // Reads an element's two points in this cycle, or refuses when the ports are taken.
  virtual bool read_pair(std::uint32_t start, std::uint32_t end) = 0;
  // Streaming overlap: both points hold their node update of step `step` - 1 by `cycle`.
  virtual bool updated(std::uint32_t start, std::uint32_t end, std::size_t step,
                       std::int64_t cycle) const = 0;
};

class PointMemory : public sc_core::sc_module, public PointReadIf {
 public:
  sc_core::sc_export<PointReadIf> read;
  PointMemory(const sc_core::sc_module_name& name, std::uint32_t read_ports);
  const char* kind() const override { return "PointMemory"; }
  void begin_cycle() override { ports_.begin_cycle(); }
  bool read_pair(std::uint32_t start, std::uint32_t end) override;
  bool updated(std::uint32_t start, std::uint32_t end, std::size_t step,
               std::int64_t cycle) const override;
  std::uint64_t reads() const { return reads_; }
  // The node-update unit writes a point: its update number `count` is there from `cycle`.
  void write_point(std::uint32_t point, std::int64_t cycle);
  void reset(std::size_t points);

 private:
  issue::ReadPorts ports_;
  issue::OperandScoreboard written_{0};  // when each point's latest update is written
  std::vector<std::size_t> updates_;     // node updates each point received this RUN
  std::uint64_t reads_ = 0;
};

// One time-multiplexed element circuit: a D-stage pipeline that accepts an element every II
// cycles. Its output register is read by the fabric in the cycle an element leaves.
class ElementUnit : public sc_core::sc_module {
 public:
  ElementUnit(const sc_core::sc_module_name& name, std::uint32_t depth_cycles,
              std::uint32_t initiation_interval);
  const char* kind() const override { return "ElementUnit"; }

  bool ready(std::int64_t cycle) const { return free_at_ <= cycle; }
  // `position` is the element's place in the issue stream (step x K + table position).
  void accept(std::uint64_t position, std::int64_t cycle);
  // Pops the element that leaves the pipeline in `cycle`, if any (II >= 1: at most one).
  bool leaving(std::int64_t cycle, std::uint64_t& position);
  bool empty() const { return pipeline_.empty(); }
  std::int64_t free_at() const { return free_at_; }
  std::uint64_t accepted() const { return accepted_; }
  void reset();
  void trace(tlmlib::TraceSchedule& schedule, const ClockDomain& clock);

  // Trace: the unit's input stage is taken (II cycles per element), and the elements in its
  // pipeline.
  tlmlib::TraceSignal busy{"busy", tlmlib::TraceSignal::Shows::any};
  tlmlib::TraceSignal in_flight{"in_flight"};

 private:
  std::int64_t depth_, ii_;
  std::int64_t free_at_ = 0;
  std::deque<std::pair<std::int64_t, std::uint64_t>> pipeline_;  // (leaves in cycle, position)
  std::uint64_t accepted_ = 0;
  tlmlib::TraceSchedule* trace_ = nullptr;
  const ClockDomain* clock_ = nullptr;
};

// One accumulator bank: a read-modify-write pipeline of A cycles behind one port.
class AccumulatorBank : public sc_core::sc_module {
 public:
  AccumulatorBank(const sc_core::sc_module_name& name, std::uint32_t adder_latency_cycles);
  const char* kind() const override { return "AccumulatorBank"; }
  // Starts an update of a point in `cycle`; returns the cycle it retires. A second update in
  // one cycle is a collision the scoreboard should have prevented: reported as an error.
  std::int64_t start_update(std::uint32_t point, std::int64_t cycle);
  std::uint64_t updates() const { return updates_; }
  void reset() { port_ = issue::BankPort{}; }
  void trace(tlmlib::TraceSchedule& schedule, const ClockDomain& clock);

  // Trace: a read-modify-write is in the bank's adder pipeline.
  tlmlib::TraceSignal busy{"busy", tlmlib::TraceSignal::Shows::any};

 private:
  std::int64_t adder_;
  tlmlib::TraceSchedule* trace_ = nullptr;
  const ClockDomain* clock_ = nullptr;
  issue::BankPort port_;  // the port's actual use, as opposed to the scoreboard's reservations
  std::uint64_t updates_ = 0;
};

// The FIFO between the element units and the banks (accelerator.result_fifo_depth entries;
// 0: unbounded). A result takes an entry when it leaves its unit's pipeline and holds it until
// both of its read-modify-writes are written back (the adders read their operand from it).
// The issue stage reserves the entry when it issues the element, as it reserves the bank
// ports, so a result never finds the FIFO full: the element waits instead, and the units with
// it (stall cause backpressure). Where the results arrive, the FIFO checks that it never holds
// more than its depth.
class ResultFifo : public sc_core::sc_module {
 public:
  ResultFifo(const sc_core::sc_module_name& name, std::uint32_t depth);
  const char* kind() const override { return "ResultFifo"; }
  // Scoreboard: would a result that enters in cycle `enter` find the FIFO full? Calls come in
  // issue order, so `enter` never decreases.
  bool full_at(std::int64_t enter);
  void reserve(std::int64_t leave) {
    if (depth_ > 0) reserved_.push(leave);
  }
  // A result enters in `cycle` and leaves in `leave`.
  void enter(std::int64_t cycle, std::int64_t leave);
  void reset();
  void trace(tlmlib::TraceSchedule& schedule, const ClockDomain& clock);

  // Trace: results in the FIFO.
  tlmlib::TraceSignal fill{"fill"};

 private:
  using Leaving = std::priority_queue<std::int64_t, std::vector<std::int64_t>, std::greater<>>;
  std::uint32_t depth_;
  Leaving reserved_, held_;  // when each reserved entry, each held result, leaves
  tlmlib::TraceSchedule* trace_ = nullptr;
  const ClockDomain* clock_ = nullptr;
};

// The issue stage's questions to the fabric: may an element whose start-point update begins
// in `cycle` go, and if so reserve what it will use.
class FabricScoreboardIf : public virtual sc_core::sc_interface {
 public:
  virtual issue::Block reserve(std::uint32_t start, std::uint32_t end, std::int64_t cycle) = 0;
};

class NodeUpdateUnit;

// The banked accumulation fabric: the scoreboard the issue stage consults, B banks, and the
// result path from the units' pipelines into the banks.
class AccumulationFabric : public sc_core::sc_module, public FabricScoreboardIf {
 public:
  sc_core::sc_export<FabricScoreboardIf> scoreboard;
  ResultFifo fifo;
  sc_core::sc_vector<AccumulatorBank> banks;

  AccumulationFabric(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                     ClockDomain& clock, sc_core::sc_vector<ElementUnit>& units);
  const char* kind() const override { return "AccumulationFabric"; }

  // A force pass, or with `streaming` a RUN of `steps` steps whose sums go to `node_update`
  // point by point as they complete.
  void begin_pass(const ElementEnds& ends, std::size_t points, std::size_t steps = 1,
                  NodeUpdateUnit* streaming = nullptr);
  issue::Block reserve(std::uint32_t start, std::uint32_t end, std::int64_t cycle) override;
  // An element leaves some unit's pipeline `delay_cycles` from now.
  void expect_results(std::int64_t delay_cycles);
  const sc_core::sc_event& done() const { return done_; }
  std::int64_t last_result_cycle(std::size_t step = 0) const { return last_result_[step]; }
  std::int64_t last_retire_cycle(std::size_t step = 0) const { return last_retire_[step]; }

 private:
  void results_method();

  const AcceleratorConfig config_;
  ClockDomain& clock_;
  sc_core::sc_vector<ElementUnit>& units_;
  const ElementEnds* ends_ = nullptr;
  std::vector<std::int64_t> point_retires_;  // when each point's update in flight leaves
  issue::PointScoreboard points_{0, 1};
  issue::BankPorts reserved_{1};
  sc_core::sc_event_queue results_;
  sc_core::sc_event done_;
  std::size_t received_ = 0, expected_ = 0;
  std::vector<std::int64_t> last_result_, last_retire_;  // per step
  NodeUpdateUnit* streaming_ = nullptr;
  std::vector<std::uint32_t> degree_, remaining_;  // each point's updates left this step
};

// The issue stage: takes elements in table order, each cycle as many as it has free units,
// read ports and a willing fabric; counts the cycles it could not, by cause.
class IssueStage : public sc_core::sc_module {
 public:
  sc_core::sc_port<PointReadIf> point_memory;
  sc_core::sc_port<FabricScoreboardIf> fabric;

  IssueStage(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
             ClockDomain& clock, sc_core::sc_vector<ElementUnit>& units,
             AccumulationFabric& results);
  const char* kind() const override { return "IssueStage"; }

  // Issues `steps` x K elements; with `streaming` an element waits for its points' node update
  // of the previous step.
  void start(const ElementEnds& ends, std::size_t steps = 1, bool streaming = false);
  const sc_core::sc_event& done() const { return done_; }
  void trace(tlmlib::TraceSchedule& schedule) { trace_ = &schedule; }
  const StallCycles& stalls(std::size_t step = 0) const { return stalls_[step]; }
  std::int64_t first_issue_cycle(std::size_t step = 0) const { return first_issue_[step]; }
  std::int64_t last_issue_cycle(std::size_t step = 0) const { return last_issue_[step]; }

 private:
  void issue_thread();

  const AcceleratorConfig config_;
  ClockDomain& clock_;
  sc_core::sc_vector<ElementUnit>& units_;
  AccumulationFabric& results_;
  const ElementEnds* ends_ = nullptr;
  sc_core::sc_event start_, done_;
  std::size_t steps_ = 1;
  bool streaming_ = false;
  std::vector<StallCycles> stalls_;  // per step, counted for the step of the waiting element
  std::vector<std::int64_t> first_issue_, last_issue_;
  tlmlib::TraceSchedule* trace_ = nullptr;

 public:
  // Trace: elements issued in the cycle, and the cycle's stall cause (issue::Block's code).
  tlmlib::TraceSignal issued{"issued"};
  tlmlib::TraceSignal stall_cause{"stall_cause"};
};

// The spatial fabric (paper Fig. 4): a circuit per element, all starting together, and per
// point an adder network (balanced or chain) whose depth follows the point's degree. The
// number of circuits is the loaded table's, known only at LOAD, after elaboration: they are
// one module here, not one each.
class SpatialFabric : public sc_core::sc_module {
 public:
  SpatialFabric(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                ClockDomain& clock);
  const char* kind() const override { return "SpatialFabric"; }
  void load(const ElementEnds& ends, std::size_t points);
  // Runs a pass from a thread; returns (circuits' cycles, adder networks' cycles).
  std::pair<std::uint64_t, std::uint64_t> run();

 private:
  const AcceleratorConfig config_;
  ClockDomain& clock_;
  std::size_t elements_ = 0;
  std::uint32_t deepest_network_levels_ = 0;
};

// Q lanes: Q points enter per cycle, each leaves `latency` cycles later.
class NodeUpdateUnit : public sc_core::sc_module {
 public:
  NodeUpdateUnit(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                 ClockDomain& clock);
  const char* kind() const override { return "NodeUpdateUnit"; }
  // Integrates `points` from a thread; returns the cycles until the last one left.
  std::uint64_t run(std::size_t points);
  void trace(tlmlib::TraceSchedule& schedule) { trace_ = &schedule; }
  // Trace: a point is in the unit's lanes.
  tlmlib::TraceSignal busy{"busy", tlmlib::TraceSignal::Shows::any};
  // What run() will take, for the report before the first step.
  std::uint64_t cycles_for(std::size_t points) const;

  // Streaming overlap: a RUN of `steps` steps; points arrive through sum_ready() as their
  // sums complete (points without elements when their previous update is written) and enter
  // Q a cycle, the longest-waiting first, one step after the other.
  void begin_streaming(std::size_t steps, const std::vector<std::uint32_t>& degree,
                       PointMemory& memory);
  void sum_ready(std::uint32_t point, std::int64_t ready_cycle, std::size_t step);
  const sc_core::sc_event& done() const { return done_; }
  std::int64_t step_end(std::size_t step) const { return step_end_[step]; }

 private:
  void lanes_method();
  void wake_at(std::int64_t cycle);

  std::uint32_t lanes_, latency_;
  ClockDomain& clock_;
  // Streaming state.
  using Waiting = std::pair<std::int64_t, std::uint32_t>;  // (ready cycle, point)
  std::map<std::size_t, std::priority_queue<Waiting, std::vector<Waiting>, std::greater<>>>
      waiting_;  // per step
  const std::vector<std::uint32_t>* degree_ = nullptr;
  PointMemory* memory_ = nullptr;
  std::size_t steps_ = 0, step_ = 0, entered_ = 0;
  std::int64_t cycle_ = -1, used_ = 0;          // lanes used in cycle_
  std::int64_t previous_step_last_entry_ = -1;  // a step's first entry comes after it
  std::vector<std::int64_t> step_end_;
  sc_core::sc_event wake_, done_;
  tlmlib::TraceSchedule* trace_ = nullptr;
};

// The compute side as a whole: what the controller starts and waits for.
class ComputeEngine : public sc_core::sc_module {
 public:
  ClockDomain clock;
  PointMemory point_memory;
  sc_core::sc_vector<ElementUnit> units;
  AccumulationFabric fabric;
  IssueStage issue;
  SpatialFabric spatial;
  NodeUpdateUnit node_update_unit;

  ComputeEngine(const sc_core::sc_module_name& name, const AcceleratorConfig& config);
  const char* kind() const override { return "ComputeEngine"; }

  // LOAD: the element table's ends as the issue stage's element memory holds them.
  void load(ElementEnds ends, std::size_t points);
  // From a thread: one force pass (elements and accumulation), then the node update. Both
  // return the cycles they took; force_pass fills every field of StepTiming but the node
  // update's.
  StepTiming force_pass();
  std::uint64_t node_update();
  // From a thread, accelerator.overlap = streaming: a RUN of `steps` steps with the phases
  // overlapped; each step's figures as streaming_step_timing() defines them.
  std::vector<StepTiming> run_streaming(std::size_t steps);

 private:
  const AcceleratorConfig config_;
  ElementEnds ends_;
  std::size_t points_ = 0;
  std::vector<std::uint32_t> degree_;

 public:
  // Traces the units', banks', issue stage's and node-update unit's signals.
  void trace(tlmlib::TraceSchedule& schedule);
};

}  // namespace rheosim::hw::structural
