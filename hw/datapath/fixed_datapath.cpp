// The fixed-point datapath: the element circuit, the accumulation fabric and the node-update
// unit with every operation rounded into its signal class's Qm.n format (docs/numerics.md has
// the operation list and each result's format). The bus carries float64 words: the DMA ingress
// rounds each into its signal's format, the egress converts back.

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "hw/datapath/circuits.hpp"
#include "hw/datapath/datapath.hpp"
#include "hw/datapath/fixed_element_batch.hpp"
#include "hw/datapath/point_incidence.hpp"
#include "hw/numerics/fixed_kernels.hpp"
#include "hw/numerics/operator_graph.hpp"
#include "sw/util/cpu_features.hpp"
#include "sw/util/thread_pool.hpp"

namespace rheosim::hw {

using namespace device;

namespace {

// The formats of the element circuit's operation `name` in the graph: its first and second
// operands' (the first again for a one-operand operation) and its result's.
void operation_formats(const OperatorGraph& g, const char* name, const FixedPointConfig& fixed,
                       FixedFormat& a, FixedFormat& b, FixedFormat& to) {
  const int v = g.find_first(name);
  const GraphOp& o = g.op_of(v);
  a = value_format(g, o.operands[0], fixed);
  b = o.operands[1] >= 0 ? value_format(g, o.operands[1], fixed) : a;
  to = value_format(g, v, fixed);
}

// A value's bound on its magnitude (graph_value_bounds: at most 2^63) as the batch takes it.
std::uint64_t magnitude_bound(const GraphValueBounds& bounds, int value) {
  return static_cast<std::uint64_t>(bounds.largest[static_cast<std::size_t>(value)]);
}

using Raw = std::int64_t;

struct FixedElement {
  std::uint32_t start, end, material;
  Raw natural_length;  // damper_length format
};

struct FixedMaterial {
  Raw k1, c1, c2, inv_c1_plus_c2;  // material format
};

// What one chunk of a parallel pass found, and its scratch space.
struct ChunkResult {
  ComputeStatus status;
  FixedOverflowCounts overflows;
  std::vector<std::int64_t> level;     // the balanced adder tree's current level
  std::vector<std::uint32_t> misfits;  // points whose sums might saturate
};

// Indices [begin, end) eight at a time through `batch` (true: it did all eight), one at a time
// through `single` where it did not and for the rest; the first failing status ends it.
template <class Batch, class Single>
ComputeStatus in_groups_of_eight(std::size_t begin, std::size_t end, bool batched, Batch&& batch,
                                 Single&& single) {
  std::size_t i = begin;
  if (batched) {
    for (; i + 8 <= end; i += 8) {
      if (batch(i)) continue;
      for (std::size_t e = i; e < i + 8; ++e) {
        const ComputeStatus s = single(e);
        if (!s.ok()) return s;
      }
    }
  }
  for (; i < end; ++i) {
    const ComputeStatus s = single(i);
    if (!s.ok()) return s;
  }
  return {};
}

// The batch's plain-data counts and ranges (fixed_element_batch.hpp): a shift count in the
// low 64 bits; the range of a format `width` bits wide (64: none; 0 or less: 0 alone).
void set_count(FixedShiftCount& c, int count) {
  c.bits[0] = count;
}
void set_range(FixedRange& r, int width) {
  r.offset = width <= 0 ? 0 : static_cast<std::int64_t>(std::uint64_t{1} << (width - 1));
  set_count(r.bits, width <= 0 ? 0 : width);
}

// An adder or multiplier of the element batch (fixed_element_batch.hpp) for the same formats as
// FixedAdder or FixedMultiplier: every format the configuration accepts (`usable` stays as it
// is; it is there for shapes a later operator might have that the batch does not handle).
FixedBatchAdder batch_adder(const FixedFormat& fa, const FixedFormat& fb, const FixedFormat& to,
                            Rounding rounding, bool& usable) {
  const int fine = std::max(fa.fraction_bits, fb.fraction_bits);
  FixedBatchAdder a;
  a.scale_a = fine - fa.fraction_bits;
  a.scale_b = fine - fb.fraction_bits;
  a.shift = fine - to.fraction_bits;  // in [-63, 63]: fraction bits are 0..63
  usable &= a.scale_a <= 63 && a.scale_b <= 63 && a.shift >= -63 && a.shift <= 63;
  a.half = a.shift > 0 && rounding == Rounding::nearest ? std::int64_t(1) << (a.shift - 1) : 0;
  a.max = to.max_raw();
  a.min = to.min_raw();
  if (a.shift < 0) {
    a.hi = static_cast<std::int64_t>(FixedWide(a.max) >> -a.shift);
    a.lo = static_cast<std::int64_t>(-((-FixedWide(a.min)) >> -a.shift));
  }
  // |raw| <= 2^(width - 1): scaled, both at most 2^60, their sum or difference at most 2^61,
  // and half at most 2^62.
  a.cannot_overflow =
      fa.width() - 1 + a.scale_a <= 60 && fb.width() - 1 + a.scale_b <= 60 && a.shift <= 63;
  a.range_checked = to.width() < 64;
  // [lo, hi] is the range of a format up bits narrower (or just 0 where none is left).
  set_range(a.range, a.shift < 0 ? to.width() + a.shift : to.width());
  set_count(a.by_scale_a, a.scale_a);
  set_count(a.by_scale_b, a.scale_b);
  set_count(a.by_shift, a.shift < 0 ? -a.shift : a.shift);
  return a;
}
// The longest shift the IFMA form takes (fixed_element_batch.hpp): beyond it, nothing of a
// product of two 52-bit magnitudes is left but its rounding, and the 128-bit path is as good.
constexpr int kIfmaLongestShift = 104;
FixedBatchMultiplier batch_multiplier(const FixedFormat& fa, const FixedFormat& fb,
                                      const FixedFormat& to, Rounding rounding, bool& usable) {
  FixedBatchMultiplier m;
  m.shift = fa.fraction_bits + fb.fraction_bits - to.fraction_bits;  // in [-63, 126]
  usable &= m.shift >= -63 && m.shift <= 126;
  const bool nearest = rounding == Rounding::nearest;
  m.max = to.max_raw();
  m.min = to.min_raw();
  if (m.shift >= 1 && m.shift <= 63) {
    m.half = nearest ? std::int64_t(1) << (m.shift - 1) : 0;
    m.half_negative = static_cast<std::int64_t>((std::uint64_t{1} << m.shift) - 1 - m.half);
  } else if (m.shift >= 64) {
    const FixedWide half = nearest ? FixedWide(1) << (m.shift - 1) : 0;
    m.half_hi = static_cast<std::int64_t>(half >> 64);
    m.half_lo = static_cast<std::int64_t>(static_cast<std::uint64_t>(half));
    if (m.shift <= kIfmaLongestShift) {
      // The IFMA form's biases in digits of 2^52: the low one added to l, the high one to h.
      const FixedWide digit = (FixedWide(1) << 52) - 1;
      const FixedWide negative = (FixedWide(1) << m.shift) - 1 - half;
      m.half = static_cast<std::int64_t>(half & digit);
      m.half_high = static_cast<std::int64_t>(half >> 52);
      m.half_negative = static_cast<std::int64_t>(negative & digit);
      m.half_negative_high = static_cast<std::int64_t>(negative >> 52);
    }
  } else if (m.shift < 0) {
    m.hi = static_cast<std::int64_t>(FixedWide(m.max) >> -m.shift);
    m.lo = static_cast<std::int64_t>(-((-FixedWide(m.min)) >> -m.shift));
  }
  m.range_checked = to.width() < 64;
  set_range(m.range, m.shift < 0 ? to.width() + m.shift : to.width());
  if (m.shift >= 1 && m.shift <= kIfmaLongestShift)
    m.ifma = fa.width() <= 52 && fb.width() <= 52 ? 2 : 1;
  m.high_limit = m.shift < 40 && m.shift >= 1 ? std::int64_t(1) << (m.shift + 11) : 0;
  set_count(m.by_shift, m.shift);
  set_count(m.by_52_less_shift, 52 - m.shift);
  set_count(m.by_shift_less_52, m.shift - 52);
  set_count(m.by_64_less_shift, 64 - m.shift);
  set_count(m.by_shift_less_64, m.shift - 64);
  set_count(m.by_minus_shift, -m.shift);
  return m;
}

// Which signal classes saturated during one element's or one point's operations, a bit each.
using SignalMask = unsigned;
constexpr SignalMask bit(FixedSignal s) {
  return 1u << static_cast<unsigned>(s);
}

class FixedDatapath final : public Datapath, public DatapathCircuits {
 public:
  explicit FixedDatapath(const AcceleratorConfig& config)
      : fabric_(config.fabric), tree_(config.adder_tree), fixed_(config.fixed_point) {
    if (config.simulation_threads > 1)
      pool_ = std::make_unique<ThreadPool>(config.simulation_threads);
    const FixedFormat& P = format(FixedSignal::position);
    const FixedFormat& V = format(FixedSignal::velocity);
    const FixedFormat& F = format(FixedSignal::force);
    const FixedFormat& A = format(FixedSignal::accumulator);
    const FixedFormat& M = format(FixedSignal::material);
    const Rounding r = fixed_.mode.rounding;
    // Each operator takes its own fastest path, or the one forced where it has that path.
    const FixedPath forced = config.fixed_scalar_path;
    auto op = [forced](auto make) {
      try {
        return make(forced);
      } catch (const std::invalid_argument&) {
        return make(FixedPath::automatic);
      }
    };
    auto adder = [&](const FixedFormat& a, const FixedFormat& b, const FixedFormat& to) {
      return op([&](FixedPath p) { return FixedAdder(a, b, to, r, p); });
    };
    auto multiplier = [&](const FixedFormat& a, const FixedFormat& b, const FixedFormat& to) {
      return op([&](FixedPath p) { return FixedMultiplier(a, b, to, r, p); });
    };
    // The element circuit's operators, each in the formats of its operation in the graph
    // (its operands' and its own, hw/numerics/operator_graph.hpp).
    const OperatorGraph& g = element_circuit_graph();
    auto formats_of = [&](const char* name, FixedFormat& a, FixedFormat& b, FixedFormat& to) {
      operation_formats(g, name, fixed_, a, b, to);
    };
    auto graph_adder = [&](const char* name) {
      FixedFormat a, b, to;
      formats_of(name, a, b, to);
      return adder(a, b, to);
    };
    auto graph_multiplier = [&](const char* name) {
      FixedFormat a, b, to;
      formats_of(name, a, b, to);
      return multiplier(a, b, to);
    };
    ops_.d = graph_adder("d");
    ops_.dv = graph_adder("dv");
    ops_.d_squared = graph_multiplier("d_squared");
    ops_.length_squared = graph_adder("length_squared");
    ops_.d_dv = graph_multiplier("d_dv");
    ops_.d_dot_dv = graph_adder("d_dot_dv");
    ops_.length_rate = graph_multiplier("length_rate");
    ops_.voigt_length = graph_adder("voigt_length");
    ops_.stretch = graph_adder("stretch");
    ops_.spring_term = graph_multiplier("spring_term");
    ops_.damping_term = graph_multiplier("damping_term");
    ops_.drive = graph_adder("drive");
    ops_.damper_rate = graph_multiplier("damper_rate");
    ops_.force_magnitude = graph_multiplier("force_magnitude");
    ops_.force_over_length = graph_multiplier("force_over_length");
    ops_.force_terms = graph_multiplier("force_terms");
    {
      FixedFormat a, b, to;
      formats_of("length", a, b, to);
      ops_.length = op([&](FixedPath p) { return FixedSquareRoot(a, to, fixed_.mode, p); });
      formats_of("inverse_length", a, b, to);
      ops_.inverse_length = op([&](FixedPath p) { return FixedReciprocal(a, to, fixed_.mode, p); });
    }
    length_format_ = operator_format("length", fixed_);
    rate_format_ = operator_format("damper_rate", fixed_);
    rate_resolution_ = rate_format_.resolution();
    accumulate_ = adder(A, F, A);
    term_to_accumulator_ = FixedRounder(F.fraction_bits, A, r);
    accumulator_sum_ = adder(A, A, A);
    velocity_increment_ = multiplier(A, M, V);
    velocity_sum_ = adder(V, V, V);
    position_increment_ = multiplier(V, M, P);
    position_sum_ = adder(P, P, P);
    drive_offset_ = multiplier(P, M, P);
    drive_velocity_ = multiplier(V, M, V);
    damper_increment_ = graph_multiplier("damper_increment");
    damper_sum_ = graph_adder("damper_next");
    for (int c = 0; c < kFixedSignalCount; ++c)
      resolution_[c] = fixed_.formats[c].resolution();
    plan_ = make_fixed_element_batch_plan(fixed_);
    unscaled_plan_ = plan_;
    avx512_ = fixed_element_batch_available() && config.fixed_batches == FixedBatches::fastest;
    batch_ = plan_.usable && avx512_;
    const bool ifma = fixed_element_batch_ifma_available();
    element_batch_ = ifma ? fixed_element_batch_avx512_ifma : fixed_element_batch_avx512;
    element_pair_ = ifma ? fixed_element_batch_pair_avx512_ifma : fixed_element_batch_pair_avx512;
    if (!avx512_ && config.fixed_batches != FixedBatches::none &&
        fixed_element_batch_avx2_available() && plan_.usable && plan_.avx2_usable) {
      // Without AVX-512 the element circuits in AVX2 lanes; the rest of the step scalar.
      batch_ = true;
      element_batch_ = fixed_element_batch_avx2;
      element_pair_ = fixed_element_batch_pair_avx2;
    }
    node_plan_ = make_fixed_node_batch_plan(fixed_);
    node_batch_ = node_plan_.usable && avx512_;
    point_update_ = ifma ? fixed_point_update_batch_avx512_ifma : fixed_point_update_batch_avx512;
    damper_update_ = ifma ? fixed_damper_update_avx512_ifma : fixed_damper_update_avx512;

    // Terms into sums exactly (the accumulator has at least the force's fraction bits): a
    // point whose terms' magnitudes add up within the accumulator's range saturates in no
    // order of addition, and its sum is the exact one.
    term_scale_bits_ = A.fraction_bits - F.fraction_bits;
    fast_sums_ = term_scale_bits_ >= 0 && term_scale_bits_ <= 62;
    if (fast_sums_)
      term_magnitude_limit_ = static_cast<std::uint64_t>(A.max_raw()) >> term_scale_bits_;
    // The AVX-512 sums also where the accumulator is coarser: each term rounded as the
    // fabric's adders round it (their sum of a partial sum and a term rounds the term alone,
    // the partial sum being a whole number of the accumulator's units).
    vector_sums_ = make_fixed_point_sums(F, A, r);
  }

