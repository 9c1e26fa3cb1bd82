#pragma once

#include <string>
#include <vector>

#include "platform/transaction_trace.hpp"
#include "tlm/trace_schedule.hpp"

#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>
#include <systemc>
#include <tlm>

namespace rheosim::platform {

// A pass-through on one initiator's path that remembers when each of its transfers was on
// the bus (arrival to completion, in modelled time), for traces. Recording is off by default
// and costs a comparison per transfer.
class TrafficRecorder : public sc_core::sc_module {
 public:
  const char* kind() const override { return "TrafficRecorder"; }
  struct Span {
    sc_core::sc_time start, end;
  };

  tlm_utils::simple_target_socket<TrafficRecorder> in;
  tlm_utils::simple_initiator_socket<TrafficRecorder> out;

  explicit TrafficRecorder(const sc_core::sc_module_name& name);

  void record_window(sc_core::sc_time from, sc_core::sc_time until) {
    from_ = from;
    until_ = until;
  }
  const std::vector<Span>& spans() const { return spans_; }
  // The structural model's trace: `transfer` is 1 while one of the initiator's transfers is on
  // the bus.
  void trace(tlmlib::TraceSchedule& schedule) {
    trace_ = &schedule;
    schedule.trace(transfer, transfer.name(), 1);
  }
  tlmlib::TraceSignal transfer{"transfer", tlmlib::TraceSignal::Shows::any};
  // The transaction trace (--tlm-trace): every transfer, named as `initiator`'s.
  void trace_transactions(TransactionTrace& trace, std::string initiator) {
    transactions_ = &trace;
    initiator_ = std::move(initiator);
  }

 private:
  void b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi);
  unsigned int transport_dbg(tlm::tlm_generic_payload& trans);
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);

  sc_core::sc_time from_ = sc_core::SC_ZERO_TIME, until_ = sc_core::SC_ZERO_TIME;
  std::vector<Span> spans_;
  tlmlib::TraceSchedule* trace_ = nullptr;
  TransactionTrace* transactions_ = nullptr;
  std::string initiator_;
};

}  // namespace rheosim::platform
