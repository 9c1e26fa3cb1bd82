#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <systemc>

#include "tlm/initiator.hpp"
#include "tlm/log.hpp"

namespace rheosim::hw {

// The DMA engine as another block sees it (the structural model's element streamer): moves
// bytes between DRAM and a buffer, from the caller's thread, in the bus's time.
class DmaIf : public virtual sc_core::sc_interface {
 public:
  virtual tlmlib::BusResult fetch(std::uint64_t address, std::size_t bytes,
                                  std::vector<std::uint8_t>& into) = 0;
  virtual tlmlib::BusResult send(std::uint64_t address, const std::vector<std::uint8_t>& bytes) = 0;
  // Waits until simulated time has caught up with the transfers (temporal decoupling).
  virtual void sync() = 0;
};

// The accelerator's DMA engine: the bus master that moves tables between DRAM and the local
// memories in bursts of at most accelerator.dma_burst_bytes, on the accelerator's side of the
// temporal decoupling, counting the time and the bytes of each direction.
class DmaEngine : public tlmlib::Initiator, public DmaIf {
 public:
  sc_core::sc_export<DmaIf> port;

  DmaEngine(const sc_core::sc_module_name& name, const tlmlib::InitiatorConfig& config)
      : Initiator(name, config), port("port") {
    port.bind(*this);
  }
  const char* kind() const override { return "DmaEngine"; }
  void sync() override { Initiator::sync(); }

  struct Counters {
    sc_core::sc_time time_in, time_out;  // bus and DRAM time, waits for the bus included
    std::uint64_t bytes_in = 0, bytes_out = 0;
  };

  // Reads `bytes` at `address` into `into` (resized). A failed transfer names its chunk, and
  // what `into` holds then must not be used; its bytes are not counted.
  tlmlib::BusResult fetch(std::uint64_t address, std::size_t bytes,
                          std::vector<std::uint8_t>& into) override {
    into.resize(bytes);
    if (bytes == 0) return {};
    const sc_core::sc_time start = current_time();
    const tlmlib::BusResult result = try_burst_read(address, into.data(), bytes);
    counters_.time_in += current_time() - start;
    if (result.ok()) counters_.bytes_in += bytes;
    log_transfer("read", address, bytes, start, result);
    return result;
  }
  tlmlib::BusResult send(std::uint64_t address, const std::vector<std::uint8_t>& bytes) override {
    if (bytes.empty()) return {};
    const sc_core::sc_time start = current_time();
    const tlmlib::BusResult result = try_burst_write(address, bytes.data(), bytes.size());
    counters_.time_out += current_time() - start;
    if (result.ok()) counters_.bytes_out += bytes.size();
    log_transfer("wrote", address, bytes.size(), start, result);
    return result;
  }
  const Counters& counters() const { return counters_; }

 private:
  // A debug line per transfer, with the DMA's own time: under temporal decoupling it runs
  // ahead of the kernel's, which the line's stamp shows.
  void log_transfer(const char* what, std::uint64_t address, std::size_t bytes,
                    const sc_core::sc_time& start, const tlmlib::BusResult& result) {
    tlmlib::log(*this, sc_core::SC_DEBUG, [&] {
      char text[160];
      std::snprintf(text, sizeof text, "%s %zu bytes at 0x%llx from %s to %s%s", what, bytes,
                    static_cast<unsigned long long>(address), start.to_string().c_str(),
                    current_time().to_string().c_str(), result.ok() ? "" : ": bus error");
      return std::string(text);
    });
  }

  Counters counters_;
};

}  // namespace rheosim::hw