  void load_elements(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    elements_.resize(count);
    start3_.resize(count);
    end3_.resize(count);
    natural_length_.resize(count);
    batch_indices_ok_ = true;
    for (std::size_t k = 0; k < count; ++k) {
      const auto r = decode<ElementTableRecord>(bytes.data(), k, 8);
      elements_[k] = {
          r.start, r.end, r.material,
          ingress(r.natural_length_m, FixedSignal::damper_length, ErrorSubject::element, k)};
      // The batch's gather offsets are 32-bit; the tables' bounds keep them far below 2^31.
      start3_[k] = static_cast<std::int32_t>(3 * std::min<std::uint32_t>(r.start, kMaxBatchIndex));
      end3_[k] = static_cast<std::int32_t>(3 * std::min<std::uint32_t>(r.end, kMaxBatchIndex));
      natural_length_[k] = elements_[k].natural_length;
      batch_indices_ok_ &= r.start < kMaxBatchIndex && r.end < kMaxBatchIndex;
    }
    element_materials_stale_ = true;
    damper_.assign(count, 0);
    damper_next_.assign(count, 0);
    damper_rate_.assign(count, 0);
    terms_.assign(3 * count + 1, 0);  // one more: the lanes of the sums load four values
    incidence_ = build_point_incidence(element_ends(), points_);
    build_sum_lists();
  }

  void load_materials(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    materials_.resize(count);
    for (std::size_t m = 0; m < count; ++m) {
      const auto r = decode<MaterialTableRecord>(bytes.data(), m, 8);
      auto constant = [&](double value) {
        return ingress(value, FixedSignal::material, ErrorSubject::material, m);
      };
      materials_[m] = {constant(r.k1), constant(r.c1), constant(r.c2), constant(r.inv_c1_plus_c2)};
    }
    element_materials_stale_ = true;
  }

  void load_points(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    points_ = count;
    mass_kg_.resize(count);
    x0_.resize(3 * count);
    mode_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const auto r = decode<PointTableRecord>(bytes.data(), i, 8);
      mass_kg_[i] = r.mass_kg;
      for (int c = 0; c < 3; ++c)
        x0_[3 * i + c] = ingress(r.x0[c], FixedSignal::position, ErrorSubject::point, i);
      mode_[i] = r.mode;
    }
    // One more value each: the AVX-512 batch loads four values a point, the last point's too.
    x_.assign(3 * count + 1, 0);
    v_.assign(3 * count + 1, 0);
    ext_.assign(3 * count, 0);
    force_.assign(3 * count, 0);
    incidence_ = build_point_incidence(element_ends(), points_);
    build_sum_lists();
  }

  void load_state(const std::vector<std::uint8_t>& bytes) override {
    for (std::size_t i = 0; i < points_; ++i) {
      const auto r = decode<StateRecord>(bytes.data(), i, 8);
      for (int c = 0; c < 3; ++c) {
        x_[3 * i + c] = ingress(r.x[c], FixedSignal::position, ErrorSubject::point, i);
        v_[3 * i + c] = ingress(r.v[c], FixedSignal::velocity, ErrorSubject::point, i);
      }
    }
  }
  void load_damper(const std::vector<std::uint8_t>& bytes) override {
    for (std::size_t k = 0; k < damper_.size(); ++k)
      damper_[k] = ingress(get_real(bytes.data() + 8 * k, 8), FixedSignal::damper_length,
                           ErrorSubject::element, k);
  }
  void load_external(const std::vector<std::uint8_t>& bytes) override {
    for (std::size_t j = 0; j < ext_.size(); ++j)
      ext_[j] = ingress(get_real(bytes.data() + 8 * j, 8), FixedSignal::accumulator,
                        ErrorSubject::point, j / 3);
  }
  void load_probe_list(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    probe_points_.resize(count);
    for (std::size_t j = 0; j < count; ++j)
      probe_points_[j] = get_u32(bytes.data() + 4 * j);
    probe_x_.assign(3 * count, 0);
    probe_f_.assign(3 * count, 0);
  }
  void load_drive(const std::vector<std::uint8_t>& bytes, std::size_t steps) override {
    drive_.resize(2 * steps);
    for (std::size_t j = 0; j < steps; ++j) {
      const auto r = decode<DriveRecord>(bytes.data(), j, 8);
      drive_[2 * j] = ingress(r.displacement_m, FixedSignal::position, ErrorSubject::point, 0);
      drive_[2 * j + 1] = ingress(r.speed_m_s, FixedSignal::velocity, ErrorSubject::point, 0);
    }
  }
  void set_constants(double dt_s, double min_length_m, const double direction[3]) override {
    dt_s_ = dt_s;
    dt_ = ingress(dt_s, FixedSignal::material, ErrorSubject::material, 0);
    // In the format of l, with which it is compared; counted as an intermediate.
    min_length_ =
        ingress(min_length_m, length_format_, FixedSignal::intermediate, ErrorSubject::element, 0);
    plan_.min_length = min_length_;
    for (int c = 0; c < 3; ++c)
      direction_[c] = ingress(direction[c], FixedSignal::material, ErrorSubject::material, 0);
    derive_point_constants();
  }

