#pragma once

// The fixed-point operators' latencies as time budgets (default_operator_library.json, compiled
// in; accelerator.operator_library names a file that overrides it): the schedule
// (circuit_schedule.hpp) turns them into cycles for accelerator.clock_hz.

#include <cstdint>
#include <string>

namespace rheosim::hw {

struct OperatorLibrary {
  double cycle_overhead_ns = 1.0;  // clock-to-out, setup and routing of a pipeline stage
  double carry_ns_per_bit = 0.08333333;
  std::uint32_t dsp_register_cycles = 3;
  double dsp_max_clock_hz = 600e6;
  double tree_level_ns = 4.0;
  double iteration_ns = 4.0;
  std::string source = "built-in operator library";  // for messages

  // The compiled-in default_operator_library.json.
  static const OperatorLibrary& builtin();
  // A file in the same layout; missing entries keep the built-in values. Throws
  // std::invalid_argument naming the file and the key.
  static OperatorLibrary from_file(const std::string& path);

  // The cycles of each kind of operator at `clock_hz`. Throws std::invalid_argument naming
  // accelerator.clock_hz where the library has no stage that fits (a budget of 0 or less, or
  // beyond the DSP blocks' clock).
  struct AtClock {
    int carry_bits_per_cycle = 48;
    int tree_levels_per_cycle = 1;
    int iterations_per_cycle = 1;
    std::uint32_t dsp_register_cycles = 3;
  };
  AtClock at_clock(double clock_hz) const;
  std::uint32_t adder_cycles(int bits, double clock_hz) const;
  std::uint32_t multiplier_cycles(int a_bits, int b_bits, std::uint64_t tiles,
                                  double clock_hz) const;
  std::uint32_t digit_recurrence_cycles(int iterations, int result_bits, double clock_hz) const;
};

}  // namespace rheosim::hw
