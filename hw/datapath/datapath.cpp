#include "hw/datapath/datapath.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "hw/datapath/circuits.hpp"

#include "hw/datapath/point_incidence.hpp"
#include "sw/model/element_kernel.hpp"
#include "sw/model/force_accumulation.hpp"
#include "sw/model/force_engine.hpp"
#include "sw/model/point_order.hpp"
#include "sw/model/point_update.hpp"
#include "sw/model/point_update_avx2.hpp"

namespace rheosim::hw {

void DatapathCircuits::element_constants(std::uint32_t, Word[6]) const {
  throw std::logic_error("element_constants: only the fixed-point datapath has an RTL circuit");
}
void DatapathCircuits::judge_element(std::uint32_t, bool, const ElementCircuitFlags&,
                                     ElementResult&) {
  throw std::logic_error("judge_element: only the fixed-point datapath has an RTL circuit");
}

using namespace device;

namespace {

template <class Real>
struct ElementEntry {
  std::uint32_t start, end, material;
  Real natural_length;
};

// A Real's bits as a datapath word and back (float32 in the low 32 bits).
template <class Real>
Word to_word(Real value) {
  if constexpr (sizeof(Real) == 8) {
    Word w;
    std::memcpy(&w, &value, 8);
    return w;
  } else {
    std::uint32_t bits;
    std::memcpy(&bits, &value, 4);
    return bits;
  }
}
template <class Real>
Real from_word(Word w) {
  Real value;
  if constexpr (sizeof(Real) == 8) {
    std::memcpy(&value, &w, 8);
  } else {
    const auto bits = static_cast<std::uint32_t>(w);
    std::memcpy(&value, &bits, 4);
  }
  return value;
}
template <class Real>
void from_words(const Word* w, Real* out) {
  for (int c = 0; c < 3; ++c)
    out[c] = from_word<Real>(w[c]);
}
template <class Real>
void to_words(const Real* values, Word* out) {
  for (int c = 0; c < 3; ++c)
    out[c] = to_word(values[c]);
}

template <class Real>
class LocalDatapath final : public Datapath, public DatapathCircuits {
 public:
  explicit LocalDatapath(const AcceleratorConfig& config)
      : fabric_(config.fabric), tree_(config.adder_tree), threads_(config.simulation_threads) {}

  void load_elements(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    drop_engine();
    advanced_ = false;
    elements_.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      const auto r = decode<ElementTableRecord>(bytes.data(), k, kReal);
      elements_[k] = {r.start, r.end, r.material, static_cast<Real>(r.natural_length_m)};
    }
    damper_.assign(count, Real(0));
    damper_next_.assign(count, Real(0));
    damper_rate_.assign(count, Real(0));
    build_incidence();
  }

  void load_materials(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    drop_engine();
    materials_.resize(count);
    for (std::size_t m = 0; m < count; ++m) {
      const auto r = decode<MaterialTableRecord>(bytes.data(), m, kReal);
      materials_[m] = {static_cast<Real>(r.k1), static_cast<Real>(r.c1), static_cast<Real>(r.c2),
                       static_cast<Real>(r.inv_c1_plus_c2)};
    }
  }

  void load_points(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    drop_engine();
    points_ = count;
    mass_.resize(count);
    x0_.resize(3 * count);
    mode_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const auto r = decode<PointTableRecord>(bytes.data(), i, kReal);
      mass_[i] = static_cast<Real>(r.mass_kg);
      for (int c = 0; c < 3; ++c)
        x0_[3 * i + c] = static_cast<Real>(r.x0[c]);
      mode_[i] = r.mode;
    }
    // Per point, whether a node update integrates it (0, as the vector update takes it),
    // while the indenter drives its points and once it has let them go.
    for (const bool driving : {false, true}) {
      std::vector<std::uint8_t>& integrated = integrated_[driving];
      integrated.resize(count);
      for (std::size_t i = 0; i < count; ++i)
        integrated[i] =
            mode_[i] == PointMode::free || (mode_[i] == PointMode::driven && !driving) ? 0 : 1;
    }
    x_.assign(3 * count, Real(0));
    v_.assign(3 * count, Real(0));
    ext_.assign(3 * count, Real(0));
    force_.assign(3 * count, Real(0));
    build_incidence();
  }

