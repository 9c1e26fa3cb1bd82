#pragma once

// The datapath's local memories and its circuits one operation at a time, for the structural
// model (hw/structural): its element units, accumulator banks and node-update unit carry the
// words below in their registers and compute with these functions on the cycle the hardware
// would, in the configured number format. The zero-time passes of Datapath (the analytic model)
// compute the same operations on whole tables.

#include <cstdint>
#include <vector>

#include "hw/datapath/datapath.hpp"

namespace rheosim::hw {

// A value in the datapath's number format: the bits of a double (float64), of a float (float32,
// in the low 32 bits) or a fixed-point raw integer (two's complement).
using Word = std::uint64_t;

// What the issue stage reads for one element and hands to a unit: its record from the element
// memory, its D and both points from the point memory.
struct ElementOperands {
  std::uint32_t element = 0;  // table position
  std::uint32_t start = 0, end = 0, material = 0;
  Word natural_length = 0, damper_length = 0;
  Word x_start[3] = {}, v_start[3] = {}, x_end[3] = {}, v_end[3] = {};
};

// What a unit's last stage holds for one element.
struct ElementResult {
  Word force[3] = {};    // f e: subtracted at the start point, added at the end point
  Word damper_rate = 0;  // Ddot
  Word damper_next = 0;  // D + dt Ddot
  // The element circuit's verdict: collapsed, D out of (0, l), or (overflow = error) a
  // saturation; device::ErrorCode::none otherwise.
  ComputeStatus status;
  // D + dt Ddot is not finite, or (overflow = error) saturated: the node update's failure,
  // named after the points' (the analytic datapath updates D after the points).
  ComputeStatus damper_status;
};

// What an element circuit simulated as RTL reports beside its words (hw/rtl/verilog_emitter.hpp):
// its three checks and, per signal class, whether any of its operations saturated.
struct ElementCircuitFlags {
  bool collapsed = false, damper_positive = false, voigt_positive = false;
  bool saturated_intermediate = false, saturated_force = false, saturated_damper_length = false;
};

// One point's update as the node-update unit's lane forms it (written back later).
struct PointUpdate {
  Word x[3] = {}, v[3] = {};
  ComputeStatus status;  // non-finite state, or a saturation with overflow = error
};

class DatapathCircuits {
 public:
  virtual ~DatapathCircuits() = default;

  // Element memory: the record of element k, and its D of the state that step `step` of the
  // current RUN reads (D is double-buffered by step: step j reads one half and writes the
  // other). commit_damper(n) makes the D that n completed steps wrote the current one.
  virtual void read_element(std::uint32_t k, ElementOperands& into) const = 0;
  virtual Word damper(std::uint32_t k, std::size_t step) const = 0;
  virtual void write_damper(std::uint32_t k, std::size_t step, Word value) = 0;
  virtual void write_damper_rate(std::uint32_t k, Word value) = 0;
  virtual void commit_damper(std::size_t steps) = 0;

  // Point memory.
  virtual void read_point(std::uint32_t p, Word x[3], Word v[3]) const = 0;
  virtual void write_point(std::uint32_t p, const Word x[3], const Word v[3]) = 0;

  // The element circuit on the operands a unit carried; with `advance` it also forms
  // D + dt Ddot (a RUN's step; EVALUATE leaves D alone). Counts its saturations.
  virtual void evaluate(const ElementOperands& in, bool advance, ElementResult& out) = 0;

  // Fixed point, for an element circuit simulated as RTL (accelerator.element_circuit =
  // "verilated"): its constant operands as it takes them (material m's k1, c1, c2,
  // 1/(c1 + c2), then dt and the collapse length), and the verdict on its result from its
  // flags, its saturations counted as evaluate() counts them (`advance`: D + dt Ddot's too).
  // The other formats have no RTL: they throw std::logic_error.
  virtual void element_constants(std::uint32_t material, Word out[6]) const;
  virtual void judge_element(std::uint32_t element, bool advance, const ElementCircuitFlags& flags,
                             ElementResult& out);

  // A bank's read-modify-write: sum -/+ term into the accumulator format (`first`: the point's
  // first update, from +0); sets `saturated` where a fixed-point sum saturated.
  virtual void accumulate(Word sum[3], const Word term[3], bool subtract, bool first,
                          bool& saturated) const = 0;
  // The spatial fabric's balanced adder networks: a term (negated for the start point) as a
  // partial sum, and the sum of two partial sums, both in the accumulator format.
  virtual void term_to_sum(const Word term[3], bool negate, Word out[3], bool& saturated) const = 0;
  virtual void add_sums(const Word a[3], const Word b[3], Word out[3], bool& saturated) const = 0;
  // Accumulator memory (the internal forces every reader of the pass sees).
  virtual void read_sum(std::uint32_t p, Word sum[3]) const = 0;
  virtual void write_sum(std::uint32_t p, const Word sum[3]) = 0;
  // A point's sum of the pass saturated: counted once per point and pass, and with
  // overflow = error the failure naming the point.
  virtual ComputeStatus note_sum_saturation(std::uint32_t p) = 0;

  // The node-update lane for point p in step `drive_step` of the RUN, from its position x,
  // velocity v and sum: its new position and velocity (fixed points keep theirs, driven ones
  // follow the drive table). Counts its saturations.
  virtual void update_point(std::uint32_t p, std::size_t drive_step, bool driving, const Word x[3],
                            const Word v[3], const Word sum[3], PointUpdate& out) = 0;

  // A streamed table's chunk as the DMA fetched it (device_abi.hpp records; D as table words):
  // element k's record and D from the bytes of the chunk that starts at element `first`.
  virtual void decode_element(const std::vector<std::uint8_t>& records, std::uint32_t first,
                              std::uint32_t k, ElementOperands& into) const = 0;
  virtual Word decode_damper(const std::vector<std::uint8_t>& damper, std::uint32_t first,
                             std::uint32_t k) const = 0;
  // Appends D words to a chunk's write-back bytes.
  virtual void encode_damper(Word value, std::vector<std::uint8_t>& bytes) const = 0;

  // The probe capture (positions before the node update, this pass's internal forces) from the
  // memories, and of point p from its words, for streaming overlap, where no moment holds one
  // step's whole state.
  virtual void capture_probes() = 0;
  virtual void capture_probe_point(std::uint32_t p, const Word x[3], const Word sum[3]) = 0;
  // The words as doubles, for the verification hooks.
  virtual double position_value(Word w) const = 0;
  virtual double velocity_value(Word w) const = 0;
  virtual double damper_value(Word w) const = 0;
  virtual double sum_value(Word w) const = 0;
  virtual double rate_value(Word w) const = 0;
};

}  // namespace rheosim::hw
