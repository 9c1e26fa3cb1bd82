#include "hw/structural/issue_stage.hpp"

#include <algorithm>
#include <limits>

namespace rheosim::hw::structural {

namespace {
constexpr std::int64_t kLongAgo = std::numeric_limits<std::int64_t>::min() / 4;
}

const char* to_string(StallCause cause) {
  switch (cause) {
    case StallCause::memory_port:
      return "memory_port";
    case StallCause::raw_hazard:
      return "raw_hazard";
    case StallCause::bank_conflict:
      return "bank_conflict";
    case StallCause::operand_wait:
      return "operand_wait";
    case StallCause::backpressure:
      return "backpressure";
    case StallCause::unit_stalled:
      return "unit_stalled";
    case StallCause::none:
      break;
  }
  return "none";
}

IssueStage::IssueStage(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                       const AcceleratorConfig& config, StepStalls& stalls)
    : sc_module(name),
      elements("elements"),
      points("points"),
      units("unit", config.fabric == Fabric::banked ? config.element_units : 0),
      clock_(clock),
      process_(clock, AcceleratorClock::issue),
      config_(config),
      scoreboard_(config.hazard_control == HazardControl::scoreboard),
      stalls_(stalls) {
  SC_HAS_PROCESS(IssueStage);
  SC_METHOD(issue_method);
  sensitive << process_.wake_event();
  dont_initialize();
}

void IssueStage::end_of_elaboration() {
  for (auto& port : units)
    unit_.push_back(port.operator->());
  eligible_.assign(unit_.size(), 0);
}

void IssueStage::load(std::size_t element_count, std::size_t point_count) {
  elements_ = element_count;
  point_free_.assign(point_count, kLongAgo);
}

void IssueStage::begin_pass(std::size_t steps, bool overlap) {
  steps_ = std::max<std::size_t>(1, steps);
  overlap_ = overlap;
  halted_ = head_valid_ = false;
  next_ = 0;
  total_ = elements_ * steps_;
  first_issue_.assign(steps_, -1);
  last_issue_.assign(steps_, 0);
  std::fill(point_free_.begin(), point_free_.end(), kLongAgo);
  bank_last_.assign(config_.banks, kLongAgo);
  bank_previous_.assign(config_.banks, kLongAgo);
  fifo_pops_.assign(config_.element_units, {});
  next_unit_ = 0;
  if (total_ > 0) process_.wake();
}

bool IssueStage::fifo_room(std::uint32_t unit, std::int64_t arrives) {
  if (config_.result_fifo_depth == 0) return true;
  // Written at the end of cycle arrives - 1, after that cycle's pops: the unit's results popped
  // in cycle `arrives` or later still hold their entries.
  std::deque<std::int64_t>& pops = fifo_pops_[unit];
  while (!pops.empty() && pops.front() < arrives)
    pops.pop_front();
  return pops.size() < config_.result_fifo_depth;
}

void IssueStage::issue_method() {
  if (process_.woken()) return;
  const std::int64_t t = clock_.cycle();
  if (halted_ || next_ >= total_) {
    if (tracing && !trace_clear_) {
      issued.write(0), stall_cause.write(0);
      trace_clear_ = true;
    }
    return process_.sleep();
  }
  trace_clear_ = false;
  const std::uint32_t P = config_.element_units, B = config_.banks;
  const std::int64_t D = config_.pipeline_depth_cycles, A = config_.adder_latency_cycles;
  StallCause stall = StallCause::none;
  std::uint32_t issued_now = 0;
  std::size_t waiting_step = next_ / elements_;
  // What the units say this cycle, asked once: which are free, and which of those can take an
  // element (under scoreboard: whose FIFO has an entry for a result arriving in t + D, the same
  // for every element of the cycle). A unit that takes one is neither for the rest of it.
  std::uint32_t free_units = 0;
  for (std::uint32_t u = 0; u < P; ++u) {
    const bool free = unit_[u]->free(t);
    free_units += free;
    eligible_[u] = free && (scoreboard_ ? fifo_room(u, t + D) : unit_[u]->can_take(t));
  }
  while (next_ < total_) {
    const std::size_t step = next_ / elements_;
    const auto k = static_cast<std::uint32_t>(next_ % elements_);
    waiting_step = step;
    if (free_units == 0) break;  // every unit busy: not a stall
    if (!head_valid_) {
      if (!elements->available(k, t)) {
        stall = StallCause::operand_wait;
        break;
      }
      elements->read_record(k, head_);
      head_valid_ = true;
    }
    const std::uint32_t s = head_.start, e = head_.end;
    if (overlap_ && !(points->updated(s, step) && points->updated(e, step))) {
      stall = StallCause::operand_wait;
      break;
    }
    if (!points->can_read_pair(t)) {
      stall = StallCause::memory_port;
      break;
    }
    std::uint32_t chosen = P;
    std::int64_t update_start = -1, update_end = -1;
    if (scoreboard_) {
      // Its updates start when it leaves its unit; both ends in one bank: one after the other.
      update_start = t + D;
      update_end = s % B == e % B ? update_start + 1 : update_start;
      if (point_free_[s] > update_start || point_free_[e] > update_end) {
        stall = StallCause::raw_hazard;
        break;
      }
      if (bank_reserved(s % B, update_start) || bank_reserved(e % B, update_end)) {
        stall = StallCause::bank_conflict;
        break;
      }
      for (std::uint32_t i = 0; i < P && chosen == P; ++i) {
        const std::uint32_t v = (next_unit_ + i) % P;
        if (eligible_[v]) chosen = v;
      }
      if (chosen == P) {
        stall = StallCause::backpressure;
        break;
      }
      point_free_[s] = update_start + A;
      point_free_[e] = update_end + A;
      reserve_bank(s % B, update_start);
      reserve_bank(e % B, update_end);
      if (config_.result_fifo_depth > 0) fifo_pops_[chosen].push_back(update_end);
    } else {
      for (std::uint32_t i = 0; i < P && chosen == P; ++i) {
        const std::uint32_t v = (next_unit_ + i) % P;
        if (eligible_[v]) chosen = v;
      }
      if (chosen == P) {
        stall = StallCause::unit_stalled;
        break;
      }
    }
    IssuedElement element{head_, next_, step, update_start, update_end};
    element.operands.damper_length = elements->read_damper(k, step);
    points->read_pair(t, element.operands);
    unit_[chosen]->take(element, t);
    eligible_[chosen] = false;
    --free_units;
    next_unit_ = (chosen + 1) % P;
    head_valid_ = false;
    ++issued_now;
    ++next_;
    if (first_issue_[step] < 0) first_issue_[step] = t;
    last_issue_[step] = t;
  }
  // A stall counts once per cycle, for the step of the element that waits.
  StallCycles& counted = stalls_[waiting_step];
  switch (stall) {
    case StallCause::memory_port:
      ++counted.memory_port;
      break;
    case StallCause::raw_hazard:
      ++counted.raw_hazard;
      break;
    case StallCause::bank_conflict:
      ++counted.bank_conflict;
      break;
    case StallCause::operand_wait:
      ++counted.operand_wait;
      break;
    case StallCause::backpressure:
      ++counted.backpressure;
      break;
    case StallCause::unit_stalled:
      ++counted.unit_stalled;
      break;
    case StallCause::none:
      break;
  }
  if (tracing) {
    issued.write(issued_now);
    stall_cause.write(static_cast<std::uint64_t>(stall));
  }
  process_.again();
}

}  // namespace rheosim::hw::structural
