#include "hw/timing/operator_library.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace rheosim::hw {

extern const char* const kDefaultOperatorLibrary;  // default_operator_library.json, compiled in

namespace {

void merge(OperatorLibrary& lib, const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw std::invalid_argument(where + ": an operator library is a JSON object");
  auto number = [&](const nlohmann::json& v, const std::string& key, double lo, double hi) {
    if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
      throw std::invalid_argument(where + "." + key + ": expected a number in [" +
                                  nlohmann::json(lo).dump() + ", " + nlohmann::json(hi).dump() +
                                  "]");
    return v.get<double>();
  };
  auto section = [&](const char* name, auto&& field) {
    if (!j.contains(name)) return;
    const nlohmann::json& s = j[name];
    if (!s.is_object()) throw std::invalid_argument(where + "." + name + ": expected an object");
    for (auto it = s.begin(); it != s.end(); ++it)
      if (it.key() != "about") field(it.key(), it.value(), std::string(name) + "." + it.key());
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k == "about" || k == "adder" || k == "multiplier" || k == "digit_recurrence") continue;
    if (k == "cycle_overhead_ns")
      lib.cycle_overhead_ns = number(it.value(), k, 0, 1e3);
    else
      throw std::invalid_argument(where + "." + k +
                                  ": unknown key (cycle_overhead_ns, adder, multiplier, "
                                  "digit_recurrence)");
  }
  section("adder", [&](const std::string& key, const nlohmann::json& v, const std::string& path) {
    if (key != "carry_ns_per_bit")
      throw std::invalid_argument(where + "." + path + ": unknown key (carry_ns_per_bit)");
    lib.carry_ns_per_bit = number(v, path, 1e-6, 1e3);
  });
  section("multiplier",
          [&](const std::string& key, const nlohmann::json& v, const std::string& path) {
            if (key == "dsp_register_cycles") {
              const double c = number(v, path, 0, 16);
              if (c != std::floor(c))
                throw std::invalid_argument(where + "." + path + ": expected a whole number");
              lib.dsp_register_cycles = static_cast<std::uint32_t>(c);
            } else if (key == "dsp_max_clock_hz") {
              lib.dsp_max_clock_hz = number(v, path, 1e6, 1e10);
            } else if (key == "tree_level_ns") {
              lib.tree_level_ns = number(v, path, 1e-6, 1e3);
            } else {
              throw std::invalid_argument(
                  where + "." + path +
                  ": unknown key (dsp_register_cycles, dsp_max_clock_hz, tree_level_ns)");
            }
          });
  section("digit_recurrence",
          [&](const std::string& key, const nlohmann::json& v, const std::string& path) {
            if (key != "iteration_ns")
              throw std::invalid_argument(where + "." + path + ": unknown key (iteration_ns)");
            lib.iteration_ns = number(v, path, 1e-6, 1e3);
          });
}

std::uint32_t ceil_log2(std::uint64_t n) {
  std::uint32_t levels = 0;
  while ((std::uint64_t{1} << levels) < n)
    ++levels;
  return levels;
}

std::uint32_t ceil_div(std::uint64_t n, std::uint64_t d) {
  return static_cast<std::uint32_t>((n + d - 1) / d);
}

}  // namespace

const OperatorLibrary& OperatorLibrary::builtin() {
  static const OperatorLibrary lib = [] {
    OperatorLibrary l;
    merge(l, nlohmann::json::parse(kDefaultOperatorLibrary), "built-in operator library");
    return l;
  }();
  return lib;
}

OperatorLibrary OperatorLibrary::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read operator library '" + path + "'");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded())
    throw std::invalid_argument("operator library '" + path + "' is not valid JSON");
  OperatorLibrary lib = builtin();
  merge(lib, j, "operator library '" + path + "'");
  lib.source = "operator library '" + path + "'";
  return lib;
}

OperatorLibrary::AtClock OperatorLibrary::at_clock(double clock_hz) const {
  const double budget_ns = 1e9 / clock_hz - cycle_overhead_ns;
  char text[160];
  if (!(budget_ns > 0)) {
    std::snprintf(text, sizeof text,
                  "accelerator.clock_hz: a cycle of %.4g ns leaves no time for logic after the "
                  "%.4g ns cycle overhead of the ",
                  1e9 / clock_hz, cycle_overhead_ns);
    throw std::invalid_argument(text + source);
  }
  if (clock_hz > dsp_max_clock_hz) {
    std::snprintf(text, sizeof text,
                  "accelerator.clock_hz: %.4g Hz is beyond the DSP blocks' %.4g Hz of the ",
                  clock_hz, dsp_max_clock_hz);
    throw std::invalid_argument(text + source);
  }
  // The small tolerance keeps 4 ns / (4 / 48 ns) at 48 bits despite the decimal figures.
  auto per_cycle = [&](double ns) {
    return std::max(1, static_cast<int>(std::floor(budget_ns / ns + 1e-6)));
  };
  AtClock a;
  a.carry_bits_per_cycle = per_cycle(carry_ns_per_bit);
  a.tree_levels_per_cycle = per_cycle(tree_level_ns);
  a.iterations_per_cycle = per_cycle(iteration_ns);
  a.dsp_register_cycles = dsp_register_cycles;
  return a;
}

std::uint32_t OperatorLibrary::adder_cycles(int bits, double clock_hz) const {
  return std::max<std::uint32_t>(
      1, ceil_div(static_cast<std::uint64_t>(std::max(1, bits)),
                  static_cast<std::uint64_t>(at_clock(clock_hz).carry_bits_per_cycle)));
}

std::uint32_t OperatorLibrary::multiplier_cycles(int a_bits, int b_bits, std::uint64_t tiles,
                                                 double clock_hz) const {
  const AtClock a = at_clock(clock_hz);
  std::uint32_t cycles =
      a.dsp_register_cycles +
      ceil_div(ceil_log2(tiles), static_cast<std::uint64_t>(a.tree_levels_per_cycle));
  if (tiles > 1) cycles += adder_cycles(a_bits + b_bits, clock_hz);
  return std::max<std::uint32_t>(1, cycles);
}

std::uint32_t OperatorLibrary::digit_recurrence_cycles(int iterations, int result_bits,
                                                       double clock_hz) const {
  const AtClock a = at_clock(clock_hz);
  return ceil_div(static_cast<std::uint64_t>(std::max(1, iterations)),
                  static_cast<std::uint64_t>(a.iterations_per_cycle)) +
         adder_cycles(result_bits, clock_hz);
}

}  // namespace rheosim::hw
