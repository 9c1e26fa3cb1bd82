#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <systemc>
#include <tlm>

#include "sw/io/output_file.hpp"

namespace rheosim::platform {

// The bus's transactions in a window of modelled time, written as they complete, in one of two
// well-known formats chosen by the file's name:
//   - CSV (any name but *.json): start_ns,initiator,target,command,address,length_bytes,
//     latency_ns,response, one row per transaction (a burst of an initiator that splits its
//     transfers is one row per burst);
//   - Chrome trace-event JSON (*.json), which Perfetto (ui.perfetto.dev) and chrome://tracing
//     open as a timeline: a track per initiator with each transaction as a span, and a track of
//     the accelerator's phases and commands.
// Rows come in the order the transactions completed: under temporal decoupling an initiator may
// run up to a quantum ahead of the other, so start times can step back by that much. The file
// follows the output rule (written as it goes to a temporary file, renamed by finish()).
class TransactionTrace {
 public:
  struct Region {
    std::uint64_t base, size;
    std::string name;
  };
  // Throws std::runtime_error naming the file if it cannot be created.
  TransactionTrace(const std::string& path, sc_core::sc_time from, sc_core::sc_time until,
                   std::vector<Region> targets);
  ~TransactionTrace();

  static bool is_chrome_json(const std::string& path);

  // A transaction of `initiator` that was on the bus from `start` to `end`.
  void transaction(const std::string& initiator, const tlm::tlm_generic_payload& trans,
                   const sc_core::sc_time& start, const sc_core::sc_time& end);
  // A span of the accelerator (JSON only: a phase or a command), on track `track`.
  void span(const std::string& track, const std::string& name, const sc_core::sc_time& start,
            const sc_core::sc_time& end);
  // Completes the file. Throws std::runtime_error naming it if it cannot be written.
  void finish();
  std::uint64_t transactions() const { return transactions_; }

 private:
  int track_id(const std::string& track);
  void event(const std::string& json);
  void flush_if_full();

  AtomicFileWriter file_;
  bool json_;
  sc_core::sc_time from_, until_;
  std::vector<Region> targets_;
  std::vector<std::string> tracks_;
  std::string buffer_;
  bool first_event_ = true, finished_ = false;
  std::uint64_t transactions_ = 0;
};

}  // namespace rheosim::platform
