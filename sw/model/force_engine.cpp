#include "sw/model/force_engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "sw/model/force_engine_tables.hpp"
#include "sw/model/point_order.hpp"
#include "sw/model/point_update.hpp"
#include "sw/util/cpu_features.hpp"

namespace rheosim {

namespace {

// Orders the streaming (non-temporal) stores before every later store: these stores are
// weakly ordered, so the ones that publish a chunk's end to the other threads could otherwise
// overtake them.
void store_fence() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_sfence();
#endif
}

// The mean distance between an element's two ends in a point numbering (rank).
double mean_span(const ElementTable& table, const std::vector<std::uint32_t>& rank) {
  double span = 0.0;
  for (const ElementRecord& e : table.elements)
    span += std::abs(static_cast<double>(rank[e.start]) - static_cast<double>(rank[e.end]));
  return table.size() ? span / static_cast<double>(table.size()) : 0.0;
}

// Internal position -> caller's point id.
std::vector<std::uint32_t> choose_point_order(const ElementTable& table, std::size_t points) {
  // Renumber the points only where that brings an element's ends markedly closer.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(table.size());
  for (const ElementRecord& e : table.elements)
    edges.emplace_back(e.start, e.end);
  std::vector<std::uint32_t> identity(points);
  std::iota(identity.begin(), identity.end(), 0u);
  std::vector<std::uint32_t> order = reverse_cuthill_mckee(points, edges);
  const std::vector<std::uint32_t> rank = inverse_permutation(order);
  return 2.0 * mean_span(table, rank) > mean_span(table, identity) ? identity : order;
}

}  // namespace

EngineOrder choose_engine_order(const ElementTable& table, std::size_t points) {
  const std::size_t K = table.size();
  EngineOrder order;
  order.point = choose_point_order(table, points);
  const std::vector<std::uint32_t> rank = inverse_permutation(order.point);
  // Visit elements in the order of their lower internal point, so that consecutive elements
  // read neighbouring points and each point's terms are complete soon after its first one (a
  // generated lattice lists all edges before the diagonals); then by their upper point and
  // only then by table index, so that two tables of the same elements in different orders
  // (a scenario's and a device's) are visited in the same sequence.
  // A counting sort by the lower point (in ascending table index within each), then each
  // point's few elements by their upper point, keeping that order among equals.
  std::vector<std::uint32_t> lower(K), upper(K), first(points + 1, 0);
  for (std::size_t k = 0; k < K; ++k) {
    const std::uint32_t a = rank[table.elements[k].start], b = rank[table.elements[k].end];
    lower[k] = std::min(a, b), upper[k] = std::max(a, b);
    ++first[lower[k] + 1];
  }
  for (std::size_t i = 0; i < points; ++i)
    first[i + 1] += first[i];
  order.visit.resize(K);
  std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
  for (std::uint32_t k = 0; k < K; ++k)
    order.visit[fill[lower[k]]++] = k;
  for (std::size_t i = 0; i < points; ++i)
    std::stable_sort(order.visit.begin() + first[i], order.visit.begin() + first[i + 1],
                     [&](std::uint32_t a, std::uint32_t b) { return upper[a] < upper[b]; });
  return order;
}

