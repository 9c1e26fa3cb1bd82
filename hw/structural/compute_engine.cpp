#include "hw/structural/compute_engine.hpp"

#include <algorithm>

#include "hw/timing/streaming_timing.hpp"
#include "sw/device/device_abi.hpp"

namespace rheosim::hw::structural {

namespace {

std::uint32_t banked(const AcceleratorConfig& c, std::uint32_t n) {
  return c.fabric == Fabric::banked ? n : 0;
}

}  // namespace

ComputeEngine::ComputeEngine(const sc_core::sc_module_name& name, const AcceleratorConfig& config)
    : sc_module(name),
      clock("clock", config.clock_hz),
      point_memory("point_memory", config.effective_node_read_ports()),
      element_memory("element_memory", faults_),
      streamer("streamer", clock),
      issue("issue", clock, config, stalls_),
      fifos(
          "fifo", banked(config, config.element_units),
          [&](const char* n, std::size_t) { return new ResultFifo(n, config.result_fifo_depth); }),
      units("unit", banked(config, config.element_units),
            [&](const char* n, std::size_t) {
              return new ElementUnit(n, clock, config.pipeline_depth_cycles,
                                     config.initiation_interval, stalls_,
                                     config.element_circuit == ElementCircuit::verilated);
            }),
      crossbar("crossbar", clock, config),
      banks("bank", banked(config, config.banks),
            [&](const char* n, std::size_t b) {
              return new AccumulatorBank(n, clock, static_cast<std::uint32_t>(b), config.banks,
                                         config.adder_latency_cycles, faults_, stalls_);
            }),
      node_update_unit("node_update", clock, config, faults_),
      spatial("spatial", clock, config, faults_),
      config_(config) {
  issue.elements.bind(element_memory.source);
  issue.points.bind(point_memory.read_port);
  for (std::size_t u = 0; u < units.size(); ++u) {
    issue.units[u].bind(units[u].in);
    units[u].out.bind(fifos[u].in);
    units[u].state.bind(element_memory.state);
    crossbar.fifo[u].bind(fifos[u].out);
    fifos[u].set_reader(crossbar.process());
  }
  for (std::size_t b = 0; b < banks.size(); ++b) {
    crossbar.bank[b].bind(banks[b].in);
    banks[b].sums.bind(node_update_unit.sums);
  }
  node_update_unit.points.bind(point_memory.update_port);
  streamer.buffer.bind(element_memory.buffer);
  spatial.elements.bind(element_memory.source);
  spatial.state.bind(element_memory.state);
  spatial.points.bind(point_memory.read_port);
  spatial.sums.bind(node_update_unit.sums);
  node_update_unit.on_step_end = nullptr;
}

void ComputeEngine::load(DatapathCircuits& circuits, ElementEnds ends, std::size_t points,
                         const StreamedTable* streamed) {
  circuits_ = &circuits;
  ends_ = std::move(ends);
  points_ = points;
  degree_.assign(points, 0);
  for (const auto& [s, e] : ends_)
    ++degree_[s], ++degree_[e];
  point_memory.load(circuits, points);
  const std::uint32_t chunk =
      streamed ? std::max<std::uint32_t>(1, config_.element_capacity / 2) : 0;
  element_memory.load(circuits, ends_.size(), chunk);
  if (streamed) {
    const unsigned rb = real_bytes(config_.number_format);
    DmaStreamer::Table table;
    table.elements_address = streamed->elements_address;
    table.damper_address = streamed->damper_address;
    table.elements = static_cast<std::uint32_t>(ends_.size());
    table.chunk_elements = chunk;
    table.record_bytes = static_cast<unsigned>(device::element_record_bytes(rb));
    table.real_bytes = rb;
    streamer.load(table);
  }
  issue.load(ends_.size(), points);
  for (ElementUnit& u : units)
    u.load(circuits);
  for (AccumulatorBank& b : banks)
    b.load(circuits, degree_);
  node_update_unit.load(circuits, degree_);
  if (config_.fabric == Fabric::spatial) spatial.load(circuits, ends_, points);
  // Points without elements have no bank to write their sum: it is +0 in every pass.
  const Word zero[3] = {0, 0, 0};
  for (std::size_t p = 0; p < points; ++p)
    if (degree_[p] == 0) circuits.write_sum(static_cast<std::uint32_t>(p), zero);
}

void ComputeEngine::begin(std::size_t steps, bool advance, bool overlap,
                          const NodeUpdateUnit::Pass& pass) {
  faults_.clear();
  stalls_.reset(steps);
  clock.start();
  point_memory.begin_run();
  element_memory.begin_pass(advance);
  for (ResultFifo& f : fifos)
    f.clear();
  for (ElementUnit& u : units)
    u.begin_pass(advance);
  for (AccumulatorBank& b : banks)
    b.begin_pass();
  node_update_unit.begin_pass(pass);
  if (config_.fabric == Fabric::spatial) {
    spatial.begin_pass(advance);
  } else {
    issue.begin_pass(steps, overlap);
  }
  if (element_memory.streamed()) streamer.begin_pass(advance);
}

void ComputeEngine::wait_for_end() {
  while (true) {
    const bool streaming_done = !element_memory.streamed() || streamer.done();
    if (node_update_unit.done() && streaming_done) break;
    // A failed transfer leaves a chunk that never comes: the pass ends there.
    if (element_memory.streamed() && streamer.done() && !streamer.failure().ok()) break;
    sc_core::wait(node_update_unit.done_event() | streamer.done_event());
  }
  pass_cycles_ =
      static_cast<std::uint64_t>(clock.first_cycle_at_or_after(sc_core::sc_time_stamp()));
}

// A pass that ended early (a fault, a failed transfer) stops issuing and integrating, and runs
// on until what is in flight has left the units, FIFOs and banks, so no block's work spills
// into the next pass.
void ComputeEngine::end() {
  issue.halt();
  node_update_unit.halt();
  auto idle = [this] {
    for (const ElementUnit& u : units)
      if (!u.empty()) return false;
    for (const ResultFifo& f : fifos)
      if (f.occupancy() > 0) return false;
    for (const AccumulatorBank& b : banks)
      if (!b.idle()) return false;
    return true;
  };
  while (!idle())
    sc_core::wait(clock.phase(AcceleratorClock::issue));
  clock.stop();
}

StepTiming ComputeEngine::banked_timing(std::size_t step) const {
  StepTiming t;
  const std::size_t K = ends_.size();
  if (K == 0) return t;
  std::int64_t last_result = 0;
  for (const ElementUnit& u : units)
    last_result = std::max(last_result, u.last_result_cycle(step));
  const std::int64_t last_sum = node_update_unit.last_sum_cycle(step);
  t.elements_cycles = static_cast<std::uint64_t>(last_result);
  t.accumulate_cycles =
      last_sum > last_result ? static_cast<std::uint64_t>(last_sum - last_result) : 0;
  t.issue_span_cycles =
      static_cast<std::uint64_t>(issue.last_issue(step)) + config_.initiation_interval;
  t.stalls = stalls_.at(step);
  t.unit_utilization =
      static_cast<double>(K) * static_cast<double>(config_.initiation_interval) /
      (static_cast<double>(config_.element_units) * static_cast<double>(t.issue_span_cycles));
  return t;
}

StepTiming ComputeEngine::spatial_timing() const {
  StepTiming t;
  if (ends_.empty()) return t;
  t.elements_cycles = static_cast<std::uint64_t>(spatial.circuits_cycles());
  t.accumulate_cycles = static_cast<std::uint64_t>(spatial.networks_cycles());
  t.issue_span_cycles = config_.initiation_interval;
  t.unit_utilization = 1.0;  // every circuit takes its one element per pass
  return t;
}

ComputeEngine::Outcome ComputeEngine::run_step(std::size_t drive_step, bool driving,
                                               bool capture_probe) {
  NodeUpdateUnit::Pass pass;
  pass.mode = NodeUpdateUnit::Mode::step;
  pass.drive_step = drive_step;
  pass.driving = driving;
  pass.capture_probe = capture_probe;
  begin(1, true, false, pass);
  wait_for_end();
  end();
  Outcome out;
  out.status = faults_.first();
  out.bus = streamer.failure();
  timing_ = config_.fabric == Fabric::spatial ? spatial_timing() : banked_timing(0);
  const std::uint64_t force_pass = timing_.force_pass_cycles();
  const auto step_end = static_cast<std::uint64_t>(node_update_unit.step_end(0));
  timing_.node_update_cycles = step_end > force_pass ? step_end - force_pass : 0;
  // A step whose force pass failed integrates nothing; one whose node update failed has
  // integrated (as the analytic datapath has) but is not done. A write-back that failed after
  // the step's compute leaves a done step.
  const bool computed = out.bus.ok() || out.bus.command == tlm::TLM_WRITE_COMMAND;
  if (!faults_.force_pass_failed() && computed) circuits_->commit_damper(1);
  out.steps_done = !faults_.any() && computed ? 1 : 0;
  return out;
}

ComputeEngine::Outcome ComputeEngine::evaluate() {
  NodeUpdateUnit::Pass pass;
  pass.mode = NodeUpdateUnit::Mode::evaluate;
  begin(1, false, false, pass);
  wait_for_end();
  end();
  Outcome out;
  out.status = faults_.first();
  out.bus = streamer.failure();
  timing_ = config_.fabric == Fabric::spatial ? spatial_timing() : banked_timing(0);
  return out;
}

const DatapathView& ComputeEngine::step_view(std::size_t step,
                                             const NodeUpdateUnit::StepState& state) {
  const std::size_t n = points_, K = ends_.size();
  view_x_.resize(3 * n), view_v_.resize(3 * n), view_force_.resize(3 * n), view_damper_.resize(K);
  for (std::size_t j = 0; j < 3 * n; ++j) {
    view_x_[j] = circuits_->position_value(state.x[j]);
    view_v_[j] = circuits_->velocity_value(state.v[j]);
    view_force_[j] = circuits_->sum_value(state.sum[j]);
  }
  // D after step s is the half step s wrote, the one step s + 1 reads.
  for (std::size_t k = 0; k < K; ++k)
    view_damper_[k] =
        circuits_->damper_value(circuits_->damper(static_cast<std::uint32_t>(k), step + 1));
  view_ = {&view_x_, &view_v_, &view_damper_, &view_force_, nullptr, nullptr, 0};
  return view_;
}

ComputeEngine::Outcome ComputeEngine::run_streaming(std::size_t steps, bool driving,
                                                    bool capture_probe,
                                                    const StepObserver& observer) {
  Outcome out;
  run_timings_.clear();
  if (steps == 0) return out;
  NodeUpdateUnit::Pass pass;
  pass.mode = NodeUpdateUnit::Mode::streaming;
  pass.steps = steps;
  pass.driving = driving;
  pass.capture_probe = capture_probe;
  std::size_t completed = 0;
  bool failed = false;
  node_update_unit.on_step_end = [&](std::size_t step, const NodeUpdateUnit::StepState& state) {
    if (failed) return;
    // A fault of this step (or an earlier one) ends the RUN: the steps before it are done.
    if (faults_.any() && faults_.first_step() <= step) {
      failed = true;
      issue.halt();
      node_update_unit.halt();
      return;
    }
    completed = step + 1;
    if (observer) observer(step, step_view(step, state));
  };
  begin(steps, true, true, pass);
  wait_for_end();
  end();
  node_update_unit.on_step_end = nullptr;
  out.status = faults_.first();
  out.steps_done = completed;
  circuits_->commit_damper(completed);
  const std::size_t K = ends_.size();
  for (std::size_t j = 0; j < completed; ++j) {
    StreamingStepEvents events;
    events.start = j == 0 ? 0 : node_update_unit.step_end(j - 1);
    events.end = node_update_unit.step_end(j);
    if (K > 0) {
      events.first_issue = issue.first_issue(j);
      events.last_issue = issue.last_issue(j);
      std::int64_t last_result = 0;
      for (const ElementUnit& u : units)
        last_result = std::max(last_result, u.last_result_cycle(j));
      events.last_exit = last_result;
      events.last_retire = node_update_unit.last_sum_cycle(j);
      events.stalls = stalls_.at(j);
    }
    run_timings_.push_back(streaming_step_timing(events, K, config_));
  }
  if (!run_timings_.empty()) timing_ = run_timings_.back();
  return out;
}

void ComputeEngine::trace(tlmlib::TraceSchedule& schedule) {
  // Widths: a pipeline holds at most D <= 1024 elements, P units issue at most 4096 a cycle,
  // a FIFO holds at most every result of a pass (2^23 elements).
  for (ElementUnit& u : units) {
    schedule.gate(u.tracing);
    schedule.trace(u.valid, u.valid.name(), 1);
    schedule.trace(u.ready, u.ready.name(), 1);
    schedule.trace(u.stalled, u.stalled.name(), 1);
    schedule.trace(u.in_flight, u.in_flight.name(), 11);
  }
  for (ResultFifo& f : fifos) {
    schedule.gate(f.tracing);
    schedule.trace(f.fill, f.fill.name(), 24);
  }
  for (AccumulatorBank& b : banks) {
    schedule.gate(b.tracing);
    schedule.trace(b.busy, b.busy.name(), 1);
  }
  if (config_.fabric == Fabric::banked) {
    schedule.gate(issue.tracing);
    schedule.trace(issue.issued, issue.issued.name(), 13);
    schedule.trace(issue.stall_cause, issue.stall_cause.name(), 3);
  }
  schedule.gate(node_update_unit.tracing);
  schedule.trace(node_update_unit.busy, node_update_unit.busy.name(), 1);
  schedule.gate(element_memory.tracing);
  schedule.trace(element_memory.half0, element_memory.half0.name(), 24);
  schedule.trace(element_memory.half1, element_memory.half1.name(), 24);
  schedule.gate(streamer.tracing);
  schedule.trace(streamer.state, streamer.state.name(), 2);
}

}  // namespace rheosim::hw::structural
