#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/control/controller.hpp"
#include "hw/control/dma_engine.hpp"
#include "hw/control/register_block.hpp"
#include "hw/datapath/datapath.hpp"
#include "hw/structural/compute_engine.hpp"
#include "hw/timing/step_timing.hpp"
#include "hw/timing/streaming_timing.hpp"

namespace rheosim::hw {

// Where the accelerator spent its modelled time, summed over all commands.
struct AcceleratorStats {
  std::uint64_t commands = 0;
  std::uint64_t steps = 0;         // time steps run (RUN)
  std::uint64_t force_passes = 0;  // RUN steps plus EVALUATEs
  sc_core::sc_time busy;           // command start to completion
  sc_core::sc_time dma_in;         // DMA reads
  sc_core::sc_time dma_out;        // DMA writes
  std::uint64_t dma_bytes_in = 0;
  std::uint64_t dma_bytes_out = 0;
  // Of the DMA above: an element table larger than local memory, streamed from DRAM every
  // force pass (its records and D in, D back out).
  sc_core::sc_time stream_in;
  sc_core::sc_time stream_out;
  std::uint64_t stream_bytes_in = 0;
  std::uint64_t stream_bytes_out = 0;
  std::uint64_t elements_cycles = 0;  // sums over force passes of the step timing's phases
  std::uint64_t accumulate_cycles = 0;
  std::uint64_t node_update_cycles = 0;
  StallCycles stalls;  // summed likewise
  // Structural model, a streamed table: the stream overlaps the compute, so its transfers are
  // part of the phases above (waits for a chunk are the issue stage's operand_wait) but for the
  // write-back that runs on after the node update.
  std::uint64_t stream_tail_cycles = 0;
  // Structural model: the analytic model's prediction of the same passes, the compute cycles
  // and (a streamed table) the transfers one after the other.
  std::uint64_t predicted_compute_cycles = 0;
  std::uint64_t predicted_stream_cycles = 0;
};

// A span of modelled time the accelerator spent in one phase, for traces.
struct PhaseSpan {
  enum Phase : std::uint8_t { dma_in, elements, accumulate, node_update, dma_out, command };
  sc_core::sc_time start, end;
  Phase phase;
};

// The accelerator: control and status registers, a DMA engine, local memories and the
// datapath (element circuits, accumulation fabric, node-update unit), and an interrupt line.
// Commands and registers are defined in sw/device/device_abi.hpp. With the analytic model
// (the default) time is charged from the issue-slot model of the loaded element table
// (hw/timing); with the structural model the compute modules of hw/structural run on the
// accelerator clock. Either way the numbers come from the same functional datapath.
class Accelerator : public sc_core::sc_module {
  // First, so that the socket references below can bind to the children.
  AcceleratorConfig config_;
  std::unique_ptr<RegisterBlock> registers_;
  std::unique_ptr<DmaEngine> dma_;

 public:
  // The register target socket, the DMA master socket and the interrupt line.
  tlm_utils::simple_target_socket<tlmlib::RegisterBank>& in;
  tlm_utils::simple_initiator_socket<tlmlib::Initiator>& out;
  sc_core::sc_out<bool> irq;

  Accelerator(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
              const tlmlib::InitiatorConfig& dma_config);
  ~Accelerator() override;
  const char* kind() const override { return "Accelerator"; }

  RegisterBlock& registers() { return *registers_; }
  DmaEngine& dma() { return *dma_; }

  const AcceleratorConfig& config() const { return config_; }
  AcceleratorStats stats() const;
  // The loaded element table did not fit local memory and is streamed from DRAM each pass.
  bool element_table_streamed() const { return streamed_; }
  // Fixed point: saturated results so far, per signal class (zero for float formats).
  FixedOverflowCounts fixed_overflows() const { return datapath_->overflows(); }
  // Fixed point: the local memories' raw words, read outside simulated time (nothing for a
  // float format).
  std::optional<FixedRawState> fixed_raw_state() const { return datapath_->fixed_raw_state(); }
  // The timing of one time step for the loaded table (valid after LOAD; with the structural
  // model, after the first force pass).
  const StepTiming& step_timing() const { return timing_; }
  const std::vector<IssueTraceEvent>& issue_trace() const { return issue_trace_; }
  sc_core::sc_time clock_period() const { return period_; }

