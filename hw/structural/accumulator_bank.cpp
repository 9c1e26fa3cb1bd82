#include "hw/structural/accumulator_bank.hpp"

#include <algorithm>
#include <limits>

namespace rheosim::hw::structural {

namespace {
constexpr std::int64_t kLongAgo = std::numeric_limits<std::int64_t>::min() / 4;
}

AccumulatorBank::AccumulatorBank(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                                 std::uint32_t index, std::uint32_t banks,
                                 std::uint32_t adder_latency_cycles, PassFaults& faults,
                                 StepStalls& stalls)
    : sc_module(name),
      in("in"),
      sums("sums"),
      clock_(clock),
      process_(clock, AcceleratorClock::banks),
      index_(index),
      banks_(banks),
      adder_(adder_latency_cycles),
      faults_(faults),
      stalls_(stalls) {
  in.bind(*this);
  SC_HAS_PROCESS(AccumulatorBank);
  SC_METHOD(write_method);
  sensitive << process_.wake_event();
  dont_initialize();
}

void AccumulatorBank::load(DatapathCircuits& circuits, const std::vector<std::uint32_t>& degree) {
  circuits_ = &circuits;
  degree_.clear();
  for (std::size_t p = index_; p < degree.size(); p += banks_)
    degree_.push_back(degree[p]);
  accepted_.assign(degree_.size(), kLongAgo);
  saturated_.assign(degree_.size(), 0);
  left_ = degree_;
}

void AccumulatorBank::begin_pass() {
  pipeline_.clear();
  std::fill(accepted_.begin(), accepted_.end(), kLongAgo);
  std::fill(saturated_.begin(), saturated_.end(), 0);
  left_ = degree_;
  port_cycle_ = -1;
  last_write_ = 0;
  if (tracing) busy.write(0);
}

Refusal AccumulatorBank::offer(const BankUpdate& u, std::int64_t cycle) {
  if (held_ || port_cycle_ == cycle) {
    ++stalls_[u.step].bank_port;
    return Refusal::port;
  }
  const std::uint32_t i = u.point / banks_;
  // The sum the update would read is written A cycles after the previous update was taken.
  if (accepted_[i] + adder_ > cycle) {
    ++stalls_[u.step].bank_raw;
    return Refusal::raw;
  }
  port_cycle_ = cycle;
  accepted_[i] = cycle;
  // The write-back A cycles on.
  if (pipeline_.empty()) clock_.wake_at(cycle + adder_, process_);
  pipeline_.push_back({cycle + adder_, u});
  ++updates_;
  if (tracing) busy.write(1);
  return Refusal::none;
}

void AccumulatorBank::write(const BankUpdate& u, std::int64_t cycle) {
  const std::uint32_t i = u.point / banks_;
  // The point's first update of the pass (of the step) starts from +0.
  const bool first = left_[i] == degree_[i];
  Word sum[3];
  if (!first) circuits_->read_sum(u.point, sum);
  bool saturated = false;
  circuits_->accumulate(sum, u.term, u.subtract, first, saturated);
  circuits_->write_sum(u.point, sum);
  saturated_[i] |= saturated ? 1 : 0;
  last_write_ = cycle;
  if (--left_[i] > 0) return;
  if (saturated_[i]) faults_.sum(circuits_->note_sum_saturation(u.point), u.step);
  saturated_[i] = 0;
  left_[i] = degree_[i];
  sums->sum_complete(u.point, u.step, cycle);
}

void AccumulatorBank::write_method() {
  const std::int64_t t = clock_.cycle();
  // One port: at most one update entered a cycle, so at most one completes now.
  while (!pipeline_.empty() && pipeline_.front().writes <= t) {
    write(pipeline_.front().update, t);
    pipeline_.pop_front();
  }
  process_.sleep();
  if (!pipeline_.empty()) return clock_.wake_at(pipeline_.front().writes, process_);
  if (tracing) busy.write(0);
}

}  // namespace rheosim::hw::structural
