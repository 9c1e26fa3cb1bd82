#pragma once

// An independent, brute-force, cycle-by-cycle reference of the banked accelerator's compute side
// (docs/microarchitecture.md, "The banked accelerator, cycle by cycle"), written from that
// document alone and sharing no code with hw/structural or hw/timing.
//
// One non-overlapped RUN step (force pass, then node update) on the banked fabric, for both
// hazard controls. No numbers are computed: only timing and orders. The simulator is as plain as
// possible: it steps every cycle from 0 until the step ends, never skipping a cycle, keeps
// every fact in simple containers and recomputes what it needs from scratch each cycle. Within a
// cycle the blocks act in the document's order:
//   1. accumulator banks   (write back the read-modify-writes that complete in this cycle)
//   2. node-update unit    (takes points, writes back points whose latency ends now)
//   3. crossbar            (offers the FIFOs' updates to the banks, oldest result first by its
//                           place in the issue stream; banks accept/refuse; pops)
//   4. element units       (each advances or freezes)
//   5. issue stage         (gives elements to units, turning round the units)
//
// Under scoreboard every update must be accepted in the cycle the issue stage reserved for it;
// a refusal or an acceptance in any other cycle throws std::logic_error naming the element.
// A table must have N >= 1 points and elements with two distinct ends in range (as LOAD
// demands); anything else throws std::invalid_argument.
//
// Not modelled (outside a non-overlapped step with the table in local memory): streaming
// overlap, the DMA streamer and operand_wait (stall code 4 never appears), the spatial fabric.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hw/accelerator_config.hpp"