  void load_state(const std::vector<std::uint8_t>& bytes) override {
    advanced_ = false;
    for (std::size_t i = 0; i < points_; ++i) {
      const auto r = decode<StateRecord>(bytes.data(), i, kReal);
      for (int c = 0; c < 3; ++c) {
        x_[3 * i + c] = static_cast<Real>(r.x[c]);
        v_[3 * i + c] = static_cast<Real>(r.v[c]);
      }
    }
  }
  void load_damper(const std::vector<std::uint8_t>& bytes) override {
    unpack(bytes, damper_);
    to_visit_order(damper_);
    advanced_ = false;
  }
  void load_external(const std::vector<std::uint8_t>& bytes) override { unpack(bytes, ext_); }
  void load_probe_list(const std::vector<std::uint8_t>& bytes, std::size_t count) override {
    probe_points_.resize(count);
    for (std::size_t j = 0; j < count; ++j)
      probe_points_[j] = get_u32(bytes.data() + 4 * j);
    probe_x_.assign(3 * count, Real(0));
    probe_f_.assign(3 * count, Real(0));
  }
  void load_drive(const std::vector<std::uint8_t>& bytes, std::size_t steps) override {
    drive_.resize(2 * steps);
    for (std::size_t j = 0; j < steps; ++j) {
      const auto r = decode<DriveRecord>(bytes.data(), j, kReal);
      drive_[2 * j] = static_cast<Real>(r.displacement_m);
      drive_[2 * j + 1] = static_cast<Real>(r.speed_m_s);
    }
  }
  void set_constants(double dt_s, double min_length_m, const double direction[3]) override {
    advanced_ = false;
    dt_ = static_cast<Real>(dt_s);
    min_length_ = static_cast<Real>(min_length_m);
    for (int c = 0; c < 3; ++c)
      direction_[c] = static_cast<Real>(direction[c]);
  }

  void prepare_passes() override {
    if constexpr (std::is_same_v<Real, double>) {
      if (!engine_ && !structural_) make_engine();
    }
  }

  ComputeStatus force_pass() override { return pass(true); }
  ComputeStatus step_force_pass() override { return pass(false); }

  void capture_probe() override {
    capture_probe_points(probe_points_, x_, force_, probe_x_, probe_f_);
  }

  // The points [begin, end) of a node update; returns a sum that is finite when they all are.
  // The integrated points first (in double precision the golden model's update, four points
  // at a time where the CPU can), then the driven ones' prescribed motion.
  Real update_points(std::size_t begin, std::size_t end, Real d, Real speed, bool driving) {
    Real check;
    if constexpr (std::is_same_v<Real, double>)
      check = semi_implicit_euler_points_fast(x_.data(), v_.data(), force_.data(), ext_.data(),
                                              mass_.data(), integrated_[driving].data(), dt_, begin,
                                              end);
    else
      check =
          semi_implicit_euler_points(x_.data(), v_.data(), force_.data(), ext_.data(), mass_.data(),
                                     integrated_[driving].data(), dt_, begin, end);
    if (driving)
      for (std::size_t i = begin; i < end; ++i)
        if (mode_[i] == PointMode::driven) drive_point(i, d, speed);
    return check;
  }

  // A driven point at drive distance d [m] along the indenter's direction, at its speed.
  void drive_point(std::size_t i, Real d, Real speed) {
    for (int c = 0; c < 3; ++c) {
      x_[3 * i + c] = x0_[3 * i + c] + d * direction_[c];
      v_[3 * i + c] = speed * direction_[c];
    }
  }

