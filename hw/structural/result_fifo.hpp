#pragma once

// An element unit's result FIFO (docs/microarchitecture.md, "Result FIFOs and crossbar"): F
// entries (0: unbounded), one writer (its unit, at most one result a cycle) and one reader (the
// crossbar). A result written in cycle t is visible to the crossbar from cycle t + 1; the
// crossbar pops before the unit writes in a cycle, so the unit's room check sees that cycle's
// pops.

#include <cstdint>

#include <systemc>

#include "hw/datapath/circuits.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/ring.hpp"
#include "tlm/trace_schedule.hpp"

namespace rheosim::hw::structural {

// An element's result on its way from its unit to the banks.
struct UnitResult {
  ElementResult numbers;
  std::uint32_t element = 0, start = 0, end = 0;
  std::uint64_t sequence = 0;  // its place in the issue stream: the crossbar serves oldest first
  std::size_t step = 0;        // the step of the RUN it belongs to (0 without overlap)
  std::int64_t written = 0;    // the cycle its unit wrote it
  bool start_granted = false, end_granted = false;
  // Under scoreboard control: the cycles the issue stage reserved for its two updates.
  std::int64_t reserved_start = -1, reserved_end = -1;
};

class ResultFifoWriteIf : public virtual sc_core::sc_interface {
 public:
  // An entry is free now (after this cycle's pops).
  virtual bool has_room() const = 0;
  virtual void write(const UnitResult& result) = 0;
  // The entry written last, for a writer that completes its numbers later in the same cycle
  // (before any reader sees it).
  virtual UnitResult& newest() = 0;
};

class ResultFifoReadIf : public virtual sc_core::sc_interface {
 public:
  // Results visible in `cycle` (written before it), oldest first.
  virtual std::size_t visible(std::int64_t cycle) const = 0;
  virtual UnitResult& at(std::size_t i) = 0;
  virtual void pop() = 0;
};

// A hierarchical channel: a module with no process of its own, whose state its writer and
// reader change through the two interfaces.
class ResultFifo : public sc_core::sc_module, public ResultFifoWriteIf, public ResultFifoReadIf {
 public:
  sc_core::sc_export<ResultFifoWriteIf> in;
  sc_core::sc_export<ResultFifoReadIf> out;

  ResultFifo(const sc_core::sc_module_name& name, std::uint32_t depth)
      : sc_module(name), in("in"), out("out"), depth_(depth) {
    in.bind(*this);
    out.bind(*this);
  }
  const char* kind() const override { return "ResultFifo"; }

  // The crossbar's process, woken by every write.
  void set_reader(PhaseProcess& reader) { reader_ = &reader; }

  bool has_room() const override { return depth_ == 0 || entries_.size() < depth_; }
  void write(const UnitResult& result) override {
    if (!has_room())
      SC_REPORT_ERROR("rheosim/structural", (std::string(name()) + ": written while full").c_str());
    entries_.push_back(result);
    note_fill();
    if (reader_) reader_->wake();
  }
  UnitResult& newest() override { return entries_.back(); }
  std::size_t visible(std::int64_t cycle) const override {
    // Written in cycle order: only the newest can be too new.
    std::size_t n = entries_.size();
    while (n > 0 && entries_[n - 1].written >= cycle)
      --n;
    return n;
  }
  UnitResult& at(std::size_t i) override { return entries_[i]; }
  void pop() override {
    entries_.pop_front();
    note_fill();
  }

  std::size_t occupancy() const { return entries_.size(); }
  std::size_t peak_occupancy() const { return peak_; }
  void clear() {
    entries_.clear();
    peak_ = 0;
  }

  // Trace: results held.
  tlmlib::TraceSignal fill{"fill"};
  bool tracing = false;

 private:
  void note_fill() {
    if (entries_.size() > peak_) peak_ = entries_.size();
    if (tracing) fill.write(entries_.size());
  }

  std::uint32_t depth_;
  Ring<UnitResult> entries_;
  std::size_t peak_ = 0;
  PhaseProcess* reader_ = nullptr;
};

}  // namespace rheosim::hw::structural