namespace rheosim::hw::testing {

// Results of one non-overlapped RUN step (force pass + node update) on the banked fabric.
struct ElasticReference {
  std::uint64_t elements_cycles = 0, accumulate_cycles = 0, node_update_cycles = 0,
                issue_span_cycles = 0;
  // Issue-stage stall cycles by cause.
  std::uint64_t memory_port = 0, raw_hazard = 0, bank_conflict = 0, backpressure = 0,
                unit_stalled = 0;
  // Downstream counts (elastic): unit-cycles frozen, refused updates.
  std::uint64_t fifo_full = 0, bank_raw = 0, bank_port = 0;
  // Per cycle from 0 to the last issue cycle: 0 none, 1 memory_port, 2 raw_hazard,
  // 3 bank_conflict, 5 backpressure, 6 unit_stalled.
  std::vector<int> stall_cause;
  std::vector<std::uint32_t> unit_of;       // the unit each element (table position) went to
  std::vector<std::int64_t> written_cycle;  // the cycle each element's result entered its FIFO
  // The cycle each element's start-/end-point update was accepted by its bank.
  std::vector<std::int64_t> start_accept, end_accept;
  // Per point: the elements whose updates its bank accepted, in acceptance order (the
  // summation order).
  std::vector<std::vector<std::uint32_t>> accepted_order;
  std::vector<std::size_t> peak_fifo;  // per unit: the most results its FIFO held
  // Addition beyond the requested API: the cycle each element was issued (taken by its unit).
  std::vector<std::int64_t> issue_cycle;
};

inline ElasticReference reference_step(
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ends, std::size_t points,
    const AcceleratorConfig& config) {
  using i64 = std::int64_t;
  const i64 P = config.element_units;
  const i64 D = config.pipeline_depth_cycles;
  const i64 II = config.initiation_interval;
  const i64 A = config.adder_latency_cycles;
  const i64 B = config.banks;
  const i64 R = config.node_read_ports ? config.node_read_ports : 2 * i64(config.element_units);
  const i64 F = config.result_fifo_depth;  // 0: unbounded
  const i64 Q = config.node_update_lanes;
  const i64 L = config.node_update_latency_cycles;
  const bool scoreboard = config.hazard_control == HazardControl::scoreboard;
  const std::size_t K = ends.size();
  const std::size_t N = points;

  if (P < 1 || D < 1 || II < 1 || A < 1 || B < 1 || Q < 1)
    throw std::invalid_argument("reference_step: P, D, II, A, B and Q must be at least 1");
  if (K > 0 && R < 2)
    throw std::invalid_argument("reference_step: fewer than 2 point reads a cycle never issue");
  if (N < 1) throw std::invalid_argument("reference_step: a table has at least one point");
  for (std::size_t k = 0; k < K; ++k) {
    const auto& [s, e] = ends[k];
    if (s >= N || e >= N)
      throw std::invalid_argument("reference_step: element " + std::to_string(k) +
                                  ": point out of range");
    if (s == e)
      throw std::invalid_argument("reference_step: element " + std::to_string(k) +
                                  ": its two ends are the same point");
  }

  auto bank_of = [&](std::uint32_t p) { return i64(p) % B; };
  auto same_bank = [&](std::size_t k) { return bank_of(ends[k].first) == bank_of(ends[k].second); };

  ElasticReference r;
  r.unit_of.assign(K, std::numeric_limits<std::uint32_t>::max());
  r.written_cycle.assign(K, -1);
  r.start_accept.assign(K, -1);
  r.end_accept.assign(K, -1);
  r.issue_cycle.assign(K, -1);
  r.accepted_order.assign(N, {});
  r.peak_fifo.assign(P, 0);

  // ---- State -------------------------------------------------------------------------------
  // Element units: the elements in each pipeline (oldest first) and how many advancing cycles
  // each element has done in its unit.
  std::vector<std::vector<std::size_t>> pipeline(P);
  std::vector<i64> advanced_cycles(K, 0);
  // Per unit, per cycle so far: whether the unit advanced (1) or froze (0) in that cycle.
  std::vector<std::vector<char>> unit_advanced(P);
  std::vector<i64> last_take(P, -1);  // -1: never took an element in this pass
  std::vector<char> frozen(P, 0);     // frozen in the current cycle (phase 4)
  // Result FIFOs: the results each holds, oldest first.
  std::vector<std::vector<std::size_t>> fifo(P);
  // Every update any bank ever accepted: (cycle, point).
  std::vector<std::pair<i64, std::uint32_t>> accepts;
  // Scoreboard reservations: every bank-port cycle reserved, each point's free cycle (its
  // latest reserved update + A), each issued element's reserved update cycles u(s) and u(e)
  // (u(e) is also its reserved pop cycle).
  std::vector<std::set<i64>> port_reserved(B);
  std::vector<i64> point_free(N, std::numeric_limits<i64>::min());
  std::vector<i64> reserved_start(K, -1), reserved_pop(K, -1);
  // Node-update unit.
  i64 node_start = -1, step_end = -1;
  std::vector<i64> node_enter(N, -1);
  std::vector<char> node_written(N, 0);

  std::size_t next = 0;  // the next element in stream order
  i64 last_issue = -1;
  i64 last_unit = -1;  // the unit that took the previous element (-1: none yet in this pass)

  // A generous deadlock guard (the rules always make progress; this only stops a runaway).
  const i64 limit = 100000 + 8 * (i64(K) + 1) * (D + II + 2 * A + 4) * 2 + 2 * (i64(N) / Q + 1 + L);

  for (i64 t = 0;; ++t) {
    if (t > limit) throw std::logic_error("reference_step: no end in sight (deadlock?)");

    // ---- 1. Accumulator banks: write back the read-modify-writes that complete in t. ------
    // (An update accepted in t0 is added into its point's sum in t0 + A. Nothing is computed
    // here; the node-update unit below reads "all sums written" from the accept list.)

    // ---- 2. Node-update unit. ------------------------------------------------------------
    if (node_start < 0) {
      // It starts in the cycle the pass's last sum is written (cycle 0 with no elements).
      bool all_written = true;
      for (std::size_t k = 0; k < K; ++k)
        if (r.start_accept[k] < 0 || r.end_accept[k] < 0) all_written = false;
      for (const auto& [cycle, p] : accepts)
        if (cycle + A > t) all_written = false;
      if (all_written) node_start = t;
    }
    if (node_start >= 0 && step_end < 0) {
      // Takes up to Q points a cycle in index order...
      i64 taken = 0;
      for (std::size_t i = 0; i < N && taken < Q; ++i)
        if (node_enter[i] < 0) {
          node_enter[i] = t;
          ++taken;
        }
      // ...and writes back the points whose latency ends in this cycle.
      for (std::size_t i = 0; i < N; ++i)
        if (node_enter[i] >= 0 && node_enter[i] + L == t) node_written[i] = 1;
      bool all = true;
      for (std::size_t i = 0; i < N; ++i)
        all = all && node_written[i];
      if (all) step_end = t;
    }

    // ---- 3. Crossbar and banks. -----------------------------------------------------------
    {
      std::vector<char> port_used(B, 0);  // the bank's port accepted an update in t
      // Under scoreboard: an update refused, or accepted in a cycle other than its reserved
      // one, is a broken scoreboard.
      auto broken = [&](std::size_t k, const char* which, const std::string& what) {
        throw std::logic_error("reference_step: broken scoreboard: element " + std::to_string(k) +
                               "'s " + which + "-point update " + what);
      };
      const std::string in_t = " in cycle " + std::to_string(t);
      // Offers one update of element k to its bank: accepts it, or refuses it (counted).
      auto offer = [&](std::uint32_t p, std::size_t k, bool is_start) -> bool {
        const char* which = is_start ? "start" : "end";
        const i64 b = bank_of(p);
        bool refuse_port = port_used[b] != 0;
        bool refuse_raw = false;
        for (const auto& [cycle, q] : accepts)
          if (q == p && cycle > t - A) refuse_raw = true;
        if (refuse_port || refuse_raw) {
          if (scoreboard) broken(k, which, "refused" + in_t);
          if (refuse_port)
            ++r.bank_port;  // both apply: counted as bank_port
          else
            ++r.bank_raw;
          return false;
        }
        const i64 reserved = is_start ? reserved_start[k] : reserved_pop[k];
        if (scoreboard && t != reserved)
          broken(k, which, "accepted" + in_t + ", reserved for " + std::to_string(reserved));
        port_used[b] = 1;
        accepts.emplace_back(t, p);
        r.accepted_order[p].push_back(static_cast<std::uint32_t>(k));
        return true;
      };
      // Serves the results oldest first by their place in the issue stream (an element's index
      // in the stream): each round takes, among the FIFOs with a visible result (written in
      // t - 1 or earlier) not yet done this cycle, the one whose oldest visible result has the
      // smallest place, and offers that result's pending updates (start, then end).
      std::vector<char> done(P, 0);   // the FIFO's turn has ended for this cycle
      std::vector<int> popped(P, 0);  // results popped from the FIFO in this cycle
      for (;;) {
        i64 u = -1;
        for (i64 v = 0; v < P; ++v) {
          if (done[v] || fifo[v].empty()) continue;
          const std::size_t oldest = fifo[v].front();     // a FIFO holds its results in issue order
          if (r.written_cycle[oldest] > t - 1) continue;  // not yet visible
          if (u < 0 || oldest < fifo[u].front()) u = v;
        }
        if (u < 0) break;
        const std::size_t k = fifo[u].front();
        if (r.start_accept[k] < 0) {
          if (offer(ends[k].first, k, true)) {
            r.start_accept[k] = t;
          } else {
            // Refused: the FIFO is done for the cycle; the end point's update, which comes
            // after the start point's, is not offered in this cycle.
            done[u] = 1;
            continue;
          }
        }
        if (same_bank(k) && r.start_accept[k] == t) {
          done[u] = 1;  // the end follows in a later cycle: not a refusal, ends the FIFO's turn
          continue;
        }
        if (offer(ends[k].second, k, false)) {
          r.end_accept[k] = t;
        } else {
          done[u] = 1;
          continue;
        }
        // Both accepted: popped in the cycle its last update was accepted; its entry is free
        // for the unit in this same cycle. The next visible result competes again by its own
        // place unless this FIFO has had two results popped this cycle.
        fifo[u].erase(fifo[u].begin());
        if (++popped[u] == 2) done[u] = 1;
      }
      if (scoreboard)  // an update not accepted in its reserved cycle will be in another one
        for (std::size_t k = 0; k < next; ++k) {
          if (reserved_start[k] == t && r.start_accept[k] != t)
            broken(k, "start", "not accepted in its reserved cycle " + std::to_string(t));
          if (reserved_pop[k] == t && r.end_accept[k] != t)
            broken(k, "end", "not accepted in its reserved cycle " + std::to_string(t));
        }
    }

    // ---- 4. Element units. ----------------------------------------------------------------
    for (i64 u = 0; u < P; ++u) {
      frozen[u] = 0;
      if (!pipeline[u].empty()) {
        const std::size_t oldest = pipeline[u].front();
        const bool due = advanced_cycles[oldest] == D - 1;  // its D-th advancing cycle is t
        const bool fifo_has_entry = F == 0 || i64(fifo[u].size()) < F;  // after t's pops
        if (due && !fifo_has_entry) {
          if (scoreboard)  // the reserved FIFO entry is not there: its updates would be late
            throw std::logic_error("reference_step: broken scoreboard: element " +
                                   std::to_string(oldest) +
                                   "'s result finds its FIFO full in cycle " + std::to_string(t));
          frozen[u] = 1;
        }
      }
      if (frozen[u]) {
        ++r.fifo_full;
        unit_advanced[u].push_back(0);
        continue;
      }
      unit_advanced[u].push_back(1);
      for (std::size_t k : pipeline[u])
        ++advanced_cycles[k];
      if (!pipeline[u].empty() && advanced_cycles[pipeline[u].front()] == D) {
        const std::size_t k = pipeline[u].front();
        pipeline[u].erase(pipeline[u].begin());
        r.written_cycle[k] = t;
        fifo[u].push_back(k);
      }
    }

    // ---- 5. Issue stage. ------------------------------------------------------------------
    if (next < K) {
      i64 reads = 0;
      int cause = 0;
      std::vector<char> took(P, 0);
      while (next < K) {
        // 1. Units: free when it never took an element, or at least II of the cycles from
        // its last take up to t - 1 were cycles it advanced in; not again in the cycle it took.
        // Listed in the order the round takes them: from the unit after the one that took the
        // previous element (unit 0 first in a pass).
        std::vector<i64> free_units;
        const i64 first = (last_unit + 1) % P;
        for (i64 i = 0; i < P; ++i) {
          const i64 u = (first + i) % P;
          if (took[u]) continue;
          if (last_take[u] < 0) {
            free_units.push_back(u);
            continue;
          }
          i64 advanced = 0;
          for (i64 c = last_take[u]; c <= t - 1; ++c)
            advanced += unit_advanced[u][c];
          if (advanced >= II) free_units.push_back(u);
        }
        if (free_units.empty()) break;  // not a stall

        const std::uint32_t s = ends[next].first, e = ends[next].second;
        // 2.2 memory_port
        if (reads + 2 > R) {
          cause = 1;
          break;
        }
        i64 chosen = -1;
        const i64 us = t + D, ue = t + D + (same_bank(next) ? 1 : 0);
        if (scoreboard) {
          if (us < point_free[s] || ue < point_free[e]) {
            cause = 2;
            break;
          }
          if (port_reserved[bank_of(s)].count(us) || port_reserved[bank_of(e)].count(ue)) {
            cause = 3;
            break;
          }
          for (i64 u : free_units) {
            bool entry = F == 0;
            if (!entry) {
              i64 still_held = 0;  // the unit's earlier results popped in t + D or later
              for (std::size_t k = 0; k < next; ++k)
                if (r.unit_of[k] == u && reserved_pop[k] >= t + D) ++still_held;
              entry = still_held < F;
            }
            if (entry) {
              chosen = u;
              break;
            }
          }
          if (chosen < 0) {
            cause = 5;
            break;
          }
        } else {
          for (i64 u : free_units) {
            bool ok = !frozen[u];
            if (D == 1 && F > 0 && i64(fifo[u].size()) >= F) ok = false;
            if (ok) {
              chosen = u;
              break;
            }
          }
          if (chosen < 0) {
            cause = 6;
            break;
          }
        }
        // 3. The element goes to the chosen unit: the first free unit in the round that can
        // take it.
        const std::size_t k = next++;
        r.issue_cycle[k] = t;
        r.unit_of[k] = static_cast<std::uint32_t>(chosen);
        last_unit = chosen;
        last_take[chosen] = t;
        took[chosen] = 1;
        reads += 2;
        last_issue = t;
        if (scoreboard) {
          port_reserved[bank_of(s)].insert(us);
          port_reserved[bank_of(e)].insert(ue);
          point_free[s] = us + A;
          point_free[e] = ue + A;
          reserved_start[k] = us;
          reserved_pop[k] = ue;
        }
        advanced_cycles[k] = 1;  // the issue cycle is its first advancing cycle
        if (D == 1) {
          if (F > 0 && i64(fifo[chosen].size()) >= F)  // both controls checked the entry
            throw std::logic_error("reference_step: element " + std::to_string(k) +
                                   " written into a full FIFO");
          r.written_cycle[k] = t;  // written into the FIFO in the cycle it was taken
          fifo[chosen].push_back(k);
        } else {
          pipeline[chosen].push_back(k);
        }
      }
      r.stall_cause.push_back(cause);
      r.memory_port += cause == 1;
      r.raw_hazard += cause == 2;
      r.bank_conflict += cause == 3;
      r.backpressure += cause == 5;
      r.unit_stalled += cause == 6;
    }

    for (i64 u = 0; u < P; ++u)
      r.peak_fifo[u] = std::max(r.peak_fifo[u], fifo[u].size());

    if (step_end >= 0) break;
  }

  // ---- The figures of the step. --------------------------------------------------------------
  i64 last_written = -1;
  for (std::size_t k = 0; k < K; ++k)
    last_written = std::max(last_written, r.written_cycle[k]);
  const i64 elements = K ? last_written + 1 : 0;
  i64 last_sum = 0;
  for (const auto& [cycle, p] : accepts)
    last_sum = std::max(last_sum, cycle + A);
  if (last_sum != node_start)
    throw std::logic_error("reference_step: node update did not start at the last sum");
  r.elements_cycles = static_cast<std::uint64_t>(elements);
  r.accumulate_cycles = static_cast<std::uint64_t>(last_sum - elements);
  r.node_update_cycles = static_cast<std::uint64_t>(step_end - node_start);
  r.issue_span_cycles = K ? static_cast<std::uint64_t>(last_issue + II) : 0;
  return r;
}

}  // namespace rheosim::hw::testing