  ComputeStatus node_update(std::size_t drive_step, bool driving) override {
    const Real d = driving ? drive_[2 * drive_step] : Real(0);
    const Real speed = driving ? drive_[2 * drive_step + 1] : Real(0);
    // Every point on its own: on the engine's threads where it has them (the sum below only
    // tells whether all are finite, so its order does not matter).
    ThreadPool* pool = engine_ ? engine_->pool() : nullptr;
    Real check = 0;
    if (pool && points_ >= kParallelPoints) {
      const std::size_t chunks = pool->threads();
      std::vector<Real> sums(chunks, Real(0));
      pool->for_each(chunks, [&](std::size_t c) {
        sums[c] =
            update_points(points_ * c / chunks, points_ * (c + 1) / chunks, d, speed, driving);
      });
      for (const Real sum : sums)
        check += sum;
    } else {
      check = update_points(0, points_, d, speed, driving);
    }
    // D += dt Ddot: the element circuit's state update needs no divide. Whether D stays in
    // (0, l) is checked by the next force pass, which has l. The engine formed it with the
    // pass (the same operation on the same values).
    if (advanced_) {
      damper_.swap(damper_next_);
      check += static_cast<Real>(advanced_sum_);
      advanced_ = false;
    } else {
      for (std::size_t k = 0; k < damper_.size(); ++k) {
        damper_[k] = advance_damper_length(damper_[k], damper_rate_[k], dt_);
        check += damper_[k];
      }
    }
    if (!std::isfinite(check)) {
      for (std::size_t i = 0; i < points_; ++i)
        for (int c = 0; c < 3; ++c)
          if (!std::isfinite(x_[3 * i + c]) || !std::isfinite(v_[3 * i + c]))
            return {ErrorCode::non_finite, static_cast<std::uint32_t>(i)};
      for (std::size_t k = 0; k < damper_.size(); ++k)
        if (!std::isfinite(damper_[at(k)]))
          return {ErrorCode::damper_out_of_range, static_cast<std::uint32_t>(k)};
    }
    return {};
  }

  void store_state(std::vector<std::uint8_t>& bytes) const override {
    bytes.clear();
    for (std::size_t i = 0; i < points_; ++i) {
      StateRecord r;
      for (int c = 0; c < 3; ++c) {
        r.x[c] = x_[3 * i + c];
        r.v[c] = v_[3 * i + c];
      }
      encode(r, kReal, bytes);
    }
  }
  void store_damper(std::vector<std::uint8_t>& bytes) const override {
    pack_in_table_order(damper_, bytes);
  }
  void store_forces(std::vector<std::uint8_t>& bytes) const override { pack(force_, bytes); }
  void store_damper_rate(std::vector<std::uint8_t>& bytes) const override {
    pack_in_table_order(damper_rate_, bytes);
  }
  void store_probe(std::vector<std::uint8_t>& bytes) const override {
    bytes.clear();
    for (std::size_t j = 0; j < probe_points_.size(); ++j) {
      ProbeRecord r;
      for (int c = 0; c < 3; ++c) {
        r.x[c] = probe_x_[3 * j + c];
        r.force[c] = probe_f_[3 * j + c];
      }
      encode(r, kReal, bytes);
    }
  }

  std::vector<std::pair<std::uint32_t, std::uint32_t>> element_ends() const override {
    return element_ends_of(elements_);
  }
  std::uint32_t max_point_degree() const override { return incidence_.max_degree(); }
  std::size_t points() const override { return points_; }
  std::size_t elements() const override { return elements_.size(); }

  DatapathView view() override {
    if constexpr (std::is_same_v<Real, double>) {
      return {&x_,
              &v_,
              &damper_,
              &force_,
              rates_stored_ ? &damper_rate_ : nullptr,
              visit_.empty() ? nullptr : &visit_,
              layout_};
    } else {
      widen(x_, view_x_), widen(v_, view_v_), widen(damper_, view_damper_);
      widen(force_, view_force_), widen(damper_rate_, view_damper_rate_);
      return {&view_x_, &view_v_, &view_damper_, &view_force_, &view_damper_rate_};
    }
  }

