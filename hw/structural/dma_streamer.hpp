#pragma once

// The DMA streamer of a table beyond local memory (docs/microarchitecture.md, "Element memory
// and a table beyond local memory"): for each force pass it fetches the element records (and
// in a RUN D) chunk by chunk through the accelerator's DMA engine into the element memory's
// double buffer, and in a RUN writes each chunk's D + dt Ddot back once its results are in.
// The transfers are bus transactions one after the other, so a chunk arrives when the bus and
// DRAM let it; the issue stage waits for it.

#include <cstdint>
#include <vector>

#include <systemc>

#include "hw/control/dma_engine.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/element_memory.hpp"
#include "tlm/initiator.hpp"

namespace rheosim::hw::structural {

class DmaStreamer : public sc_core::sc_module {
 public:
  sc_core::sc_port<DmaIf, 1, sc_core::SC_ZERO_OR_MORE_BOUND> dma;  // bound by the accelerator
  sc_core::sc_port<ChunkBufferIf> buffer;

  DmaStreamer(const sc_core::sc_module_name& name, const AcceleratorClock& clock);
  const char* kind() const override { return "DmaStreamer"; }

  struct Table {
    std::uint64_t elements_address = 0, damper_address = 0;
    std::uint32_t elements = 0, chunk_elements = 0;
    unsigned record_bytes = 0, real_bytes = 0;
  };
  void load(const Table& table) { table_ = table; }
  // From the controller's thread: the pass starts streaming now (`advance`: a RUN's step,
  // which moves D both ways).
  void begin_pass(bool advance);
  bool done() const { return done_; }
  const sc_core::sc_event& done_event() const { return done_event_; }
  // The first failed transfer of the pass (ok() when none).
  const tlmlib::BusResult& failure() const { return failure_; }

  // Per pass: bytes and bus time of each direction.
  struct Counters {
    std::uint64_t bytes_in = 0, bytes_out = 0;
    sc_core::sc_time time_in, time_out;
  };
  const Counters& counters() const { return counters_; }

  tlmlib::TraceSignal state{"state"};  // 0 idle, 1 fetching, 2 writing back
  bool tracing = false;

 private:
  void stream_thread();
  bool fetch(std::uint32_t chunk);
  bool write_back(std::uint32_t chunk);
  bool fail(const tlmlib::BusResult& r);

  const AcceleratorClock& clock_;
  Table table_;
  bool advance_ = false;
  bool done_ = true;
  sc_core::sc_event start_, done_event_;
  tlmlib::BusResult failure_;
  Counters counters_;
  std::vector<std::uint8_t> records_, damper_, outgoing_;
};

}  // namespace rheosim::hw::structural
