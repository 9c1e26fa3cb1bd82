#include "hw/structural/crossbar.hpp"

#include <string>

namespace rheosim::hw::structural {

Crossbar::Crossbar(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                   const AcceleratorConfig& config)
    : sc_module(name),
      fifo("fifo", config.fabric == Fabric::banked ? config.element_units : 0),
      bank("bank", config.fabric == Fabric::banked ? config.banks : 0),
      clock_(clock),
      process_(clock, AcceleratorClock::crossbar),
      units_(config.element_units),
      banks_(config.banks),
      scoreboard_(config.hazard_control == HazardControl::scoreboard) {
  SC_HAS_PROCESS(Crossbar);
  SC_METHOD(route_method);
  sensitive << process_.wake_event();
  dont_initialize();
}

void Crossbar::end_of_elaboration() {
  for (auto& port : fifo)
    fifo_.push_back(port.operator->());
  for (auto& port : bank)
    bank_.push_back(port.operator->());
}

bool Crossbar::offer(UnitResult& r, bool end_point, std::int64_t cycle) {
  BankUpdate u;
  u.point = end_point ? r.end : r.start;
  for (int c = 0; c < 3; ++c)
    u.term[c] = r.numbers.force[c];
  u.subtract = !end_point;
  u.step = r.step;
  const Refusal refused = bank_[u.point % banks_]->offer(u, cycle);
  if (scoreboard_) {
    const std::int64_t reserved = end_point ? r.reserved_end : r.reserved_start;
    if (refused != Refusal::none || reserved != cycle)
      SC_REPORT_ERROR("rheosim/structural",
                      (std::string(name()) + ": element " + std::to_string(r.element) +
                       "'s update of point " + std::to_string(u.point) +
                       (refused == Refusal::none ? " went in cycle " : " was refused in cycle ") +
                       std::to_string(cycle) + ", reserved for cycle " + std::to_string(reserved) +
                       ": the scoreboard let a hazard through")
                          .c_str());
  }
  return refused == Refusal::none;
}

void Crossbar::route_method() {
  if (process_.woken()) return;
  const std::int64_t t = clock_.cycle();
  for (std::uint32_t u = 0; u < units_; ++u)
    if (fifo_[u]->visible(t) > 0) oldest_.emplace(fifo_[u]->at(0).sequence, u);
  std::vector<int>& served = served_;
  served.assign(units_, 0);
  while (!oldest_.empty()) {
    const std::uint32_t u = oldest_.top().second;
    oldest_.pop();
    ResultFifoReadIf& f = *fifo_[u];
    // The result's updates in order, until the first refusal. A result whose ends share a
    // bank sends its end point's update a cycle after its start point's.
    UnitResult& r = f.at(0);
    if (!r.start_granted) {
      if (!(r.start_granted = offer(r, false, t))) continue;
      if (r.start % banks_ == r.end % banks_) continue;
    }
    if (!r.end_granted && !(r.end_granted = offer(r, true, t))) continue;
    f.pop();
    ++results_;
    // Its FIFO's next result competes by its own age: two of each FIFO a cycle at most.
    if (++served[u] < 2 && f.visible(t) > 0) oldest_.emplace(f.at(0).sequence, u);
  }
  bool left = false;
  for (std::uint32_t u = 0; u < units_ && !left; ++u)
    left = fifo_[u]->visible(t + 1) > 0;
  if (left) return process_.again();
  process_.sleep();
}

}  // namespace rheosim::hw::structural