  ComputeStatus force_pass() override {
    if (batch_ && element_materials_stale_) copy_element_materials();
    const bool batch = batch_ && batch_indices_ok_ && batch_materials_ok_;
    const FixedElementBatchData data = {
        x_.data(),          v_.data(),           start3_.data(),
        end3_.data(),       element_k1_.data(),  element_c1_.data(),
        element_c2_.data(), element_inv_.data(), natural_length_.data(),
        damper_.data()};
    const ComputeStatus circuits = in_chunk_ranges(
        elements_.size(),
        [&](std::size_t begin, std::size_t end, ChunkResult& chunk) -> ComputeStatus {
          std::size_t k = begin;
          // Eight at a time; a group with any lane the batch cannot finish is evaluated again,
          // element by element, by the scalar circuit, which counts and fails in order.
          // Keeps a group's outputs or evaluates it again with the scalar circuit. The batch
          // writes its terms in place: they are read only by this pass's sums, which a pass
          // that fails does not reach, and the scalar circuit writes over a marked group's.
          // D's rates, which are state, wait for the group to be kept.
          auto settle = [&](std::size_t first, unsigned marked, const Raw* rate) -> ComputeStatus {
            if (marked == 0) {
              std::copy(rate, rate + 8, &damper_rate_[first]);
              return {};
            }
            for (std::size_t e = first; e < first + 8; ++e) {
              const ComputeStatus s = element_circuit(e, chunk.overflows);
              if (!s.ok()) return s;
            }
            return {};
          };
          if (batch) {
            for (; k + 16 <= end; k += 16) {
              Raw rate[16];
              const unsigned marked = element_pair_(plan_, data, k, &terms_[3 * k], rate);
              for (std::size_t g = 0; g < 2; ++g) {
                const ComputeStatus s =
                    settle(k + 8 * g, (marked >> (8 * g)) & 0xffu, rate + 8 * g);
                if (!s.ok()) return s;
              }
            }
            for (; k + 8 <= end; k += 8) {
              Raw rate[8];
              const ComputeStatus s =
                  settle(k, element_batch_(plan_, data, k, &terms_[3 * k], rate), rate);
              if (!s.ok()) return s;
            }
          }
          for (; k < end; ++k) {
            const ComputeStatus s = element_circuit(k, chunk.overflows);
            if (!s.ok()) return s;
          }
          return {};
        },
        /*parallel=*/true, /*grain=*/16, {ChunkState{&damper_rate_, 1}});
    if (!circuits.ok()) return circuits;
    if (avx512_ && sum_start_.size() == 2 * points_ + 1) {
      // The sums that cannot saturate in AVX-512 lanes; the points that might, in order, by
      // the fabric's own adders. Where the largest term bounds every sum, none is checked.
      FixedPointSums sums = vector_sums_;
      sums.checked = !vector_sums_fit();
      return in_chunk_ranges(
          points_, [&](std::size_t begin, std::size_t end, ChunkResult& chunk) -> ComputeStatus {
            chunk.misfits.resize(end - begin);
            const std::size_t misfits =
                fixed_point_sums_avx512(sums, sum_start_.data(), sum_offsets_.data(), terms_.data(),
                                        begin, end, force_.data(), chunk.misfits.data());
            for (std::size_t m = 0; m < misfits; ++m) {
              const ComputeStatus s = accumulate(chunk.misfits[m], chunk);
              if (!s.ok()) return s;
            }
            return {};
          });
    }
    const bool bounded = fast_sums_ && all_sums_fit();
    return in_chunks(points_, [&](std::size_t i, ChunkResult& chunk) {
      if (bounded) return exact_sum(i), ComputeStatus{};
      if (fast_sums_ && quick_accumulate(i)) return ComputeStatus{};
      return accumulate(i, chunk);
    });
  }

  void capture_probe() override {
    capture_probe_points(probe_points_, x_, force_, probe_x_, probe_f_);
  }

  ComputeStatus node_update(std::size_t drive_step, bool driving) override {
    const Raw d = driving ? drive_[2 * drive_step] : 0;
    const Raw speed = driving ? drive_[2 * drive_step + 1] : 0;
    // Saturation is the node update's only failure, and a failure only where it is an error:
    // otherwise its passes need not save the state they write.
    const bool can_fail = fixed_.mode.overflow == Overflow::error;
    auto kept = [can_fail](std::array<ChunkState, 2> state) {
      return can_fail ? state : std::array<ChunkState, 2>{};
    };
    auto point = [&](std::size_t i, ChunkResult& chunk) {
      return point_update(i, d, speed, driving, chunk);
    };
    const ComputeStatus points = in_chunk_ranges(
        points_,
        [&](std::size_t begin, std::size_t end, ChunkResult& chunk) -> ComputeStatus {
          // Eight points at a time where none of them is being driven (those take the drive
          // table); a group in which something would saturate is done again point by point.
          return in_groups_of_eight(
              begin, end, node_batch_ && dt_over_m3_.size() == 3 * points_,
              [&](std::size_t i) {
                const bool drives = driving && driven_before_[i + 8] != driven_before_[i];
                return !drives &&
                       point_update_(node_plan_, x_.data(), v_.data(), force_.data(), ext_.data(),
                                     dt_over_m3_.data(), moves_.data(), dt_, i) == 0;
              },
              [&](std::size_t i) { return point(i, chunk); });
        },
        /*parallel=*/true, /*grain=*/8, kept({ChunkState{&x_, 3}, ChunkState{&v_, 3}}));
    if (!points.ok()) return points;
    // D += dt Ddot, the element circuit's state update.
    auto element = [&](std::size_t k, ChunkResult& chunk) {
      bool of = false;
      damper_[k] = advance_damper(damper_[k], damper_rate_[k], of);
      return of ? note(bit(FixedSignal::damper_length), ErrorSubject::element, k, chunk.overflows)
                : ComputeStatus{};
    };
    return in_chunk_ranges(
        damper_.size(),
        [&](std::size_t begin, std::size_t end, ChunkResult& chunk) -> ComputeStatus {
          // Batched up to a group of eight in which something would saturate; that group one
          // element at a time, and the batch again after it.
          std::size_t k = begin;
          while (node_batch_ && k + 8 <= end) {
            k = damper_update_(node_plan_, damper_.data(), damper_rate_.data(), dt_, k, end);
            if (k + 8 > end) break;
            for (const std::size_t group = k; k < group + 8; ++k)
              if (const ComputeStatus s = element(k, chunk); !s.ok()) return s;
          }
          for (; k < end; ++k)
            if (const ComputeStatus s = element(k, chunk); !s.ok()) return s;
          return {};
        },
        // Batched, D += dt Ddot takes a few microseconds: less than a wake-up of the pool.
        !node_batch_, /*grain=*/8, kept({ChunkState{&damper_, 1}}));
  }

  void store_state(std::vector<std::uint8_t>& bytes) const override {
    bytes.clear();
    for (std::size_t i = 0; i < points_; ++i) {
      StateRecord r;
      for (int c = 0; c < 3; ++c) {
        r.x[c] = to_double(x_[3 * i + c], FixedSignal::position);
        r.v[c] = to_double(v_[3 * i + c], FixedSignal::velocity);
      }
      encode(r, 8, bytes);
    }
  }
  void store_damper(std::vector<std::uint8_t>& bytes) const override {
    egress(damper_, FixedSignal::damper_length, bytes);
  }
  void store_forces(std::vector<std::uint8_t>& bytes) const override {
    egress(force_, FixedSignal::accumulator, bytes);
  }
  void store_damper_rate(std::vector<std::uint8_t>& bytes) const override {
    bytes.clear();
    for (Raw v : damper_rate_)
      put_real(bytes, static_cast<double>(v) * rate_resolution_, 8);
  }
  void store_probe(std::vector<std::uint8_t>& bytes) const override {
    bytes.clear();
    for (std::size_t j = 0; j < probe_points_.size(); ++j) {
      ProbeRecord r;
      for (int c = 0; c < 3; ++c) {
        r.x[c] = to_double(probe_x_[3 * j + c], FixedSignal::position);
        r.force[c] = to_double(probe_f_[3 * j + c], FixedSignal::accumulator);
      }
      encode(r, 8, bytes);
    }
  }

  std::vector<std::pair<std::uint32_t, std::uint32_t>> element_ends() const override {
    return element_ends_of(elements_);
  }
  std::uint32_t max_point_degree() const override { return incidence_.max_degree(); }
  std::size_t points() const override { return points_; }
  std::size_t elements() const override { return elements_.size(); }