ForceEngine::ForceEngine(const ElementTable& table, std::size_t points,
                         const ForceEngineOptions& options)
    : tables_(std::make_unique<Tables>()), order_(options.order) {
  Tables& t = *tables_;
  const std::size_t K = table.size();
  t.points = points;
  t.elements = K;
  EngineOrder order;
  if (options.summation_index) {  // the caller's table is already in visit order
    if (options.points_in_engine_order) {
      order.point.resize(points);
      std::iota(order.point.begin(), order.point.end(), 0u);
    } else {
      order.point = choose_point_order(table, points);
    }
    order.visit.resize(K);
    std::iota(order.visit.begin(), order.visit.end(), 0u);
  } else {
    order = choose_engine_order(table, points);
  }
  t.point_order = order.point;
  const std::vector<std::uint32_t>& visit = order.visit;
  const std::vector<std::uint32_t> rank = inverse_permutation(t.point_order);
  t.points_in_place = true;
  for (std::uint32_t r = 0; r < points && t.points_in_place; ++r)
    t.points_in_place = t.point_order[r] == r;
  t.in_place = std::is_sorted(visit.begin(), visit.end());
  // Cache lines of table-order arrays that blocks of the visit order write, per element: about
  // 1/8 where they are written in order, about 1 in a shuffled table.
  std::size_t lines = 0;
  constexpr std::size_t kLocalityBlock = 2048;
  for (std::size_t begin = 0; begin < K; begin += kLocalityBlock) {
    std::vector<std::uint32_t> line(
        visit.begin() + static_cast<std::ptrdiff_t>(begin),
        visit.begin() + static_cast<std::ptrdiff_t>(std::min(K, begin + kLocalityBlock)));
    for (std::uint32_t& k : line)
      k /= 8;
    std::sort(line.begin(), line.end());
    lines += static_cast<std::size_t>(std::unique(line.begin(), line.end()) - line.begin());
  }
  t.fuse_advance = t.in_place || 2 * lines < K;
  t.stream_next_damper_length =
      t.in_place && K * sizeof(double) >= options.min_streamed_damper_bytes;
  t.start3.resize(K), t.end3.resize(K), t.element.resize(K), t.material4.resize(K);
  t.natural_length.resize(K);
  std::vector<std::uint32_t> position(K);
  const std::int32_t last3 = 3 * static_cast<std::int32_t>(points) - 3;  // the last point's
  for (std::size_t q = 0; q < K; ++q) {
    const ElementRecord& e = table.elements[visit[q]];
    t.start3[q] = static_cast<std::int32_t>(3 * rank[e.start]);
    t.end3[q] = static_cast<std::int32_t>(3 * rank[e.end]);
    t.element[q] = static_cast<std::int32_t>(visit[q]);
    t.material4[q] = static_cast<std::int32_t>(4 * e.material);
    t.natural_length[q] = e.natural_length;
    position[visit[q]] = static_cast<std::uint32_t>(q);
    const auto quad = static_cast<std::uint32_t>(q / 4);
    if ((t.start3[q] == last3 || t.end3[q] == last3) &&
        (t.last_point_quads.empty() || t.last_point_quads.back() != quad))
      t.last_point_quads.push_back(quad);
  }
  t.one_material = K > 0 && std::all_of(t.material4.begin(), t.material4.end(),
                                        [&](std::int32_t m) { return m == t.material4[0]; });
  for (const MaterialParams& m : table.materials)
    t.materials.insert(t.materials.end(), {m.k1, m.c1, m.c2, m.inv_c1_plus_c2});

  // Incidence in ascending summation index: filling it in that order keeps each list sorted.
  std::vector<std::uint32_t> summation_order(K);  // the table indices by summation index
  for (std::uint32_t k = 0; k < K; ++k)
    summation_order[options.summation_index ? (*options.summation_index)[k] : k] = k;
  t.incidence_start.assign(points + 1, 0);
  for (const ElementRecord& e : table.elements)
    ++t.incidence_start[rank[e.start] + 1], ++t.incidence_start[rank[e.end] + 1];
  for (std::size_t i = 0; i < points; ++i)
    t.incidence_start[i + 1] += t.incidence_start[i];
  t.incidence.resize(t.incidence_start[points]);
  std::vector<std::uint32_t> fill(t.incidence_start.begin(), t.incidence_start.end() - 1);
  for (std::uint32_t k : summation_order) {
    const ElementRecord& e = table.elements[k];
    t.incidence[fill[rank[e.start]]++] = position[k] << 1;
    t.incidence[fill[rank[e.end]]++] = (position[k] << 1) | 1u;
  }
  // The interleaved lists of the point groups, and the visit positions each reads.
  constexpr std::size_t G = Tables::kGroup;
  const std::size_t groups = (points + G - 1) / G;
  t.group_start.assign(groups + 1, 0);
  t.group_last.assign(groups, 0);
  std::vector<std::uint32_t> group_first(groups, static_cast<std::uint32_t>(K));
  for (std::size_t g = 0; g < groups; ++g) {
    std::uint32_t longest = 0;
    for (std::size_t i = g * G; i < std::min(points, (g + 1) * G); ++i) {
      longest = std::max(longest, t.incidence_start[i + 1] - t.incidence_start[i]);
      for (std::uint32_t j = t.incidence_start[i]; j < t.incidence_start[i + 1]; ++j) {
        t.group_last[g] = std::max(t.group_last[g], t.incidence[j] >> 1);
        group_first[g] = std::min(group_first[g], t.incidence[j] >> 1);
      }
    }
    t.group_start[g + 1] = t.group_start[g] + static_cast<std::uint32_t>(longest * G);
  }
  if (!t.points_in_place) t.x_copy.resize(3 * points), t.v_copy.resize(3 * points);

  simd_ = options.allow_simd && cpu_has_avx2();
  if (options.threads > 1 && K >= options.min_parallel_elements)
    pool_ = std::make_unique<ThreadPool>(options.threads);
  const unsigned chunks = threads();
  chunk_extremes_.resize(chunks);
  t.chunk_groups.assign(chunks, {});
  for (unsigned c = 0; c < chunks; ++c)
    chunk_begin_.push_back(c == 0 ? 0 : (K * c / chunks) / 4 * 4);
  chunk_begin_.push_back(K);
  for (std::uint32_t g = 0; g < groups; ++g) {
    // The chunk holding the group's first term; it must hold the last one too.
    const std::size_t c = chunk_of(group_first[g]);
    if (group_first[g] >= K || t.group_last[g] < chunk_begin_[c + 1])
      t.chunk_groups[group_first[g] >= K ? 0 : c].push_back(g);
    else
      t.straddling_groups.push_back(g);
  }
  for (std::vector<std::uint32_t>& list : t.chunk_groups)
    std::stable_sort(list.begin(), list.end(), [&](std::uint32_t a, std::uint32_t b) {
      return t.group_last[a] < t.group_last[b];
    });
  place_terms(group_first);

  // The entries name slots: the padding is the zero record after the last slot.
  if (t.term_slots + 1 > std::numeric_limits<std::uint32_t>::max() / 4)
    throw std::length_error("the force engine takes at most " +
                            std::to_string(std::numeric_limits<std::uint32_t>::max() / 4 - 1) +
                            " elements, this table has " + std::to_string(K));
  t.group_entry.assign(t.group_start[groups], static_cast<std::uint32_t>(4 * t.term_slots));
  for (std::size_t i = 0; i < points; ++i) {
    const std::size_t g = i / G, lane = i % G;
    for (std::uint32_t j = t.incidence_start[i]; j < t.incidence_start[i + 1]; ++j) {
      const std::size_t at = t.group_start[g] + (j - t.incidence_start[i]) * G + lane;
      const std::uint32_t q = t.incidence[j] >> 1;
      const std::size_t slot = t.term_place[chunk_of(q)].slot(q);
      t.group_entry[at] =
          static_cast<std::uint32_t>(4 * slot) + ((t.incidence[j] & 1u) ? Tables::kEndEntry : 0u);
    }
  }
  t.term.assign(4 * (t.term_slots + 1), 0.0);
}

