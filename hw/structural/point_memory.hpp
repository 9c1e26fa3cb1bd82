#pragma once

// The point memory (positions and velocities): R read ports a cycle for the issue stage, and a
// port of the node-update unit that reads a point and writes it back. With streaming overlap
// it also knows, per point, how many node updates of the RUN have been written, which is what
// an element of the next step waits for.

#include <cstdint>
#include <vector>

#include <systemc>

#include "hw/datapath/circuits.hpp"

namespace rheosim::hw::structural {

class PointReadIf : public virtual sc_core::sc_interface {
 public:
  // An element's two reads fit in the ports left in `cycle`.
  virtual bool can_read_pair(std::int64_t cycle) const = 0;
  // Reads both points of an element in `cycle` into its operands (takes two ports).
  virtual void read_pair(std::int64_t cycle, ElementOperands& into) = 0;
  // Point p holds its node update of the step before `step` of the RUN.
  virtual bool updated(std::uint32_t p, std::size_t step) const = 0;
};

class PointUpdateIf : public virtual sc_core::sc_interface {
 public:
  virtual void read(std::uint32_t p, Word x[3], Word v[3]) const = 0;
  virtual void write(std::uint32_t p, const Word x[3], const Word v[3]) = 0;
};

class PointMemory : public sc_core::sc_module, public PointReadIf, public PointUpdateIf {
 public:
  sc_core::sc_export<PointReadIf> read_port;
  sc_core::sc_export<PointUpdateIf> update_port;

  PointMemory(const sc_core::sc_module_name& name, std::uint32_t read_ports)
      : sc_module(name), read_port("read_port"), update_port("update_port"), ports_(read_ports) {
    read_port.bind(*this);
    update_port.bind(*this);
  }
  const char* kind() const override { return "PointMemory"; }

  void load(DatapathCircuits& circuits, std::size_t points) {
    circuits_ = &circuits;
    updates_.assign(points, 0);
  }
  // A RUN (or pass) starts: no node update written yet.
  void begin_run() {
    std::fill(updates_.begin(), updates_.end(), 0);
    cycle_ = -1;
  }

  bool can_read_pair(std::int64_t cycle) const override {
    const std::uint32_t used = cycle == cycle_ ? used_ : 0;
    return ports_ == 0 || used + 2 <= ports_;
  }
  void read_pair(std::int64_t cycle, ElementOperands& into) override {
    if (cycle != cycle_) cycle_ = cycle, used_ = 0;
    used_ += 2;
    reads_ += 2;
    circuits_->read_point(into.start, into.x_start, into.v_start);
    circuits_->read_point(into.end, into.x_end, into.v_end);
  }
  bool updated(std::uint32_t p, std::size_t step) const override { return updates_[p] >= step; }

  void read(std::uint32_t p, Word x[3], Word v[3]) const override {
    circuits_->read_point(p, x, v);
  }
  void write(std::uint32_t p, const Word x[3], const Word v[3]) override {
    circuits_->write_point(p, x, v);
    ++updates_[p];
  }

  std::uint64_t reads() const { return reads_; }

 private:
  std::uint32_t ports_;  // 0: never limiting
  DatapathCircuits* circuits_ = nullptr;
  std::int64_t cycle_ = -1;
  std::uint32_t used_ = 0;
  std::vector<std::uint32_t> updates_;  // node updates of each point written this RUN
  std::uint64_t reads_ = 0;
};

}  // namespace rheosim::hw::structural
