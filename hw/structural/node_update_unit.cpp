#include "hw/structural/node_update_unit.hpp"

#include <algorithm>

namespace rheosim::hw::structural {

NodeUpdateUnit::NodeUpdateUnit(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                               const AcceleratorConfig& config, PassFaults& faults)
    : sc_module(name),
      sums("sums"),
      points("points"),
      clock_(clock),
      process_(clock, AcceleratorClock::node_update),
      lanes_(config.node_update_lanes),
      latency_(config.node_update_latency_cycles),
      faults_(faults) {
  sums.bind(*this);
  SC_HAS_PROCESS(NodeUpdateUnit);
  SC_METHOD(lanes_method);
  sensitive << process_.wake_event();
  dont_initialize();
}

void NodeUpdateUnit::load(DatapathCircuits& circuits, const std::vector<std::uint32_t>& degree) {
  circuits_ = &circuits;
  degree_ = degree;
  summed_points_ = static_cast<std::size_t>(
      std::count_if(degree.begin(), degree.end(), [](std::uint32_t d) { return d > 0; }));
}

void NodeUpdateUnit::begin_pass(const Pass& pass) {
  pass_ = pass;
  done_ = halted_ = false;
  lanes_in_use_.clear();
  complete_ = 0;
  sums_ready_ = -1;
  next_point_ = 0;
  started_ = false;
  waiting_.clear();
  step_ = entered_ = written_ = 0;
  previous_step_last_entry_ = -1;
  last_sum_.assign(pass.steps, 0);
  step_end_.assign(pass.steps, 0);
  const std::size_t n = degree_.size();
  if (pass.mode == Mode::streaming) {
    for (StepState& s : state_) {
      s.x.assign(3 * n, 0), s.v.assign(3 * n, 0), s.sum.assign(3 * n, 0);
    }
    // Points without elements have nothing to wait for in the first step.
    for (std::size_t p = 0; p < n; ++p)
      if (degree_[p] == 0) waiting_[0].emplace(0, static_cast<std::uint32_t>(p));
    if (!waiting_[0].empty()) process_.wake();
  } else if (summed_points_ == 0) {
    sums_ready_ = 0;
    process_.wake();
  }
}

void NodeUpdateUnit::sum_complete(std::uint32_t p, std::size_t step, std::int64_t cycle) {
  if (step < last_sum_.size()) last_sum_[step] = std::max(last_sum_[step], cycle);
  if (pass_.mode == Mode::streaming) {
    waiting_[step].emplace(cycle, p);
    if (step == step_) process_.wake();
    return;
  }
  if (++complete_ == summed_points_) {
    sums_ready_ = cycle;
    process_.wake();
  }
}

void NodeUpdateUnit::enter(std::uint32_t p, std::size_t step, std::int64_t cycle) {
  Word x[3], v[3], sum[3];
  points->read(p, x, v);
  circuits_->read_sum(p, sum);
  if (pass_.mode == Mode::streaming) {
    if (pass_.capture_probe && step == 0) circuits_->capture_probe_point(p, x, sum);
    std::copy(sum, sum + 3, &state_[step % 2].sum[3 * p]);
  }
  InLane lane{cycle + latency_, p, step, {}};
  circuits_->update_point(p, pass_.drive_step + step, pass_.driving, x, v, sum, lane.update);
  faults_.point(lane.update.status, step);
  lanes_in_use_.push_back(lane);
  if (tracing) busy.write(1);
}

void NodeUpdateUnit::finish(std::int64_t cycle) {
  (void)cycle;
  done_ = true;
  if (tracing) busy.write(0);
  done_event_.notify();
}

void NodeUpdateUnit::lanes_method() {
  if (process_.woken()) return;
  if (done_) return process_.sleep();
  const std::int64_t t = clock_.cycle();
  const std::size_t n = degree_.size();
  const bool streaming = pass_.mode == Mode::streaming;

  // Write-backs first: a lane's point is written in the cycle its latency ends.
  while (!lanes_in_use_.empty() && lanes_in_use_.front().writes <= t) {
    const InLane& lane = lanes_in_use_.front();
    points->write(lane.point, lane.update.x, lane.update.v);
    if (streaming) {
      StepState& s = state_[lane.step % 2];
      std::copy(lane.update.x, lane.update.x + 3, &s.x[3 * lane.point]);
      std::copy(lane.update.v, lane.update.v + 3, &s.v[3 * lane.point]);
      // A point without elements is ready for its next step once this update is written.
      if (degree_[lane.point] == 0 && lane.step + 1 < pass_.steps)
        waiting_[lane.step + 1].emplace(t, lane.point);
      if (++written_ == n) {
        written_ = 0;
        step_end_[lane.step] = t;
        if (on_step_end) on_step_end(lane.step, s);
        if (lane.step + 1 == pass_.steps) {
          lanes_in_use_.pop_front();
          return finish(t), process_.sleep();
        }
      }
    }
    lanes_in_use_.pop_front();
  }
  if (halted_) return finish(t), process_.sleep();

  if (!streaming) {
    if (!started_ && sums_ready_ >= 0 && t >= sums_ready_) {
      started_ = true;
      // A failed force pass is not integrated; EVALUATE integrates nothing.
      if (pass_.mode == Mode::evaluate || faults_.force_pass_failed())
        return finish(t), process_.sleep();
      if (pass_.capture_probe) circuits_->capture_probes();
    }
    if (started_) {
      for (std::uint32_t lane = 0; lane < lanes_ && next_point_ < n; ++lane)
        enter(next_point_++, 0, t);
      if (next_point_ == n && lanes_in_use_.empty()) {
        step_end_[0] = t;
        return finish(t), process_.sleep();
      }
    }
    // Started, or the sums are complete in a later cycle (the spatial fabric's networks).
    if (started_ || sums_ready_ >= 0) return process_.again();
    return process_.sleep();
  }

  // Streaming overlap: a step's first point enters after the previous step's last.
  if (step_ < pass_.steps && t > previous_step_last_entry_) {
    Queue& queue = waiting_[step_];
    for (std::uint32_t lane = 0; lane < lanes_ && !queue.empty() && queue.top().first <= t;
         ++lane) {
      const std::uint32_t p = queue.top().second;
      queue.pop();
      enter(p, step_, t);
      if (++entered_ < n) continue;
      // The step's last point entered: the next step's first enters next cycle at the earliest.
      previous_step_last_entry_ = t;
      waiting_.erase(step_);
      entered_ = 0;
      ++step_;
      break;
    }
  }
  const bool more = !lanes_in_use_.empty() || (step_ < pass_.steps && !waiting_[step_].empty());
  if (more) return process_.again();
  process_.sleep();
}

}  // namespace rheosim::hw::structural
