#include "hw/structural/dma_streamer.hpp"

#include <algorithm>

namespace rheosim::hw::structural {

DmaStreamer::DmaStreamer(const sc_core::sc_module_name& name, const AcceleratorClock& clock)
    : sc_module(name), dma("dma"), buffer("buffer"), clock_(clock) {
  SC_HAS_PROCESS(DmaStreamer);
  SC_THREAD(stream_thread);
}

void DmaStreamer::begin_pass(bool advance) {
  advance_ = advance;
  done_ = false;
  failure_ = {};
  counters_ = {};
  start_.notify(sc_core::SC_ZERO_TIME);
}

bool DmaStreamer::fail(const tlmlib::BusResult& r) {
  if (r.ok()) return true;
  failure_ = r;
  return false;
}

bool DmaStreamer::fetch(std::uint32_t chunk) {
  const std::uint32_t first = chunk * table_.chunk_elements;
  const std::uint32_t count = std::min(table_.chunk_elements, table_.elements - first);
  if (tracing) state.write(1);
  const sc_core::sc_time start = sc_core::sc_time_stamp();  // NOLINT: a copy, time moves on
  if (!fail(dma->fetch(table_.elements_address + std::uint64_t{first} * table_.record_bytes,
                       std::size_t{count} * table_.record_bytes, records_)))
    return false;
  if (advance_) {
    if (!fail(dma->fetch(table_.damper_address + std::uint64_t{first} * table_.real_bytes,
                         std::size_t{count} * table_.real_bytes, damper_)))
      return false;
  } else {
    damper_.clear();
  }
  dma->sync();  // the chunk is there when the bus says so
  counters_.bytes_in += records_.size() + damper_.size();
  counters_.time_in += sc_core::sc_time_stamp() - start;
  if (tracing) state.write(0);
  buffer->fill(chunk, std::move(records_), std::move(damper_),
               clock_.first_cycle_at_or_after(sc_core::sc_time_stamp()));
  records_ = {};
  damper_ = {};
  return true;
}

bool DmaStreamer::write_back(std::uint32_t chunk) {
  while (!buffer->used_up(chunk))
    sc_core::wait(buffer->used_up_event());
  if (!advance_) return true;
  if (tracing) state.write(2);
  const std::uint32_t first = chunk * table_.chunk_elements;
  buffer->write_back_bytes(chunk, outgoing_);
  const sc_core::sc_time start = sc_core::sc_time_stamp();  // NOLINT: a copy, time moves on
  if (!fail(dma->send(table_.damper_address + std::uint64_t{first} * table_.real_bytes, outgoing_)))
    return false;
  dma->sync();
  counters_.bytes_out += outgoing_.size();
  counters_.time_out += sc_core::sc_time_stamp() - start;
  if (tracing) state.write(0);
  return true;
}

void DmaStreamer::stream_thread() {
  while (true) {
    sc_core::wait(start_);
    const std::uint32_t chunks =
        table_.chunk_elements == 0
            ? 0
            : (table_.elements + table_.chunk_elements - 1) / table_.chunk_elements;
    // Fetch chunk c into the half chunk c - 2 left, once that one is written back.
    bool ok = true;
    std::uint32_t written = 0;
    for (std::uint32_t c = 0; c < chunks && ok; ++c) {
      if (c >= 2) ok = write_back(written++);
      if (ok) ok = fetch(c);
    }
    while (ok && written < chunks)
      ok = write_back(written++);
    done_ = true;
    done_event_.notify();
  }
}

}  // namespace rheosim::hw::structural
