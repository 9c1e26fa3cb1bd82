#pragma once

// The engine's internal tables, shared by its scalar and AVX2 element passes.

#include <cstdint>
#include <vector>

#include "sw/model/force_engine.hpp"

namespace rheosim {

struct ForceEngine::Tables {
  std::size_t points = 0, elements = 0;
  // The caller's point numbering is kept where it is already local (a generated lattice's
  // is); the elements stay in table order where that is already the visit order.
  bool points_in_place = false;
  bool in_place = false;                   // elements: visit position q is table index q
  std::vector<std::uint32_t> point_order;  // internal position -> caller's point id
  // Per visit position q, elements ordered by their lower internal point.
  std::vector<std::int32_t> start3, end3;  // 3 * internal point index of each end
  std::vector<std::int32_t> element;       // table index
  std::vector<std::int32_t> material4;     // 4 * material index (4 reals a material)
  bool one_material = false;               // every element has material4[0]
  std::vector<double> natural_length;
  // The AVX2 pass reads a point's (x, y, z) as four reals, the fourth (the next point's x)
  // unused; masked loads, which read no further, are slower. Only the point stored last has
  // nothing after it: the quads of visit positions (q / 4) with an element there, ascending,
  // take masked loads.
  std::vector<std::uint32_t> last_point_quads;
  std::vector<double> materials;  // k1, c1, c2, 1 / (c1 + c2) per material
  // Per internal point, its elements in ascending table index: (q << 1) | (1 if the end).
  std::vector<std::uint32_t> incidence_start, incidence;
  // The same lists for groups of kGroup consecutive internal points, interleaved so that the
  // group's chains advance together: entry j of lane l at group_start[g] + j * kGroup + l.
  // An entry is 4 * slot of the term (the index of its first real in `term`), plus kEndEntry
  // where the point is the element's end (+f e), 0 where it is the start (-f e). Both parts
  // then come out of the entry with a single AND each, and each serves as a scaled index:
  // the term's at term[e & ~3], and its sign mask (for the start, the sign bits of x, y and z)
  // at the reals kSignMasks[e & 3 ...]. Shorter lists are padded with the zero term after the
  // last slot, taken as a start: f - (+0) = f for every f.
  static constexpr std::size_t kGroup = 4;
  static constexpr std::uint32_t kEndEntry = 3;
  std::vector<std::uint32_t> group_start, group_entry;
  std::vector<std::uint32_t> group_last;  // the largest visit position a group reads
  // Per chunk of the element pass (one per thread): the groups whose terms all come from it,
  // by their last position, gathered while the chunk's terms are still in cache; then the
  // groups that straddle chunks, gathered after all chunks.
  std::vector<std::vector<std::uint32_t>> chunk_groups;
  std::vector<std::uint32_t> straddling_groups;
  // Where the element pass leaves visit position q's f e: term[4 s .. 4 s + 2] for the slot s
  // of q in its chunk. A term is read only by the gathers of its element's two points; where
  // the visit order is local they come soon after it is written, so a chunk keeps all but its
  // first `head` terms in a ring of ring_mask + 1 records (a power of two) that stays in cache.
  // One slot per element instead goes out to memory and back every pass on large lattices.
  // The head's terms stay until the pass ends, for the groups that straddle chunks; a chunk
  // without a ring is all head, and then slot s is q.
  struct TermPlace {
    std::size_t begin = 0, head = 0, head_base = 0, ring_base = 0, ring_mask = 0;
    std::size_t slot(std::size_t q) const {
      const std::size_t offset = q - begin;
      return offset < head ? head_base + offset : ring_base + ((offset - head) & ring_mask);
    }
  };
  std::vector<TermPlace> term_place;  // per chunk of the element pass
  std::size_t term_slots = 0;         // then one more, a zero, for the padding
  // The element pass goes through a chunk in blocks of this many elements (a multiple of the
  // vector width), and after each gathers the chunk's groups whose last term it has written.
  static constexpr std::size_t kBlock = 2048;
  // Positions and velocities in internal order (unless in place), the terms, and this
  // evaluation's inputs.
  mutable std::vector<double> x_copy, v_copy;
  // A record per slot: f e and a zero that pads it to 32 bytes (separate x, y and z arrays
  // made every store 4K-alias the others).
  mutable std::vector<double> term;
  mutable const double* x = nullptr;
  mutable const double* v = nullptr;
  // The fused D + dt Ddot of this evaluation, per table index (none where null).
  mutable double* next_damper_length = nullptr;
  mutable double dt_s = 0.0;
  // Whether the element pass forms D + dt Ddot itself: only where its stores by table index
  // fall on few cache lines. In a shuffled table each would be a cache miss of its own, and a
  // separate pass in table order after the element pass is faster.
  bool fuse_advance = true;
  // Whether the AVX2 pass stores the new damper lengths past the cache: on large tables, where
  // D is mostly gone from the cache before the next step reads it, and streamed it neither
  // evicts the term ring nor costs a read of the line it fills. On smaller ones, stored
  // through the cache, D is still there for the next step (and for any reader right after
  // this one). The size between is measured, not derived
  // (ForceEngineOptions::min_streamed_damper_bytes).
  bool stream_next_damper_length = false;
};

// The AVX2 element pass over visit positions [begin, end) of the chunk `place` belongs to, with
// begin and end multiples of 4 from the chunk's start
// (force_engine_avx2.cpp, marked RHEOSIM_TARGET_AVX2; call only where the CPU has it).
// Adds the new damper lengths (if any) to next_sum.
void element_pass_avx2(const ForceEngine::Tables& t, const ForceEngine::Tables::TermPlace& place,
                       std::size_t begin, std::size_t end, const double* damper_length,
                       double* damper_rate, PassExtremes& seen, double& next_sum);

// The gather of groups[0 .. count) with a point's (x, y, z) sum in one AVX2 register: the same
// adds in the same order as ForceEngine::gather_groups, one instruction for three.
void gather_groups_avx2(const ForceEngine::Tables& t, const std::uint32_t* groups,
                        std::size_t count, double* force);

}  // namespace rheosim
