#pragma once
// Loosely-timed shared bus: N initiators, M targets, an address map, one shared data path.
//
// Timing (see docs/tlm.md): a transfer of L bytes costs
//   cost = (latency_cycles + ceil(L / width_bytes)) * (1 / clock_hz)
// and holds the bus for exactly that time. The target's own latency (what it adds to the
// annotated delay) does not hold the bus: the model is a split-transaction bus that is free again
// once the address and data beats are through, which is also the only choice that stays
// consistent when a target calls wait().

#include <cstdint>
#include <string>
#include <vector>

#include <tlm_utils/multi_passthrough_initiator_socket.h>
#include <systemc>
#include <tlm>

#include "tlm/address_map.hpp"
#include "tlm/indexed_target_socket.hpp"
#include "tlm/interconnect_stats.hpp"
#include "tlm/sim_time.hpp"

namespace rheosim::tlmlib {

enum class Arbitration {
  // Bus slots are reserved in the order the interconnect is called, in the earliest idle gap at
  // or after each transfer's arrival time. No extra context switches; under temporal decoupling an
  // initiator running ahead may take slots a lagging initiator would have won (error bounded by
  // the quantum).
  first_come,
  // The interconnect synchronises each caller to its arrival time and grants the bus, whenever it
  // becomes free, to the pending request whose initiator index follows the last granted one
  // (cyclically). Exact arbitration at the cost of two waits per transfer.
  round_robin,
};

struct InterconnectConfig {
  std::uint32_t width_bytes = 8;     // data path width: bytes per beat
  double clock_hz = 1e9;             // one beat per cycle
  std::uint32_t latency_cycles = 1;  // fixed cycles per transfer (arbitration + address phase)
  Arbitration arbitration = Arbitration::first_come;
  std::vector<Region> regions;  // address map; more can be added with map() before simulation
};

class Interconnect : public sc_core::sc_module {
 public:
  const char* kind() const override { return "Interconnect"; }
  IndexedTargetSocket<Interconnect> in;                             // bind initiators here
  tlm_utils::multi_passthrough_initiator_socket<Interconnect> out;  // bind targets here

  // Throws std::invalid_argument for width_bytes 0, a clock_hz that is not positive and finite,
  // a clock period below the time resolution, or a bad region.
  Interconnect(const sc_core::sc_module_name& name, InterconnectConfig config);

  // Adds a region; throws std::invalid_argument naming both regions on overlap, or an empty one.
  void map(Region region);

  // Names used in counters and reports; defaults are "in[i]" and "out[i]" (binding order).
  void name_initiator(std::size_t index, std::string name);
  void name_target(std::size_t index, std::string name);

  const AddressMap& address_map() const { return map_; }
  const InterconnectConfig& config() const { return config_; }
  sc_core::sc_time cycle() const { return cycle_; }
  sc_core::sc_time transfer_cost(std::uint64_t bytes) const;

  PortCounters initiator_counters(std::size_t index) const;  // throws std::out_of_range
  PortCounters target_counters(std::size_t index) const;
  InterconnectStats stats() const;

 private:
  friend class IndexedTargetSocket<Interconnect>;

  struct Slot {
    sc_core::sc_time start;
    sc_core::sc_time end;
  };
  struct Request {  // a round_robin request, on the waiting caller's stack
    Request(int p, const sc_core::sc_time& c) : port(p), cost(c) {}
    int port;
    sc_core::sc_time cost;
    bool granted = false;
    sc_core::sc_event grant;
  };

  void end_of_elaboration() override;
  void start_of_simulation() override;
  [[gnu::always_inline]] void b_transport(int id, tlm::tlm_generic_payload& trans,
                                          sc_core::sc_time& delay);
  bool get_direct_mem_ptr(int id, tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi);
  unsigned int transport_dbg(int id, tlm::tlm_generic_payload& trans);
  void invalidate_direct_mem_ptr(int id, sc_dt::uint64 start, sc_dt::uint64 end);

