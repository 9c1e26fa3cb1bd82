#include "platform/traffic_recorder.hpp"

namespace rheosim::platform {

TrafficRecorder::TrafficRecorder(const sc_core::sc_module_name& name)
    : sc_module(name), in("in"), out("out") {
  in.register_b_transport(this, &TrafficRecorder::b_transport);
  in.register_get_direct_mem_ptr(this, &TrafficRecorder::get_direct_mem_ptr);
  in.register_transport_dbg(this, &TrafficRecorder::transport_dbg);
  out.register_invalidate_direct_mem_ptr(this, &TrafficRecorder::invalidate_direct_mem_ptr);
}

void TrafficRecorder::b_transport(tlm::tlm_generic_payload& trans, sc_core::sc_time& delay) {
  const sc_core::sc_time start = sc_core::sc_time_stamp() + delay;
  out->b_transport(trans, delay);
  const sc_core::sc_time end = sc_core::sc_time_stamp() + delay;
  if (start < until_ && end > from_) spans_.push_back({start, end});
  if (trace_) trace_->pulse(transfer, start, sc_core::sc_time_stamp() + delay);
  if (transactions_) transactions_->transaction(initiator_, trans, start, end);
}

bool TrafficRecorder::get_direct_mem_ptr(tlm::tlm_generic_payload& trans, tlm::tlm_dmi& dmi) {
  return out->get_direct_mem_ptr(trans, dmi);
}

unsigned int TrafficRecorder::transport_dbg(tlm::tlm_generic_payload& trans) {
  return out->transport_dbg(trans);
}

void TrafficRecorder::invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) {
  in->invalidate_direct_mem_ptr(start, end);
}

}  // namespace rheosim::platform
