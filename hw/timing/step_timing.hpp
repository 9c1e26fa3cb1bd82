#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "hw/accelerator_config.hpp"

namespace rheosim::hw {

// Stalls by cause (docs/microarchitecture.md, "What is counted where"). The issue stage's
// causes are cycles in which a unit was free and elements were waiting but the next one in
// order could not issue, named by the first failing rule; they add up to total(). The elastic
// design's refusals downstream are counted where they happen, in their own units.
struct StallCycles {
  std::uint64_t memory_port = 0;    // not enough point-memory read ports this cycle
  std::uint64_t raw_hazard = 0;     // scoreboard: a point still has an update in an adder
  std::uint64_t bank_conflict = 0;  // scoreboard: a bank's port is taken in the update cycle
  std::uint64_t operand_wait = 0;   // a point's previous node update (streaming overlap) or the
                                    // element's chunk (a streamed table) is not there yet
  std::uint64_t backpressure = 0;   // scoreboard: no free unit's result FIFO has an entry
  std::uint64_t unit_stalled = 0;   // elastic: every free unit is frozen
  // Elastic, downstream of the issue stage:
  std::uint64_t fifo_full = 0;  // unit-cycles a unit froze because its result FIFO was full
  std::uint64_t bank_raw = 0;   // updates a bank refused: the point's previous one in its adder
  std::uint64_t bank_port = 0;  // updates a bank refused: its port taken this cycle
  std::uint64_t total() const {
    return memory_port + raw_hazard + bank_conflict + operand_wait + backpressure + unit_stalled;
  }
  StallCycles& operator+=(const StallCycles& o) {
    memory_port += o.memory_port;
    raw_hazard += o.raw_hazard;
    bank_conflict += o.bank_conflict;
    operand_wait += o.operand_wait;
    backpressure += o.backpressure;
    unit_stalled += o.unit_stalled;
    fifo_full += o.fifo_full;
    bank_raw += o.bank_raw;
    bank_port += o.bank_port;
    return *this;
  }
  StallCycles& operator-=(const StallCycles& o) {
    memory_port -= o.memory_port;
    raw_hazard -= o.raw_hazard;
    bank_conflict -= o.bank_conflict;
    operand_wait -= o.operand_wait;
    backpressure -= o.backpressure;
    unit_stalled -= o.unit_stalled;
    fifo_full -= o.fifo_full;
    bank_raw -= o.bank_raw;
    bank_port -= o.bank_port;
    return *this;
  }
  StallCycles& operator*=(std::uint64_t n) {
    memory_port *= n;
    raw_hazard *= n;
    bank_conflict *= n;
    operand_wait *= n;
    backpressure *= n;
    unit_stalled *= n;
    fifo_full *= n;
    bank_raw *= n;
    bank_port *= n;
    return *this;
  }
};

// The cycles of one time step on the critical path, phase by phase (they do not overlap:
// node update waits for the last accumulation).
struct StepTiming {
  std::uint64_t elements_cycles = 0;     // first issue to the last element leaving its pipeline
  std::uint64_t accumulate_cycles = 0;   // then until the last accumulation is written
  std::uint64_t node_update_cycles = 0;  // then integrating every point
  std::uint64_t issue_span_cycles = 0;   // cycles the units are occupied: last issue + II
  StallCycles stalls;
  double unit_utilization = 0.0;  // K II / (P issue_span): issue slots used while issuing

  std::uint64_t force_pass_cycles() const { return elements_cycles + accumulate_cycles; }
  std::uint64_t step_cycles() const { return force_pass_cycles() + node_update_cycles; }
};

// What the issue stream did in each cycle, for traces: elements issued and the stall cause
// (0 none, 1 memory port, 2 RAW hazard, 3 bank conflict). Only cycles where either changes
// are kept.
struct IssueTraceEvent {
  std::uint64_t cycle;
  std::uint32_t issued;
  std::uint32_t stall;
};

// The banked fabric's issue-slot model, exact for this micro-architecture:
// - Elements issue in table order. In a cycle, each free unit takes the next element (a unit
//   is free II cycles after it took one), while the element's two point reads fit in the
//   point memory's read ports.
// - An element issued in cycle c leaves its pipeline at c + D and starts one read-modify-write
//   per end point then; each holds its point for A cycles and needs its bank's port in its
//   start cycle. Both ends in one bank: the end point's update starts one cycle later.
// - The scheduler issues an element only when all of that will be free (a scoreboard), so
//   hazards show as issue stalls, never as wrong sums.
StepTiming banked_step_timing(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ends,
                              std::size_t points, const AcceleratorConfig& config,
                              std::vector<IssueTraceEvent>* trace = nullptr);

// The spatial fabric: every element has its own circuit, so the elements take D cycles and
// the per-point adder networks (depth from the largest point degree) A cycles per level.
StepTiming spatial_step_timing(std::size_t elements, std::size_t points, std::uint32_t max_degree,
                               const AcceleratorConfig& config);

// ceil(N / Q) - 1 + node update latency: Q points enter the node-update unit per cycle.
std::uint64_t node_update_cycles(std::size_t points, const AcceleratorConfig& config);

// Adder levels of the spatial fabric's network for a point of `degree` elements.
std::uint32_t adder_tree_depth(std::uint32_t degree, AdderTree tree);

}  // namespace rheosim::hw