std::size_t ForceEngine::chunk_of(std::size_t q) const {
  return static_cast<std::size_t>(
      std::upper_bound(chunk_begin_.begin(), chunk_begin_.end() - 1, q) - chunk_begin_.begin() - 1);
}

void ForceEngine::place_terms(const std::vector<std::uint32_t>& group_first) {
  Tables& t = *tables_;
  const std::size_t chunks = chunk_begin_.size() - 1, K = t.elements;
  std::size_t ring = 0;  // none: every term has a slot of its own
  if (order_ == PointSumOrder::ascending) {
    // A group is gathered after the block that writes its last term, and its first term must
    // not have been overwritten by then: the ring must span that reach.
    std::size_t reach = 4;
    for (std::size_t c = 0; c < chunks; ++c)
      for (std::uint32_t g : t.chunk_groups[c]) {
        if (group_first[g] >= K) continue;  // no terms, only padding
        const std::size_t blocks = (t.group_last[g] - chunk_begin_[c]) / Tables::kBlock + 1;
        const std::size_t gathered_after =
            std::min(chunk_begin_[c] + blocks * Tables::kBlock, chunk_begin_[c + 1]);
        reach = std::max(reach, gathered_after - group_first[g]);
      }
    ring = 4;
    while (ring < reach)
      ring *= 2;
  }
  // The groups that straddle chunks are gathered once every chunk is done: those of their
  // terms that are not among the last `ring` of their chunk go to its head.
  std::vector<std::size_t> head(chunks, 0);
  for (std::size_t c = 0; c < chunks; ++c)
    head[c] = ring ? 0 : chunk_begin_[c + 1] - chunk_begin_[c];
  constexpr std::size_t G = Tables::kGroup;
  for (std::uint32_t g : t.straddling_groups)
    for (std::size_t i = g * G; i < std::min(t.points, (g + 1) * G); ++i)
      for (std::uint32_t j = t.incidence_start[i]; j < t.incidence_start[i + 1]; ++j) {
        const std::size_t q = t.incidence[j] >> 1, c = chunk_of(q);
        if (chunk_begin_[c + 1] - q > ring) head[c] = std::max(head[c], q - chunk_begin_[c] + 1);
      }
  t.term_place.assign(chunks, {});
  t.term_slots = 0;
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t length = chunk_begin_[c + 1] - chunk_begin_[c];
    const std::size_t h = std::min(length, (head[c] + 3) / 4 * 4);  // keeps quads together
    const std::size_t ring_length = std::min(ring, length - h);
    Tables::TermPlace& place = t.term_place[c];
    place.begin = chunk_begin_[c];
    place.head = h;
    place.head_base = t.term_slots;
    place.ring_base = t.term_slots + h;
    place.ring_mask = ring ? ring - 1 : 0;
    t.term_slots += h + ring_length;
  }
}

