#pragma once

// The accelerator's issue rules for the banked fabric, written once: the analytic timing
// model (hw/timing), the host's list scheduler (element_schedule) and the structural model's
// issue stage and fabric (hw/structural) all decide with these pieces, so they cannot drift
// apart. Plain C++: the rules are part of the device's contract (the host reads P, II, A and
// the bank count from the capability registers), not of its implementation.
//
// The rules (cycles are those of the accelerator clock):
// - Units: P units; a unit that takes an element in cycle c is free again in c + II.
// - Read ports: an element reads its two points in its issue cycle; at most R reads a cycle.
// - RAW: an element's accumulator update of a point starts in its update cycle t and holds the
//   point until t + A; an update of a point may start only when every earlier one has left
//   the adder (sums are built in issue order, so an update never overtakes another).
// - Bank port: point i lives in bank i mod B, and each bank has one port, taken in the start
//   cycle of each update. When both ends of an element are in one bank, the end point's update
//   starts one cycle after the start point's.
// An element issued in cycle c starts its updates in cycle c + D (the start point) and c + D or
// c + D + 1 (the end point). Callers that only compare elements against each other may use
// the issue cycle as the update cycle: the constant D cancels out of every rule.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace rheosim::issue {

// Why the next element in order could not issue; the first failing rule names the cause.
enum class Block : std::uint8_t {
  none = 0,
  memory_port = 1,
  raw_hazard = 2,
  bank_conflict = 3,
  operand_wait = 4,  // streaming overlap: a point's node update of the previous step not done
  backpressure = 5,  // structural model: the result FIFO would be full when the result leaves
};

inline const char* to_string(Block block) {
  switch (block) {
    case Block::memory_port:
      return "memory_port";
    case Block::raw_hazard:
      return "raw_hazard";
    case Block::bank_conflict:
      return "bank_conflict";
    case Block::operand_wait:
      return "operand_wait";
    case Block::backpressure:
      return "backpressure";
    default:
      return "none";
  }
}

// The two update cycles of an element whose start-point update starts in cycle `t`.
struct UpdateCycles {
  std::int64_t start_point;
  std::int64_t end_point;
};

inline std::uint32_t bank_of(std::uint32_t point, std::uint32_t banks) {
  return point % banks;
}

inline UpdateCycles update_cycles(std::uint32_t start, std::uint32_t end, std::uint32_t banks,
                                  std::int64_t t) {
  return {t, bank_of(start, banks) == bank_of(end, banks) ? t + 1 : t};
}

// The units: each is free again II cycles after it took an element.
class UnitPool {
 public:
  UnitPool(std::uint32_t units, std::uint32_t initiation_interval)
      : free_at_(std::max<std::uint32_t>(1, units), 0),
        ii_(std::max<std::uint32_t>(1, initiation_interval)) {}

  std::uint32_t free_units(std::int64_t cycle) const {
    std::uint32_t n = 0;
    for (std::int64_t f : free_at_)
      n += f <= cycle;
    return n;
  }
  // Gives a free unit the element; returns the unit's index. Call only with a free unit.
  std::uint32_t take(std::int64_t cycle) {
    for (std::size_t u = 0; u < free_at_.size(); ++u)
      if (free_at_[u] <= cycle) {
        free_at_[u] = cycle + ii_;
        return static_cast<std::uint32_t>(u);
      }
    return static_cast<std::uint32_t>(free_at_.size());  // none free: the caller's bug
  }
  // The first cycle in which some unit is free.
  std::int64_t next_free() const { return *std::min_element(free_at_.begin(), free_at_.end()); }
  std::uint32_t size() const { return static_cast<std::uint32_t>(free_at_.size()); }

 private:
  std::vector<std::int64_t> free_at_;
  std::int64_t ii_;
};

// The point memory's read ports, per issue cycle. 0 ports: never limiting.
class ReadPorts {
 public:
  explicit ReadPorts(std::uint32_t ports) : ports_(ports) {}
  void begin_cycle() { used_ = 0; }
  bool fits(std::uint32_t reads) const { return ports_ == 0 || used_ + reads <= ports_; }
  void take(std::uint32_t reads) { used_ += reads; }
  std::uint32_t used() const { return used_; }

 private:
  std::uint32_t ports_;
  std::uint32_t used_ = 0;
};

