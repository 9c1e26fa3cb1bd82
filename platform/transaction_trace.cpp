#include "platform/transaction_trace.hpp"

#include <cmath>
#include <cstdio>

#include "sw/io/text_output.hpp"

namespace rheosim::platform {

namespace {

// A time in whole picoseconds (SystemC's resolution here), as exact decimal text in `unit_ps`
// units: 36000 ps is "36.000" ns, "0.036000" us.
std::string exact(std::uint64_t ps, std::uint64_t unit_ps, int decimals) {
  char text[48];
  std::snprintf(text, sizeof text, "%llu.%0*llu", static_cast<unsigned long long>(ps / unit_ps),
                decimals, static_cast<unsigned long long>(ps % unit_ps));
  return text;
}

std::uint64_t picoseconds(const sc_core::sc_time& t) {
  return static_cast<std::uint64_t>(std::llround(t.to_seconds() * 1e12));
}

std::string hex(std::uint64_t v) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%llx", static_cast<unsigned long long>(v));
  return text;
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;
  }
  return q + "\"";
}

const char* response_text(tlm::tlm_response_status status) {
  switch (status) {
    case tlm::TLM_OK_RESPONSE:
      return "OK";
    case tlm::TLM_INCOMPLETE_RESPONSE:
      return "INCOMPLETE";
    case tlm::TLM_GENERIC_ERROR_RESPONSE:
      return "GENERIC_ERROR";
    case tlm::TLM_ADDRESS_ERROR_RESPONSE:
      return "ADDRESS_ERROR";
    case tlm::TLM_COMMAND_ERROR_RESPONSE:
      return "COMMAND_ERROR";
    case tlm::TLM_BURST_ERROR_RESPONSE:
      return "BURST_ERROR";
    case tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE:
      return "BYTE_ENABLE_ERROR";
  }
  return "UNKNOWN";
}

}  // namespace

bool TransactionTrace::is_chrome_json(const std::string& path) {
  return path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
}

TransactionTrace::TransactionTrace(const std::string& path, sc_core::sc_time from,
                                   sc_core::sc_time until, std::vector<Region> targets)
    : file_(path),
      json_(is_chrome_json(path)),
      from_(from),
      until_(until),
      targets_(std::move(targets)) {
  if (json_) {
    buffer_ =
        "{\"displayTimeUnit\": \"ns\", \"otherData\": {\"tool\": \"rheosim run\"},\n"
        "\"traceEvents\": [\n";
    event("{\"name\": \"process_name\", \"ph\": \"M\", \"pid\": 1, \"args\": {\"name\": \"soc\"}}");
  } else {
    buffer_ = "start_ns,initiator,target,command,address,length_bytes,latency_ns,response\n";
  }
}

TransactionTrace::~TransactionTrace() = default;  // unfinished: the writer removes its file

int TransactionTrace::track_id(const std::string& track) {
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (tracks_[i] == track) return static_cast<int>(i) + 1;
  tracks_.push_back(track);
  const int id = static_cast<int>(tracks_.size());
  event("{\"name\": \"thread_name\", \"ph\": \"M\", \"pid\": 1, \"tid\": " + std::to_string(id) +
        ", \"args\": {\"name\": " + quoted(track) + "}}");
  event("{\"name\": \"thread_sort_index\", \"ph\": \"M\", \"pid\": 1, \"tid\": " +
        std::to_string(id) + ", \"args\": {\"sort_index\": " + std::to_string(id) + "}}");
  return id;
}

void TransactionTrace::event(const std::string& json) {
  buffer_ += (first_event_ ? "" : ",\n") + json;
  first_event_ = false;
  flush_if_full();
}

void TransactionTrace::flush_if_full() {
  if (buffer_.size() < (1u << 16)) return;
  file_.write(buffer_);
  buffer_.clear();
}

void TransactionTrace::transaction(const std::string& initiator,
                                   const tlm::tlm_generic_payload& trans,
                                   const sc_core::sc_time& start, const sc_core::sc_time& end) {
  if (finished_ || !(start < until_ && end >= from_)) return;
  ++transactions_;
  const std::uint64_t address = trans.get_address();
  std::string target = "unmapped";
  for (const Region& r : targets_)
    if (address >= r.base && address - r.base < r.size) target = r.name;
  const char* command = trans.is_read() ? "read" : trans.is_write() ? "write" : "ignore";
  const std::uint64_t start_ps = picoseconds(start), latency_ps = picoseconds(end) - start_ps;
  const std::string response = response_text(trans.get_response_status());
  if (!json_) {
    buffer_ += exact(start_ps, 1000, 3) + "," + csv_field(initiator) + "," + csv_field(target) +
               "," + command + "," + hex(address) + "," + std::to_string(trans.get_data_length()) +
               "," + exact(latency_ps, 1000, 3) + "," + response + "\n";
    flush_if_full();
    return;
  }
  const int tid = track_id("bus: " + initiator);
  event("{\"name\": " + quoted(std::string(command) + " " + target) +
        ", \"cat\": \"bus\", \"ph\": \"X\", \"pid\": 1, \"tid\": " + std::to_string(tid) +
        ", \"ts\": " + exact(start_ps, 1000000, 6) + ", \"dur\": " + exact(latency_ps, 1000000, 6) +
        ", \"args\": {\"address\": " + quoted(hex(address)) + ", \"length_bytes\": " +
        std::to_string(trans.get_data_length()) + ", \"response\": " + quoted(response) + "}}");
}

void TransactionTrace::span(const std::string& track, const std::string& name,
                            const sc_core::sc_time& start, const sc_core::sc_time& end) {
  if (!json_ || finished_ || !(start < until_ && end > from_)) return;
  const int tid = track_id(track);
  event("{\"name\": " + quoted(name) + ", \"cat\": \"accelerator\", \"ph\": \"X\", \"pid\": 1, " +
        "\"tid\": " + std::to_string(tid) + ", \"ts\": " + exact(picoseconds(start), 1000000, 6) +
        ", \"dur\": " + exact(picoseconds(end) - picoseconds(start), 1000000, 6) + "}");
}

void TransactionTrace::finish() {
  if (finished_) return;
  finished_ = true;
  if (json_) buffer_ += "\n]}\n";
  file_.write(buffer_);
  buffer_.clear();
  file_.commit();
}

}  // namespace rheosim::platform
