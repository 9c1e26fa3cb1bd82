#include "sw/scenario/memory_budget.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "sw/scenario/config_object.hpp"

namespace rheosim {

namespace {

MemoryBudget& budget_storage() {
  static MemoryBudget budget = make_memory_budget(kGoldenMemoryCost, std::nullopt);
  return budget;
}

std::optional<std::uint64_t> read_number_file(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text == "max") return std::nullopt;
  try {
    return std::stoull(text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string mib(double bytes) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.0f MiB", bytes / 1048576.0);
  return buf;
}

}  // namespace

void set_memory_budget(const MemoryBudget& budget) {
  budget_storage() = budget;
}

const MemoryBudget& memory_budget() {
  return budget_storage();
}

std::uint64_t available_memory_bytes() {
  std::uint64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);) {
    std::istringstream fields(line);
    std::string name;
    std::uint64_t kib = 0;
    if (fields >> name >> kib && name == "MemAvailable:") available = kib * 1024;
  }
  // A container's limit (cgroup v2) may be far below the machine's memory.
  const auto max = read_number_file("/sys/fs/cgroup/memory.max");
  const auto used = read_number_file("/sys/fs/cgroup/memory.current");
  if (max && used && *max > *used && (available == 0 || *max - *used < available))
    available = *max - *used;
  return available;
}

MemoryBudget make_memory_budget(const MemoryCost& cost, std::optional<double> limit_mb) {
  MemoryBudget b;
  b.cost = cost;
  b.from_option = limit_mb.has_value();
  b.limit_bytes =
      limit_mb ? static_cast<std::uint64_t>(*limit_mb * 1048576.0) : available_memory_bytes();
  return b;
}

void check_memory(double nodes, double elements, const std::string& where) {
  const MemoryBudget& b = memory_budget();
  if (b.limit_bytes == 0 && !b.from_option) return;  // nothing known about the machine
  const double need = nodes * b.cost.bytes_per_node + elements * b.cost.bytes_per_element;
  if (need <= static_cast<double>(b.limit_bytes)) return;
  char counts[96];
  std::snprintf(counts, sizeof counts, "%.0f points and %.0f elements", nodes, elements);
  throw ConfigError(
      where + ": " + counts + " need about " + mib(need) + " for " + b.cost.consumer +
      ", more than " +
      (b.from_option
           ? "the limit of " + mib(static_cast<double>(b.limit_bytes)) + " given by --max-memory-mb"
           : mib(static_cast<double>(b.limit_bytes)) + " available on this machine") +
      "; use a smaller lattice, or raise the limit with --max-memory-mb");
}

}  // namespace rheosim