  DatapathView view() override {
    widen(x_, 3 * points_, FixedSignal::position, view_x_);
    widen(v_, 3 * points_, FixedSignal::velocity, view_v_);
    widen(damper_, damper_.size(), FixedSignal::damper_length, view_damper_);
    widen(force_, force_.size(), FixedSignal::accumulator, view_force_);
    // No rates: the lock-step checker does not read them (the host reads them on the bus),
    // and widening them every step cost as much as D's.
    return {&view_x_, &view_v_, &view_damper_, &view_force_, nullptr};
  }

  ComputeStatus take_ingress_status() override {
    const ComputeStatus s = ingress_status_;
    ingress_status_ = {};
    return s;
  }
  FixedOverflowCounts overflows() const override { return overflows_; }
  std::optional<FixedRawState> fixed_raw_state() const override {
    FixedRawState s;
    s.x_format = format(FixedSignal::position);
    s.v_format = format(FixedSignal::velocity);
    s.sums_format = format(FixedSignal::accumulator);
    s.damper_length_format = format(FixedSignal::damper_length);
    s.damper_rate_format = rate_format_;
    s.x.assign(x_.begin(), x_.begin() + static_cast<std::ptrdiff_t>(3 * points_));
    s.v.assign(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(3 * points_));
    s.sums = force_;
    s.damper_length = damper_;
    s.damper_rate = damper_rate_;
    return s;
  }

  // --- DatapathCircuits (the structural model)

  DatapathCircuits& circuits() override {
    damper_next_.resize(damper_.size());
    return *this;
  }

  void read_element(std::uint32_t k, ElementOperands& into) const override {
    const FixedElement& e = elements_[k];
    into.element = k;
    into.start = e.start;
    into.end = e.end;
    into.material = e.material;
    into.natural_length = word(e.natural_length);
  }
  Word damper(std::uint32_t k, std::size_t step) const override {
    return word(step % 2 == 0 ? damper_[k] : damper_next_[k]);
  }
  void write_damper(std::uint32_t k, std::size_t step, Word value) override {
    (step % 2 == 0 ? damper_next_[k] : damper_[k]) = raw(value);
  }
  void write_damper_rate(std::uint32_t k, Word value) override { damper_rate_[k] = raw(value); }
  void commit_damper(std::size_t steps) override {
    if (steps % 2 == 1) damper_.swap(damper_next_);
  }

  void read_point(std::uint32_t p, Word x[3], Word v[3]) const override {
    for (int c = 0; c < 3; ++c) {
      x[c] = word(x_[3 * p + c]);
      v[c] = word(v_[3 * p + c]);
    }
  }
  void write_point(std::uint32_t p, const Word x[3], const Word v[3]) override {
    for (int c = 0; c < 3; ++c) {
      x_[3 * p + c] = raw(x[c]);
      v_[3 * p + c] = raw(v[c]);
    }
  }

  void evaluate(const ElementOperands& in, bool advance, ElementResult& out) override {
    Raw xi[3], vi[3], xj[3], vj[3];
    for (int c = 0; c < 3; ++c) {
      xi[c] = raw(in.x_start[c]), vi[c] = raw(in.v_start[c]);
      xj[c] = raw(in.x_end[c]), vj[c] = raw(in.v_end[c]);
    }
    const Raw damper = raw(in.damper_length);
    CircuitOutput circuit;
    element_arithmetic(xi, vi, xj, vj, damper, raw(in.natural_length), materials_[in.material],
                       circuit);
    for (int c = 0; c < 3; ++c)
      out.force[c] = word(circuit.terms[c]);
    out.damper_rate = word(circuit.damper_rate);
    out.status = element_verdict(in.element, damper, circuit, overflows_);
    out.damper_status = {};
    if (advance) {
      bool of = false;
      out.damper_next = word(advance_damper(damper, circuit.damper_rate, of));
      if (of)
        out.damper_status =
            note(bit(FixedSignal::damper_length), ErrorSubject::element, in.element, overflows_);
    }
  }

  void element_constants(std::uint32_t material, Word out[6]) const override {
    const FixedMaterial& m = materials_[material];
    const Raw words[6] = {m.k1, m.c1, m.c2, m.inv_c1_plus_c2, dt_, min_length_};
    for (int i = 0; i < 6; ++i)
      out[i] = word(words[i]);
  }
  // element_verdict's rules on the RTL's flags.
  void judge_element(std::uint32_t element, bool advance, const ElementCircuitFlags& flags,
                     ElementResult& out) override {
    out.status = {};
    const SignalMask saturated =
        (flags.saturated_intermediate ? bit(FixedSignal::intermediate) : 0) |
        (flags.saturated_force ? bit(FixedSignal::force) : 0);
    if (saturated) out.status = note(saturated, ErrorSubject::element, element, overflows_);
    if (out.status.ok()) {
      if (flags.collapsed)
        out.status = {ErrorCode::element_collapsed, element};
      else if (!(flags.damper_positive && flags.voigt_positive))
        out.status = {ErrorCode::damper_out_of_range, element};
    }
    out.damper_status = {};
    if (advance && flags.saturated_damper_length)
      out.damper_status =
          note(bit(FixedSignal::damper_length), ErrorSubject::element, element, overflows_);
  }

  void accumulate(Word sum[3], const Word term[3], bool subtract, bool first,
                  bool& saturated) const override {
    for (int c = 0; c < 3; ++c) {
      const Raw s = first ? 0 : raw(sum[c]);
      const Raw t = raw(term[c]);
      sum[c] = word(subtract ? accumulate_.sub(s, t, saturated) : accumulate_.add(s, t, saturated));
    }
  }
  void term_to_sum(const Word term[3], bool negate, Word out[3], bool& saturated) const override {
    for (int c = 0; c < 3; ++c) {
      const FixedWide t = raw(term[c]);
      out[c] = word(term_to_accumulator_(negate ? -t : t, saturated));
    }
  }
  void add_sums(const Word a[3], const Word b[3], Word out[3], bool& saturated) const override {
    for (int c = 0; c < 3; ++c)
      out[c] = word(accumulator_sum_.add(raw(a[c]), raw(b[c]), saturated));
  }
  void read_sum(std::uint32_t p, Word sum[3]) const override {
    for (int c = 0; c < 3; ++c)
      sum[c] = word(force_[3 * p + c]);
  }
  void write_sum(std::uint32_t p, const Word sum[3]) override {
    for (int c = 0; c < 3; ++c)
      force_[3 * p + c] = raw(sum[c]);
  }
  ComputeStatus note_sum_saturation(std::uint32_t p) override {
    return note(bit(FixedSignal::accumulator), ErrorSubject::point, p, overflows_);
  }

  void update_point(std::uint32_t p, std::size_t drive_step, bool driving, const Word xw[3],
                    const Word vw[3], const Word sum[3], PointUpdate& out) override {
    Raw x[3], v[3], force[3];
    for (int c = 0; c < 3; ++c) {
      x[c] = raw(xw[c]);
      v[c] = raw(vw[c]);
      force[c] = raw(sum[c]);
    }
    const Raw d = driving ? drive_[2 * drive_step] : 0;
    const Raw speed = driving ? drive_[2 * drive_step + 1] : 0;
    const SignalMask saturated = point_arithmetic(p, d, speed, driving, force, x, v);
    for (int c = 0; c < 3; ++c) {
      out.x[c] = word(x[c]);
      out.v[c] = word(v[c]);
    }
    out.status = saturated ? note(saturated, ErrorSubject::point, p, overflows_) : ComputeStatus{};
  }

  // A streamed chunk's words are rounded as LOAD rounded them; their saturations were counted
  // (and with overflow = error refused) when LOAD read the whole table.
  void decode_element(const std::vector<std::uint8_t>& records, std::uint32_t first,
                      std::uint32_t k, ElementOperands& into) const override {
    const auto r = decode<ElementTableRecord>(records.data(), k - first, 8);
    into.element = k;
    into.start = r.start;
    into.end = r.end;
    into.material = r.material;
    into.natural_length = word(
        fixed_from_double(r.natural_length_m, format(FixedSignal::damper_length), fixed_.mode).raw);
  }
  Word decode_damper(const std::vector<std::uint8_t>& damper, std::uint32_t first,
                     std::uint32_t k) const override {
    return word(fixed_from_double(get_real(damper.data() + 8 * (k - first), 8),
                                  format(FixedSignal::damper_length), fixed_.mode)
                    .raw);
  }
  void encode_damper(Word value, std::vector<std::uint8_t>& bytes) const override {
    put_real(bytes, to_double(raw(value), FixedSignal::damper_length), 8);
  }

  void capture_probes() override { capture_probe(); }
  void capture_probe_point(std::uint32_t p, const Word x[3], const Word sum[3]) override {
    for (std::size_t j = 0; j < probe_points_.size(); ++j) {
      if (probe_points_[j] != p) continue;
      for (int c = 0; c < 3; ++c) {
        probe_x_[3 * j + c] = raw(x[c]);
        probe_f_[3 * j + c] = raw(sum[c]);
      }
    }
  }
  double position_value(Word w) const override { return to_double(raw(w), FixedSignal::position); }
  double velocity_value(Word w) const override { return to_double(raw(w), FixedSignal::velocity); }
  double damper_value(Word w) const override {
    return to_double(raw(w), FixedSignal::damper_length);
  }
  double sum_value(Word w) const override { return to_double(raw(w), FixedSignal::accumulator); }
  double rate_value(Word w) const override {
    return static_cast<double>(raw(w)) * rate_resolution_;
  }

