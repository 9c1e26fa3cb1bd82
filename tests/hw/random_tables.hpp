#pragma once

// Random element tables and accelerator configurations for the timing-model tests.

#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hw/accelerator_config.hpp"

namespace rheosim::hw::testing {

using Ends = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

// Random configurations and tables that provoke every cause: few points (RAW), few banks
// (bank conflicts), ends a multiple of the bank count apart (both updates in one bank), odd
// read-port counts (memory port), II > 1.
struct Case {
  Ends ends;
  std::size_t points;
  AcceleratorConfig config;
  std::string describe() const {
    std::ostringstream s;
    s << "K=" << ends.size() << " N=" << points << " P=" << config.element_units
      << " D=" << config.pipeline_depth_cycles << " II=" << config.initiation_interval
      << " A=" << config.adder_latency_cycles << " B=" << config.banks
      << " ports=" << config.node_read_ports;
    return s.str();
  }
};

inline Case random_case(std::mt19937& rng) {
  auto draw = [&](std::uint32_t n) { return static_cast<std::uint32_t>(rng() % n); };
  Case c;
  AcceleratorConfig& a = c.config;
  a.element_units = 1 + draw(20);
  a.initiation_interval = 1 + draw(4);
  a.pipeline_depth_cycles = a.initiation_interval + draw(40);
  a.adder_latency_cycles = 1 + draw(16);
  a.banks = draw(2) ? 1 + draw(6) : 1 + draw(70);
  a.node_read_ports = draw(3) == 0 ? 2 + draw(9) : 0;  // odd counts too
  c.points = draw(2) ? 2 + draw(30) : 2 + draw(1500);
  const std::uint32_t K = 1 + draw(400);
  const int mix = static_cast<int>(draw(3));
  const auto N = static_cast<std::uint32_t>(c.points);
  for (std::uint32_t k = 0; k < K; ++k) {
    const std::uint32_t s = draw(N);
    std::uint32_t e = (s + 1 + draw(N - 1)) % N;
    if (mix == 1 && draw(2)) {
      // Same-bank ends: a multiple of the bank count apart, when the lattice has room.
      const std::uint64_t other = s + a.banks * (1 + draw(3));
      if (other < c.points) e = static_cast<std::uint32_t>(other);
    }
    // Chains: reuse the previous element's start point (RAW hazards on purpose).
    if (mix == 2 && draw(4) == 0 && k > 0 && c.ends.back().first != s) e = c.ends.back().first;
    if (e == s) e = (s + 1) % N;
    c.ends.emplace_back(s, e);
  }
  return c;
}

}  // namespace rheosim::hw::testing
