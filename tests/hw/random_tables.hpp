#pragma once

// Random element tables and accelerator configurations for the timing-model tests, and a
// brute-force reference of the issue rules.

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hw/accelerator_config.hpp"

namespace rheosim::hw::testing {

using Ends = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

// An independent brute-force reference of the banked fabric's issue rules (step_timing.hpp,
// issue_rules.hpp), sharing no code with them: a plain cycle-by-cycle simulator that keeps
// every bank-port claim ever made (a set per bank), looks at every unit every cycle and never
// skips a cycle.
struct Reference {
  std::uint64_t elements_cycles = 0, accumulate_cycles = 0, issue_span_cycles = 0;
  std::uint64_t memory_port = 0, raw_hazard = 0, bank_conflict = 0, backpressure = 0;
  std::vector<std::uint64_t> unit_elements;          // elements each unit took
  std::vector<std::set<std::uint64_t>> port_claims;  // cycles each bank's port started an update
  std::vector<int> stall_cause;  // per cycle: 0 none, 1 port, 2 RAW, 3 bank, 5 result FIFO
};

inline Reference brute_force(const Ends& ends, std::size_t points, const AcceleratorConfig& c) {
  const std::uint64_t D = c.pipeline_depth_cycles, A = c.adder_latency_cycles;
  const std::uint64_t II = c.initiation_interval;
  const std::uint32_t B = c.banks;
  const std::uint32_t read_ports = c.node_read_ports ? c.node_read_ports : 2 * c.element_units;
  std::vector<std::uint64_t> unit_busy_until(c.element_units, 0);  // free when <= cycle
  std::vector<std::uint64_t> point_last_done(points, 0);           // the last update's adder exit
  std::vector<std::set<std::uint64_t>> port_claims(B);  // every cycle a bank's port was used
  // The units' result FIFOs (depth F each, 0 unbounded), as the scoreboard reserves them: every
  // result of a unit holds an entry until the cycle its last update goes to its bank (its end
  // point's update cycle); a result written in cycle c + D - 1 finds an entry when fewer than F
  // of its unit's results leave in cycle c + D or later.
  const std::uint64_t F = c.result_fifo_depth;
  std::vector<std::vector<std::uint64_t>> fifo_leaves(c.element_units);
  Reference r;
  r.unit_elements.assign(c.element_units, 0);
  std::uint64_t last_issue = 0, last_done = 0;
  std::size_t next = 0, next_unit = 0;
  for (std::uint64_t cycle = 0; next < ends.size(); ++cycle) {
    std::uint32_t reads = 0;
    int cause = 0;
    while (next < ends.size()) {
      bool any_free = false;
      for (std::size_t u = 0; u < unit_busy_until.size(); ++u)
        any_free |= unit_busy_until[u] <= cycle;
      if (!any_free) break;  // every unit busy: not a stall
      const std::uint32_t s = ends[next].first, e = ends[next].second;
      const std::uint64_t start_update = cycle + D;
      const std::uint64_t end_update = start_update + (s % B == e % B ? 1 : 0);
      // The first free unit whose FIFO has an entry for the result, from the one after the unit
      // that took the previous element.
      std::size_t unit = unit_busy_until.size();
      for (std::size_t i = 0; i < unit_busy_until.size() && unit == unit_busy_until.size(); ++i) {
        const std::size_t u = (next_unit + i) % unit_busy_until.size();
        if (unit_busy_until[u] <= cycle &&
            (F == 0 || static_cast<std::uint64_t>(std::count_if(
                           fifo_leaves[u].begin(), fifo_leaves[u].end(),
                           [&](std::uint64_t leave) { return leave >= start_update; })) < F))
          unit = u;
      }
      if (reads + 2 > read_ports) {
        cause = 1;
      } else if (point_last_done[s] > start_update || point_last_done[e] > end_update) {
        cause = 2;
      } else if (port_claims[s % B].count(start_update) || port_claims[e % B].count(end_update)) {
        cause = 3;
      } else if (unit == unit_busy_until.size()) {
        cause = 5;
      }
      if (cause) break;
      port_claims[s % B].insert(start_update);
      port_claims[e % B].insert(end_update);
      fifo_leaves[unit].push_back(end_update);
      point_last_done[s] = start_update + A;
      point_last_done[e] = end_update + A;
      last_done = std::max({last_done, start_update + A, end_update + A});
      unit_busy_until[unit] = cycle + II;
      next_unit = (unit + 1) % unit_busy_until.size();
      ++r.unit_elements[unit];
      reads += 2;
      last_issue = cycle;
      ++next;
    }
    r.memory_port += cause == 1;
    r.raw_hazard += cause == 2;
    r.bank_conflict += cause == 3;
    r.backpressure += cause == 5;
    r.stall_cause.push_back(cause);
  }
  r.port_claims = std::move(port_claims);
  r.elements_cycles = last_issue + D;
  r.accumulate_cycles = last_done - r.elements_cycles;
  r.issue_span_cycles = last_issue + II;
  return r;
}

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
