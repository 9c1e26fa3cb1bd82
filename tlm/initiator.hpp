#pragma once
// Initiator helper: word and burst accesses over one socket, with status checks, temporal
// decoupling through a quantum keeper, and optional DMI. Call it from an SC_THREAD only.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include <systemc>
#include <tlm>

#include "tlm/sim_time.hpp"

namespace rheosim::tlmlib {

// A failed access: "bus error: write of 4 bytes at 0x0: TLM_ADDRESS_ERROR_RESPONSE".
class BusError : public std::runtime_error {
 public:
  BusError(tlm::tlm_command command, std::uint64_t address, std::uint64_t length,
           tlm::tlm_response_status status);
  tlm::tlm_command command() const { return command_; }
  std::uint64_t address() const { return address_; }
  std::uint64_t length() const { return length_; }
  tlm::tlm_response_status status() const { return status_; }

 private:
  tlm::tlm_command command_;
  std::uint64_t address_;
  std::uint64_t length_;
  tlm::tlm_response_status status_;
};

// tlm_quantumkeeper with a quantum of its own (the standard one shares tlm_global_quantum among
// all initiators), aligned like the global one: sync points fall on multiples of the quantum.
// A quantum of 0 syncs after every transfer. Counts its syncs.
class QuantumKeeper : public tlm_utils::tlm_quantumkeeper {
 public:
  explicit QuantumKeeper(const std::optional<sc_core::sc_time>& quantum = std::nullopt);
  void set_quantum(const std::optional<sc_core::sc_time>& quantum);  // nullopt: the global quantum
  sc_core::sc_time quantum() const;
  void sync() override;
  // Same rule as the base, without the out-of-line sc_time_stamp() call.
  bool need_sync() const override { return sim_now() + m_local_time >= m_next_sync_point; }
  std::uint64_t syncs() const { return syncs_; }

 protected:
  sc_core::sc_time compute_local_quantum() override;

 private:
  std::optional<sc_core::sc_time> quantum_;
  std::uint64_t syncs_ = 0;
};

struct InitiatorConfig {
  std::optional<sc_core::sc_time> quantum;  // nullopt: tlm_global_quantum
  std::size_t max_burst_bytes = 64;         // bursts are split into chunks of at most this
  bool use_dmi = false;  // request DMI when a target hints it, and use it while valid
};

// Outcome of an access; for a burst, the chunk that failed (or the whole burst when ok()).
struct BusResult {
  tlm::tlm_response_status status = tlm::TLM_OK_RESPONSE;
  tlm::tlm_command command = tlm::TLM_IGNORE_COMMAND;
  std::uint64_t address = 0;
  std::uint64_t length = 0;
  bool ok() const { return status == tlm::TLM_OK_RESPONSE; }
};

struct InitiatorCounters {
  std::uint64_t transfers = 0;      // b_transport calls
  std::uint64_t dmi_accesses = 0;   // chunks served through DMI
  std::uint64_t dmi_grants = 0;     // successful get_direct_mem_ptr requests
  std::uint64_t invalidations = 0;  // invalidate_direct_mem_ptr calls received
};

class Initiator : public sc_core::sc_module {
 public:
  const char* kind() const override { return "Initiator"; }
  tlm_utils::simple_initiator_socket<Initiator> out;

  // Throws std::invalid_argument for max_burst_bytes 0 or above 2^32 - 1.
  Initiator(const sc_core::sc_module_name& name, const InitiatorConfig& config);

  // Throwing flavour: BusError names command, address, length and status.
  std::uint32_t read32(std::uint64_t address);
  std::uint64_t read64(std::uint64_t address);
  void write32(std::uint64_t address, std::uint32_t value);
  void write64(std::uint64_t address, std::uint64_t value);
  void burst_read(std::uint64_t address, void* bytes, std::size_t count);
  void burst_write(std::uint64_t address, const void* bytes, std::size_t count);

  // Status flavour: never throws for bus errors; `value` is untouched on error.
  tlm::tlm_response_status try_read32(std::uint64_t address, std::uint32_t& value);
  tlm::tlm_response_status try_read64(std::uint64_t address, std::uint64_t& value);
  tlm::tlm_response_status try_write32(std::uint64_t address, std::uint32_t value);
  tlm::tlm_response_status try_write64(std::uint64_t address, std::uint64_t value);
  BusResult try_burst_read(std::uint64_t address, void* bytes, std::size_t count);
  BusResult try_burst_write(std::uint64_t address, const void* bytes, std::size_t count);

  // Temporal decoupling. inc() charges computation time and syncs if the quantum is used up.
  sc_core::sc_time local_time() const { return keeper_.get_local_time(); }
  sc_core::sc_time current_time() const { return keeper_.get_current_time(); }
  void inc(const sc_core::sc_time& t);
  void sync() { keeper_.sync(); }
  QuantumKeeper& quantum_keeper() { return keeper_; }

  // DMI. request_dmi() asks the target and caches a grant that covers `address`.
  bool request_dmi(std::uint64_t address, tlm::tlm_command command = tlm::TLM_READ_COMMAND);
  bool has_dmi(std::uint64_t address, tlm::tlm_command command) const;
  void drop_dmi() { dmi_.clear(); }

  const InitiatorCounters& counters() const { return counters_; }
  const InitiatorConfig& config() const { return config_; }

 private:
  BusResult access(tlm::tlm_command command, std::uint64_t address, unsigned char* data,
                   std::size_t count);
  tlm::tlm_response_status transport(tlm::tlm_command command, std::uint64_t address,
                                     unsigned char* data, unsigned int length);
  const tlm::tlm_dmi* find_dmi(std::uint64_t address, std::uint64_t length,
                               tlm::tlm_command command) const;
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);

  InitiatorConfig config_;
  QuantumKeeper keeper_;
  tlm::tlm_generic_payload payload_;  // reused: no allocation per transfer
  std::vector<tlm::tlm_dmi> dmi_;
  InitiatorCounters counters_;
};

}  // namespace rheosim::tlmlib
