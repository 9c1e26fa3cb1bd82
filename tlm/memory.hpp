#pragma once
// Memory target: a byte array with fixed read/write latency, DMI, byte enables and streaming.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

namespace rheosim::tlmlib {

struct MemoryConfig {
  std::uint64_t size_bytes = 0;
  sc_core::sc_time read_latency = sc_core::SC_ZERO_TIME;   // added to the delay of a good read
  sc_core::sc_time write_latency = sc_core::SC_ZERO_TIME;  // added to the delay of a good write
  bool dmi_enabled = true;
  sc_core::sc_time dmi_read_latency = sc_core::SC_ZERO_TIME;  // per access, reported in grants
  sc_core::sc_time dmi_write_latency = sc_core::SC_ZERO_TIME;
  bool read_only = false;  // writes answer TLM_COMMAND_ERROR_RESPONSE; DMI grants read access
};

class Memory : public sc_core::sc_module {
 public:
  const char* kind() const override { return "Memory"; }
  tlm_utils::simple_target_socket<Memory> in;

  // Throws std::invalid_argument for size_bytes 0 ("memory 'dram': size_bytes cannot be 0").
  // Storage comes from calloc, so untouched pages of a large memory cost no host memory.
  Memory(const sc_core::sc_module_name& name, const MemoryConfig& config);

  // Backdoor for test and platform set-up: no timing, no checks beyond bounds.
  std::uint8_t* data() { return storage_.get(); }
  const std::uint8_t* data() const { return storage_.get(); }
  std::uint64_t size() const { return config_.size_bytes; }
  void load(std::uint64_t offset, const void* bytes, std::size_t count);  // throws out_of_range
  void load(std::uint64_t offset, const std::vector<std::uint8_t>& bytes) {
    load(offset, bytes.data(), bytes.size());
  }
  void peek(std::uint64_t offset, void* bytes, std::size_t count) const;  // throws out_of_range

  // Turning DMI off first invalidates every pointer handed out.
  void set_dmi_enabled(bool enabled);
  // Tells every initiator upstream to drop its DMI pointers into this memory.
  void invalidate_dmi();

  const MemoryConfig& config() const { return config_; }

 private:
  struct Free {
    void operator()(std::uint8_t* p) const { std::free(p); }
  };

  void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi);
  unsigned int transport_dbg(tlm::tlm_generic_payload& trans);
  tlm::tlm_response_status execute(tlm::tlm_generic_payload& trans);
  void check_backdoor(std::uint64_t offset, std::size_t count, const char* what) const;

  MemoryConfig config_;
  std::unique_ptr<std::uint8_t, Free> storage_;
};

}  // namespace rheosim::tlmlib