 private:
  static Word word(Raw r) { return static_cast<Word>(r); }
  static Raw raw(Word w) { return static_cast<Raw>(w); }
  const FixedFormat& format(FixedSignal s) const { return fixed_.format(s); }
  // fixed_to_double's value: raw rounded to a double, times 2^-n exactly.
  double to_double(Raw raw, FixedSignal s) const {
    return static_cast<double>(raw) * resolution_[static_cast<int>(s)];
  }

  // A float64 word from the bus into signal class `s`: rounded, and counted (saturate) or
  // kept as the command's failure (error) when it does not fit.
  Raw ingress(double value, FixedSignal s, ErrorSubject subject, std::size_t index) {
    return ingress(value, format(s), s, subject, index);
  }
  // The same into `to`, counted under class `s`.
  Raw ingress(double value, const FixedFormat& to, FixedSignal s, ErrorSubject subject,
              std::size_t index) {
    const FixedResult r = fixed_from_double(value, to, fixed_.mode);
    if (r.overflowed) {
      ++overflows_.by_signal[static_cast<int>(s)];
      if (fixed_.mode.overflow == Overflow::error && ingress_status_.ok())
        ingress_status_ = {ErrorCode::fixed_overflow, static_cast<std::uint32_t>(index),
                           error_detail(s, subject)};
    }
    return r.raw;
  }
  void egress(const std::vector<Raw>& values, FixedSignal s,
              std::vector<std::uint8_t>& bytes) const {
    bytes.clear();
    for (Raw v : values)
      put_real(bytes, to_double(v, s), 8);
  }
  // The first `count` values of `from`, as doubles.
  void widen(const std::vector<Raw>& from, std::size_t count, FixedSignal s,
             std::vector<double>& to) const {
    to.resize(count);
    if (avx512_ &&
        sum_start_.size() == 2 * points_ + 1) {  // every step, for the lock-step checker: eight at
                                                 // a time where there is AVX-512
      fixed_widen_avx512(from.data(), count, resolution_[static_cast<int>(s)], to.data());
      return;
    }
    for (std::size_t j = 0; j < count; ++j)
      to[j] = to_double(from[j], s);
  }

  // Point i's node update on its position x and velocity v (3 words each, updated in place)
  // from its internal force: v += (dt/m) (F + F_ext), x += dt v (free, or driven between drive
  // steps); x = x0 + d e, v = speed e (driven); nothing (fixed). Returns what saturated.
  SignalMask point_arithmetic(std::size_t i, Raw d, Raw speed, bool driving, const Raw* force,
                              Raw* x, Raw* v) const {
    const PointMode mode = mode_[i];
    bool of_v = false, of_x = false, of_a = false;
    if (mode == PointMode::free || (mode == PointMode::driven && !driving)) {
      // v += (dt/m) (F + F_ext); x += dt v, with the new v.
      for (int c = 0; c < 3; ++c) {
        const Raw total = accumulator_sum_.add(force[c], ext_[3 * i + c], of_a);
        v[c] = velocity_sum_.add(v[c], velocity_increment_(total, dt_over_m_[i], of_v), of_v);
        x[c] = position_sum_.add(x[c], position_increment_(v[c], dt_, of_x), of_x);
      }
    } else if (mode == PointMode::driven) {
      for (int c = 0; c < 3; ++c) {
        x[c] = position_sum_.add(x0_[3 * i + c], drive_offset_(d, direction_[c], of_x), of_x);
        v[c] = drive_velocity_(speed, direction_[c], of_v);
      }
    }
    return (of_v ? bit(FixedSignal::velocity) : 0) | (of_x ? bit(FixedSignal::position) : 0) |
           (of_a ? bit(FixedSignal::accumulator) : 0);
  }

  ComputeStatus point_update(std::size_t i, Raw d, Raw speed, bool driving, ChunkResult& chunk) {
    const SignalMask saturated =
        point_arithmetic(i, d, speed, driving, &force_[3 * i], &x_[3 * i], &v_[3 * i]);
    return saturated ? note(saturated, ErrorSubject::point, i, chunk.overflows) : ComputeStatus{};
  }

  // D + dt Ddot, the element circuit's state update.
  Raw advance_damper(Raw damper, Raw damper_rate, bool& of) const {
    return damper_sum_.add(damper, damper_increment_(damper_rate, dt_, of), of);
  }

  // dt/m per point, a host-side constant like 1/(c1 + c2): rounded once from float64. LOAD
  // sets the constants after the point table, so dt and the masses are both this LOAD's.
  void derive_point_constants() {
    dt_over_m_.resize(points_);
    for (std::size_t i = 0; i < points_; ++i)
      dt_over_m_[i] = mass_kg_[i] > 0 ? ingress(dt_s_ / mass_kg_[i], FixedSignal::material,
                                                ErrorSubject::point, i)
                                      : 0;
    // The node batch's per-component view of dt/m and of which points move on their own.
    dt_over_m3_.resize(3 * points_);
    moves_.resize(3 * points_);
    driven_before_.assign(points_ + 1, 0);
    for (std::size_t i = 0; i < points_; ++i) {
      for (int c = 0; c < 3; ++c) {
        dt_over_m3_[3 * i + c] = dt_over_m_[i];
        moves_[3 * i + c] = mode_[i] == PointMode::fixed ? 0 : 1;
      }
      driven_before_[i + 1] = driven_before_[i] + (mode_[i] == PointMode::driven ? 1 : 0);
    }
  }

  // Counts saturations; with overflow = error the first one fails the command, naming the
  // lowest signal class that saturated and the element or point.
  ComputeStatus note(SignalMask saturated, ErrorSubject subject, std::size_t index,
                     FixedOverflowCounts& overflows) const {
    for (int s = 0; s < kFixedSignalCount; ++s)
      if (saturated & (1u << s)) ++overflows.by_signal[s];
    if (fixed_.mode.overflow != Overflow::error) return {};
    int first = 0;
    while (!(saturated & (1u << first)))
      ++first;
    return {ErrorCode::fixed_overflow, static_cast<std::uint32_t>(index),
            error_detail(static_cast<FixedSignal>(first), subject)};
  }

  // The AVX-512 sums' view of the fabric's wiring: per point the terms it adds (the elements it
  // ends), then those it subtracts (those it starts), as offsets into terms_.
  void build_sum_lists() {
    sum_start_.clear();
    sum_offsets_.clear();
    most_terms_at_a_point_ = incidence_.max_degree();
    if (incidence_.start.size() != points_ + 1) return;  // no wiring: nothing is summed
    sum_start_.reserve(2 * points_ + 1);
    sum_offsets_.reserve(incidence_.entries.size());
    for (std::size_t i = 0; i < points_; ++i)
      for (const std::uint32_t sign : {1u, 0u}) {
        sum_start_.push_back(static_cast<std::uint32_t>(sum_offsets_.size()));
        for (std::uint32_t j = incidence_.start[i]; j < incidence_.start[i + 1]; ++j)
          if ((incidence_.entries[j] & 1) == sign)
            sum_offsets_.push_back(3 * (incidence_.entries[j] >> 1));
      }
    sum_start_.push_back(static_cast<std::uint32_t>(sum_offsets_.size()));
  }

  // Each element's material constants for the batch, after a LOAD of either table; an element
  // naming no loaded material keeps the batch off (the scalar circuit reads what it reads).
  void copy_element_materials() {
    const std::size_t n = elements_.size();
    element_k1_.resize(n);
    element_c1_.resize(n);
    element_c2_.resize(n);
    element_inv_.resize(n);
    batch_materials_ok_ = true;
    for (std::size_t k = 0; k < n; ++k) {
      if (elements_[k].material >= materials_.size()) {
        batch_materials_ok_ = false;
        continue;
      }
      const FixedMaterial& m = materials_[elements_[k].material];
      element_k1_[k] = m.k1;
      element_c1_[k] = m.c1;
      element_c2_[k] = m.c2;
      element_inv_[k] = m.inv_c1_plus_c2;
    }
    const FixedElementBatchPlan& u = unscaled_plan_;
    const GraphValueBounds bounds = graph_value_bounds(element_circuit_graph(), fixed_);
    plan_.spring_product =
        scaled_material_product("spring_term", u.spring_product, element_k1_, bounds);
    plan_.damping_product =
        scaled_material_product("damping_term", u.damping_product, element_c1_, bounds);
    plan_.damper_rate_product =
        scaled_material_product("damper_rate", u.damper_rate_product, element_inv_, bounds);
    plan_.force_magnitude_product =
        scaled_material_product("force_magnitude", u.force_magnitude_product, element_c2_, bounds);
    element_materials_stale_ = false;
  }