ForceEngine::~ForceEngine() = default;

void ForceEngine::element_pass(std::size_t chunk, std::size_t begin, std::size_t end,
                               const double* damper_length, double* damper_rate, PassExtremes& seen,
                               double& next_sum) const {
  const Tables& t = *tables_;
  const Tables::TermPlace& place = t.term_place[chunk];
  std::size_t q = begin;
  if (simd_) {
    const std::size_t vector_end = begin + (end - begin) / 4 * 4;
    element_pass_avx2(t, place, begin, vector_end, damper_length, damper_rate, seen, next_sum);
    q = vector_end;
  }
  double* next = t.next_damper_length;
  for (; q < end; ++q) {
    const double* xs = t.x + t.start3[q];
    const double* xe = t.x + t.end3[q];
    const double* vs = t.v + t.start3[q];
    const double* ve = t.v + t.end3[q];
    const double* m = &t.materials[t.material4[q]];
    const MaterialParams params{m[0], m[1], m[2], m[3]};
    const double d = damper_length[t.element[q]];
    const ElementOutput out = evaluate_element(xs, vs, xe, ve, d, t.natural_length[q], params);
    double* term = &t.term[4 * place.slot(q)];
    term[0] = out.fe_x, term[1] = out.fe_y, term[2] = out.fe_z;
    if (damper_rate) damper_rate[t.element[q]] = out.damper_rate;
    if (next) {
      const double advanced = advance_damper_length(d, out.damper_rate, t.dt_s);
      next[t.element[q]] = advanced;
      next_sum += advanced;
    }
    seen.note(out, d);
  }
}

void ForceEngine::gather_groups(const std::uint32_t* groups, std::size_t count,
                                double* force) const {
  const Tables& t = *tables_;
  if (simd_) return gather_groups_avx2(t, groups, count, force);
  constexpr std::size_t G = Tables::kGroup;
  // Exactly the serial scatter's operations on each point, +0 then -f e where it starts an
  // element and +f e where it ends one (f + (-t) is f - t: the sign bit is flipped for a
  // start), for a group of points at a time so that their independent chains overlap.
  auto signed_term = [](double term, std::uint32_t entry) {
    std::uint64_t bits;
    std::memcpy(&bits, &term, sizeof bits);
    bits ^= static_cast<std::uint64_t>((entry & 3u) != Tables::kEndEntry) << 63;
    std::memcpy(&term, &bits, sizeof bits);
    return term;
  };
  for (std::size_t n = 0; n < count; ++n) {
    const std::uint32_t g = groups[n];
    double fx[G] = {}, fy[G] = {}, fz[G] = {};
    for (std::uint32_t at = t.group_start[g]; at < t.group_start[g + 1]; at += G)
      for (std::size_t l = 0; l < G; ++l) {
        const std::uint32_t entry = t.group_entry[at + l];
        const double* term = &t.term[entry & ~3u];
        fx[l] = fx[l] + signed_term(term[0], entry);
        fy[l] = fy[l] + signed_term(term[1], entry);
        fz[l] = fz[l] + signed_term(term[2], entry);
      }
    for (std::size_t l = 0; l < G; ++l) {
      const std::size_t i = g * G + l;
      if (i >= t.points) break;
      double* f = force + 3 * static_cast<std::size_t>(t.point_order[i]);
      f[0] = fx[l], f[1] = fy[l], f[2] = fz[l];
    }
  }
}

void ForceEngine::gather_tree(std::size_t begin, std::size_t end, double* force) const {
  const Tables& t = *tables_;
  std::vector<double> level;
  for (std::size_t i = begin; i < end; ++i) {
    double* f = force + 3 * static_cast<std::size_t>(t.point_order[i]);
    const std::uint32_t* first = t.incidence.data() + t.incidence_start[i];
    const std::uint32_t* last = t.incidence.data() + t.incidence_start[i + 1];
    for (int c = 0; c < 3; ++c) {
      level.clear();
      for (const std::uint32_t* e = first; e != last; ++e) {
        const double term = t.term[4 * static_cast<std::size_t>(*e >> 1) + c];
        level.push_back((*e & 1u) ? term : -term);
      }
      while (level.size() > 1) {
        std::size_t out = 0;
        for (std::size_t j = 0; j + 1 < level.size(); j += 2)
          level[out++] = level[j] + level[j + 1];
        if (level.size() % 2) level[out++] = level.back();
        level.resize(out);
      }
      f[c] = level.empty() ? 0.0 : level[0];
    }
  }
}