  // Books [start, start + cost) at the earliest idle time >= arrival and returns start. The
  // common case (a request after every reservation) stays inline; gaps are searched out of line.
  sc_core::sc_time reserve(const sc_core::sc_time& now, const sc_core::sc_time& arrival,
                           const sc_core::sc_time& cost) {
    while (busy_head_ < busy_.size() && busy_[busy_head_].end <= now)
      ++busy_head_;
    if (busy_head_ == busy_.size()) {
      busy_.clear();
      busy_head_ = 0;
      busy_.push_back(Slot{arrival, arrival + cost});
      return arrival;
    }
    Slot& last = busy_.back();
    if (arrival > last.end) {
      busy_.push_back(Slot{arrival, arrival + cost});
      return arrival;
    }
    if (arrival == last.end) {
      last.end += cost;
      return arrival;
    }
    return reserve_in_gap(arrival, cost);
  }
  sc_core::sc_time reserve_in_gap(const sc_core::sc_time& arrival, const sc_core::sc_time& cost);
  [[gnu::noinline]] void decode_error(int id, tlm::tlm_generic_payload& trans);
  [[gnu::noinline]] void update_cost(unsigned int length);
  [[gnu::noinline]] void arbitrated_transport(int id, const Region& region,
                                              tlm::tlm_generic_payload& trans,
                                              sc_core::sc_time& delay);
  void wait_for_grant(int id, const sc_core::sc_time& cost, sc_core::sc_time& delay);
  void arbitrate();
  void book(int id, const Region& region, const tlm::tlm_generic_payload& trans,
            const sc_core::sc_time& cost, const sc_core::sc_time& waited);
  // Hot-path counters in resolution units; PortCounters are assembled from them on request.
  struct Tally {
    std::uint64_t reads = 0;
    std::uint64_t writes = 0;
    std::uint64_t bytes_read = 0;
    std::uint64_t bytes_written = 0;
    std::uint64_t errors = 0;
    sc_core::sc_time::value_type busy = 0;
    sc_core::sc_time::value_type waiting = 0;
    std::uint64_t spare = 0;  // 64 bytes: indexing and bounds checks stay shifts
  };
  struct Ports {
    const char* prefix;
    std::vector<Tally> tally;
    std::vector<std::string> names;
  };
  static Tally& grow(Ports& ports, std::size_t index);  // adds ports up to index, named
  static Tally& tally(Ports& ports, std::size_t index) {
    return index < ports.tally.size() ? ports.tally[index] : grow(ports, index);
  }
  static PortCounters assemble(const Ports& ports, std::size_t index);

  InterconnectConfig config_;
  AddressMap map_;
  // out[i] converted once to the interface that declares b_transport (a virtual base of
  // tlm_fw_transport_if), so a transfer does not pay the virtual-base adjustment.
  std::vector<tlm::tlm_blocking_transport_if<>*> forward_;
  sc_core::sc_time cycle_;
  sc_core::sc_time::value_type cycle_value_ = 0;
  // Transfers mostly repeat the same length: remember the last cost (saves a division and an
  // out-of-line sc_time construction per transfer).
  unsigned int cached_length_ = 0;
  sc_core::sc_time cached_cost_;

  // first_come: bus reservations, sorted, adjacent ones merged. Live entries start at
  // busy_head_; a vector with a moving head reuses its storage, so steady state never allocates.
  std::vector<Slot> busy_;
  std::size_t busy_head_ = 0;
  sc_core::sc_time::value_type busy_total_ = 0;
  std::uint64_t transfers_ = 0;
  Ports initiators_{"in", {}, {}};
  Ports targets_{"out", {}, {}};

  // round_robin state
  std::vector<Request*> pending_;
  sc_core::sc_event arbitrate_event_;
  sc_core::sc_time bus_free_;
  bool settled_ = false;
  int last_granted_ = -1;
};

// The transfer hot path is inline so that the socket's per-binding call compiles into one
// function with it; everything unusual is out of line in interconnect.cpp.
inline void Interconnect::b_transport(int id, tlm::tlm_generic_payload& trans,
                                      sc_core::sc_time& delay) {
  const sc_dt::uint64 address = trans.get_address();
  const unsigned int length = trans.get_data_length();
  const Region* region = map_.decode(address, length);
  if (region == nullptr) return decode_error(id, trans);
  if (config_.arbitration != Arbitration::first_come) {
    return arbitrated_transport(id, *region, trans, delay);
  }
  if (length != cached_length_) update_cost(length);
  const sc_core::sc_time cost = cached_cost_;
  const sc_core::sc_time& now = sim_now();  // stable: nothing below waits before its last use
  const sc_core::sc_time arrival = now + delay;
  const sc_core::sc_time start =
      cost == sc_core::SC_ZERO_TIME ? arrival : reserve(now, arrival, cost);
  delay = start + cost - now;
  trans.set_address(region->to_local(address));
  forward_[region->target]->b_transport(trans, delay);
  trans.set_address(address);
  book(id, *region, trans, cost, start - arrival);
}

inline void Interconnect::book(int id, const Region& region, const tlm::tlm_generic_payload& trans,
                               const sc_core::sc_time& cost, const sc_core::sc_time& waited) {
  Tally& ini = tally(initiators_, static_cast<std::size_t>(id));
  Tally& tgt = tally(targets_, region.target);
  const bool ok = trans.is_response_ok();
  const std::uint64_t moved = ok ? trans.get_data_length() : 0;
  const tlm::tlm_command command = trans.get_command();
  if (command == tlm::TLM_READ_COMMAND) {
    ++ini.reads;
    ++tgt.reads;
    ini.bytes_read += moved;
    tgt.bytes_read += moved;
  } else if (command == tlm::TLM_WRITE_COMMAND) {
    ++ini.writes;
    ++tgt.writes;
    ini.bytes_written += moved;
    tgt.bytes_written += moved;
  }
  ini.errors += ok ? 0 : 1;
  tgt.errors += ok ? 0 : 1;
  ini.busy += cost.value();
  tgt.busy += cost.value();
  ini.waiting += waited.value();
  tgt.waiting += waited.value();
  busy_total_ += cost.value();
  ++transfers_;
}

}  // namespace rheosim::tlmlib
