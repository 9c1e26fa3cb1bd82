#include "hw/timing/streaming_timing.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "sw/driver/issue_rules.hpp"

namespace rheosim::hw {

namespace {

constexpr std::int64_t kLongAgo = std::numeric_limits<std::int64_t>::min() / 4;

}  // namespace

// The whole machine's state between steps, and one step of the RUN.
struct StreamingTiming::Machine {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends;
  std::size_t points;
  AcceleratorConfig config;
  std::vector<std::uint32_t> degree;

  issue::UnitPool units;
  issue::ReadPorts ports;
  issue::HazardScoreboard hazards;
  issue::OperandScoreboard operands;  // each point's latest node update written
  std::int64_t cycle = 0;             // the issue stream's current cycle (may be part used)
  std::int64_t nu_last_entry = -1;    // the node-update unit's last entry cycle
  std::int64_t step_end = 0;          // the last step's last node update written
  // Bank claims are only compared for equality with future update cycles, never earlier than
  // cycle + D: the state snapshot needs the claims themselves, so they are kept here too.
  std::vector<std::int64_t> bank_last, bank_previous;

  Machine(std::vector<std::pair<std::uint32_t, std::uint32_t>> e, std::size_t n,
          const AcceleratorConfig& c)
      : ends(std::move(e)),
        points(n),
        config(c),
        degree(n, 0),
        units(c.element_units, c.initiation_interval),
        ports(c.effective_node_read_ports()),
        hazards(n, c.adder_latency_cycles, c.banks),
        operands(n),
        bank_last(std::max<std::uint32_t>(1, c.banks), kLongAgo),
        bank_previous(std::max<std::uint32_t>(1, c.banks), kLongAgo) {
    for (const auto& [s, t] : ends)
      ++degree[s], ++degree[t];
  }

  void note_claim(std::uint32_t bank, std::int64_t at) {
    bank_previous[bank] = bank_last[bank];
    bank_last[bank] = at;
  }

  // Everything the future depends on, relative to the current cycle; times that can no longer
  // matter are clamped (a unit, point or operand free in the past is free now; a bank claim
  // before the earliest future update cycle can never collide).
  std::vector<std::int64_t> snapshot() const {
    std::vector<std::int64_t> s;
    const std::int64_t now = cycle, D = config.pipeline_depth_cycles;
    auto rel = [&](std::int64_t t) { return std::max<std::int64_t>(t - now, 0); };
    s.push_back(ports.used());
    s.push_back(nu_last_entry - now);
    s.push_back(step_end - now);
    for (std::int64_t f : unit_free_times)
      s.push_back(rel(f));
    for (std::size_t p = 0; p < points; ++p) {
      const auto point = static_cast<std::uint32_t>(p);
      s.push_back(rel(hazards.free_at(point)));
      // A point without elements is ready when its previous update was written: that time
      // itself sets its next node update, past or not.
      s.push_back(degree[p] > 0 ? rel(operands.updated_at(point))
                                : operands.updated_at(point) - now);
    }
    for (std::size_t b = 0; b < bank_last.size(); ++b) {
      s.push_back(bank_last[b] >= now + D ? bank_last[b] - now : -1);
      s.push_back(bank_previous[b] >= now + D ? bank_previous[b] - now : -1);
    }
    return s;
  }
  std::vector<std::int64_t> unit_free_times;  // mirrors `units`, for the snapshot

