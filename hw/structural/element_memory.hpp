#pragma once

// The element memory: the records (start, end, material, L) and the damper lengths D, read by
// the issue stage and written back by the element units (D + dt Ddot and Ddot). D is
// double-buffered by step (docs/microarchitecture.md, "Element memory and a table beyond local
// memory"). A table beyond local memory stays in DRAM: the memory is then an on-chip double
// buffer of two chunks that the DMA streamer fills and empties.

#include <cstdint>
#include <vector>

#include <systemc>

#include "hw/datapath/circuits.hpp"
#include "hw/structural/pass_record.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

class ElementSourceIf : public virtual sc_core::sc_interface {
 public:
  // Element k can be read in `cycle`: the table is local, or k's chunk has arrived.
  virtual bool available(std::uint32_t k, std::int64_t cycle) const = 0;
  // Element k's record (start, end, material, L), into the issue stage's head register.
  virtual void read_record(std::uint32_t k, ElementOperands& into) = 0;
  // Its D as step `step` of the RUN reads it, in the cycle it issues.
  virtual Word read_damper(std::uint32_t k, std::size_t step) = 0;
};

class ElementStateIf : public virtual sc_core::sc_interface {
 public:
  // A unit's result for element k leaves: D + dt Ddot (in a RUN) and Ddot are written back,
  // and the circuit's faults reach the error register.
  virtual void write_back(std::uint32_t k, std::size_t step, const ElementResult& result) = 0;
};

// The DMA streamer's side of the double buffer.
class ChunkBufferIf : public virtual sc_core::sc_interface {
 public:
  // Chunk c's bytes have arrived (D's only in a RUN): readable from `ready_cycle`.
  virtual void fill(std::uint32_t chunk, std::vector<std::uint8_t>&& records,
                    std::vector<std::uint8_t>&& damper, std::int64_t ready_cycle) = 0;
  // Chunk c is used up (in a RUN every result written back, in EVALUATE every element read):
  // its half can take chunk c + 2 once its D is written back.
  virtual bool used_up(std::uint32_t chunk) const = 0;
  virtual const sc_core::sc_event& used_up_event() const = 0;
  // Chunk c's D + dt Ddot as table words, for its write-back.
  virtual void write_back_bytes(std::uint32_t chunk, std::vector<std::uint8_t>& bytes) = 0;
};

class ElementMemory : public sc_core::sc_module,
                      public ElementSourceIf,
                      public ElementStateIf,
                      public ChunkBufferIf {
 public:
  sc_core::sc_export<ElementSourceIf> source;
  sc_core::sc_export<ElementStateIf> state;
  sc_core::sc_export<ChunkBufferIf> buffer;

  ElementMemory(const sc_core::sc_module_name& name, PassFaults& faults);
  const char* kind() const override { return "ElementMemory"; }

  // LOAD. `chunk_elements` > 0: the table is streamed in chunks of that many elements.
  void load(DatapathCircuits& circuits, std::size_t elements, std::uint32_t chunk_elements);
  bool streamed() const { return chunk_ > 0; }
  std::uint32_t chunk_elements() const { return chunk_; }
  std::uint32_t chunks() const;
  // A pass starts; `advance`: a RUN's steps, which write D + dt Ddot.
  void begin_pass(bool advance);

  bool available(std::uint32_t k, std::int64_t cycle) const override;
  void read_record(std::uint32_t k, ElementOperands& into) override;
  Word read_damper(std::uint32_t k, std::size_t step) override;
  void write_back(std::uint32_t k, std::size_t step, const ElementResult& result) override;

  void fill(std::uint32_t chunk, std::vector<std::uint8_t>&& records,
            std::vector<std::uint8_t>&& damper, std::int64_t ready_cycle) override;
  bool used_up(std::uint32_t chunk) const override;
  const sc_core::sc_event& used_up_event() const override { return used_up_; }
  void write_back_bytes(std::uint32_t chunk, std::vector<std::uint8_t>& bytes) override;

  // Trace (a streamed table): the chunk each half holds, plus one (0: none).
  tlmlib::TraceSignal half0{"half0"}, half1{"half1"};
  bool tracing = false;

 private:
  struct Half {
    std::int64_t chunk = -1;  // the chunk it holds
    std::int64_t ready_cycle = -1;
    std::vector<std::uint8_t> records, damper;
    std::vector<Word> damper_next;                 // written back by the units
    std::uint32_t first = 0, count = 0, left = 0;  // elements, and results (reads) still due
  };
  Half& half_of(std::uint32_t k) { return halves_[(k / chunk_) % 2]; }
  const Half& half_of(std::uint32_t k) const { return halves_[(k / chunk_) % 2]; }

  PassFaults& faults_;
  DatapathCircuits* circuits_ = nullptr;
  std::size_t elements_ = 0;
  std::uint32_t chunk_ = 0;  // 0: local
  bool advance_ = false;
  Half halves_[2];
  sc_core::sc_event used_up_;
};

}  // namespace rheosim::hw::structural
