#pragma once
// Register bank target: registers declared as data, with access policies and callbacks.
//
// Bus access rules (first failing rule wins):
//   command other than read/write/ignore          -> TLM_COMMAND_ERROR_RESPONSE
//   byte enables present (not supported)          -> TLM_BYTE_ENABLE_ERROR_RESPONSE
//   no register covers the address                -> TLM_ADDRESS_ERROR_RESPONSE
//   address inside a register but not its offset  -> TLM_ADDRESS_ERROR_RESPONSE (misaligned)
//   length != register width, or streaming        -> TLM_BURST_ERROR_RESPONSE
//   null data pointer                             -> TLM_GENERIC_ERROR_RESPONSE
//   read of WO, write of RO, vetoed write         -> TLM_COMMAND_ERROR_RESPONSE
// Register values travel in host byte order, the TLM-2.0 convention for the data array.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

namespace rheosim::tlmlib {

enum class RegisterAccess {
  rw,   // read/write
  ro,   // read-only: writes are command errors
  wo,   // write-only: reads are command errors
  w1c,  // write-one-to-clear: a write clears the bits written as 1, reads return the value
};

const char* to_string(RegisterAccess access);

struct RegisterSpec {
  std::string name;
  std::uint64_t offset = 0;  // must be a multiple of width_bytes
  unsigned width_bytes = 4;  // 4 or 8
  std::uint64_t reset_value = 0;
  RegisterAccess access = RegisterAccess::rw;
  // Computes what a bus read returns from the stored value, e.g. a live status register.
  std::function<std::uint64_t(std::uint64_t stored)> on_read;
  // Sees the stored value and the value the write would store (after the W1C rule). Returns the
  // value to store (it may modify it, or return old_value to ignore the write silently) or
  // std::nullopt to refuse the write with TLM_COMMAND_ERROR_RESPONSE.
  std::function<std::optional<std::uint64_t>(std::uint64_t old_value, std::uint64_t new_value)>
      on_write;
};

class Register {
 public:
  explicit Register(RegisterSpec spec);

  const RegisterSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }
  std::uint64_t value() const { return value_; }
  // For the owning model: stores the value (masked to the width) with no policy or callback.
  void set(std::uint64_t value) { value_ = value & mask_; }
  void reset() { value_ = spec_.reset_value & mask_; }
  std::uint64_t mask() const { return mask_; }

 private:
  RegisterSpec spec_;
  std::uint64_t mask_;
  std::uint64_t value_;
};

struct RegisterBankConfig {
  sc_core::sc_time access_latency = sc_core::SC_ZERO_TIME;  // added to every good access
  std::vector<RegisterSpec> registers;
};

struct RegisterInfo {
  std::string name;
  std::uint64_t offset;
  unsigned width_bytes;
  RegisterAccess access;
  std::uint64_t value;
};

class RegisterBank : public sc_core::sc_module {
 public:
  const char* kind() const override { return "RegisterBank"; }
  tlm_utils::simple_target_socket<RegisterBank> in;

  // Throws std::invalid_argument for a bad register (see add()).
  RegisterBank(const sc_core::sc_module_name& name, RegisterBankConfig config);

  // Throws std::invalid_argument for an empty or duplicate name, a width other than 4 or 8, a
  // misaligned offset or an overlap with another register. The reference stays valid.
  Register& add(RegisterSpec spec);

  Register& reg(std::string_view name);  // throws std::out_of_range for an unknown name
  const Register& reg(std::string_view name) const;
  const Register* at_offset(std::uint64_t offset) const;  // register at exactly this offset

  void reset();                             // every register back to its reset value, no callbacks
  std::vector<RegisterInfo> table() const;  // sorted by offset
  std::string report() const;               // the table as aligned text

  const sc_core::sc_time& access_latency() const { return latency_; }

 private:
  void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi);
  unsigned int transport_dbg(tlm::tlm_generic_payload& trans);
  tlm::tlm_response_status execute(tlm::tlm_generic_payload& trans);
  Register* covering(std::uint64_t address) const;
  std::string who() const;

  sc_core::sc_time latency_;
  std::deque<Register> registers_;    // stable references
  std::vector<Register*> by_offset_;  // sorted by offset
  std::map<std::string, Register*, std::less<>> by_name_;
};

}  // namespace rheosim::tlmlib
