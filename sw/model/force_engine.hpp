#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sw/model/element_table.hpp"
#include "sw/model/force_accumulation.hpp"
#include "sw/util/thread_pool.hpp"

namespace rheosim {

// How the gather forms each point's internal force from its elements' terms.
enum class PointSumOrder {
  ascending,  // from +0, in ascending element index: the golden model's documented order
  balanced,   // pairwise tree over the terms in ascending element index (spatial fabric)
};

struct ForceEngineOptions {
  unsigned threads = 1;    // 1: the calling thread only
  bool allow_simd = true;  // AVX2 where the CPU has it; the scalar path gives the same bits
  PointSumOrder order = PointSumOrder::ascending;
  // Smaller tables run on the calling thread: their pass is over before threads would wake.
  std::size_t min_parallel_elements = 16384;
  // Where given: the table is already in the engine's visit order (permuted as
  // choose_engine_order's visit says), so the engine visits it as it is and the caller keeps
  // D and Ddot in that order too; each point's terms are still summed in ascending
  // summation_index[k] (the element's index in the caller's own table) instead of ascending k.
  // Must be a permutation of 0 .. K-1.
  const std::vector<std::uint32_t>* summation_index = nullptr;
  // Where set (with summation_index): the points, too, are numbered as choose_engine_order's
  // `point` says, so the engine keeps them as they are without looking for a better order.
  bool points_in_engine_order = false;
  // From this many bytes of D on, the AVX2 pass of a table visited in place stores D + dt Ddot
  // past the cache (ForceEngine::Tables::stream_next_damper_length). On this machine (32 MB
  // L3, 1 MB L2 a core) the golden model ran 5 % faster with D stored through the cache at
  // 20^3 and 30^3 (D 0.5 and 1.8 MB), and no faster at 40^3 (4.4 MB; slower on two threads).
  std::size_t min_streamed_damper_bytes = std::size_t{2} << 20;
};

// The numbering the engine works in: points in reverse Cuthill-McKee order where that brings an
// element's ends markedly closer (else as given), elements by their lower internal point.
// A caller that keeps its state in this numbering saves the engine a copy in and out per pass.
struct EngineOrder {
  std::vector<std::uint32_t> point;  // internal position -> caller's point id
  std::vector<std::uint32_t> visit;  // visit position -> caller's table index
};
EngineOrder choose_engine_order(const ElementTable& table, std::size_t points);

// The force pass in two passes, giving exactly the bits of the serial definition
// (scatter_element_forces) for any number of threads and either instruction set:
// 1. the element pass evaluates every element on its own (vectorised, split over threads),
//    writing its f e and Ddot;
// 2. the gather sums, per point and in the documented order, the terms of its elements (split
//    over threads by point): the per-point adder network of the paper's Fig. 4.
// Points are stored internally in reverse Cuthill-McKee order and elements visited in the order
// of their points, so a shuffled mesh reads memory as an ordered one does; every value comes
// and goes in the caller's numbering.
class ForceEngine {
 public:
  ForceEngine(const ElementTable& table, std::size_t points, const ForceEngineOptions& options);
  ~ForceEngine();
  ForceEngine(const ForceEngine&) = delete;
  ForceEngine& operator=(const ForceEngine&) = delete;

  // The semi-implicit Euler step's D + dt Ddot (advance_damper_length), formed by the engine's
  // threads: in the element pass where its stores fall in order (saving a pass over the
  // elements' arrays), else in table order right after it. `next` gets one value per element
  // in table order; `sum` is set to a sum of them (in no fixed order: it only tells whether all
  // are finite).
  struct DamperAdvance {
    double dt_s = 0.0;
    double* next = nullptr;
    double sum = 0.0;
  };

  // x, v, force: 3 reals per point in the caller's point numbering; damper_length and
  // damper_rate: one per element in table order. Writes every point's force and every
  // element's rate (and advance->next where given). damper_rate may be null where the caller
  // needs only the update: a step of semi-implicit Euler then saves a stream of stores.
  PassExtremes evaluate(const double* x, const double* v, const double* damper_length,
                        double* force, double* damper_rate, DamperAdvance* advance = nullptr);

  bool uses_simd() const { return simd_; }
  unsigned threads() const { return pool_ ? pool_->threads() : 1; }
  // The engine's threads, for the caller's own per-point and per-element work between passes
  // (nullptr where the engine runs on the calling thread alone).
  ThreadPool* pool() const { return pool_.get(); }

  // The element pass over visit positions [begin, end), for the instruction-set variants.
  struct Tables;

 private:
  // The element pass over visit positions [begin, end) of the given chunk.
  void element_pass(std::size_t chunk, std::size_t begin, std::size_t end,
                    const double* damper_length, double* damper_rate, PassExtremes& seen,
                    double& next_sum) const;
  std::size_t chunk_of(std::size_t q) const;  // the element-pass chunk of visit position q
  // Where each chunk keeps its terms (Tables::TermPlace), once the chunks and their groups are
  // known.
  void place_terms(const std::vector<std::uint32_t>& group_first);
  void gather_groups(const std::uint32_t* groups, std::size_t count, double* force) const;
  void gather_tree(std::size_t begin, std::size_t end, double* force) const;

  std::unique_ptr<Tables> tables_;
  std::unique_ptr<ThreadPool> pool_;
  bool simd_ = false;
  PointSumOrder order_;
  std::vector<PassExtremes> chunk_extremes_;
  std::vector<double> chunk_next_sum_;    // a cache line (8 reals) per chunk
  std::vector<double> rate_scratch_;      // the rates a separate update needs, if not kept
  std::vector<std::size_t> chunk_begin_;  // element-pass chunks, one per thread, and the end
};

}  // namespace rheosim