  // --- DatapathCircuits (the structural model)

  DatapathCircuits& circuits() override {
    // The structural model reads and writes D in table order, and sums in its banks' order:
    // the zero-time engine and its visit order go.
    if (!structural_) {
      drop_engine();
      structural_ = true;
    }
    damper_next_.resize(damper_.size());
    return *this;
  }

  void read_element(std::uint32_t k, ElementOperands& into) const override {
    const ElementEntry<Real>& e = elements_[k];
    into.element = k;
    into.start = e.start;
    into.end = e.end;
    into.material = e.material;
    into.natural_length = to_word(e.natural_length);
  }
  Word damper(std::uint32_t k, std::size_t step) const override {
    return to_word(step % 2 == 0 ? damper_[k] : damper_next_[k]);
  }
  void write_damper(std::uint32_t k, std::size_t step, Word value) override {
    (step % 2 == 0 ? damper_next_[k] : damper_[k]) = from_word<Real>(value);
  }
  void write_damper_rate(std::uint32_t k, Word value) override {
    damper_rate_[k] = from_word<Real>(value);
    rates_stored_ = true;
  }
  void commit_damper(std::size_t steps) override {
    if (steps % 2 == 1) damper_.swap(damper_next_);
    advanced_ = false;
  }

  void read_point(std::uint32_t p, Word x[3], Word v[3]) const override {
    to_words(&x_[3 * p], x);
    to_words(&v_[3 * p], v);
  }
  void write_point(std::uint32_t p, const Word x[3], const Word v[3]) override {
    from_words(x, &x_[3 * p]);
    from_words(v, &v_[3 * p]);
  }

  void evaluate(const ElementOperands& in, bool advance, ElementResult& out) override {
    Real xi[3], vi[3], xj[3], vj[3];
    from_words(in.x_start, xi), from_words(in.v_start, vi);
    from_words(in.x_end, xj), from_words(in.v_end, vj);
    const Real damper = from_word<Real>(in.damper_length);
    const ElementOutputT<Real> e = evaluate_element(
        xi, vi, xj, vj, damper, from_word<Real>(in.natural_length), materials_[in.material]);
    const Real fe[3] = {e.fe_x, e.fe_y, e.fe_z};
    to_words(fe, out.force);
    out.damper_rate = to_word(e.damper_rate);
    out.status = {};
    out.damper_status = {};
    // The force pass's checks, as pass() makes them: collapse first, then D in (0, l).
    if (!(e.length >= min_length_))
      out.status = {ErrorCode::element_collapsed, in.element};
    else if (!(damper > Real(0) && e.voigt_length > Real(0)))
      out.status = {ErrorCode::damper_out_of_range, in.element};
    if (advance) {
      const Real next = advance_damper_length(damper, e.damper_rate, dt_);
      out.damper_next = to_word(next);
      if (!std::isfinite(next)) out.damper_status = {ErrorCode::damper_out_of_range, in.element};
    }
  }

  void accumulate(Word sum[3], const Word term[3], bool subtract, bool first,
                  bool&) const override {
    for (int c = 0; c < 3; ++c) {
      const Real s = first ? Real(0) : from_word<Real>(sum[c]);
      const Real t = from_word<Real>(term[c]);
      sum[c] = to_word(subtract ? s - t : s + t);
    }
  }
  void term_to_sum(const Word term[3], bool negate, Word out[3], bool&) const override {
    for (int c = 0; c < 3; ++c) {
      const Real t = from_word<Real>(term[c]);
      out[c] = to_word(negate ? -t : t);
    }
  }
  void add_sums(const Word a[3], const Word b[3], Word out[3], bool&) const override {
    for (int c = 0; c < 3; ++c)
      out[c] = to_word(from_word<Real>(a[c]) + from_word<Real>(b[c]));
  }
  void read_sum(std::uint32_t p, Word sum[3]) const override { to_words(&force_[3 * p], sum); }
  void write_sum(std::uint32_t p, const Word sum[3]) override { from_words(sum, &force_[3 * p]); }
  ComputeStatus note_sum_saturation(std::uint32_t) override { return {}; }

