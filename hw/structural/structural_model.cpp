#include "hw/structural/structural_model.hpp"

#include <algorithm>
#include <limits>
#include <string>

namespace rheosim::hw::structural {

namespace {

constexpr const char* kMsgType = "rheosim/structural";

void collision(const std::string& what) {
  SC_REPORT_ERROR(kMsgType, what.c_str());
}

}  // namespace

// --- ClockDomain

ClockDomain::ClockDomain(const sc_core::sc_module_name& name, double clock_hz)
    : sc_module(name), period_(sc_core::sc_time(1.0 / clock_hz, sc_core::SC_SEC)) {}

std::int64_t ClockDomain::cycle() const {
  return static_cast<std::int64_t>((sc_core::sc_time_stamp() - origin_) / period_ + 0.5);
}

// --- PointMemory

PointMemory::PointMemory(const sc_core::sc_module_name& name, std::uint32_t read_ports)
    : sc_module(name), read("read"), ports_(read_ports) {
  read.bind(*this);
}

bool PointMemory::updated(std::uint32_t start, std::uint32_t end, std::size_t step,
                          std::int64_t cycle) const {
  // Step `step` needs update number `step` of both points (the first is the loaded state).
  return updates_[start] >= step && updates_[end] >= step && !written_.blocked(start, end, cycle);
}

void PointMemory::write_point(std::uint32_t point, std::int64_t cycle) {
  ++updates_[point];
  written_.set(point, cycle);
}

void PointMemory::reset(std::size_t points) {
  written_ = issue::OperandScoreboard(points);
  updates_.assign(points, 0);
}

bool PointMemory::read_pair(std::uint32_t, std::uint32_t) {
  if (!ports_.fits(2)) return false;
  ports_.take(2);
  reads_ += 2;
  return true;
}

// --- ElementUnit

ElementUnit::ElementUnit(const sc_core::sc_module_name& name, std::uint32_t depth_cycles,
                         std::uint32_t initiation_interval)
    : sc_module(name), depth_(depth_cycles), ii_(initiation_interval) {}

void ElementUnit::accept(std::uint64_t position, std::int64_t cycle) {
  if (!ready(cycle)) collision(std::string(name()) + ": took an element while busy");
  free_at_ = cycle + ii_;
  pipeline_.emplace_back(cycle + depth_, position);
  ++accepted_;
  if (trace_) {
    trace_->pulse(busy, clock_->from_now(cycle), clock_->from_now(cycle + ii_));
    trace_->add(in_flight, clock_->from_now(cycle), 1);
  }
}

bool ElementUnit::leaving(std::int64_t cycle, std::uint64_t& position) {
  if (pipeline_.empty() || pipeline_.front().first != cycle) return false;
  position = pipeline_.front().second;
  pipeline_.pop_front();
  if (trace_) trace_->add(in_flight, clock_->from_now(cycle), -1);
  return true;
}

void ElementUnit::trace(tlmlib::TraceSchedule& schedule, const ClockDomain& clock) {
  trace_ = &schedule;
  clock_ = &clock;
}

void ElementUnit::reset() {
  free_at_ = 0;
  pipeline_.clear();
}

// --- AccumulatorBank

AccumulatorBank::AccumulatorBank(const sc_core::sc_module_name& name,
                                 std::uint32_t adder_latency_cycles)
    : sc_module(name), adder_(adder_latency_cycles) {}

std::int64_t AccumulatorBank::start_update(std::uint32_t point, std::int64_t cycle) {
  if (!port_.free(cycle))
    collision(std::string(name()) + ": two updates on its port in cycle " + std::to_string(cycle) +
              " (point " + std::to_string(point) + ")");
  port_.claim(cycle);
  ++updates_;
  if (trace_) trace_->pulse(busy, clock_->from_now(cycle), clock_->from_now(cycle + adder_));
  return cycle + adder_;
}

void AccumulatorBank::trace(tlmlib::TraceSchedule& schedule, const ClockDomain& clock) {
  trace_ = &schedule;
  clock_ = &clock;
}

// --- ResultFifo

ResultFifo::ResultFifo(const sc_core::sc_module_name& name, std::uint32_t depth)
    : sc_module(name), depth_(depth) {}

bool ResultFifo::full_at(std::int64_t enter) {
  if (depth_ == 0) return false;
  while (!reserved_.empty() && reserved_.top() <= enter)
    reserved_.pop();
  return reserved_.size() >= depth_;
}

void ResultFifo::enter(std::int64_t cycle, std::int64_t leave) {
  if (trace_) {
    trace_->add(fill, clock_->from_now(cycle), 1);
    trace_->add(fill, clock_->from_now(leave), -1);
  }
  if (depth_ == 0) return;
  while (!held_.empty() && held_.top() <= cycle)
    held_.pop();
  if (held_.size() >= depth_)
    collision(std::string(name()) + ": a result arrived in cycle " + std::to_string(cycle) +
              " with all " + std::to_string(depth_) + " entries taken");
  held_.push(leave);
}

void ResultFifo::reset() {
  reserved_ = Leaving();
  held_ = Leaving();
}

void ResultFifo::trace(tlmlib::TraceSchedule& schedule, const ClockDomain& clock) {
  trace_ = &schedule;
  clock_ = &clock;
}

// --- AccumulationFabric

AccumulationFabric::AccumulationFabric(const sc_core::sc_module_name& name,
                                       const AcceleratorConfig& config, ClockDomain& clock,
                                       sc_core::sc_vector<ElementUnit>& units)
    : sc_module(name),
      scoreboard("scoreboard"),
      fifo("fifo", config.result_fifo_depth),
      banks("bank", config.fabric == Fabric::banked ? config.banks : 0,
            [&](const char* n, std::size_t) {
              return new AccumulatorBank(n, config.adder_latency_cycles);
            }),
      config_(config),
      clock_(clock),
      units_(units),
      results_("results") {
  scoreboard.bind(*this);
  SC_HAS_PROCESS(AccumulationFabric);
  SC_METHOD(results_method);
  sensitive << results_;
  dont_initialize();
}

void AccumulationFabric::begin_pass(const ElementEnds& ends, std::size_t points, std::size_t steps,
                                    NodeUpdateUnit* streaming) {
  ends_ = &ends;
  streaming_ = streaming;
  expected_ = ends.size() * steps;
  last_result_.assign(steps, 0);
  last_retire_.assign(steps, 0);
  if (streaming) {
    degree_.assign(points, 0);
    for (const auto& [s, e] : ends)
      ++degree_[s], ++degree_[e];
    remaining_ = degree_;
  }
  points_ = issue::PointScoreboard(points, config_.adder_latency_cycles);
  reserved_ = issue::BankPorts(config_.banks);
  point_retires_.assign(points, std::numeric_limits<std::int64_t>::min() / 4);
  received_ = 0;
  // Cycles count from the pass's start: every module starts the pass empty.
  for (ElementUnit& u : units_)
    u.reset();
  for (AccumulatorBank& b : banks)
    b.reset();
  fifo.reset();
  if (ends.empty() && !streaming) done_.notify(sc_core::SC_ZERO_TIME);
}

issue::Block AccumulationFabric::reserve(std::uint32_t start, std::uint32_t end,
                                         std::int64_t cycle) {
  const issue::UpdateCycles t = issue::update_cycles(start, end, config_.banks, cycle);
  if (points_.blocked(start, end, t)) return issue::Block::raw_hazard;
  if (reserved_.blocked(start, end, t)) return issue::Block::bank_conflict;
  if (fifo.full_at(t.start_point)) return issue::Block::backpressure;
  points_.claim(start, end, t);
  reserved_.claim(start, end, t);
  fifo.reserve(t.end_point + config_.adder_latency_cycles);

  return issue::Block::none;
}

void AccumulationFabric::expect_results(std::int64_t delay_cycles) {
  results_.notify(clock_.cycles(delay_cycles));
}

void AccumulationFabric::results_method() {
  const std::int64_t now = clock_.cycle();
  const std::uint32_t B = config_.banks;
  // The units' output registers, in unit order: elements issued in one cycle went to the free
  // units in index order, so this is issue order.
  const std::size_t K = ends_->size();
  for (ElementUnit& unit : units_) {
    std::uint64_t position = 0;
    while (unit.leaving(now, position)) {
      const std::size_t step = position / K;
      const auto [s, e] = (*ends_)[position % K];
      const issue::UpdateCycles t = issue::update_cycles(s, e, B, now);
      // The result waits in the FIFO until its last update is written back.
      fifo.enter(now, t.end_point + config_.adder_latency_cycles);
      for (const auto& [point, cycle] : {std::pair{s, t.start_point}, std::pair{e, t.end_point}}) {
        if (point_retires_[point] > cycle)
          collision(std::string(name()) + ": point " + std::to_string(point) +
                    " entered an adder while its previous update was in flight (cycle " +
                    std::to_string(cycle) + ")");
        point_retires_[point] = banks[issue::bank_of(point, B)].start_update(point, cycle);
        last_retire_[step] = std::max(last_retire_[step], point_retires_[point]);
        // Streaming: the point's sum is complete when its last update of the step retires.
        if (streaming_ && --remaining_[point] == 0) {
          remaining_[point] = degree_[point];
          streaming_->sum_ready(point, point_retires_[point], step);
        }
      }
      last_result_[step] = now;
      ++received_;
    }
  }
  if (received_ == expected_ && !streaming_) done_.notify(clock_.cycles(last_retire_[0] - now));
}

// --- IssueStage

IssueStage::IssueStage(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                       ClockDomain& clock, sc_core::sc_vector<ElementUnit>& units,
                       AccumulationFabric& results)
    : sc_module(name),
      point_memory("point_memory"),
      fabric("fabric"),
      config_(config),
      clock_(clock),
      units_(units),
      results_(results) {
  SC_HAS_PROCESS(IssueStage);
  SC_THREAD(issue_thread);
}

void IssueStage::start(const ElementEnds& ends, std::size_t steps, bool streaming) {
  ends_ = &ends;
  steps_ = steps;
  streaming_ = streaming;
  start_.notify(sc_core::SC_ZERO_TIME);
}

void IssueStage::issue_thread() {
  const std::int64_t D = config_.pipeline_depth_cycles;
  while (true) {
    sc_core::wait(start_);
    stalls_.assign(steps_, StallCycles{});
    first_issue_.assign(steps_, -1);
    last_issue_.assign(steps_, 0);
    const ElementEnds& ends = *ends_;
    const std::size_t K = ends.size(), total = K * steps_;
    std::size_t next = 0;
    while (next < total) {
      const std::int64_t cycle = clock_.cycle();
      point_memory->begin_cycle();
      issue::Block stall = issue::Block::none;
      std::size_t unit = 0, taken = 0;
      std::size_t step = next / K;
      while (next < total) {
        while (unit < units_.size() && !units_[unit].ready(cycle))
          ++unit;
        if (unit == units_.size()) break;  // every unit busy: not a stall
        step = next / K;
        const auto [s, e] = ends[next % K];
        // The element reads its points and the fabric reserves its adders and ports, or the
        // first of them to refuse names the stall.
        if (streaming_ && !point_memory->updated(s, e, step, cycle)) {
          stall = issue::Block::operand_wait;
        } else if (!point_memory->read_pair(s, e)) {
          stall = issue::Block::memory_port;
        } else {
          stall = fabric->reserve(s, e, cycle + D);
        }
        if (stall != issue::Block::none) break;
        units_[unit].accept(next, cycle);
        ++taken;
        ++next;
        if (first_issue_[step] < 0) first_issue_[step] = cycle;
        last_issue_[step] = cycle;
      }
      // A stall counts for the step of the element that waits.
      StallCycles& stalls = stalls_[step];
      if (stall == issue::Block::memory_port) ++stalls.memory_port;
      if (stall == issue::Block::raw_hazard) ++stalls.raw_hazard;
      if (stall == issue::Block::bank_conflict) ++stalls.bank_conflict;
      if (stall == issue::Block::operand_wait) ++stalls.operand_wait;
      if (stall == issue::Block::backpressure) ++stalls.backpressure;
      if (taken > 0) results_.expect_results(D);
      if (trace_) {
        trace_->set(issued, clock_.from_now(cycle), taken);
        trace_->set(stall_cause, clock_.from_now(cycle), static_cast<std::uint64_t>(stall));
      }
      if (next == total) {
        if (trace_) {
          trace_->set(issued, clock_.from_now(cycle + 1), 0);
          trace_->set(stall_cause, clock_.from_now(cycle + 1), 0);
        }
        break;
      }
      std::int64_t wake = cycle + 1;
      if (stall == issue::Block::none) {
        // Every unit busy: sleep until the first one is free again.
        std::int64_t soonest = std::numeric_limits<std::int64_t>::max();
        for (const ElementUnit& u : units_)
          soonest = std::min(soonest, u.free_at());
        wake = std::max(cycle + 1, soonest);
      }
      if (trace_ && wake > cycle + 1) trace_->set(issued, clock_.from_now(cycle + 1), 0);
      sc_core::wait(clock_.cycles(wake - cycle));
    }
    done_.notify(sc_core::SC_ZERO_TIME);
  }
}

// --- SpatialFabric

SpatialFabric::SpatialFabric(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                             ClockDomain& clock)
    : sc_module(name), config_(config), clock_(clock) {}

void SpatialFabric::load(const ElementEnds& ends, std::size_t points) {
  elements_ = ends.size();
  std::vector<std::uint32_t> degree(points, 0);
  for (const auto& [s, e] : ends)
    ++degree[s], ++degree[e];
  deepest_network_levels_ = 0;
  for (std::uint32_t d : degree)
    deepest_network_levels_ =
        std::max(deepest_network_levels_, adder_tree_depth(d, config_.adder_tree));
}

std::pair<std::uint64_t, std::uint64_t> SpatialFabric::run() {
  if (elements_ == 0) return {0, 0};
  // Every circuit takes its element in cycle 0 and delivers it D cycles later; each point's
  // network then adds level by level, A cycles a level; the deepest finishes last.
  const std::uint64_t circuits = config_.pipeline_depth_cycles;
  const std::uint64_t networks =
      std::uint64_t{deepest_network_levels_} * config_.adder_latency_cycles;
  sc_core::wait(clock_.cycles(static_cast<std::int64_t>(circuits)));
  if (networks > 0) sc_core::wait(clock_.cycles(static_cast<std::int64_t>(networks)));
  return {circuits, networks};
}

// --- NodeUpdateUnit

NodeUpdateUnit::NodeUpdateUnit(const sc_core::sc_module_name& name, const AcceleratorConfig& config,
                               ClockDomain& clock)
    : sc_module(name),
      lanes_(config.node_update_lanes),
      latency_(config.node_update_latency_cycles),
      clock_(clock) {
  SC_HAS_PROCESS(NodeUpdateUnit);
  SC_METHOD(lanes_method);
  sensitive << wake_;
  dont_initialize();
}

std::uint64_t NodeUpdateUnit::cycles_for(std::size_t points) const {
  if (points == 0) return 0;
  // The last group of Q points enters in cycle ceil(N / Q) - 1 and leaves `latency` later.
  const std::uint64_t last_enters = (points + lanes_ - 1) / lanes_ - 1;
  return last_enters + latency_;
}

std::uint64_t NodeUpdateUnit::run(std::size_t points) {
  const std::uint64_t cycles = cycles_for(points);
  if (trace_ && cycles > 0)
    trace_->pulse(busy, sc_core::sc_time_stamp(),
                  sc_core::sc_time_stamp() + clock_.cycles(static_cast<std::int64_t>(cycles)));
  if (cycles > 0) sc_core::wait(clock_.cycles(static_cast<std::int64_t>(cycles)));
  return cycles;
}

void NodeUpdateUnit::begin_streaming(std::size_t steps, const std::vector<std::uint32_t>& degree,
                                     PointMemory& memory) {
  degree_ = &degree;
  memory_ = &memory;
  steps_ = steps;
  step_ = entered_ = 0;
  cycle_ = -1;
  used_ = 0;
  previous_step_last_entry_ = -1;
  step_end_.assign(steps, 0);
  waiting_.clear();
  // Points without elements have nothing to wait for in the first step.
  for (std::size_t p = 0; p < degree.size(); ++p)
    if (degree[p] == 0) sum_ready(static_cast<std::uint32_t>(p), 0, 0);
}

void NodeUpdateUnit::wake_at(std::int64_t cycle) {
  // An sc_event keeps the earliest of its pending notifications.
  wake_.notify(clock_.cycles(std::max<std::int64_t>(0, cycle - clock_.cycle())));
}

void NodeUpdateUnit::sum_ready(std::uint32_t point, std::int64_t ready_cycle, std::size_t step) {
  waiting_[step].emplace(ready_cycle, point);
  if (step == step_) wake_at(ready_cycle);
}

void NodeUpdateUnit::lanes_method() {
  if (step_ >= steps_) return;
  const std::int64_t now = clock_.cycle();
  if (now != cycle_) cycle_ = now, used_ = 0;
  // A step's first point enters after the previous step's last.
  if (now <= previous_step_last_entry_) return wake_at(previous_step_last_entry_ + 1);
  const std::size_t points = degree_->size();
  auto& queue = waiting_[step_];
  while (used_ < lanes_ && !queue.empty() && queue.top().first <= now) {
    const std::uint32_t p = queue.top().second;
    queue.pop();
    ++used_;
    const std::int64_t written = now + latency_;
    memory_->write_point(p, written);
    if (trace_) trace_->pulse(busy, clock_.from_now(now), clock_.from_now(written));
    // A point without elements is ready for its next step when this update is written.
    if ((*degree_)[p] == 0 && step_ + 1 < steps_) waiting_[step_ + 1].emplace(written, p);
    if (++entered_ < points) continue;
    // The step's last point entered: it ends when that one is written.
    step_end_[step_] = written;
    previous_step_last_entry_ = now;
    waiting_.erase(step_);
    entered_ = 0;
    if (++step_ == steps_) {
      done_.notify(clock_.cycles(latency_));
      return;
    }
    return wake_at(now + 1);
  }
  if (!queue.empty()) wake_at(std::max(now + 1, queue.top().first));
}

// --- ComputeEngine

ComputeEngine::ComputeEngine(const sc_core::sc_module_name& name, const AcceleratorConfig& config)
    : sc_module(name),
      clock("clock", config.clock_hz),
      point_memory("point_memory", config.effective_node_read_ports()),
      units("unit", config.fabric == Fabric::banked ? config.element_units : 0,
            [&](const char* n, std::size_t) {
              return new ElementUnit(n, config.pipeline_depth_cycles, config.initiation_interval);
            }),
      fabric("fabric", config, clock, units),
      issue("issue", config, clock, units, fabric),
      spatial("spatial", config, clock),
      node_update_unit("node_update", config, clock),
      config_(config) {
  issue.point_memory.bind(point_memory.read);
  issue.fabric.bind(fabric.scoreboard);
}

void ComputeEngine::load(ElementEnds ends, std::size_t points) {
  ends_ = std::move(ends);
  points_ = points;
  degree_.assign(points, 0);
  for (const auto& [s, e] : ends_)
    ++degree_[s], ++degree_[e];
  if (config_.fabric == Fabric::spatial) spatial.load(ends_, points_);
}

StepTiming ComputeEngine::force_pass() {
  StepTiming t;
  clock.set_origin();
  const std::size_t K = ends_.size();
  if (config_.fabric == Fabric::spatial) {
    const auto [circuits, networks] = spatial.run();
    t.elements_cycles = circuits;
    t.accumulate_cycles = networks;
    if (K > 0) {
      t.issue_span_cycles = config_.initiation_interval;
      t.unit_utilization = 1.0;
    }
    return t;
  }
  fabric.begin_pass(ends_, points_);
  issue.start(ends_);
  sc_core::wait(fabric.done());
  if (K == 0) return t;
  t.elements_cycles = static_cast<std::uint64_t>(fabric.last_result_cycle());
  t.accumulate_cycles =
      static_cast<std::uint64_t>(fabric.last_retire_cycle() - fabric.last_result_cycle());
  t.issue_span_cycles =
      static_cast<std::uint64_t>(issue.last_issue_cycle()) + config_.initiation_interval;
  t.stalls = issue.stalls();
  t.unit_utilization =
      static_cast<double>(K) * static_cast<double>(config_.initiation_interval) /
      (static_cast<double>(config_.element_units) * static_cast<double>(t.issue_span_cycles));
  return t;
}

std::vector<StepTiming> ComputeEngine::run_streaming(std::size_t steps) {
  std::vector<StepTiming> timings;
  if (steps == 0) return timings;
  clock.set_origin();
  point_memory.reset(points_);
  fabric.begin_pass(ends_, points_, steps, &node_update_unit);
  node_update_unit.begin_streaming(steps, degree_, point_memory);
  issue.start(ends_, steps, true);
  sc_core::wait(node_update_unit.done());
  const std::size_t K = ends_.size();
  for (std::size_t j = 0; j < steps; ++j) {
    StreamingStepEvents events;
    events.start = j == 0 ? 0 : node_update_unit.step_end(j - 1);
    events.end = node_update_unit.step_end(j);
    if (K > 0) {
      events.first_issue = issue.first_issue_cycle(j);
      events.last_issue = issue.last_issue_cycle(j);
      events.last_exit = fabric.last_result_cycle(j);
      events.last_retire = fabric.last_retire_cycle(j);
      events.stalls = issue.stalls(j);
    }
    timings.push_back(streaming_step_timing(events, K, config_));
  }
  return timings;
}

void ComputeEngine::trace(tlmlib::TraceSchedule& schedule) {
  // Widths: P units issue at most 4096 a cycle, a pipeline holds at most D <= 1024 elements.
  for (ElementUnit& u : units) {
    u.trace(schedule, clock);
    schedule.trace(u.busy, u.busy.name(), 1);
    schedule.trace(u.in_flight, u.in_flight.name(), 11);
  }
  for (AccumulatorBank& b : fabric.banks) {
    b.trace(schedule, clock);
    schedule.trace(b.busy, b.busy.name(), 1);
  }
  if (config_.fabric == Fabric::banked) {
    // At most every result of a pass: 2^23 elements.
    fabric.fifo.trace(schedule, clock);
    schedule.trace(fabric.fifo.fill, fabric.fifo.fill.name(), 24);
  }
  issue.trace(schedule);
  schedule.trace(issue.issued, issue.issued.name(), 13);
  schedule.trace(issue.stall_cause, issue.stall_cause.name(), 3);
  node_update_unit.trace(schedule);
  schedule.trace(node_update_unit.busy, node_update_unit.busy.name(), 1);
}

std::uint64_t ComputeEngine::node_update() {
  clock.set_origin();
  return node_update_unit.run(points_);
}

}  // namespace rheosim::hw::structural
