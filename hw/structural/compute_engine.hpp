#pragma once

// The structural model's compute side (accelerator.model = structural): the accelerator's
// clock, point and element memories, the DMA streamer of a table beyond local memory, the issue
// stage, P element units with their result FIFOs, the crossbar, B accumulator banks, the
// node-update unit and the spatial fabric, bound to each other through ports and exports
// (docs/microarchitecture.md). The controller starts a pass from its thread and waits for it
// to end in simulated time; the numbers come out of the blocks into the datapath's memories.
//
//   ElementMemory ─┐            ┌─> ElementUnit[P] ─> ResultFifo[P] ─┐
//   (DmaStreamer)  ├─ IssueStage┤                                     Crossbar ─>
//   AccumulatorBank[B] PointMemory ───┘            └─ (scoreboard) │ sums
//        ^──────────────────────── NodeUpdateUnit <──────────────────────────────────┘

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/datapath/circuits.hpp"
#include "hw/structural/accumulator_bank.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/crossbar.hpp"
#include "hw/structural/dma_streamer.hpp"
#include "hw/structural/element_memory.hpp"
#include "hw/structural/element_unit.hpp"
#include "hw/structural/issue_stage.hpp"
#include "hw/structural/node_update_unit.hpp"
#include "hw/structural/pass_record.hpp"
#include "hw/structural/point_memory.hpp"
#include "hw/structural/result_fifo.hpp"
#include "hw/structural/spatial_fabric.hpp"
#include "hw/timing/step_timing.hpp"
#include "tlm/initiator.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

using ElementEnds = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

class ComputeEngine : public sc_core::sc_module {
  // First: the blocks below write into them.
  PassFaults faults_;
  StepStalls stalls_;

 public:
  AcceleratorClock clock;
  PointMemory point_memory;
  ElementMemory element_memory;
  DmaStreamer streamer;
  IssueStage issue;
  sc_core::sc_vector<ResultFifo> fifos;
  sc_core::sc_vector<ElementUnit> units;
  Crossbar crossbar;
  sc_core::sc_vector<AccumulatorBank> banks;
  NodeUpdateUnit node_update_unit;
  SpatialFabric spatial;

  ComputeEngine(const sc_core::sc_module_name& name, const AcceleratorConfig& config);
  const char* kind() const override { return "ComputeEngine"; }

  // A table beyond local memory: where LOAD found it in DRAM; it is streamed through the DMA
  // port (streamer.dma) every force pass.
  struct StreamedTable {
    std::uint64_t elements_address = 0, damper_address = 0;
  };
  // LOAD: the datapath the blocks compute with and whose memories they use, the table's ends.
  void load(DatapathCircuits& circuits, ElementEnds ends, std::size_t points,
            const StreamedTable* streamed = nullptr);

  struct Outcome {
    ComputeStatus status;   // the first fault, ok when none
    tlmlib::BusResult bus;  // a streamed table's failed transfer, ok when none
    std::size_t steps_done = 0;
    bool ok() const { return status.ok() && bus.ok(); }
  };
  // From a thread, in simulated time. A RUN's step: force pass and node update with drive record
  // `drive_step`; `capture_probe`: the RUN's first step, whose probe reads precede the update.
  Outcome run_step(std::size_t drive_step, bool driving, bool capture_probe);
  // EVALUATE's force pass: sums and Ddot, nothing integrated, D left alone.
  Outcome evaluate();
  // Streaming overlap: a RUN of `steps` steps; `observer` sees each step's state (its points as
  // they were written in that step, D after it) when its last point is written.
  using StepObserver = std::function<void(std::size_t step, const DatapathView& state)>;
  Outcome run_streaming(std::size_t steps, bool driving, bool capture_probe,
                        const StepObserver& observer);

  // The last pass's timing (of a streaming RUN: each step's).
  const StepTiming& pass_timing() const { return timing_; }
  const std::vector<StepTiming>& run_timings() const { return run_timings_; }
  // The last pass's cycles from its start to its end, the streamed table's last write-back
  // included (a streamed table: it may end after the node update).
  std::uint64_t pass_cycles() const { return pass_cycles_; }
  bool streamed() const { return element_memory.streamed(); }

  // Traces every block's signals; they are written only while `active` says so.
  void trace(tlmlib::TraceSchedule& schedule);

 private:
  void begin(std::size_t steps, bool advance, bool overlap, const NodeUpdateUnit::Pass& pass);
  void wait_for_end();
  void end();
  StepTiming banked_timing(std::size_t step) const;
  StepTiming spatial_timing() const;
  // A streaming step's state as the observer sees it, from the words the node update wrote.
  const DatapathView& step_view(std::size_t step, const NodeUpdateUnit::StepState& state);

  const AcceleratorConfig config_;
  DatapathCircuits* circuits_ = nullptr;
  ElementEnds ends_;
  std::size_t points_ = 0;
  std::vector<std::uint32_t> degree_;
  StepTiming timing_;
  std::vector<StepTiming> run_timings_;
  std::uint64_t pass_cycles_ = 0;
  std::vector<double> view_x_, view_v_, view_force_, view_damper_;
  DatapathView view_;
};

}  // namespace rheosim::hw::structural
