#include "hw/accelerator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "sw/device/device_abi.hpp"
#include "tlm/log.hpp"

namespace rheosim::hw {

using namespace device;

namespace {

// A command that cannot complete; becomes the ERROR status and the error registers.
struct CommandFailure {
  ErrorCode code;
  std::uint32_t index = 0;
  std::uint64_t address = 0;
  std::uint32_t detail = 0;  // ERROR_DETAIL
};

// Ends the command when a compute phase or the DMA ingress failed.
void fail_unless_ok(const ComputeStatus& status) {
  if (!status.ok()) throw CommandFailure{status.code, status.index, 0, status.detail};
}

}  // namespace

Accelerator::Accelerator(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                         const tlmlib::InitiatorConfig& dma_config)
    : sc_module(name),
      config_((config.validate(), config)),
      registers_(std::make_unique<RegisterBlock>(
          "registers", config_,
          RegisterBlockHooks{[this] { return busy_; }, [this] { start_command(); },
                             [this]() -> std::uint64_t {
                               return (busy_ ? kBusy : 0u) | (done_ ? kDone : 0u) |
                                      (failed_ ? kError : 0u);
                             },
                             [this] { irq_event_.notify(sc_core::SC_ZERO_TIME); }})),
      dma_(std::make_unique<DmaEngine>("dma", dma_config)),
      in(registers_->in),
      out(dma_->out),
      irq("irq"),
      period_(sc_core::sc_time(1.0 / config.clock_hz, sc_core::SC_SEC)),
      datapath_(make_datapath(config)),
      compute_(config.model == TimingModel::structural
                   ? std::make_unique<structural::ComputeEngine>("compute", config)
                   : nullptr),
      controller_("controller", [this] { control_thread(); }) {
  if (compute_) compute_->streamer.dma.bind(dma_->port);
  SC_HAS_PROCESS(Accelerator);
  SC_METHOD(irq_method);
  sensitive << irq_event_;
}

Accelerator::~Accelerator() = default;

void Accelerator::start_command() {
  busy_ = true;
  done_ = failed_ = false;
  start_event_.notify(sc_core::SC_ZERO_TIME);
}

AcceleratorStats Accelerator::stats() const {
  AcceleratorStats s = stats_;
  const DmaEngine::Counters& dma = dma_->counters();
  s.dma_in = dma.time_in;
  s.dma_out = dma.time_out;
  s.dma_bytes_in = dma.bytes_in;
  s.dma_bytes_out = dma.bytes_out;
  return s;
}

void Accelerator::irq_method() {
  const std::uint64_t pending = registers_->irq_status->value() & registers_->irq_enable->value();
  irq.write(pending != 0);
}

void Accelerator::trace(tlmlib::TraceSchedule& schedule) {
  trace_ = &schedule;
  schedule.trace(busy, busy.name(), 1);
  if (compute_) compute_->trace(schedule);
}

namespace {

const char* command_name(Command command) {
  switch (command) {
    case Command::load:
      return "LOAD";
    case Command::run:
      return "RUN";
    case Command::evaluate:
      return "EVALUATE";
    case Command::store:
      return "STORE";
    default:
      return "an unknown command";
  }
}

}  // namespace

void Accelerator::control_thread() {
  while (true) {
    sc_core::wait(start_event_);
    const sc_core::sc_time start = sc_core::sc_time_stamp();
    if (trace_) trace_->set(busy, start, 1);
    const auto command = static_cast<Command>(registers_->control->value());
    tlmlib::log(controller_, sc_core::SC_HIGH, [&] {
      std::string text = std::string(command_name(command)) + " starts";
      if (command == Command::run)
        text += ": " + std::to_string(registers_->steps->value()) + " steps";
      return text;
    });
    bool ok = true;
    try {
      execute(command);
    } catch (const CommandFailure& f) {
      ok = false;
      tlmlib::log(controller_, sc_core::SC_MEDIUM, [&] {
        return std::string(command_name(command)) + " failed: " + device::to_string(f.code) +
               " (index " + std::to_string(f.index) + ", address 0x" +
               [](std::uint64_t a) {
                 char text[24];
                 std::snprintf(text, sizeof text, "%llx", static_cast<unsigned long long>(a));
                 return std::string(text);
               }(f.address) +
               ")";
      });
      registers_->error_code->set(static_cast<std::uint64_t>(f.code));
      registers_->error_index->set(f.index);
      registers_->error_address->set(f.address);
      registers_->error_detail->set(f.detail);
    }
    dma_->sync();  // the command ends at the time it has been charged
    tlmlib::log(controller_, sc_core::SC_HIGH, [&] {
      const double cycles = (sc_core::sc_time_stamp() - start) / period_;
      return std::string(command_name(command)) + (ok ? " done" : " ended with ERROR") + " after " +
             std::to_string(static_cast<long long>(cycles + 0.5)) + " cycles; step counter " +
             std::to_string(step_counter_);
    });
    keep_phase({start, sc_core::sc_time_stamp(), PhaseSpan::command});
    if (trace_) trace_->set(busy, sc_core::sc_time_stamp(), 0);
    registers_->step_counter->set(step_counter_);
    stats_.busy += sc_core::sc_time_stamp() - start;
    ++stats_.commands;
    busy_ = false;
    done_ = ok;
    failed_ = !ok;
    if (ok) registers_->error_code->set(0);
    tlmlib::Register& status = *registers_->irq_status;
    status.set(status.value() | (ok ? kIrqDone : kIrqError));
    irq_event_.notify(sc_core::SC_ZERO_TIME);
  }
}

void Accelerator::execute(Command command) {
  switch (command) {
    case Command::load:
      load();
      break;
    case Command::run:
      run_steps();
      break;
    case Command::evaluate:
      evaluate();
      break;
    case Command::store:
      store();
      break;
    default:
      throw CommandFailure{ErrorCode::bad_command};
  }
}

void Accelerator::note_phase(sc_core::sc_time start, PhaseSpan::Phase phase) {
  keep_phase({start, dma_->current_time(), phase});
}

void Accelerator::dma_read(const char*, std::uint64_t address, std::size_t bytes) {
  const sc_core::sc_time start = dma_->current_time();
  const tlmlib::BusResult result = dma_->fetch(address, bytes, staging_);
  if (bytes > 0) note_phase(start, PhaseSpan::dma_in);
  if (!result.ok()) throw CommandFailure{ErrorCode::bus_error, 0, result.address};
}

void Accelerator::dma_write(std::uint64_t address, const std::vector<std::uint8_t>& bytes) {
  const sc_core::sc_time start = dma_->current_time();
  const tlmlib::BusResult result = dma_->send(address, bytes);
  if (!bytes.empty()) note_phase(start, PhaseSpan::dma_out);
  if (!result.ok()) throw CommandFailure{ErrorCode::bus_error, 0, result.address};
}

// An element table beyond local memory stays in DRAM: before each force pass the DMA
// engine reads its records (and, in a RUN, the damper lengths D, which live beside them) over
// the bus, competing with whatever else is on it, and after the step writes D back. The
// transfers are the real bytes, so their time is the bus's. The datapath keeps its own copy
// of the table for the numbers: the records do not change during a command, and D read back
// is what the previous step wrote.
void Accelerator::stream_elements_in(bool with_damper) {
  if (!streamed_) return;
  const unsigned rb = real_bytes(config_.number_format);
  const std::size_t elements = datapath_->elements();
  const sc_core::sc_time start = dma_->current_time();
  const std::uint64_t bytes_before = dma_->counters().bytes_in;
  dma_read("elements", stream_addresses_.elements, elements * element_record_bytes(rb));
  if (with_damper) dma_read("damper", stream_addresses_.damper, elements * rb);
  stats_.stream_in += dma_->current_time() - start;
  stats_.stream_bytes_in += dma_->counters().bytes_in - bytes_before;
}

void Accelerator::stream_damper_out() {
  if (!streamed_) return;
  const sc_core::sc_time start = dma_->current_time();
  const std::uint64_t bytes_before = dma_->counters().bytes_out;
  datapath_->store_damper(outgoing_);
  dma_write(stream_addresses_.damper, outgoing_);
  stats_.stream_out += dma_->current_time() - start;
  stats_.stream_bytes_out += dma_->counters().bytes_out - bytes_before;
}

void Accelerator::account_force_passes(std::uint64_t passes, bool with_node_update) {
  stats_.force_passes += passes;
  stats_.elements_cycles += passes * timing_.elements_cycles;
  stats_.accumulate_cycles += passes * timing_.accumulate_cycles;
  if (with_node_update) stats_.node_update_cycles += passes * timing_.node_update_cycles;
  StallCycles stalls = timing_.stalls;
  stalls *= passes;
  stats_.stalls += stalls;
}

void Accelerator::charge_streaming_run(std::size_t steps) {
  if (steps == 0) return;
  std::vector<StepTiming> timings;
  const sc_core::sc_time start = dma_->current_time();
  for (std::size_t j = 0; j < steps; ++j)
    timings.push_back(streaming_.step(j));
  std::uint64_t cycles = 0;
  for (const StepTiming& t : timings)
    cycles += t.step_cycles();
  dma_->inc(static_cast<double>(cycles) * period_);
  for (const StepTiming& t : timings) {
    account_measured_pass(t, true);
    ++stats_.steps;
  }
  timing_ = timings.back();
  // Overlapped phases cannot be drawn one after the other: the trace shows the RUN as one
  // span, marked as the elements phase it starts with.
  keep_phase({start, dma_->current_time(), PhaseSpan::elements});
}

void Accelerator::account_measured_pass(const StepTiming& pass, bool with_node_update) {
  stats_.force_passes += 1;
  stats_.elements_cycles += pass.elements_cycles;
  stats_.accumulate_cycles += pass.accumulate_cycles;
  if (with_node_update) stats_.node_update_cycles += pass.node_update_cycles;
  stats_.stalls += pass.stalls;
}

// The analytic model's figure for what the structural model just ran: the issue-slot model's
// compute cycles (with an unbounded FIFO: exact for the scoreboard's design where no FIFO holds
// the units back, and for an elastic design only a prediction) and, for a table beyond local
// memory, its transfers one after the other instead of overlapped.
void Accelerator::account_prediction(const StepTiming& predicted, bool with_node_update,
                                     const structural::DmaStreamer::Counters* stream) {
  stats_.predicted_compute_cycles += predicted.force_pass_cycles();
  if (with_node_update) stats_.predicted_compute_cycles += predicted.node_update_cycles;
  if (stream)
    stats_.predicted_stream_cycles +=
        static_cast<std::uint64_t>(std::llround((stream->time_in + stream->time_out) / period_));
}

// One structural pass's figures into the stats: its phases as the modules measured them and,
// for a table beyond local memory, its transfers and the part of the last write-back that ran
// past the node update.
void Accelerator::account_structural_pass(bool with_node_update) {
  const StepTiming& pass = compute_->pass_timing();
  timing_ = pass;
  account_measured_pass(pass, with_node_update);
  const std::uint64_t compute =
      pass.force_pass_cycles() + (with_node_update ? pass.node_update_cycles : 0);
  const structural::DmaStreamer::Counters* stream = nullptr;
  if (compute_->streamed()) {
    stream = &compute_->streamer.counters();
    stats_.stream_in += stream->time_in;
    stats_.stream_out += stream->time_out;
    stats_.stream_bytes_in += stream->bytes_in;
    stats_.stream_bytes_out += stream->bytes_out;
    const std::uint64_t total = compute_->pass_cycles();
    stats_.stream_tail_cycles += total > compute ? total - compute : 0;
  }
  account_prediction(prediction_, with_node_update, stream);
}

void Accelerator::charge(std::uint64_t cycles, PhaseSpan::Phase phase) {
  if (cycles == 0) return;
  const sc_core::sc_time start = dma_->current_time();
  dma_->inc(static_cast<double>(cycles) * period_);
  note_phase(start, phase);
}

void Accelerator::load() {
  const std::size_t points = registers_->point_count->value(),
                    elements = registers_->element_count->value();
  const std::size_t probes = registers_->probe_count->value(),
                    materials = registers_->material_count->value();
  if (points == 0 || points > config_.point_capacity)
    throw CommandFailure{ErrorCode::bad_configuration, static_cast<std::uint32_t>(points)};
  // A table beyond local memory is streamed, except where nothing could hold it between
  // passes: the spatial fabric wires a circuit per element, and streaming overlap issues the
  // next step's elements while this step's are still in flight.
  const bool streamed = elements > config_.element_capacity;
  if ((streamed && (streaming() || config_.fabric == Fabric::spatial)) || probes > points ||
      materials > config_.material_capacity || (elements > 0 && materials == 0))
    throw CommandFailure{ErrorCode::bad_configuration, static_cast<std::uint32_t>(elements)};
  const unsigned rb = real_bytes(config_.number_format);
  // Every table is fetched before any is unpacked: a failed transfer leaves the local
  // memories as they were.
  std::vector<std::uint8_t> element_bytes, material_bytes, point_bytes, state_bytes, damper_bytes,
      external_bytes, probe_bytes;
  dma_read("elements", registers_->element_table->value(), elements * element_record_bytes(rb));
  element_bytes.swap(staging_);
  dma_read("materials", registers_->material_table->value(), materials * material_record_bytes(rb));
  material_bytes.swap(staging_);
  dma_read("points", registers_->point_table->value(), points * point_record_bytes(rb));
  point_bytes.swap(staging_);
  dma_read("state", registers_->state_table->value(), points * state_record_bytes(rb));
  state_bytes.swap(staging_);
  dma_read("damper", registers_->damper_table->value(), elements * rb);
  damper_bytes.swap(staging_);
  dma_read("external", registers_->external_table->value(), points * 3 * rb);
  external_bytes.swap(staging_);
  dma_read("probe list", registers_->probe_list->value(), probes * 4);
  probe_bytes.swap(staging_);
  tlmlib::log(controller_, sc_core::SC_MEDIUM, [&] {
    return "LOAD: " + std::to_string(points) + " points, " + std::to_string(elements) +
           " elements, " + std::to_string(materials) + " materials; the element table " +
           (streamed ? "is streamed from DRAM every force pass (beyond " +
                           std::to_string(config_.element_capacity) + " elements of local memory)"
                     : std::string("fits local memory"));
  });
  for (std::size_t k = 0; k < elements; ++k) {
    const auto e = decode<ElementTableRecord>(element_bytes.data(), k, rb);
    if (e.start >= points || e.end >= points || e.start == e.end || e.material >= materials)
      throw CommandFailure{ErrorCode::bad_configuration, static_cast<std::uint32_t>(k)};
  }
  for (std::size_t j = 0; j < probes; ++j)
    if (get_u32(probe_bytes.data() + 4 * j) >= points)
      throw CommandFailure{ErrorCode::bad_configuration, static_cast<std::uint32_t>(j)};
  datapath_->load_points(point_bytes, points);
  datapath_->load_elements(element_bytes, elements);
  datapath_->load_materials(material_bytes, materials);
  datapath_->load_state(state_bytes);
  datapath_->load_damper(damper_bytes);
  datapath_->load_external(external_bytes);
  datapath_->load_probe_list(probe_bytes, probes);
  const double direction[3] = {bits_double(registers_->drive_direction_x->value()),
                               bits_double(registers_->drive_direction_y->value()),
                               bits_double(registers_->drive_direction_z->value())};
  datapath_->set_constants(bits_double(registers_->dt->value()),
                           bits_double(registers_->min_length->value()), direction);
  fail_unless_ok(datapath_->take_ingress_status());
  // The structural model computes through the datapath's circuits; the analytic one through
  // its zero-time passes, built once here.
  if (!compute_) datapath_->prepare_passes();
  issue_trace_.clear();
  step_counter_ = 0;
  loaded_ = true;
  streamed_ = streamed;
  // The tables the LOAD read are the ones streamed, whatever the registers say later.
  stream_addresses_ = {registers_->element_table->value(), registers_->damper_table->value()};
  // The analytic model's timing: the figures themselves, or (structural) its prediction of
  // what the modules will measure, with an unbounded result FIFO.
  AcceleratorConfig analytic = config_;
  analytic.result_fifo_depth = 0;
  if (streaming()) streaming_ = StreamingTiming(datapath_->element_ends(), points, analytic);
  timing_ = config_.fabric == Fabric::spatial
                ? spatial_step_timing(elements, points, datapath_->max_point_degree(), analytic)
                : banked_step_timing(datapath_->element_ends(), points, analytic,
                                     compute_ ? nullptr : &issue_trace_);
  pass_timing_ = timing_;
  if (compute_) {
    // The structural model measures each pass as it runs it, computing with the datapath's
    // circuits in its memories.
    prediction_ = timing_;
    structural::ComputeEngine::StreamedTable table{stream_addresses_.elements,
                                                   stream_addresses_.damper};
    compute_->load(datapath_->circuits(), datapath_->element_ends(), points,
                   streamed ? &table : nullptr);
    timing_ = StepTiming{};
    timing_.node_update_cycles = node_update_cycles(points, config_);
  }
}

// The numbers of step j of a RUN once its force pass is done: the probe at the first step,
// then the node update; a failure of either ends the command.
void Accelerator::step_numbers(std::size_t j, bool driving, const ComputeStatus& forces) {
  fail_unless_ok(forces);
  if (j == 0) datapath_->capture_probe();
  fail_unless_ok(datapath_->node_update(j, driving));
}

void Accelerator::run_steps() {
  if (!loaded_) throw CommandFailure{ErrorCode::bad_command};
  const std::size_t steps = registers_->steps->value();
  const std::uint64_t flags = registers_->flags->value();
  const bool driving = flags & kDriveEnable;
  const unsigned rb = real_bytes(config_.number_format);
  if (flags & kExternalDirty) {
    dma_read("external", registers_->external_table->value(), datapath_->points() * 3 * rb);
    datapath_->load_external(staging_);
    fail_unless_ok(datapath_->take_ingress_status());
    registers_->flags->set(flags & ~std::uint64_t{kExternalDirty});
  }
  if (driving && steps > config_.drive_capacity_steps)
    throw CommandFailure{ErrorCode::bad_configuration, static_cast<std::uint32_t>(steps)};
  if (driving) {
    dma_read("drive", registers_->drive_table->value(), steps * drive_record_bytes(rb));
    datapath_->load_drive(staging_, steps);
    fail_unless_ok(datapath_->take_ingress_status());
  }
  if (compute_) return structural_run(steps, driving);
  if (streaming()) {
    // Overlapped steps: the numbers of every step (the data dependences the overlap keeps
    // make them the same as one step after the other), then the RUN's time.
    for (std::size_t j = 0; j < steps; ++j) {
      step_numbers(j, driving, datapath_->step_force_pass());
      ++step_counter_;
      if (observer_) observer_(step_counter_, datapath_->view());
    }
    charge_streaming_run(steps);
    datapath_->store_probe(outgoing_);
    dma_write(registers_->probe_table->value(), outgoing_);
    return;
  }
  if (streamed_) {
    // Each step's stream in and out lies between its phases on the bus.
    for (std::size_t j = 0; j < steps; ++j) {
      stream_elements_in(true);
      step_numbers(j, driving, datapath_->step_force_pass());
      charge(timing_.elements_cycles, PhaseSpan::elements);
      charge(timing_.accumulate_cycles, PhaseSpan::accumulate);
      charge(timing_.node_update_cycles, PhaseSpan::node_update);
      ++stats_.steps;
      account_force_passes(1, true);
      ++step_counter_;
      if (observer_) observer_(step_counter_, datapath_->view());
      stream_damper_out();  // after the step is counted: a failed write-back ends a done step
    }
    datapath_->store_probe(outgoing_);
    dma_write(registers_->probe_table->value(), outgoing_);
    return;
  }
  for (std::size_t j = 0; j < steps; ++j) {
    step_numbers(j, driving, datapath_->step_force_pass());
    ++step_counter_;
    if (observer_) observer_(step_counter_, datapath_->view());
  }
  // Time: the same step timing for every step of the run.
  const sc_core::sc_time start = dma_->current_time();
  const std::uint64_t n = steps;
  if (start < trace_until_) {
    for (std::uint64_t j = 0; j < n && dma_->current_time() < trace_until_; ++j) {
      charge(timing_.elements_cycles, PhaseSpan::elements);
      charge(timing_.accumulate_cycles, PhaseSpan::accumulate);
      charge(timing_.node_update_cycles, PhaseSpan::node_update);
    }
    const std::uint64_t charged =
        static_cast<std::uint64_t>((dma_->current_time() - start) / period_ + 0.5);
    dma_->inc(static_cast<double>(n * timing_.step_cycles() - charged) * period_);
  } else {
    dma_->inc(static_cast<double>(n * timing_.step_cycles()) * period_);
  }
  stats_.steps += n;
  account_force_passes(n, true);
  datapath_->store_probe(outgoing_);
  dma_write(registers_->probe_table->value(), outgoing_);
}

// A RUN on the structural model: every step's numbers and time come from the modules as they
// run on the accelerator clock.
void Accelerator::structural_run(std::size_t steps, bool driving) {
  dma_->sync();  // the modules run in the kernel's time
  if (streaming()) {
    const sc_core::sc_time start = sc_core::sc_time_stamp();
    const structural::ComputeEngine::Outcome outcome = compute_->run_streaming(
        steps, driving, true, [this](std::size_t, const DatapathView& state) {
          ++step_counter_;
          if (observer_) observer_(step_counter_, state);
        });
    for (std::size_t j = 0; j < outcome.steps_done; ++j) {
      account_measured_pass(compute_->run_timings()[j], true);
      account_prediction(streaming_.step(j), true, nullptr);
      ++stats_.steps;
    }
    if (outcome.steps_done > 0) timing_ = compute_->pass_timing();
    // With streaming overlap a RUN is one span of the element phase, as in the analytic trace.
    keep_phase({start, sc_core::sc_time_stamp(), PhaseSpan::elements});
    fail_unless_ok(outcome.status);
  } else {
    for (std::size_t j = 0; j < steps; ++j) {
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      const structural::ComputeEngine::Outcome outcome = compute_->run_step(j, driving, j == 0);
      account_structural_pass(true);
      // The step's phases as the modules measured them, for the transaction trace's timeline.
      if (trace_until_ > trace_from_) {
        const StepTiming& pass = compute_->pass_timing();
        sc_core::sc_time at = start;
        for (const auto& [cycles, phase] :
             {std::pair{pass.elements_cycles, PhaseSpan::elements},
              std::pair{pass.accumulate_cycles, PhaseSpan::accumulate},
              std::pair{pass.node_update_cycles, PhaseSpan::node_update}}) {
          const sc_core::sc_time end = at + static_cast<double>(cycles) * period_;
          if (cycles > 0) keep_phase({at, end, phase});
          at = end;
        }
      }
      if (outcome.steps_done == 1) {
        ++stats_.steps;
        ++step_counter_;
        if (observer_) observer_(step_counter_, datapath_->view());
      }
      // A write-back that failed after a done step ends the RUN once the step is counted.
      if (!outcome.bus.ok()) throw CommandFailure{ErrorCode::bus_error, 0, outcome.bus.address};
      fail_unless_ok(outcome.status);
    }
  }
  datapath_->store_probe(outgoing_);
  dma_write(registers_->probe_table->value(), outgoing_);
}

void Accelerator::evaluate() {
  if (!loaded_) throw CommandFailure{ErrorCode::bad_command};
  const unsigned rb = real_bytes(config_.number_format);
  std::vector<std::uint8_t> state_bytes;
  dma_read("state", registers_->state_table->value(), datapath_->points() * state_record_bytes(rb));
  state_bytes.swap(staging_);
  dma_read("damper", registers_->damper_table->value(), datapath_->elements() * rb);
  datapath_->load_state(state_bytes);
  datapath_->load_damper(staging_);
  fail_unless_ok(datapath_->take_ingress_status());
  if (compute_) {
    dma_->sync();
    const structural::ComputeEngine::Outcome outcome = compute_->evaluate();
    account_structural_pass(false);
    if (!outcome.bus.ok()) throw CommandFailure{ErrorCode::bus_error, 0, outcome.bus.address};
    fail_unless_ok(outcome.status);
  } else {
    stream_elements_in(false);  // D came with the state
    fail_unless_ok(datapath_->force_pass());
    timing_ = pass_timing_;          // a RUN with overlap leaves its own step's timing
    timing_.node_update_cycles = 0;  // EVALUATE integrates nothing
    charge(timing_.elements_cycles, PhaseSpan::elements);
    charge(timing_.accumulate_cycles, PhaseSpan::accumulate);
    account_force_passes(1, false);
  }
  datapath_->store_forces(outgoing_);
  dma_write(registers_->force_table->value(), outgoing_);
  datapath_->store_damper_rate(outgoing_);
  dma_write(registers_->damper_rate_table->value(), outgoing_);
}

void Accelerator::store() {
  if (!loaded_) throw CommandFailure{ErrorCode::bad_command};
  datapath_->store_state(outgoing_);
  dma_write(registers_->state_table->value(), outgoing_);
  datapath_->store_damper(outgoing_);
  dma_write(registers_->damper_table->value(), outgoing_);
}

}  // namespace rheosim::hw