  // Verification hook: called after every step of a RUN, in zero simulated time, with the
  // device's step counter and a view of its local memories.
  using StepObserver = std::function<void(std::uint64_t, const DatapathView&)>;
  void set_step_observer(StepObserver observer) { observer_ = std::move(observer); }

  // Keeps phase spans that end after `from` and start before `until` (for the analytic model's
  // trace); off by default.
  void record_phases(const sc_core::sc_time& from, const sc_core::sc_time& until) {
    trace_from_ = from;
    trace_until_ = until;
  }
  const std::vector<PhaseSpan>& phases() const { return phases_; }
  // The structural model's trace: real signals (sc_trace), the accelerator's busy (a command
  // runs) and the compute modules' own.
  void trace(tlmlib::TraceSchedule& schedule);
  tlmlib::TraceSignal busy{"busy"};

 private:
  void control_thread();  // the controller's command loop
  void start_command();   // CONTROL written with START: the controller takes the command
  void irq_method();
  void execute(device::Command command);
  void load();
  void run_steps();
  void evaluate();
  void store();
  void dma_read(const char* table, std::uint64_t address, std::size_t bytes);
  void dma_write(std::uint64_t address, const std::vector<std::uint8_t>& bytes);
  void stream_elements_in(bool with_damper);
  void stream_damper_out();
  void charge(std::uint64_t cycles, PhaseSpan::Phase phase);
  void account_force_passes(std::uint64_t passes, bool with_node_update);
  void account_measured_pass(const StepTiming& pass, bool with_node_update);
  void step_numbers(std::size_t j, bool driving, const ComputeStatus& forces);
  void structural_run(std::size_t steps, bool driving);
  void account_structural_pass(bool with_node_update);
  void account_prediction(const StepTiming& predicted, bool with_node_update,
                          const structural::DmaStreamer::Counters* stream);
  void note_phase(sc_core::sc_time start, PhaseSpan::Phase phase);

  sc_core::sc_time period_;
  std::unique_ptr<Datapath> datapath_;
  std::unique_ptr<structural::ComputeEngine> compute_;  // structural model only
  Controller controller_;
  StreamingTiming streaming_;  // analytic model, overlap = streaming
  bool streaming() const { return config_.overlap == Overlap::streaming; }
  void charge_streaming_run(std::size_t steps);
  StepTiming timing_;
  StepTiming pass_timing_;  // analytic: one force pass without overlap, for EVALUATE
  StepTiming prediction_;   // structural: the analytic model's timing of a step, unbounded FIFO
  std::vector<IssueTraceEvent> issue_trace_;
  AcceleratorStats stats_;
  StepObserver observer_;

  sc_core::sc_event start_event_;
  sc_core::sc_event irq_event_;
  bool busy_ = false;
  bool done_ = false;
  bool failed_ = false;
  bool loaded_ = false;
  // The loaded element table exceeds element_capacity: it stays in DRAM and every force pass
  // streams it through the DMA engine.
  bool streamed_ = false;
  struct StreamAddresses {
    std::uint64_t elements = 0, damper = 0;
  } stream_addresses_;
  std::uint64_t step_counter_ = 0;
  std::vector<std::uint8_t> staging_;  // DMA buffer: data is used only after a good transfer
  std::vector<std::uint8_t> outgoing_;

  sc_core::sc_time trace_from_ = sc_core::SC_ZERO_TIME, trace_until_ = sc_core::SC_ZERO_TIME;
  void keep_phase(const PhaseSpan& span) {
    if (span.start < trace_until_ && span.end > trace_from_) phases_.push_back(span);
  }
  std::vector<PhaseSpan> phases_;
  tlmlib::TraceSchedule* trace_ = nullptr;
};

}  // namespace rheosim::hw
