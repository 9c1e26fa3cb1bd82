#include "hw/structural/element_unit.hpp"

#include <algorithm>

namespace rheosim::hw::structural {

ElementUnit::ElementUnit(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                         std::uint32_t depth_cycles, std::uint32_t initiation_interval,
                         StepStalls& stalls)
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
}

void ElementUnit::begin_pass(bool advance) {
  advance_ = advance;
  pipeline_.clear();
  frozen_cycles_ = 0;
  frozen_in_ = -1;
  last_take_ = -1;
  last_result_.assign(1, 0);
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
  if (depth_ == 1) {
    emit(cycle);
  } else {
    process_.wake();
  }
  if (tracing) {
    in_flight.write(pipeline_.size());
    process_.wake();
  }
}

void ElementUnit::emit(std::int64_t cycle) {
  InFlight& head = pipeline_.front();
  UnitResult r;
  const ElementOperands& op = head.element.operands;
  circuits_->evaluate(op, advance_, r.numbers);
  state->write_back(op.element, head.element.step, r.numbers);
  r.element = op.element;
  r.sequence = head.element.sequence;
  r.start = op.start;
  r.end = op.end;
  r.step = head.element.step;
  r.written = cycle;
  r.reserved_start = head.element.reserved_start;
  r.reserved_end = head.element.reserved_end;
  if (r.step >= last_result_.size()) last_result_.resize(r.step + 1, 0);
  last_result_[r.step] = cycle + 1;  // visible to the crossbar from the next cycle
  out->write(r);
  pipeline_.pop_front();
  if (tracing) valid.write(1);
}

void ElementUnit::advance_method() {
  if (process_.woken()) return;
  const std::int64_t t = clock_.cycle();
  if (tracing) {
    valid.write(0);
    stalled.write(0);
  }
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