  // Materials given in round numbers (200 N/m, 60 N s/m) carry dozens of trailing zero bits in
  // a wide material format, which keep them above the 52 bits of the batch's IFMA products. A
  // batch column of material constants (the first operand of `product`) is divided by the
  // largest 2^t that divides all its values, and the product's shift reduced by t: the same
  // exact product, rounded the same way, from an operand t bits narrower. t stays below the
  // shift (the rounding keeps its form) and within the fraction bits.
  // The constants being known, the column's largest magnitude bounds the product's first
  // operand where its format's would: small constants make the product exact in int64
  // (fixed_batch_product_bounds) in formats whose bounds alone would not, and where they do
  // not, give the second operand's limit below which it is (fixed_batch_operand_limit).
  FixedBatchMultiplier scaled_material_product(const char* product,
                                               const FixedBatchMultiplier& unscaled,
                                               std::vector<Raw>& column,
                                               const GraphValueBounds& bounds) const {
    const OperatorGraph& g = element_circuit_graph();
    FixedFormat material, other, to;
    operation_formats(g, product, fixed_, material, other, to);
    int t = std::min({unscaled.shift - 1, material.fraction_bits, material.width() - 2, 62});
    std::uint64_t largest = 0;
    for (const Raw value : column) {
      if (value != 0) t = std::min(t, __builtin_ctzll(static_cast<std::uint64_t>(value)));
      const auto u = static_cast<std::uint64_t>(value);
      largest = std::max(largest, value < 0 ? 0 - u : u);
    }
    FixedBatchMultiplier k = unscaled;
    if (t > 0) {
      for (Raw& value : column)
        value >>= t;  // exact: the low t bits are zero
      largest >>= t;
      material.fraction_bits -= t;
      bool usable = true;  // as the unscaled product: a shorter shift of the same kind
      k = batch_multiplier(material, other, to, fixed_.mode.rounding, usable);
      k.bounded = unscaled.bounded;  // the same values
    }
    fixed_batch_product_bounds(k, largest,
                               magnitude_bound(bounds, g.op_of(g.find_first(product)).operands[1]));
    fixed_batch_operand_limit(k, largest);
    return k;
  }

  // Whether every point's terms have magnitudes adding up within the accumulator's range, from
  // the largest term times the largest number of terms at a point: then quick_accumulate's
  // test passes at every point, and exact_sum gives its sums without making it.
  // (Where the AVX-512 sums run, vector_sums_fit decides instead.)
  bool all_sums_fit() const {
    std::uint64_t largest = 0;
    for (Raw t : terms_) {
      const auto u = static_cast<std::uint64_t>(t);
      largest = std::max(largest, t < 0 ? 0 - u : u);
    }
    std::uint64_t bound = 0;
    return !__builtin_mul_overflow(largest, std::uint64_t{most_terms_at_a_point_}, &bound) &&
           bound <= term_magnitude_limit_;
  }

  // Whether the AVX-512 sums need no checks at any point (fixed_point_sums_bounded): a pass
  // over the terms (a few microseconds on the default scenario) saves the sums' magnitudes,
  // two thirds of their instructions.
  bool vector_sums_fit() const {
    return fixed_point_sums_bounded(vector_sums_,
                                    fixed_max_magnitude_avx512(terms_.data(), terms_.size()),
                                    most_terms_at_a_point_);
  }

  // quick_accumulate's sums where all_sums_fit has shown them exact.
  void exact_sum(std::size_t i) {
    std::uint64_t sum[3] = {0, 0, 0};
    for (std::uint32_t j = incidence_.start[i], end = incidence_.start[i + 1]; j < end; ++j) {
      const std::uint32_t entry = incidence_.entries[j];
      const Raw* term = &terms_[3 * (entry >> 1)];
      const std::uint64_t negate = (entry & 1) - std::uint64_t{1};
      for (int c = 0; c < 3; ++c)
        sum[c] += (static_cast<std::uint64_t>(term[c]) ^ negate) - negate;
    }
    for (int c = 0; c < 3; ++c)
      force_[3 * i + c] = static_cast<Raw>(sum[c] << term_scale_bits_);
  }

  // Point i's sums on the fast path, exact while the magnitudes of its terms add up within
  // the accumulator's range (then no partial sum in any order saturates); false, with nothing
  // written, otherwise. The sums wrap in uint64 on the way and are exact at the end.
  bool quick_accumulate(std::size_t i) {
    std::uint64_t sum[3] = {0, 0, 0}, magnitude[3] = {0, 0, 0};
    bool misfit = false;
    for (std::uint32_t j = incidence_.start[i], end = incidence_.start[i + 1]; j < end; ++j) {
      const std::uint32_t entry = incidence_.entries[j];
      const Raw* term = &terms_[3 * (entry >> 1)];
      // +term where the point is the element's end, -term where it is its start.
      const std::uint64_t negate = (entry & 1) - std::uint64_t{1};
      for (int c = 0; c < 3; ++c) {
        const auto t = static_cast<std::uint64_t>(term[c]);
        const std::uint64_t sign = static_cast<std::uint64_t>(term[c] >> 63);
        sum[c] += (t ^ negate) - negate;
        misfit |= __builtin_add_overflow(magnitude[c], (t ^ sign) - sign, &magnitude[c]);
      }
    }
    for (int c = 0; c < 3; ++c)
      misfit |= magnitude[c] > term_magnitude_limit_;
    if (misfit) return false;
    for (int c = 0; c < 3; ++c)
      force_[3 * i + c] = static_cast<Raw>(sum[c] << term_scale_bits_);
    return true;
  }

  // One element circuit's arithmetic (sw/model/element_kernel.hpp's sequence, each result in
  // its format) on its operands.
  struct CircuitOutput {
    Raw terms[3];
    Raw damper_rate;
    Raw length, voigt_length;
    bool of_i = false, of_f = false;  // intermediate, force saturated
  };
  void element_arithmetic(const Raw* xi, const Raw* vi, const Raw* xj, const Raw* vj, Raw damper,
                          Raw natural_length, const FixedMaterial& p, CircuitOutput& out) const {
    bool of_i = false, of_f = false;
    const ElementOperators& o = ops_;
    Raw d[3], dv[3];
    for (int c = 0; c < 3; ++c) {
      d[c] = o.d.sub(xj[c], xi[c], of_i);
      dv[c] = o.dv.sub(vj[c], vi[c], of_i);
    }
    const Raw squared =
        o.length_squared.add3(o.d_squared(d[0], d[0], of_i), o.d_squared(d[1], d[1], of_i),
                              o.d_squared(d[2], d[2], of_i), of_i);  // (3)
    const Raw l = o.length(squared, of_i);
    const Raw inv_l = o.inverse_length(l, of_i);
    const Raw closing = o.d_dot_dv.add3(o.d_dv(d[0], dv[0], of_i), o.d_dv(d[1], dv[1], of_i),
                                        o.d_dv(d[2], dv[2], of_i), of_i);
    const Raw ldot = o.length_rate(closing, inv_l, of_i);  // (4)
    const Raw voigt_length = o.voigt_length.sub(l, damper, of_i);
    const Raw stretch = o.stretch.sub(voigt_length, natural_length, of_i);
    const Raw drive =
        o.drive.add(o.spring_term(p.k1, stretch, of_i), o.damping_term(p.c1, ldot, of_i), of_i);
    const Raw damper_rate = o.damper_rate(p.inv_c1_plus_c2, drive, of_i);
    const Raw f = o.force_magnitude.negated(p.c2, damper_rate, of_i);  // f = -c2 Ddot
    const Raw f_over_l = o.force_over_length(f, inv_l, of_i);          // (5)
    for (int c = 0; c < 3; ++c)
      out.terms[c] = o.force_terms(f_over_l, d[c], of_f);
    out.damper_rate = damper_rate;
    out.length = l;
    out.voigt_length = voigt_length;
    out.of_i = of_i;
    out.of_f = of_f;
  }

  // The circuit's verdict on element k: its saturations counted (and with overflow = error the
  // first one fails), a collapse (l below the collapse length), or D outside (0, l).
  ComputeStatus element_verdict(std::size_t k, Raw damper, const CircuitOutput& out,
                                FixedOverflowCounts& overflows) const {
    if (out.of_i | out.of_f) {
      const SignalMask saturated = (out.of_i ? bit(FixedSignal::intermediate) : 0) |
                                   (out.of_f ? bit(FixedSignal::force) : 0);
      const ComputeStatus s = note(saturated, ErrorSubject::element, k, overflows);
      if (!s.ok()) return s;
    }
    if (out.length < min_length_)
      return {ErrorCode::element_collapsed, static_cast<std::uint32_t>(k)};
    if (!(damper > 0 && out.voigt_length > 0))
      return {ErrorCode::damper_out_of_range, static_cast<std::uint32_t>(k)};
    return {};
  }

  // One element circuit: writes the element's force terms and damper rate, counts its
  // saturations, and fails on an overflow (overflow = error), a collapse or D outside (0, l).
  ComputeStatus element_circuit(std::size_t k, FixedOverflowCounts& overflows) {
    const FixedElement& e = elements_[k];
    CircuitOutput out;
    element_arithmetic(&x_[3 * e.start], &v_[3 * e.start], &x_[3 * e.end], &v_[3 * e.end],
                       damper_[k], e.natural_length, materials_[e.material], out);
    std::copy(out.terms, out.terms + 3, &terms_[3 * k]);
    damper_rate_[k] = out.damper_rate;
    return element_verdict(k, damper_[k], out, overflows);
  }

  // The fabric for point i: its terms in table order from 0 (banked read-modify-write, spatial
  // chain), or a pairwise tree over them (spatial balanced). Adds of one format are exact
  // unless they saturate, so the orders differ only where the accumulator overflows.
  ComputeStatus accumulate(std::size_t i, ChunkResult& chunk) {
    const bool tree = fabric_ == Fabric::spatial && tree_ == AdderTree::balanced;
    const std::uint32_t begin = incidence_.start[i], end = incidence_.start[i + 1];
    bool of = false;
    for (int c = 0; c < 3; ++c) {
      Raw sum = 0;
      if (!tree) {
        for (std::uint32_t j = begin; j < end; ++j) {
          const std::uint32_t entry = incidence_.entries[j];
          const Raw term = terms_[3 * (entry >> 1) + c];
          sum = (entry & 1) ? accumulate_.add(sum, term, of) : accumulate_.sub(sum, term, of);
        }
      } else {
        std::vector<Raw>& level = chunk.level;
        level.clear();
        for (std::uint32_t j = begin; j < end; ++j) {
          const std::uint32_t entry = incidence_.entries[j];
          const FixedWide term = terms_[3 * (entry >> 1) + c];
          level.push_back(term_to_accumulator_((entry & 1) ? term : -term, of));
        }
        while (level.size() > 1) {
          std::size_t out = 0;
          for (std::size_t j = 0; j + 1 < level.size(); j += 2)
            level[out++] = accumulator_sum_.add(level[j], level[j + 1], of);
          if (level.size() % 2) level[out++] = level.back();
          level.resize(out);
        }
        sum = level.empty() ? 0 : level[0];
      }
      force_[3 * i + c] = sum;
    }
    return of ? note(bit(FixedSignal::accumulator), ErrorSubject::point, i, chunk.overflows)
              : ComputeStatus{};
  }