// RAW: the first cycle each point may start a new update.
class PointScoreboard {
 public:
  PointScoreboard(std::size_t points, std::uint32_t adder_latency_cycles)
      : free_at_(points, kNever), adder_(adder_latency_cycles) {}

  bool blocked(std::uint32_t start, std::uint32_t end, UpdateCycles t) const {
    return free_at_[start] > t.start_point || free_at_[end] > t.end_point;
  }
  // Returns the cycle the later of the two updates leaves the adder.
  std::int64_t claim(std::uint32_t start, std::uint32_t end, UpdateCycles t) {
    free_at_[start] = t.start_point + adder_;
    free_at_[end] = t.end_point + adder_;
    return std::max(free_at_[start], free_at_[end]);
  }
  std::int64_t free_at(std::uint32_t point) const { return free_at_[point]; }

 private:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;
  std::vector<std::int64_t> free_at_;
  std::int64_t adder_;
};

// Streaming overlap: an element reads its points in its issue cycle, so with the next step's
// elements issuing while the node-update unit still works, each point's latest node update
// must have been written by then. Checked first: without its operands an element cannot read.
class OperandScoreboard {
 public:
  explicit OperandScoreboard(std::size_t points) : updated_at_(points, 0) {}
  bool blocked(std::uint32_t start, std::uint32_t end, std::int64_t cycle) const {
    return updated_at_[start] > cycle || updated_at_[end] > cycle;
  }
  void set(std::uint32_t point, std::int64_t cycle) { updated_at_[point] = cycle; }
  std::int64_t updated_at(std::uint32_t point) const { return updated_at_[point]; }

 private:
  std::vector<std::int64_t> updated_at_;
};

// One bank's port. Update cycles of successive elements never decrease, so a new claim can only
// collide with one of the last two (an element's start-point claim, then its end-point claim a
// cycle later when both are in this bank); older ones are in the past.
class BankPort {
 public:
  bool free(std::int64_t cycle) const { return last_ != cycle && previous_ != cycle; }
  void claim(std::int64_t cycle) {
    previous_ = last_;
    last_ = cycle;
  }

 private:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;
  std::int64_t last_ = kNever, previous_ = kNever;
};

class BankPorts {
 public:
  explicit BankPorts(std::uint32_t banks) : ports_(std::max<std::uint32_t>(1, banks)) {}
  std::uint32_t banks() const { return static_cast<std::uint32_t>(ports_.size()); }
  bool blocked(std::uint32_t start, std::uint32_t end, UpdateCycles t) const {
    return !ports_[bank_of(start, banks())].free(t.start_point) ||
           !ports_[bank_of(end, banks())].free(t.end_point);
  }
  void claim(std::uint32_t start, std::uint32_t end, UpdateCycles t) {
    ports_[bank_of(start, banks())].claim(t.start_point);
    ports_[bank_of(end, banks())].claim(t.end_point);
  }

 private:
  std::vector<BankPort> ports_;
};

// RAW and bank rules together, for callers that keep no separate fabric (the analytic model,
// the host's scheduler). `t` is the start-point update cycle.
class HazardScoreboard {
 public:
  HazardScoreboard(std::size_t points, std::uint32_t adder_latency_cycles, std::uint32_t banks)
      : points_(points, adder_latency_cycles), banks_(banks) {}

  UpdateCycles updates(std::uint32_t start, std::uint32_t end, std::int64_t t) const {
    return update_cycles(start, end, banks_.banks(), t);
  }
  // First failing rule, RAW before bank.
  Block check(std::uint32_t start, std::uint32_t end, std::int64_t t) const {
    const UpdateCycles u = updates(start, end, t);
    if (points_.blocked(start, end, u)) return Block::raw_hazard;
    if (banks_.blocked(start, end, u)) return Block::bank_conflict;
    return Block::none;
  }
  // The cycle the point's latest claimed update leaves the adder.
  std::int64_t free_at(std::uint32_t point) const { return points_.free_at(point); }
  // Claims points and ports; returns the cycle the element's last update leaves the adder.
  std::int64_t claim(std::uint32_t start, std::uint32_t end, std::int64_t t) {
    const UpdateCycles u = updates(start, end, t);
    banks_.claim(start, end, u);
    return points_.claim(start, end, u);
  }

 private:
  PointScoreboard points_;
  BankPorts banks_;
};

}  // namespace rheosim::issue
