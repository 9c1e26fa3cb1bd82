#include "hw/structural/element_memory.hpp"

#include <string>

namespace rheosim::hw::structural {

ElementMemory::ElementMemory(const sc_core::sc_module_name& name, PassFaults& faults)
    : sc_module(name), source("source"), state("state"), buffer("buffer"), faults_(faults) {
  source.bind(*this);
  state.bind(*this);
  buffer.bind(*this);
}

void ElementMemory::load(DatapathCircuits& circuits, std::size_t elements,
                         std::uint32_t chunk_elements) {
  circuits_ = &circuits;
  elements_ = elements;
  chunk_ = chunk_elements;
}

std::uint32_t ElementMemory::chunks() const {
  if (chunk_ == 0) return 0;
  return static_cast<std::uint32_t>((elements_ + chunk_ - 1) / chunk_);
}

void ElementMemory::begin_pass(bool advance) {
  advance_ = advance;
  for (Half& h : halves_)
    h = Half{};
  if (tracing) half0.write(0), half1.write(0);
}

bool ElementMemory::available(std::uint32_t k, std::int64_t cycle) const {
  if (chunk_ == 0) return true;
  const Half& h = half_of(k);
  return h.chunk == k / chunk_ && h.ready_cycle >= 0 && h.ready_cycle <= cycle;
}

void ElementMemory::read_record(std::uint32_t k, ElementOperands& into) {
  if (chunk_ == 0) return circuits_->read_element(k, into);
  const Half& h = half_of(k);
  circuits_->decode_element(h.records, h.first, k, into);
}

Word ElementMemory::read_damper(std::uint32_t k, std::size_t step) {
  if (chunk_ == 0) return circuits_->damper(k, step);
  Half& h = half_of(k);
  // EVALUATE takes D from the state the host sent (local), a RUN's step from the chunk.
  if (advance_) return circuits_->decode_damper(h.damper, h.first, k);
  if (--h.left == 0) used_up_.notify();
  return circuits_->damper(k, step);
}

void ElementMemory::write_back(std::uint32_t k, std::size_t step, const ElementResult& result) {
  faults_.element(result.status, step);
  circuits_->write_damper_rate(k, result.damper_rate);
  if (!advance_) return;
  faults_.damper(result.damper_status, step);
  // A streamed table's D goes back to DRAM with its chunk. The datapath's copy of D is kept as
  // well: it is the state the lock-step checker and STORE read (no bus time: not hardware).
  circuits_->write_damper(k, step, result.damper_next);
  if (chunk_ == 0) return;
  Half& h = half_of(k);
  h.damper_next[k - h.first] = result.damper_next;
  if (--h.left == 0) used_up_.notify();
}

void ElementMemory::fill(std::uint32_t chunk, std::vector<std::uint8_t>&& records,
                         std::vector<std::uint8_t>&& damper, std::int64_t ready_cycle) {
  Half& h = halves_[chunk % 2];
  if (h.chunk >= 0 && h.left > 0)
    SC_REPORT_ERROR("rheosim/structural",
                    (std::string(name()) + ": chunk " + std::to_string(chunk) +
                     " filled into a half still in use")
                        .c_str());
  h.chunk = chunk;
  h.first = chunk * chunk_;
  h.count = static_cast<std::uint32_t>(
      std::min<std::size_t>(chunk_, elements_ - static_cast<std::size_t>(h.first)));
  h.left = h.count;
  h.ready_cycle = ready_cycle;
  h.records = std::move(records);
  h.damper = std::move(damper);
  h.damper_next.assign(h.count, 0);
  if (tracing) (chunk % 2 == 0 ? half0 : half1).write(chunk + 1);
}

bool ElementMemory::used_up(std::uint32_t chunk) const {
  const Half& h = halves_[chunk % 2];
  return h.chunk == chunk && h.left == 0;
}

void ElementMemory::write_back_bytes(std::uint32_t chunk, std::vector<std::uint8_t>& bytes) {
  const Half& h = halves_[chunk % 2];
  bytes.clear();
  for (Word w : h.damper_next)
    circuits_->encode_damper(w, bytes);
}

}  // namespace rheosim::hw::structural