PassExtremes ForceEngine::evaluate(const double* x, const double* v, const double* damper_length,
                                   double* force, double* damper_rate, DamperAdvance* advance) {
  Tables& t = *tables_;
  t.next_damper_length = advance && t.fuse_advance ? advance->next : nullptr;
  t.dt_s = advance ? advance->dt_s : 0.0;
  if (!damper_rate && advance && !t.fuse_advance) {  // the separate update reads the rates
    rate_scratch_.resize(t.elements);
    damper_rate = rate_scratch_.data();
  }
  const std::size_t N = t.points;
  if (t.points_in_place) {
    t.x = x, t.v = v;
  } else {
    for (std::size_t r = 0; r < N; ++r) {
      const std::size_t from = 3 * static_cast<std::size_t>(t.point_order[r]);
      for (int c = 0; c < 3; ++c)
        t.x_copy[3 * r + c] = x[from + c], t.v_copy[3 * r + c] = v[from + c];
    }
    t.x = t.x_copy.data(), t.v = t.v_copy.data();
  }
  const unsigned chunks = threads();
  for (PassExtremes& e : chunk_extremes_)
    e = PassExtremes{};
  constexpr std::size_t kStride = 8;  // reals: a cache line per chunk's sum
  chunk_next_sum_.assign(kStride * chunks, 0.0);
  // Each chunk of the element pass in blocks; after each block the chunk's groups whose last
  // term it has written are summed, while those terms are still in cache.
  constexpr std::size_t kBlock = Tables::kBlock;
  auto chunk = [&](std::size_t c) {
    const std::vector<std::uint32_t>& groups = t.chunk_groups[c];
    std::size_t next = 0;
    for (std::size_t begin = chunk_begin_[c]; begin < chunk_begin_[c + 1]; begin += kBlock) {
      const std::size_t end = std::min(begin + kBlock, chunk_begin_[c + 1]);
      element_pass(c, begin, end, damper_length, damper_rate, chunk_extremes_[c],
                   chunk_next_sum_[kStride * c]);
      std::size_t ready = next;
      while (ready < groups.size() && t.group_last[groups[ready]] < end)
        ++ready;
      if (order_ == PointSumOrder::ascending)
        gather_groups(groups.data() + next, ready - next, force);
      next = ready;
    }
    if (order_ == PointSumOrder::ascending)  // groups of points without elements
      gather_groups(groups.data() + next, groups.size() - next, force);
    store_fence();  // the AVX2 pass streams the new damper lengths past the cache
  };
  const std::vector<std::uint32_t>& straddling = t.straddling_groups;
  auto straddling_chunk = [&](std::size_t c) {
    const std::size_t from = straddling.size() * c / chunks;
    const std::size_t to = straddling.size() * (c + 1) / chunks;
    gather_groups(straddling.data() + from, to - from, force);
  };
  auto tree_chunk = [&](std::size_t c) {
    gather_tree(N * c / chunks, N * (c + 1) / chunks, force);
  };
  // D + dt Ddot where the element pass did not form it: in table order, once every rate is
  // written, the table split into chunks as the element pass is.
  auto separate_advance = [&](std::size_t c) {
    if (!advance || t.fuse_advance) return;
    const std::size_t begin = chunk_begin_[c], end = chunk_begin_[c + 1];
    double sums[4] = {0.0, 0.0, 0.0, 0.0};
    for (std::size_t k = begin; k < end; ++k) {
      advance->next[k] = advance_damper_length(damper_length[k], damper_rate[k], advance->dt_s);
      sums[k % 4] += advance->next[k];
    }
    chunk_next_sum_[kStride * c] += (sums[0] + sums[1]) + (sums[2] + sums[3]);
  };
  auto second = [&](std::size_t c) {
    if (order_ == PointSumOrder::ascending)
      straddling_chunk(c);
    else
      tree_chunk(c);
    separate_advance(c);
  };
  if (pool_) {
    pool_->for_each(chunks, chunk);
    pool_->for_each(chunks, second);
  } else {
    chunk(0);
    second(0);
  }
  PassExtremes seen;
  for (const PassExtremes& e : chunk_extremes_)
    seen.merge(e);
  if (advance) {
    advance->sum = 0.0;
    for (unsigned c = 0; c < chunks; ++c)
      advance->sum += chunk_next_sum_[kStride * c];
  }
  t.next_damper_length = nullptr;
  return seen;
}

}  // namespace rheosim