  void update_point(std::uint32_t p, std::size_t drive_step, bool driving, const Word xw[3],
                    const Word vw[3], const Word sum[3], PointUpdate& out) override {
    Real x[3], v[3], internal[3];
    from_words(xw, x);
    from_words(vw, v);
    from_words(sum, internal);
    const PointMode mode = mode_[p];
    if (integrated_[driving][p] == 0) {
      semi_implicit_euler_point(x, v, internal, &ext_[3 * p], mass_[p], dt_);
    } else if (mode == PointMode::driven) {
      const Real d = drive_[2 * drive_step], speed = drive_[2 * drive_step + 1];
      for (int c = 0; c < 3; ++c) {
        x[c] = x0_[3 * p + c] + d * direction_[c];
        v[c] = speed * direction_[c];
      }
    }
    to_words(x, out.x);
    to_words(v, out.v);
    out.status = {};
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(x[c]) || !std::isfinite(v[c])) out.status = {ErrorCode::non_finite, p};
  }

  void decode_element(const std::vector<std::uint8_t>& records, std::uint32_t first,
                      std::uint32_t k, ElementOperands& into) const override {
    const auto r = decode<ElementTableRecord>(records.data(), k - first, kReal);
    into.element = k;
    into.start = r.start;
    into.end = r.end;
    into.material = r.material;
    into.natural_length = to_word(static_cast<Real>(r.natural_length_m));
  }
  Word decode_damper(const std::vector<std::uint8_t>& damper, std::uint32_t first,
                     std::uint32_t k) const override {
    return to_word(real(damper.data() + (k - first) * kReal));
  }
  void encode_damper(Word value, std::vector<std::uint8_t>& bytes) const override {
    put_real(bytes, from_word<Real>(value), kReal);
  }

  void capture_probes() override { capture_probe(); }
  void capture_probe_point(std::uint32_t p, const Word x[3], const Word sum[3]) override {
    for (std::size_t j = 0; j < probe_points_.size(); ++j) {
      if (probe_points_[j] != p) continue;
      from_words(x, &probe_x_[3 * j]);
      from_words(sum, &probe_f_[3 * j]);
    }
  }
  double position_value(Word w) const override { return from_word<Real>(w); }
  double velocity_value(Word w) const override { return from_word<Real>(w); }
  double damper_value(Word w) const override { return from_word<Real>(w); }
  double sum_value(Word w) const override { return from_word<Real>(w); }
  double rate_value(Word w) const override { return from_word<Real>(w); }

 private:
  // store_rates false: Ddot is left as it was (only D + dt Ddot is formed, in double precision).
  ComputeStatus pass(bool store_rates) {
    PassExtremesT<Real> seen;
    const std::size_t count = elements_.size();
    advanced_ = false;
    if constexpr (std::is_same_v<Real, double>) {
      // In double precision the golden model's engine computes the element circuits and the
      // fabric's per-point sums (every point's): the same bits as the loops below, in a
      // fraction of the time. It also forms D + dt Ddot on its threads, for the node update
      // that follows a RUN's pass (EVALUATE leaves it unused).
      if (!engine_) make_engine();
      damper_next_.resize(count);
      ForceEngine::DamperAdvance advance{dt_, damper_next_.data(), 0.0};
      seen = engine_->evaluate(x_.data(), v_.data(), damper_.data(), force_.data(),
                               store_rates ? damper_rate_.data() : nullptr, &advance);
      rates_stored_ = store_rates;
      advanced_ = true;
      advanced_sum_ = advance.sum;
    } else if (fabric_ == Fabric::banked || tree_ == AdderTree::chain) {
      std::fill(force_.begin(), force_.end(), Real(0));
      // Each point's sum is built in table order from +0: the banked fabric's read-modify-
      // write adders (hazards only delay an update, never reorder it) and the spatial chain.
      seen = scatter_element_forces(elements_.data(), count, materials_.data(), x_.data(),
                                    v_.data(), damper_.data(), force_.data(), damper_rate_.data());
    } else {
      // Spatial balanced trees: every circuit's output, then per point a pairwise tree over
      // its terms in table order.
      std::fill(force_.begin(), force_.end(), Real(0));
      terms_.resize(3 * count);
      for (std::size_t k = 0; k < count; ++k) {
        const ElementEntry<Real>& e = elements_[k];
        const ElementOutputT<Real> out =
            evaluate_element(&x_[3 * e.start], &v_[3 * e.start], &x_[3 * e.end], &v_[3 * e.end],
                             damper_[k], e.natural_length, materials_[e.material]);
        terms_[3 * k] = out.fe_x;
        terms_[3 * k + 1] = out.fe_y;
        terms_[3 * k + 2] = out.fe_z;
        damper_rate_[k] = out.damper_rate;
        seen.note(out, damper_[k]);
      }
      for (std::size_t i = 0; i < points_; ++i) {
        const std::uint32_t begin = incidence_.start[i], end = incidence_.start[i + 1];
        for (int c = 0; c < 3; ++c) {
          level_.clear();
          for (std::uint32_t j = begin; j < end; ++j) {
            const std::uint32_t entry = incidence_.entries[j];
            const Real term = terms_[3 * (entry >> 1) + c];
            level_.push_back((entry & 1) ? term : -term);  // bit 0: the point is the end
          }
          while (level_.size() > 1) {
            std::size_t out = 0;
            for (std::size_t j = 0; j + 1 < level_.size(); j += 2)
              level_[out++] = level_[j] + level_[j + 1];
            if (level_.size() % 2) level_[out++] = level_.back();
            level_.resize(out);
          }
          force_[3 * i + c] = level_.empty() ? Real(0) : level_[0];
        }
      }
    }
    if (!(seen.min_length >= min_length_) || !seen.damper_in_range()) {
      for (std::size_t k = 0; k < count; ++k) {  // the first in table order
        const ElementEntry<Real>& e = elements_[k];
        const Real damper = damper_[at(k)];
        Real d2 = 0;
        for (int c = 0; c < 3; ++c) {
          const Real d = x_[3 * e.end + c] - x_[3 * e.start + c];
          d2 += d * d;
        }
        const Real l = std::sqrt(d2);
        if (!(l >= min_length_))
          return {ErrorCode::element_collapsed, static_cast<std::uint32_t>(k)};
        if (!(damper > Real(0) && l - damper > Real(0)))
          return {ErrorCode::damper_out_of_range, static_cast<std::uint32_t>(k)};
      }
    }
    return {};
  }

  static constexpr unsigned kReal = sizeof(Real);
  static Real real(const std::uint8_t* p) { return static_cast<Real>(get_real(p, kReal)); }
  static void unpack(const std::vector<std::uint8_t>& bytes, std::vector<Real>& out) {
    for (std::size_t j = 0; j < out.size(); ++j)
      out[j] = real(bytes.data() + j * kReal);
  }
  static void pack(const std::vector<Real>& values, std::vector<std::uint8_t>& bytes) {
    bytes.clear();
    for (Real v : values)
      put_real(bytes, v, kReal);
  }
  static void widen(const std::vector<Real>& from, std::vector<double>& to) {
    to.assign(from.begin(), from.end());
  }

  // While the double-precision engine exists, D and Ddot are kept in its visit order, so that
  // its pass reads and writes them in sequence: visit_[q] is the table index at position q,
  // rank_ the inverse (both empty: table order).
  std::size_t at(std::size_t k) const { return rank_.empty() ? k : rank_[k]; }
  void to_visit_order(std::vector<Real>& by_table) const {
    if (visit_.empty()) return;
    std::vector<Real> by_visit;
    gather_by(by_table, visit_, by_visit);
    by_table.swap(by_visit);
  }
  void to_table_order(std::vector<Real>& by_visit) const {
    if (visit_.empty()) return;
    std::vector<Real> by_table;
    scatter_by(by_visit, visit_, by_table);
    by_visit.swap(by_table);
  }
  void pack_in_table_order(const std::vector<Real>& values,
                           std::vector<std::uint8_t>& bytes) const {
    if (visit_.empty()) return pack(values, bytes);
    std::vector<Real> by_table;
    scatter_by(values, visit_, by_table);
    pack(by_table, bytes);
  }
  // Before the tables change: the engine goes, and D and Ddot return to table order.
  void drop_engine() {
    engine_.reset();
    advanced_ = false;
    to_table_order(damper_);
    to_table_order(damper_rate_);
    visit_.clear(), rank_.clear();
    ++layout_;
  }

  // The fabric's order: per point from +0 in table order (banked, chain), or a pairwise
  // tree over the terms in table order (spatial, balanced).
  // The engine gets the table in its visit order, and the sums follow the table order.
  void make_engine() {
    ElementTable table;
    for (const ElementEntry<Real>& e : elements_)
      table.elements.push_back({e.start, e.end, e.material, e.natural_length});
    table.materials.assign(materials_.begin(), materials_.end());
    visit_ = choose_engine_order(table, points_).visit;
    rank_ = inverse_permutation(visit_);
    ElementTable visited;
    visited.materials = table.materials;
    gather_by(table.elements, visit_, visited.elements);
    to_visit_order(damper_);
    to_visit_order(damper_rate_);
    ++layout_;
    ForceEngineOptions options;
    options.threads = threads_;
    options.order = fabric_ == Fabric::banked || tree_ == AdderTree::chain
                        ? PointSumOrder::ascending
                        : PointSumOrder::balanced;
    options.summation_index = &visit_;
    engine_ = std::make_unique<ForceEngine>(visited, points_, options);
  }

  void build_incidence() { incidence_ = build_point_incidence(element_ends(), points_); }

  Fabric fabric_;
  AdderTree tree_;
  unsigned threads_;
  std::size_t points_ = 0;
  std::vector<ElementEntry<Real>> elements_;
  std::vector<MaterialParamsT<Real>> materials_;
  std::vector<Real> x_, v_, x0_, mass_, ext_, force_, damper_, damper_rate_, drive_;
  std::vector<PointMode> mode_;
  std::vector<std::uint8_t> integrated_[2];  // [driving]: 0 where a node update integrates
  std::vector<std::uint32_t> probe_points_;
  std::vector<Real> probe_x_, probe_f_;
  Real dt_ = 0, min_length_ = 0, direction_[3] = {0, 0, 0};
  PointIncidence incidence_;
  std::unique_ptr<ForceEngine> engine_;  // double precision; built by LOAD or the first pass
  bool structural_ = false;              // circuits() was called: no engine, table order
  std::vector<std::uint32_t> visit_, rank_;
  std::uint64_t layout_ = 0;  // DatapathView::layout
  // D + dt Ddot from the last force pass, while nothing since has changed D or dt.
  std::vector<Real> damper_next_;
  bool advanced_ = false;
  double advanced_sum_ = 0.0;
  bool rates_stored_ = true;  // damper_rate_ is the last pass's (a RUN's step may skip it)
  static constexpr std::size_t kParallelPoints = 4096;  // fewer: over before threads wake
  std::vector<Real> terms_, level_;
  std::vector<double> view_x_, view_v_, view_damper_, view_force_, view_damper_rate_;
};

}  // namespace

std::unique_ptr<Datapath> make_datapath(const AcceleratorConfig& config) {
  if (config.number_format == NumberFormat::fixed) return make_fixed_datapath(config);
  if (config.number_format == NumberFormat::float32)
    return std::make_unique<LocalDatapath<float>>(config);
  return std::make_unique<LocalDatapath<double>>(config);
}

}  // namespace rheosim::hw
