#include "hw/structural/element_unit.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rheosim::hw::structural {

ElementUnit::ElementUnit(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                         std::uint32_t depth_cycles, std::uint32_t initiation_interval,
                         StepStalls& stalls, bool rtl_circuit)
    : sc_module(name),
      in("in"),
      out("out"),
      state("state"),
      clock_(clock),
      process_(clock, AcceleratorClock::units),
      depth_(depth_cycles),
      ii_(initiation_interval),
      stalls_(stalls) {
  in.bind(*this);
  SC_HAS_PROCESS(ElementUnit);
  SC_METHOD(advance_method);
  sensitive << process_.wake_event();
  dont_initialize();
  if (rtl_circuit) {
    const RtlElementCircuitFactory make = rtl_element_circuit_factory();
    if (!make)
      throw std::logic_error(std::string(name) +
                             ": element_circuit = verilated, but no RTL circuit is installed");
    // A one-stage unit writes its result in the cycle it takes the element, before any edge
    // of a registered circuit: the RTL's results come an edge later.
    if (depth_cycles < 2)
      throw std::logic_error(std::string(name) +
                             ": an RTL element circuit needs a pipeline of at least 2 cycles");
    rtl_ = make();
    SC_METHOD(clock_edge_method);
    sensitive << edge_event_;
    dont_initialize();
  }
}

void ElementUnit::begin_pass(bool advance) {
  advance_ = advance;
  pipeline_.clear();
  frozen_cycles_ = 0;
  frozen_in_ = -1;
  last_take_ = -1;
  last_result_.assign(1, 0);
  // An edge under way (a pass ends only once every unit is empty) completes on its own.
  edge_cycle_ = -1;
}

std::int64_t ElementUnit::last_result_cycle(std::size_t step) const {
  return step < last_result_.size() ? last_result_[step] : 0;
}

bool ElementUnit::free(std::int64_t cycle) const {
  return last_take_ < 0 || advances(cycle) - last_take_ >= ii_;
}

bool ElementUnit::can_take(std::int64_t cycle) const {
  if (frozen_in_ == cycle || !free(cycle)) return false;
  // D = 1: the result is written in the cycle the element is taken.
  return depth_ > 1 || out->has_room();
}

void ElementUnit::take(const IssuedElement& element, std::int64_t cycle) {
  const std::int64_t a = advances(cycle);
  last_take_ = a;
  ++taken_;
  pipeline_.push_back({element, a + depth_ - 1});
  if (rtl_) {
    Word words[kRtlElementInputs];
    rtl_element_inputs(element.operands, *circuits_, words);
    rtl_->drive(true, words);
    schedule_edge(cycle);
  }
  if (depth_ == 1 && !rtl_) {
    emit(cycle);
  } else {
    process_.wake();
  }
  if (tracing) {
    in_flight.write(pipeline_.size());
    process_.wake();
  }
}

UnitResult ElementUnit::result_of(const IssuedElement& element, std::int64_t cycle) const {
  UnitResult r;
  const ElementOperands& op = element.operands;
  r.element = op.element;
  r.sequence = element.sequence;
  r.start = op.start;
  r.end = op.end;
  r.step = element.step;
  r.written = cycle;
  r.reserved_start = element.reserved_start;
  r.reserved_end = element.reserved_end;
  return r;
}

void ElementUnit::retire(const UnitResult& r) {
  state->write_back(r.element, r.step, r.numbers);
  if (r.step >= last_result_.size()) last_result_.resize(r.step + 1, 0);
  last_result_[r.step] = r.written + 1;  // visible to the crossbar from the next cycle
}

void ElementUnit::emit(std::int64_t cycle) {
  InFlight& head = pipeline_.front();
  UnitResult r = result_of(head.element, cycle);
  if (rtl_) {
    // The entry now (the FIFO's room and fill are this cycle's), its numbers after the edge.
    out->write(r);
    result_due_ = true;
  } else {
    circuits_->evaluate(head.element.operands, advance_, r.numbers);
    retire(r);
    out->write(r);
  }
  pipeline_.pop_front();
  if (tracing) valid.write(1);
}

void ElementUnit::schedule_edge(std::int64_t cycle) {
  if (edge_cycle_ == cycle) return;
  edge_cycle_ = cycle;
  edge_event_.notify(sc_core::SC_ZERO_TIME);
}

void ElementUnit::clock_edge_method() {
  switch (edge_delta_) {
    case 0:
      rtl_->clock(true);
      edge_delta_ = 1;
      return sc_core::next_trigger(sc_core::SC_ZERO_TIME);
    case 1:  // the circuit's process runs on the edge in this delta
      edge_delta_ = 2;
      return sc_core::next_trigger(sc_core::SC_ZERO_TIME);
    default:
      break;
  }
  edge_delta_ = 0;
  rtl_->clock(false);
  rtl_->drive_valid(false);
  if (!result_due_) return;
  result_due_ = false;
  RtlElementOutputs o;
  rtl_->read(o);
  if (!o.valid)
    SC_REPORT_ERROR("rheosim/structural",
                    (std::string(name()) +
                     ": the RTL element circuit's out_valid is low in the cycle its result is due "
                     "(its depth is not the unit's D)")
                        .c_str());
  UnitResult& r = out->newest();
  for (int c = 0; c < 3; ++c)
    r.numbers.force[c] = o.force[c];
  r.numbers.damper_rate = o.damper_rate;
  if (advance_) r.numbers.damper_next = o.damper_next;
  circuits_->judge_element(r.element, advance_, o.flags, r.numbers);
  retire(r);
}

void ElementUnit::advance_method() {
  if (process_.woken()) return;
  const std::int64_t t = clock_.cycle();
  if (tracing) {
    valid.write(0);
    stalled.write(0);
  }
  const bool holds = !pipeline_.empty();
  if (!pipeline_.empty() && advances(t) >= pipeline_.front().due) {
    if (out->has_room()) {
      emit(t);
    } else {
      // Frozen: its due result cannot leave, so nothing in it moves this cycle.
      ++frozen_cycles_;
      frozen_in_ = t;
      ++stalls_[pipeline_.front().element.step].fifo_full;
      if (tracing) stalled.write(1);
    }
  }
  // An RTL circuit holding an element gets its edge unless the unit froze.
  if (rtl_ && holds && frozen_in_ != t) schedule_edge(t);
  if (tracing) {
    ready.write(frozen_in_ != t && free(t) ? 1 : 0);
    in_flight.write(pipeline_.size());
  }
  if (!pipeline_.empty()) {
    trace_clear_ = false;
    return process_.again();
  }
  // Traced, one more cycle puts the signals back to idle.
  if (tracing && !trace_clear_) {
    trace_clear_ = true;
    return process_.again();
  }
  trace_clear_ = false;
  process_.sleep();
}

}  // namespace rheosim::hw::structural