  // body(j, chunk) for j in [0, count): independent units (element circuits, points) in chunks
  // on the pool's threads, each chunk stopping at its first failure. Chunks after the first
  // failing one are discarded, so the outcome and the saturation counts are those of one
  // unit after the other.
  template <class Body>
  ComputeStatus in_chunks(std::size_t count, const Body& body) {
    return in_chunk_ranges(count, [&](std::size_t begin, std::size_t end, ChunkResult& chunk) {
      for (std::size_t j = begin; j < end; ++j) {
        const ComputeStatus s = body(j, chunk);
        if (!s.ok()) return s;
      }
      return ComputeStatus{};
    });
  }
  // The same with body(begin, end, chunk) for a chunk's whole range, returning its first
  // failure.
  // `parallel` false keeps a pass on the calling thread: one cheaper than waking the workers.
  // Chunks begin at multiples of `grain` (the element batch's sixteen, so that no chunk but
  // the table's last ends in elements left to the scalar circuit).
  // `state`: what the body writes of the datapath's state, `per_unit` values a unit. On the
  // threads a chunk runs before those ahead of it have finished; each saves its share of the
  // state first, and where an earlier chunk fails, the shares of those after it are put back,
  // so that the state after a failed pass is also that of one unit after the other. The
  // forces are outputs, not state: after a failed pass the sums' are left as the lanes and
  // threads wrote them (the AVX-512 sums write a whole range before its misfits are added).
  struct ChunkState {
    std::vector<Raw>* values = nullptr;
    std::size_t per_unit = 1;
  };
  template <class RangeBody>
  ComputeStatus in_chunk_ranges(std::size_t count, const RangeBody& body, bool parallel = true,
                                std::size_t grain = 1, std::array<ChunkState, 2> state = {}) {
    const std::size_t chunks =
        parallel && pool_ && count >= kParallelUnits ? 4 * pool_->threads() : 1;
    if (chunk_results_.size() < chunks) chunk_results_.resize(chunks);
    const std::size_t grains = (count + grain - 1) / grain;
    auto boundary = [&](std::size_t c) { return std::min(count, grain * (grains * c / chunks)); };
    // The values of `state` from chunk c's range (saved_state_[s], at the same offsets).
    auto share = [&](std::vector<Raw>& of, std::size_t s, std::size_t c) {
      const std::size_t n = state[s].per_unit;
      return std::make_pair(of.begin() + static_cast<std::ptrdiff_t>(n * boundary(c)),
                            of.begin() + static_cast<std::ptrdiff_t>(n * boundary(c + 1)));
    };
    for (std::size_t s = 0; s < state.size(); ++s)
      if (chunks > 1 && state[s].values) saved_state_[s].resize(state[s].values->size());
    auto run_chunk = [&](std::size_t c) {
      ChunkResult& chunk = chunk_results_[c];
      chunk.overflows = {};
      for (std::size_t s = 0; s < state.size(); ++s)
        if (c > 0 && state[s].values) {
          const auto [first, last] = share(*state[s].values, s, c);
          std::copy(first, last, share(saved_state_[s], s, c).first);
        }
      chunk.status = body(boundary(c), boundary(c + 1), chunk);
    };
    if (chunks > 1)
      pool_->for_each(chunks, run_chunk);
    else
      run_chunk(0);
    for (std::size_t c = 0; c < chunks; ++c) {
      const ChunkResult& chunk = chunk_results_[c];
      for (int s = 0; s < kFixedSignalCount; ++s)
        overflows_.by_signal[s] += chunk.overflows.by_signal[s];
      if (chunk.status.ok()) continue;
      for (std::size_t later = c + 1; later < chunks; ++later)
        for (std::size_t s = 0; s < state.size(); ++s)
          if (state[s].values) {
            const auto [first, last] = share(saved_state_[s], s, later);
            std::copy(first, last, share(*state[s].values, s, later).first);
          }
      return chunk.status;
    }
    return {};
  }

  Fabric fabric_;
  AdderTree tree_;
  FixedPointConfig fixed_;
  double resolution_[kFixedSignalCount];
  // The element circuit's operators, one per operation of its graph (a vector's components
  // share one).
  struct ElementOperators {
    FixedAdder d, dv, length_squared, d_dot_dv, voigt_length, stretch, drive;
    FixedMultiplier d_squared, d_dv, length_rate, spring_term, damping_term, damper_rate,
        force_magnitude, force_over_length, force_terms;
    FixedSquareRoot length;
    FixedReciprocal inverse_length;
  };
  ElementOperators ops_;
  FixedFormat length_format_, rate_format_;  // of l (and the collapse length), of Ddot
  double rate_resolution_ = 1;
  FixedAdder accumulate_, accumulator_sum_, velocity_sum_, position_sum_, damper_sum_;
  FixedMultiplier velocity_increment_, position_increment_, drive_offset_, drive_velocity_,
      damper_increment_;
  FixedRounder term_to_accumulator_;
  bool fast_sums_ = false;
  int term_scale_bits_ = 0;  // accumulator fraction bits - force fraction bits
  std::uint64_t term_magnitude_limit_ = 0;
  FixedPointSums vector_sums_;
  std::vector<std::uint32_t> sum_start_, sum_offsets_;  // build_sum_lists()
  std::uint32_t most_terms_at_a_point_ = 0;             // build_sum_lists()

  FixedElementBatchPlan plan_;
  // The plan before copy_element_materials scales its material products.
  FixedElementBatchPlan unscaled_plan_;
  bool avx512_ = false;  // the processor runs the batches and the other AVX-512 helpers
  bool batch_ = false;
  unsigned (*element_batch_)(const FixedElementBatchPlan&, const FixedElementBatchData&,
                             std::size_t, Raw*, Raw*) = nullptr;
  unsigned (*element_pair_)(const FixedElementBatchPlan&, const FixedElementBatchData&, std::size_t,
                            Raw*, Raw*) = nullptr;
  FixedNodeBatchPlan node_plan_;
  bool node_batch_ = false;
  decltype(&fixed_point_update_batch_avx512) point_update_ = nullptr;
  decltype(&fixed_damper_update_avx512) damper_update_ = nullptr;
  std::vector<Raw> dt_over_m3_, moves_;       // per component: dt/m, 1 where the point is not fixed
  std::vector<std::uint32_t> driven_before_;  // driven points below each index
  // The element table as the batch gathers it; an index beyond kMaxBatchIndex turns it off.
  static constexpr std::uint32_t kMaxBatchIndex = 1u << 28;
  bool batch_indices_ok_ = true;
  std::vector<std::int32_t> start3_, end3_;
  std::vector<Raw> element_k1_, element_c1_, element_c2_, element_inv_;
  bool element_materials_stale_ = true, batch_materials_ok_ = false;
  std::vector<Raw> natural_length_;

  std::size_t points_ = 0;
  std::vector<FixedElement> elements_;
  std::vector<FixedMaterial> materials_;
  std::vector<double> mass_kg_;
  std::vector<Raw> x_, v_, x0_, ext_, force_, damper_, damper_rate_, terms_, drive_, dt_over_m_;
  std::vector<Raw> damper_next_;  // the structural model's second half of D (by step)
  std::vector<PointMode> mode_;
  std::vector<std::uint32_t> probe_points_;
  std::vector<Raw> probe_x_, probe_f_;
  double dt_s_ = 0;
  Raw dt_ = 0, min_length_ = 0, direction_[3] = {0, 0, 0};
  // The passes' threads (none for one thread) and what each chunk of a pass found. Below
  // kParallelUnits units a pass ends before the threads would wake. The batched element
  // circuits take about 10 ns an element on one thread: on two, the default scenario's 7560
  // took 104 us a step where one thread took 137, and 7^3 points' 2.4k elements 37 where one
  // took 43 (random format set 2 of bench_fixed_formats; the float64 engine, at about 3 ns an
  // element, ran slower on two threads there and keeps its own threshold of 16384).
  static constexpr std::size_t kParallelUnits = 2048;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<ChunkResult> chunk_results_;
  std::vector<Raw> saved_state_[2];  // in_chunk_ranges' shares of the state, by chunk
  PointIncidence incidence_;
  ComputeStatus ingress_status_;
  FixedOverflowCounts overflows_;
  std::vector<double> view_x_, view_v_, view_damper_, view_force_;
};

}  // namespace

