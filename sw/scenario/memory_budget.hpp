#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace rheosim {

// What one lattice point and one element cost in memory while a command runs: the growth of
// the peak resident set between face-diagonal lattices (183 bytes per element for the golden
// model from 30^3 to 60^3, 492 for the co-simulation from 20^3 to 40^3, points included, with
// the force engine's tables; docs/scenarios.md), with about a third more as a margin.
struct MemoryCost {
  double bytes_per_node = 0.0;
  double bytes_per_element = 0.0;
  const char* consumer = "";  // "the golden model", named in the refusal
};

// `rheosim golden` (the model, its outputs and VTK frames).
inline constexpr MemoryCost kGoldenMemoryCost{300.0, 250.0, "the golden model"};
// `rheosim run`: the golden model in lock step plus the accelerator's tables, its local
// memories and the modelled DRAM's pages.
inline constexpr MemoryCost kCosimMemoryCost{1000.0, 650.0, "the co-simulation"};

// The memory a command may plan to use: the limit given on the command line (--max-memory-mb)
// or else what the machine has available now (MemAvailable, lowered by a cgroup limit).
struct MemoryBudget {
  std::uint64_t limit_bytes = 0;
  bool from_option = false;
  MemoryCost cost = kGoldenMemoryCost;
};

// Process-wide, since one process runs one command: set by the command before it reads its
// scenario, read by the lattice reader before it allocates anything.
void set_memory_budget(const MemoryBudget& budget);
const MemoryBudget& memory_budget();

// MemAvailable from /proc/meminfo, or a cgroup's memory.max minus its usage when lower; 0 when
// neither can be read (then no check is made).
std::uint64_t available_memory_bytes();

// The default budget for `cost`: `limit_mb` if given, else available_memory_bytes().
MemoryBudget make_memory_budget(const MemoryCost& cost, std::optional<double> limit_mb);

// Throws ConfigError at `where` when `nodes` points and `elements` elements would need more
// than the budget, giving the estimate, the budget and how to raise it.
void check_memory(double nodes, double elements, const std::string& where);

}  // namespace rheosim