  StepTiming run_step() {
    StepTiming t;
    StallCycles stalls;
    const std::int64_t D = config.pipeline_depth_cycles;
    const std::int64_t ref = step_end;  // the previous step's end: this step's start
    const std::size_t K = ends.size();
    std::vector<std::int64_t> ready(points, kLongAgo);  // each point's last sum retired
    std::int64_t first_issue = -1, last_issue = 0;
    std::size_t next = 0;
    while (next < K) {
      std::uint32_t free_units = units.free_units(cycle);
      issue::Block stall = issue::Block::none;
      while (next < K && free_units > 0) {
        const auto [s, e] = ends[next];
        const std::int64_t u = cycle + D;
        if (operands.blocked(s, e, cycle)) {
          stall = issue::Block::operand_wait;
        } else if (!ports.fits(2)) {
          stall = issue::Block::memory_port;
        } else {
          stall = hazards.check(s, e, u);
        }
        if (stall != issue::Block::none) break;
        const issue::UpdateCycles uc = issue::update_cycles(s, e, config.banks, u);
        hazards.claim(s, e, u);
        note_claim(issue::bank_of(s, config.banks), uc.start_point);
        note_claim(issue::bank_of(e, config.banks), uc.end_point);
        ready[s] = std::max(ready[s], hazards.free_at(s));
        ready[e] = std::max(ready[e], hazards.free_at(e));
        ports.take(2);
        const std::uint32_t unit = units.take(cycle);
        unit_free_times[unit] = cycle + config.initiation_interval;
        --free_units;
        ++next;
        if (first_issue < 0) first_issue = cycle;
        last_issue = cycle;
      }
      if (next == K) break;  // the next step's first element may still go in this cycle
      if (stall == issue::Block::memory_port) ++stalls.memory_port;
      if (stall == issue::Block::raw_hazard) ++stalls.raw_hazard;
      if (stall == issue::Block::bank_conflict) ++stalls.bank_conflict;
      if (stall == issue::Block::operand_wait) ++stalls.operand_wait;
      cycle = stall == issue::Block::none && free_units == 0
                  ? std::max(cycle + 1, units.next_free())
                  : cycle + 1;
      ports.begin_cycle();
    }
    // The node update of this step: points in the order their sums completed.
    std::vector<std::uint32_t> order(points);
    for (std::size_t p = 0; p < points; ++p)
      if (degree[p] == 0) ready[p] = operands.updated_at(static_cast<std::uint32_t>(p));
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return ready[a] < ready[b]; });
    const std::int64_t lanes = config.node_update_lanes;
    const std::int64_t latency = config.node_update_latency_cycles;
    std::int64_t entry = nu_last_entry + 1, used = 0;
    std::int64_t last_retire = ref;
    for (std::uint32_t p : order) {
      if (degree[p] > 0) last_retire = std::max(last_retire, ready[p]);
      std::int64_t c = std::max(ready[p], entry);
      if (c == entry && used == lanes) c = entry + 1;
      if (c > entry) entry = c, used = 0;
      ++used;
      operands.set(p, c + latency);
    }
    if (points > 0) nu_last_entry = entry;
    const std::int64_t end = points > 0 ? entry + latency : ref;
    StreamingStepEvents events;
    events.start = ref;
    events.end = end;
    events.first_issue = first_issue;
    events.last_issue = last_issue;
    events.last_exit = K > 0 ? last_issue + D : ref;
    events.last_retire = last_retire;
    events.stalls = stalls;
    t = streaming_step_timing(events, K, config);
    step_end = end;
    return t;
  }
};

StepTiming streaming_step_timing(const StreamingStepEvents& ev, std::size_t elements,
                                 const AcceleratorConfig& config) {
  // Phases on the critical path of [start, end): a phase hidden under the previous step
  // counts 0.
  StepTiming t;
  const std::int64_t span = ev.end - ev.start;
  auto clamp = [&](std::int64_t v) { return std::clamp<std::int64_t>(v, 0, span); };
  const std::int64_t exit = elements > 0 ? ev.last_exit : ev.start;
  const std::int64_t retire = elements > 0 ? ev.last_retire : ev.start;
  t.elements_cycles = static_cast<std::uint64_t>(clamp(exit - ev.start));
  t.accumulate_cycles = static_cast<std::uint64_t>(clamp(retire - ev.start)) - t.elements_cycles;
  t.node_update_cycles = static_cast<std::uint64_t>(span) - t.elements_cycles - t.accumulate_cycles;
  t.stalls = ev.stalls;
  if (elements > 0 && ev.first_issue >= 0) {
    t.issue_span_cycles =
        static_cast<std::uint64_t>(ev.last_issue - ev.first_issue) + config.initiation_interval;
    t.unit_utilization =
        static_cast<double>(elements) * static_cast<double>(config.initiation_interval) /
        (static_cast<double>(config.element_units) * static_cast<double>(t.issue_span_cycles));
  }
  return t;
}

StreamingTiming::StreamingTiming(std::vector<std::pair<std::uint32_t, std::uint32_t>> ends,
                                 std::size_t points, const AcceleratorConfig& config)
    : machine_(std::make_unique<Machine>(std::move(ends), points, config)) {
  machine_->unit_free_times.assign(std::max<std::uint32_t>(1, config.element_units), 0);
}

StreamingTiming::StreamingTiming() = default;
StreamingTiming::~StreamingTiming() = default;
StreamingTiming::StreamingTiming(StreamingTiming&&) noexcept = default;
StreamingTiming& StreamingTiming::operator=(StreamingTiming&&) noexcept = default;

void StreamingTiming::simulate_next_step() {
  const std::vector<std::int64_t> before = machine_->snapshot();
  steps_.push_back(machine_->run_step());
  // The same relative state before two successive steps: every later step repeats the last.
  if (machine_->snapshot() == before) periodic_ = true;
}

const StepTiming& StreamingTiming::step(std::size_t j) {
  while (j >= steps_.size() && !periodic_)
    simulate_next_step();
  return steps_[std::min(j, steps_.size() - 1)];
}

std::uint64_t StreamingTiming::run_cycles(std::size_t steps) {
  std::uint64_t cycles = 0;
  for (std::size_t j = 0; j < steps; ++j)
    cycles += step(j).step_cycles();
  return cycles;
}

}  // namespace rheosim::hw