FixedElementBatchPlan make_fixed_element_batch_plan(const FixedPointConfig& fixed) {
  // Every operator in the formats of its operation in the graph: its operands' and its own.
  const OperatorGraph& g = element_circuit_graph();
  const Rounding r = fixed.mode.rounding;
  FixedElementBatchPlan plan;
  bool usable = true;
  auto formats_of = [&](const char* name, FixedFormat& a, FixedFormat& b, FixedFormat& to) {
    operation_formats(g, name, fixed, a, b, to);
  };
  // Operations that the formats alone keep within range need no tests in the batch.
  const GraphValueBounds bounds = graph_value_bounds(g, fixed);
  auto adder = [&](const char* name) {
    FixedFormat a, b, to;
    formats_of(name, a, b, to);
    FixedBatchAdder k = batch_adder(a, b, to, r, usable);
    // And within the lanes' int64: each scaled operand at most 2^60, their sum (of three at
    // most) and the rounding's half below 2^63.
    const int v = g.find_first(name);
    const GraphOp& o = g.op_of(v);
    bool in_int64 = true;
    for (int j = 0; j < operand_count(o.kind); ++j) {
      const int scale = j == 0 ? k.scale_a : j == 1 ? k.scale_b : 0;
      in_int64 &= scale <= 60 && bounds.largest[static_cast<std::size_t>(o.operands[j])] <=
                                     FixedWide(1) << (60 - scale);
    }
    k.bounded = bounds.saturation_free[static_cast<std::size_t>(v)] && in_int64;
    return k;
  };
  auto multiplier = [&](const char* name) {
    FixedFormat a, b, to;
    formats_of(name, a, b, to);
    FixedBatchMultiplier k = batch_multiplier(a, b, to, r, usable);
    const int v = g.find_first(name);
    k.bounded = bounds.saturation_free[static_cast<std::size_t>(v)];
    const GraphOp& o = g.op_of(v);
    fixed_batch_product_bounds(k, magnitude_bound(bounds, o.operands[0]),
                               magnitude_bound(bounds, o.operands[1]));
    return k;
  };
  plan.nearest = r == Rounding::nearest;
  plan.position_difference = adder("d");
  plan.velocity_difference = adder("dv");
  plan.intermediate_sum = adder("length_squared");
  plan.d_dot_dv_sum = adder("d_dot_dv");
  plan.drive_sum = adder("drive");
  plan.length_difference = adder("voigt_length");
  plan.stretch_difference = adder("stretch");
  plan.d_squared_product = multiplier("d_squared");
  plan.d_dv_product = multiplier("d_dv");
  plan.length_rate_product = multiplier("length_rate");
  plan.force_over_length_product = multiplier("force_over_length");
  plan.spring_product = multiplier("spring_term");
  plan.damping_product = multiplier("damping_term");
  plan.damper_rate_product = multiplier("damper_rate");
  plan.force_magnitude_product = multiplier("force_magnitude");
  plan.force_output = multiplier("force_terms");
  // FixedSquareRoot's scaling: the root of l^2 2^k, k = 2 n(l) - n(l^2), with extra bits
  // where k < 0.
  FixedFormat squared, unused, length;
  formats_of("length", squared, unused, length);
  const int root_k = 2 * length.fraction_bits - squared.fraction_bits;
  plan.root_extra_bits = root_k >= 0 ? 0 : (1 - root_k) / 2;
  plan.root_shift = root_k + 2 * plan.root_extra_bits;
  usable &= plan.root_shift >= 0 && plan.root_shift <= 126;
  plan.root_scale = std::ldexp(1.0, plan.root_shift);
  plan.root_max = length.max_raw();
  FixedFormat inverse;
  formats_of("inverse_length", length, unused, inverse);
  const int k = length.fraction_bits + inverse.fraction_bits;  // 1/l = 2^k / l
  usable &= k <= 126;
  plan.reciprocal_numerator = std::ldexp(1.0, k);
  plan.reciprocal_limit = k <= 112 ? 0x1p62 : 0x1p50;
  plan.reciprocal_numerator_hi = k >= 64 ? std::int64_t(1) << (k - 64) : 0;
  plan.reciprocal_numerator_lo = k >= 64 ? 0 : static_cast<std::int64_t>(std::uint64_t{1} << k);
  plan.reciprocal_max = inverse.max_raw();
  plan.usable = usable;
  auto shifts_1_to_63 = [](const FixedBatchMultiplier& m) { return m.shift >= 1 && m.shift <= 63; };
  plan.avx2_usable = true;
  for (const FixedBatchMultiplier* m :
       {&plan.d_squared_product, &plan.d_dv_product, &plan.length_rate_product,
        &plan.force_over_length_product, &plan.spring_product, &plan.damping_product,
        &plan.damper_rate_product, &plan.force_magnitude_product, &plan.force_output})
    plan.avx2_usable &= shifts_1_to_63(*m);
  return plan;
}

namespace {
// The largest |b| for which |a| b + half stays within int64 for every |a| up to largest_a: the
// one bound both the int64 path's plan and its limit found at run time take. 0 where the shift
// is not 1..63 (the path's rounding is an add and a right shift).
std::uint64_t int64_operand_limit(const FixedBatchMultiplier& k, std::uint64_t largest_a) {
  if (k.shift < 1 || k.shift > 63) return 0;
  const std::uint64_t room = (std::uint64_t{1} << 63) - 1 - static_cast<std::uint64_t>(k.half);
  return room / std::max<std::uint64_t>(largest_a, 1);
}
}  // namespace

void fixed_batch_product_bounds(FixedBatchMultiplier& k, std::uint64_t largest_a,
                                std::uint64_t largest_b) {
  // a = 0 leaves any b's product within int64.
  k.exact_in_int64 = k.shift >= 1 && k.shift <= 63 &&
                     (largest_a == 0 || largest_b <= int64_operand_limit(k, largest_a));
  constexpr std::uint64_t kIfmaDigit = std::uint64_t{1} << 52;
  if (k.ifma == 1 && largest_a < kIfmaDigit && largest_b < kIfmaDigit) k.ifma = 2;
}

void fixed_batch_operand_limit(FixedBatchMultiplier& k, std::uint64_t largest_a) {
  k.b_limit = k.exact_in_int64 ? 0 : static_cast<std::int64_t>(int64_operand_limit(k, largest_a));
}

FixedBatchAdder make_fixed_batch_adder(const FixedFormat& fa, const FixedFormat& fb,
                                       const FixedFormat& to, Rounding rounding, bool& usable) {
  return batch_adder(fa, fb, to, rounding, usable);
}

FixedBatchMultiplier make_fixed_batch_multiplier(const FixedFormat& fa, const FixedFormat& fb,
                                                 const FixedFormat& to, Rounding rounding,
                                                 bool& usable) {
  return batch_multiplier(fa, fb, to, rounding, usable);
}

FixedPointSums make_fixed_point_sums(const FixedFormat& force, const FixedFormat& accumulator,
                                     Rounding rounding) {
  const int scale = accumulator.fraction_bits - force.fraction_bits;
  FixedPointSums sums;
  sums.scale_bits = std::max(0, scale);
  sums.round_bits = std::max(0, -scale);
  sums.round_half = sums.round_bits > 0 && rounding == Rounding::nearest
                        ? std::int64_t(1) << (sums.round_bits - 1)
                        : 0;
  sums.limit = sums.scale_bits <= 63
                   ? static_cast<std::uint64_t>(accumulator.max_raw()) >> sums.scale_bits
                   : 0;
  return sums;
}

bool fixed_point_sums_bounded(const FixedPointSums& sums, std::uint64_t largest,
                              std::uint32_t most_terms) {
  if (largest >= std::uint64_t{1} << 62) return false;
  const std::uint64_t rounded =
      sums.round_bits > 0
          ? ((largest + static_cast<std::uint64_t>(sums.round_half)) >> sums.round_bits) + 1
          : largest;
  std::uint64_t bound = 0;
  return !__builtin_mul_overflow(rounded, std::uint64_t{most_terms}, &bound) && bound <= sums.limit;
}

FixedNodeBatchPlan make_fixed_node_batch_plan(const FixedPointConfig& fixed) {
  const FixedFormat& P = fixed.format(FixedSignal::position);
  const FixedFormat& V = fixed.format(FixedSignal::velocity);
  const FixedFormat& Dl = fixed.format(FixedSignal::damper_length);
  const FixedFormat& A = fixed.format(FixedSignal::accumulator);
  const FixedFormat& M = fixed.format(FixedSignal::material);
  const Rounding r = fixed.mode.rounding;
  FixedNodeBatchPlan plan;
  bool usable = true;
  plan.accumulator_sum = batch_adder(A, A, A, r, usable);
  plan.velocity_sum = batch_adder(V, V, V, r, usable);
  plan.position_sum = batch_adder(P, P, P, r, usable);
  plan.damper_sum = batch_adder(Dl, Dl, Dl, r, usable);
  plan.velocity_increment = batch_multiplier(A, M, V, r, usable);
  plan.position_increment = batch_multiplier(V, M, P, r, usable);
  // Ddot in its own format (the element circuit's damper_rate), dt, into D.
  plan.damper_increment = batch_multiplier(operator_format("damper_rate", fixed), M, Dl, r, usable);
  plan.usable = usable;
  return plan;
}

bool fixed_element_batch_available() {
#if defined(__x86_64__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#else
  return false;
#endif
}
bool fixed_element_batch_avx2_available() {
  return cpu_has_avx2();
}
bool fixed_element_batch_ifma_available() {
#if defined(__x86_64__)
  return fixed_element_batch_available() && __builtin_cpu_supports("avx512ifma");
#else
  return false;
#endif
}

std::unique_ptr<Datapath> make_fixed_datapath(const AcceleratorConfig& config) {
  return std::make_unique<FixedDatapath>(config);
}

}  // namespace rheosim::hw
