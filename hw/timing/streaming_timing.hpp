#pragma once

// The analytic model of accelerator.overlap = streaming on the banked fabric. Within a RUN the
// steps overlap:
// - The issue stream is continuous: the next step's elements follow the last one of this step
//   in the same in-order stream, under the same rules (issue_rules.hpp), plus one: an element
//   reads its points only once their node update of the previous step has been written
//   (stall cause operand_wait, checked first).
// - A point's node update may start when its last sum of the step has retired (a point with
//   no elements: when its previous update was written, or at the start of the RUN). The
//   node-update unit takes up to Q ready points a cycle, the longest-waiting first (ties by
//   point index), one step after the other (a step's first point enters in a cycle after the
//   previous step's last); each is written `latency` cycles after it entered.
// - A step ends when its last node update is written. Its cycles are split into phases on the
//   critical path: elements until its last element left its pipeline, accumulate until its last
//   sum retired, node update the rest (a phase hidden under the previous step counts 0).
// Timing depends only on the table and the configuration, and every RUN starts idle, so the
// per-step timings are the same in every RUN: they are simulated step by step once and, as
// soon as the machine's state relative to the step repeats, known for every later step.

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "hw/accelerator_config.hpp"
#include "hw/timing/step_timing.hpp"

namespace rheosim::hw {

// One streaming step's figures from what happened in it, both models alike: the step runs
// from `start` (the previous step's end) to `end` (its last node update written).
struct StreamingStepEvents {
  std::int64_t start = 0, end = 0;
  std::int64_t first_issue = -1, last_issue = 0;  // first_issue < 0: no elements
  std::int64_t last_exit = 0, last_retire = 0;    // last element out of its pipeline, last sum
  StallCycles stalls;
};
StepTiming streaming_step_timing(const StreamingStepEvents& events, std::size_t elements,
                                 const AcceleratorConfig& config);

class StreamingTiming {
 public:
  StreamingTiming();
  StreamingTiming(std::vector<std::pair<std::uint32_t, std::uint32_t>> ends, std::size_t points,
                  const AcceleratorConfig& config);
  ~StreamingTiming();
  StreamingTiming(StreamingTiming&&) noexcept;
  StreamingTiming& operator=(StreamingTiming&&) noexcept;

  // Step j (from 0) of any RUN. Simulates further steps as needed.
  const StepTiming& step(std::size_t j);
  // Cycles of a RUN of `steps` steps.
  std::uint64_t run_cycles(std::size_t steps);
  // Steps simulated so far, and whether the last of them repeats forever.
  std::size_t simulated_steps() const { return steps_.size(); }
  bool periodic() const { return periodic_; }

 private:
  struct Machine;
  void simulate_next_step();
  std::unique_ptr<Machine> machine_;
  std::vector<StepTiming> steps_;
  bool periodic_ = false;
};

}  // namespace rheosim::hw
