// The fixed-point datapath (element circuits, fabric, node update) against a reference written
// here from the general operations of fixed_point.hpp, which fixed_point_test.cpp checks
// against SystemC's sc_fix: the sequence of docs/numerics.md's operation table, one general
// operation per row, on a random object, for several steps. The datapath's own kernels and its
// fast paths must give the same raw values, the same saturation counts and the same first
// failure; formats narrow enough to saturate take its slow paths.

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "hw/datapath/datapath.hpp"
#include "hw/datapath/point_incidence.hpp"
#include "hw/numerics/fixed_point.hpp"

namespace rheosim::hw {
namespace {

using namespace device;
using Raw = std::int64_t;

struct Tables {
  std::size_t points = 0;
  std::vector<std::uint32_t> start, end, material;
  std::vector<double> natural_length;
  std::vector<double> k1, c1, c2;
  std::vector<double> mass, x0, x, v, damper, ext;
  std::vector<PointMode> mode;
  std::vector<double> drive_d, drive_speed;
  double dt = 1e-4, min_length = 1e-4;
  double direction[3] = {0.0, 0.0, -1.0};
};

// A jittered n x n x n lattice with its edges and face diagonals, three materials, fixed points
// at the bottom, driven ones on top, random velocities, damper lengths and external forces.
Tables random_object(int n, std::uint64_t seed, double velocity_scale) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tables t;
  const double h = 0.01;
  t.points = static_cast<std::size_t>(n) * n * n;
  auto id = [n](int i, int j, int k) { return static_cast<std::uint32_t>((k * n + j) * n + i); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double p[3] = {i * h, j * h, k * h};
        for (int c = 0; c < 3; ++c) {
          t.x0.push_back(p[c]);
          t.x.push_back(p[c] + 0.15 * h * u(rng));
          t.v.push_back(velocity_scale * u(rng));
          t.ext.push_back(0.01 * u(rng));
        }
        t.mass.push_back(1e-3 * (1.0 + 0.5 * u(rng)));
        t.mode.push_back(k == 0       ? PointMode::fixed
                         : k == n - 1 ? PointMode::driven
                                      : PointMode::free);
      }
  auto add = [&](std::uint32_t a, std::uint32_t b) {
    // Either orientation, and the table shuffled below: ends of both kinds at every point.
    if (rng() & 1) std::swap(a, b);
    t.start.push_back(a);
    t.end.push_back(b);
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (i + 1 < n) add(id(i, j, k), id(i + 1, j, k));
        if (j + 1 < n) add(id(i, j, k), id(i, j + 1, k));
        if (k + 1 < n) add(id(i, j, k), id(i, j, k + 1));
        if (i + 1 < n && j + 1 < n) add(id(i, j, k), id(i + 1, j + 1, k));
        if (j + 1 < n && k + 1 < n) add(id(i, j + 1, k), id(i, j, k + 1));
      }
  std::vector<std::size_t> order(t.start.size());
  for (std::size_t e = 0; e < order.size(); ++e)
    order[e] = e;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::uint32_t> start, end;
  for (std::size_t e : order) {
    start.push_back(t.start[e]);
    end.push_back(t.end[e]);
  }
  t.start = start;
  t.end = end;
  const double k1[3] = {200.0, 80.0, 150.0}, c1[3] = {2.0, 0.7, 1.2}, c2[3] = {20.0, 5.0, 9.0};
  for (int m = 0; m < 3; ++m) {
    t.k1.push_back(k1[m]);
    t.c1.push_back(c1[m]);
    t.c2.push_back(c2[m]);
  }
  for (std::size_t e = 0; e < t.start.size(); ++e) {
    t.material.push_back(static_cast<std::uint32_t>(rng() % 3));
    double l = 0;
    for (int c = 0; c < 3; ++c)
      l += std::pow(t.x[3 * t.end[e] + c] - t.x[3 * t.start[e] + c], 2);
    l = std::sqrt(l);
    const double share = 0.3 + 0.4 * (0.5 + 0.5 * u(rng));  // D / l
    t.damper.push_back(share * l);
    t.natural_length.push_back((1.0 - share) * l * (1.0 + 0.1 * u(rng)));
  }
  for (int s = 0; s < 8; ++s) {
    t.drive_d.push_back(-1e-4 * s);
    t.drive_speed.push_back(-1e-4 / t.dt);
  }
  return t;
}

// What the datapath and the reference report after each step.
struct Snapshot {
  std::vector<double> state, damper, forces, damper_rate;
  FixedOverflowCounts overflows;
  ComputeStatus status;
};

std::vector<std::uint8_t> reals(const std::vector<double>& values) {
  std::vector<std::uint8_t> bytes;
  for (double v : values)
    put_real(bytes, v, 8);
  return bytes;
}

// What a store command puts on the bus, as doubles.
std::vector<double> stored(const Datapath& dp,
                           void (Datapath::*store)(std::vector<std::uint8_t>&) const) {
  std::vector<std::uint8_t> bytes;
  (dp.*store)(bytes);
  std::vector<double> values(bytes.size() / 8);
  for (std::size_t j = 0; j < values.size(); ++j)
    values[j] = get_real(bytes.data() + 8 * j, 8);
  return values;
}

// Steps the datapath under test through its byte interface, as the accelerator does.
std::vector<Snapshot> run_datapath(const Tables& t, const AcceleratorConfig& config, int steps) {
  std::unique_ptr<Datapath> dp = make_fixed_datapath(config);
  std::vector<std::uint8_t> bytes;
  for (std::size_t e = 0; e < t.start.size(); ++e)
    encode(ElementTableRecord{t.start[e], t.end[e], t.material[e], t.natural_length[e]}, 8, bytes);
  dp->load_elements(bytes, t.start.size());
  bytes.clear();
  for (std::size_t m = 0; m < t.k1.size(); ++m)
    encode(MaterialTableRecord{t.k1[m], t.c1[m], t.c2[m], 1.0 / (t.c1[m] + t.c2[m])}, 8, bytes);
  dp->load_materials(bytes, t.k1.size());
  bytes.clear();
  for (std::size_t i = 0; i < t.points; ++i)
    encode(PointTableRecord{t.mass[i], {t.x0[3 * i], t.x0[3 * i + 1], t.x0[3 * i + 2]}, t.mode[i]},
           8, bytes);
  dp->load_points(bytes, t.points);
  bytes.clear();
  for (std::size_t i = 0; i < t.points; ++i)
    encode(StateRecord{{t.x[3 * i], t.x[3 * i + 1], t.x[3 * i + 2]},
                       {t.v[3 * i], t.v[3 * i + 1], t.v[3 * i + 2]}},
           8, bytes);
  dp->load_state(bytes);
  dp->load_damper(reals(t.damper));
  dp->load_external(reals(t.ext));
  bytes.clear();
  for (std::size_t s = 0; s < t.drive_d.size(); ++s)
    encode(DriveRecord{t.drive_d[s], t.drive_speed[s]}, 8, bytes);
  dp->load_drive(bytes, t.drive_d.size());
  dp->set_constants(t.dt, t.min_length, t.direction);
  EXPECT_TRUE(dp->take_ingress_status().ok());

  std::vector<Snapshot> out;
  for (int s = 0; s < steps; ++s) {
    Snapshot snap;
    snap.status = dp->force_pass();
    if (snap.status.ok()) snap.status = dp->node_update(s, s < 4);
    snap.state = stored(*dp, &Datapath::store_state);
    snap.damper = stored(*dp, &Datapath::store_damper);
    snap.forces = stored(*dp, &Datapath::store_forces);
    snap.damper_rate = stored(*dp, &Datapath::store_damper_rate);
    snap.overflows = dp->overflows();
    out.push_back(snap);
    if (!snap.status.ok()) break;
  }
  return out;
}

// The reference: the same hardware, one general fixed-point operation after the other.
class Reference {
 public:
  Reference(const Tables& t, const AcceleratorConfig& config)
      : t_(t), config_(config), fx_(config.fixed_point), mode_(fx_.mode) {
    x_ = in(t.x, FixedSignal::position);
    v_ = in(t.v, FixedSignal::velocity);
    x0_ = in(t.x0, FixedSignal::position);
    damper_ = in(t.damper, FixedSignal::damper_length);
    L_ = in(t.natural_length, FixedSignal::damper_length);
    ext_ = in(t.ext, FixedSignal::accumulator);
    for (std::size_t m = 0; m < t.k1.size(); ++m) {
      k1_.push_back(in(t.k1[m], FixedSignal::material));
      c1_.push_back(in(t.c1[m], FixedSignal::material));
      c2_.push_back(in(t.c2[m], FixedSignal::material));
      inv_.push_back(in(1.0 / (t.c1[m] + t.c2[m]), FixedSignal::material));
    }
    for (std::size_t i = 0; i < t.points; ++i)
      dt_over_m_.push_back(in(t.dt / t.mass[i], FixedSignal::material));
    dt_ = in(t.dt, FixedSignal::material);
    // The collapse length is compared with l, in l's format.
    min_length_ = fixed_from_double(t.min_length, op("length"), mode_).raw;
    for (int c = 0; c < 3; ++c)
      direction_[c] = in(t.direction[c], FixedSignal::material);
    for (std::size_t s = 0; s < t.drive_d.size(); ++s) {
      drive_d_.push_back(in(t.drive_d[s], FixedSignal::position));
      drive_speed_.push_back(in(t.drive_speed[s], FixedSignal::velocity));
    }
    terms_.assign(3 * t.start.size(), 0);
    rate_.assign(t.start.size(), 0);
    force_.assign(3 * t.points, 0);
    ends_.resize(t.start.size());
    for (std::size_t e = 0; e < t.start.size(); ++e)
      ends_[e] = {t.start[e], t.end[e]};
    incidence_ = build_point_incidence(ends_, t.points);
  }

  std::vector<Snapshot> run(int steps) {
    std::vector<Snapshot> out;
    for (int s = 0; s < steps; ++s) {
      Snapshot snap;
      snap.status = force_pass();
      if (snap.status.ok()) snap.status = node_update(s, s < 4);
      for (std::size_t i = 0; i < t_.points; ++i) {
        for (int c = 0; c < 3; ++c)
          snap.state.push_back(out_value(x_[3 * i + c], FixedSignal::position));
        for (int c = 0; c < 3; ++c)
          snap.state.push_back(out_value(v_[3 * i + c], FixedSignal::velocity));
      }
      for (Raw d : damper_)
        snap.damper.push_back(out_value(d, FixedSignal::damper_length));
      for (Raw f : force_)
        snap.forces.push_back(out_value(f, FixedSignal::accumulator));
      for (Raw r : rate_)
        snap.damper_rate.push_back(static_cast<double>(r) * op("damper_rate").resolution());
      snap.overflows = counts_;
      out.push_back(snap);
      if (!snap.status.ok()) break;
    }
    return out;
  }

 private:
  const FixedFormat& f(FixedSignal s) const { return fx_.format(s); }
  FixedFormat op(const std::string& name) const {
    const auto it = fx_.operators.find(name);
    return it != fx_.operators.end() ? it->second : f(FixedSignal::intermediate);
  }
  Raw in(double value, FixedSignal s) const { return fixed_from_double(value, f(s), mode_).raw; }
  std::vector<Raw> in(const std::vector<double>& values, FixedSignal s) const {
    std::vector<Raw> raws;
    for (double value : values)
      raws.push_back(in(value, s));
    return raws;
  }
  double out_value(Raw raw, FixedSignal s) const {
    return static_cast<double>(raw) * f(s).resolution();
  }
  // One operation's result; a saturation marks its signal class for this element or point.
  Raw take(const FixedResult& r, FixedSignal s) {
    if (r.overflowed) saturated_ |= 1u << static_cast<unsigned>(s);
    return r.raw;
  }
  // The classes marked since the last call, counted once each; the first failure with
  // overflow = error names the lowest class.
  ComputeStatus settle(ErrorSubject subject, std::size_t index) {
    const unsigned marked = saturated_;
    saturated_ = 0;
    if (!marked) return {};
    for (int s = 0; s < kFixedSignalCount; ++s)
      if (marked & (1u << s)) ++counts_.by_signal[s];
    if (mode_.overflow != Overflow::error) return {};
    int first = 0;
    while (!(marked & (1u << first)))
      ++first;
    return {ErrorCode::fixed_overflow, static_cast<std::uint32_t>(index),
            error_detail(static_cast<FixedSignal>(first), subject)};
  }

  ComputeStatus force_pass() {
    const FixedFormat &P = f(FixedSignal::position), &V = f(FixedSignal::velocity),
                      &Dl = f(FixedSignal::damper_length), &F = f(FixedSignal::force),
                      &M = f(FixedSignal::material);
    const FixedSignal is = FixedSignal::intermediate;
    // Each operation's result format: accelerator.fixed_point.operators.<name>, else the
    // intermediate class's (docs/numerics.md); each operand in its producer's format.
    const FixedFormat Fd = op("d"), Fdv = op("dv"), Fsq = op("d_squared"),
                      Fl2 = op("length_squared"), Fl = op("length"), Finv = op("inverse_length"),
                      Fddv = op("d_dv"), Fclose = op("d_dot_dv"), Fldot = op("length_rate"),
                      Fvoigt = op("voigt_length"), Fstretch = op("stretch"),
                      Fspring = op("spring_term"), Fdamp = op("damping_term"), Fdrive = op("drive"),
                      Frate = op("damper_rate"), Fforce = op("force_magnitude"),
                      Ffl = op("force_over_length");
    for (std::size_t k = 0; k < t_.start.size(); ++k) {
      const std::uint32_t a = t_.start[k], b = t_.end[k], m = t_.material[k];
      Raw d[3], dv[3];
      for (int c = 0; c < 3; ++c) {
        d[c] = take(fixed_sub(x_[3 * b + c], P, x_[3 * a + c], P, Fd, mode_), is);
        dv[c] = take(fixed_sub(v_[3 * b + c], V, v_[3 * a + c], V, Fdv, mode_), is);
      }
      // The sums of three products: an adder tree that keeps its carries, rounded once.
      FixedWide squares = 0, closing_exact = 0;
      for (int c = 0; c < 3; ++c) {
        squares += take(fixed_mul(d[c], Fd, d[c], Fd, Fsq, mode_), is);
        closing_exact += take(fixed_mul(d[c], Fd, dv[c], Fdv, Fddv, mode_), is);
      }
      const Raw squared = take(fixed_round(squares, Fsq.fraction_bits, Fl2, mode_), is);
      const Raw l = take(fixed_sqrt(squared, Fl2, Fl, mode_), is);
      const Raw inv_l = take(fixed_reciprocal(l, Fl, Finv, mode_), is);
      const Raw closing = take(fixed_round(closing_exact, Fddv.fraction_bits, Fclose, mode_), is);
      const Raw ldot = take(fixed_mul(closing, Fclose, inv_l, Finv, Fldot, mode_), is);
      const Raw voigt = take(fixed_sub(l, Fl, damper_[k], Dl, Fvoigt, mode_), is);
      const Raw stretch = take(fixed_sub(voigt, Fvoigt, L_[k], Dl, Fstretch, mode_), is);
      const Raw spring = take(fixed_mul(k1_[m], M, stretch, Fstretch, Fspring, mode_), is);
      const Raw viscous = take(fixed_mul(c1_[m], M, ldot, Fldot, Fdamp, mode_), is);
      const Raw drive = take(fixed_add(spring, Fspring, viscous, Fdamp, Fdrive, mode_), is);
      const Raw rate = take(fixed_mul(inv_[m], M, drive, Fdrive, Frate, mode_), is);
      // f = -c2 Ddot, the product negated before its one rounding.
      const Raw force = take(fixed_round(-(FixedWide(c2_[m]) * rate),
                                         M.fraction_bits + Frate.fraction_bits, Fforce, mode_),
                             is);
      const Raw f_over_l = take(fixed_mul(force, Fforce, inv_l, Finv, Ffl, mode_), is);
      for (int c = 0; c < 3; ++c)
        terms_[3 * k + c] = take(fixed_mul(f_over_l, Ffl, d[c], Fd, F, mode_), FixedSignal::force);
      rate_[k] = rate;
      const ComputeStatus s = settle(ErrorSubject::element, k);
      if (!s.ok()) return s;
      if (l < min_length_) return {ErrorCode::element_collapsed, static_cast<std::uint32_t>(k)};
      if (!(damper_[k] > 0 && voigt > 0))
        return {ErrorCode::damper_out_of_range, static_cast<std::uint32_t>(k)};
    }
    const FixedFormat& A = f(FixedSignal::accumulator);
    const FixedSignal as = FixedSignal::accumulator;
    const bool tree =
        config_.fabric == Fabric::spatial && config_.adder_tree == AdderTree::balanced;
    for (std::size_t i = 0; i < t_.points; ++i) {
      for (int c = 0; c < 3; ++c) {
        std::vector<Raw> level;
        Raw sum = 0;
        for (std::uint32_t j = incidence_.start[i]; j < incidence_.start[i + 1]; ++j) {
          const std::uint32_t entry = incidence_.entries[j];
          const Raw term = terms_[3 * (entry >> 1) + c];
          const bool plus = entry & 1;  // the point is the element's end
          if (tree)
            level.push_back(take(
                fixed_round(plus ? FixedWide(term) : -FixedWide(term), F.fraction_bits, A, mode_),
                as));
          else
            sum = take(
                plus ? fixed_add(sum, A, term, F, A, mode_) : fixed_sub(sum, A, term, F, A, mode_),
                as);
        }
        if (tree) {
          while (level.size() > 1) {
            std::vector<Raw> next;
            for (std::size_t j = 0; j + 1 < level.size(); j += 2)
              next.push_back(take(fixed_add(level[j], A, level[j + 1], A, A, mode_), as));
            if (level.size() % 2) next.push_back(level.back());
            level = next;
          }
          sum = level.empty() ? 0 : level[0];
        }
        force_[3 * i + c] = sum;
      }
      const ComputeStatus s = settle(ErrorSubject::point, i);
      if (!s.ok()) return s;
    }
    return {};
  }

  ComputeStatus node_update(std::size_t step, bool driving) {
    const FixedFormat &P = f(FixedSignal::position), &V = f(FixedSignal::velocity),
                      &Dl = f(FixedSignal::damper_length), &A = f(FixedSignal::accumulator),
                      &M = f(FixedSignal::material);
    const FixedFormat rate_format = op("damper_rate");
    const FixedSignal ps = FixedSignal::position, vs = FixedSignal::velocity;
    for (std::size_t i = 0; i < t_.points; ++i) {
      Raw* x = &x_[3 * i];
      Raw* v = &v_[3 * i];
      const PointMode mode = t_.mode[i];
      if (mode == PointMode::free || (mode == PointMode::driven && !driving)) {
        for (int c = 0; c < 3; ++c) {
          const Raw total = take(fixed_add(force_[3 * i + c], A, ext_[3 * i + c], A, A, mode_),
                                 FixedSignal::accumulator);
          const Raw dv = take(fixed_mul(total, A, dt_over_m_[i], M, V, mode_), vs);
          v[c] = take(fixed_add(v[c], V, dv, V, V, mode_), vs);
          const Raw dx = take(fixed_mul(v[c], V, dt_, M, P, mode_), ps);
          x[c] = take(fixed_add(x[c], P, dx, P, P, mode_), ps);
        }
      } else if (mode == PointMode::driven) {
        for (int c = 0; c < 3; ++c) {
          const Raw offset = take(fixed_mul(drive_d_[step], P, direction_[c], M, P, mode_), ps);
          x[c] = take(fixed_add(x0_[3 * i + c], P, offset, P, P, mode_), ps);
          v[c] = take(fixed_mul(drive_speed_[step], V, direction_[c], M, V, mode_), vs);
        }
      }
      const ComputeStatus s = settle(ErrorSubject::point, i);
      if (!s.ok()) return s;
    }
    for (std::size_t k = 0; k < damper_.size(); ++k) {
      const FixedSignal ds = FixedSignal::damper_length;
      const Raw increment = take(fixed_mul(rate_[k], rate_format, dt_, M, Dl, mode_), ds);
      damper_[k] = take(fixed_add(damper_[k], Dl, increment, Dl, Dl, mode_), ds);
      const ComputeStatus s = settle(ErrorSubject::element, k);
      if (!s.ok()) return s;
    }
    return {};
  }

  const Tables& t_;
  AcceleratorConfig config_;
  FixedPointConfig fx_;
  FixedMode mode_;
  std::vector<Raw> x_, v_, x0_, damper_, L_, ext_, k1_, c1_, c2_, inv_, dt_over_m_, drive_d_,
      drive_speed_, terms_, rate_, force_;
  Raw dt_ = 0, min_length_ = 0, direction_[3] = {0, 0, 0};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends_;
  PointIncidence incidence_;
  unsigned saturated_ = 0;
  FixedOverflowCounts counts_;
};

AcceleratorConfig fixed_config(const std::vector<std::string>& formats) {
  AcceleratorConfig config;
  config.number_format = NumberFormat::fixed;
  for (int s = 0; s < kFixedSignalCount && s < static_cast<int>(formats.size()); ++s)
    config.fixed_point.formats[s] = FixedFormat::parse(formats[s]);
  return config;
}

// Formats at most 53 bits wide, so that the egress's doubles hold every raw bit.
const std::vector<std::string> kExactFormats = {"Q4.44",  "Q4.44",  "Q4.44", "Q12.36",
                                                "Q12.36", "Q16.32", "Q16.32"};

void expect_same_runs(const Tables& t, const AcceleratorConfig& config, int steps) {
  const std::vector<Snapshot> want = Reference(t, config).run(steps);
  const std::vector<Snapshot> got = run_datapath(t, config, steps);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t s = 0; s < want.size(); ++s) {
    SCOPED_TRACE("step " + std::to_string(s));
    EXPECT_EQ(got[s].status.code, want[s].status.code);
    EXPECT_EQ(got[s].status.index, want[s].status.index);
    EXPECT_EQ(got[s].status.detail, want[s].status.detail);
    EXPECT_EQ(got[s].overflows.by_signal, want[s].overflows.by_signal);
    // Which element or point first differs, rather than a wall of numbers.
    auto first_difference = [](const std::vector<double>& a, const std::vector<double>& b) {
      if (a.size() != b.size()) return std::string("sizes differ");
      for (std::size_t j = 0; j < a.size(); ++j)
        if (!(a[j] == b[j]))
          return "entry " + std::to_string(j) + ": " + std::to_string(a[j]) + " vs " +
                 std::to_string(b[j]);
      return std::string();
    };
    EXPECT_EQ(first_difference(got[s].state, want[s].state), "") << "state";
    EXPECT_EQ(first_difference(got[s].damper, want[s].damper), "") << "damper lengths";
    EXPECT_EQ(first_difference(got[s].forces, want[s].forces), "") << "point forces";
    EXPECT_EQ(first_difference(got[s].damper_rate, want[s].damper_rate), "") << "damper rates";
  }
}

std::uint64_t total_saturations(const Tables& t, const AcceleratorConfig& config, int steps) {
  return Reference(t, config).run(steps).back().overflows.total();
}

TEST(FixedDatapath, DefaultFormatsEqualTheGeneralOperations) {
  const Tables t = random_object(6, 1, 0.05);
  const AcceleratorConfig config = fixed_config({});
  ASSERT_EQ(total_saturations(t, config, 6), 0u);  // nothing saturates: the fast paths
  expect_same_runs(t, config, 6);
}

TEST(FixedDatapath, NarrowFormatsEqualTheGeneralOperationsBitForBit) {
  const Tables t = random_object(6, 2, 0.05);
  for (const Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
    SCOPED_TRACE(to_string(rounding));
    AcceleratorConfig config = fixed_config(kExactFormats);
    config.fixed_point.mode.rounding = rounding;
    ASSERT_EQ(total_saturations(t, config, 6), 0u);
    expect_same_runs(t, config, 6);
  }
}

TEST(FixedDatapath, SumsOfTermsFinerOrCoarserThanTheAccumulatorEqualTheGeneralOperations) {
  // A finer accumulator holds every term exactly (scaled up); a coarser one rounds each
  // partial sum, in the fabric's order.
  const Tables t = random_object(6, 6, 0.05);
  for (const char* accumulator : {"Q14.38", "Q14.30"}) {
    for (const Fabric fabric : {Fabric::banked, Fabric::spatial}) {
      SCOPED_TRACE(std::string(accumulator) + (fabric == Fabric::banked ? " banked" : " spatial"));
      AcceleratorConfig config =
          fixed_config({"Q4.44", "Q4.44", "Q4.44", "Q12.34", accumulator, "Q16.32", "Q16.32"});
      config.fabric = fabric;
      ASSERT_EQ(total_saturations(t, config, 4), 0u);
      expect_same_runs(t, config, 4);
    }
  }
}

TEST(FixedDatapath, SaturatingFormatsCountAndClipAsTheGeneralOperations) {
  // Fast velocities and a narrow intermediate, force and accumulator: products and sums
  // saturate in many elements and points, which take the exact slow paths.
  const Tables t = random_object(6, 3, 0.5);
  for (const Fabric fabric : {Fabric::banked, Fabric::spatial}) {
    SCOPED_TRACE(fabric == Fabric::banked ? "banked" : "spatial");
    AcceleratorConfig config =
        fixed_config({"Q4.44", "Q1.44", "Q4.44", "Q-1.40", "Q0.40", "Q16.32", "Q8.32"});
    config.fabric = fabric;
    const FixedOverflowCounts counts = Reference(t, config).run(4).back().overflows;
    ASSERT_GT(counts.by_signal[static_cast<int>(FixedSignal::intermediate)], 0u);
    ASSERT_GT(counts.by_signal[static_cast<int>(FixedSignal::force)], 0u);
    ASSERT_GT(counts.by_signal[static_cast<int>(FixedSignal::accumulator)], 0u);
    expect_same_runs(t, config, 4);
  }
}

// One free point of 1 kg on a compressed element (l = 0.01 m, D = 0.005 m, L = 0.009 m, k1 =
// 1000 N/m: the element pushes it away from its fixed partner with about 3.6 N along +x) and
// an external force of 2047.5 N along +x, in an accumulator of Q12.36, which holds up to
// 2048 N: their sum F + F_ext leaves the format in the node update of every step, and only
// there (each alone fits; y and z are zero). So the point's accumulator saturates once a step
// (a point's saturations are counted once per class and update), nothing else does, and the
// velocity gained in the first step is the clipped sum's: 2048 N x dt / m.
TEST(FixedDatapath, AnAccumulatorSumBeyondItsFormatInTheNodeUpdateIsCountedOnceAStep) {
  Tables t;
  t.points = 2;
  t.start = {0};
  t.end = {1};
  t.material = {0};
  t.natural_length = {0.009};
  t.k1 = {1000.0}, t.c1 = {1.0}, t.c2 = {10.0};
  t.mass = {1.0, 1.0};
  t.x0 = {0, 0, 0, 0.01, 0, 0};
  t.x = t.x0;
  t.v.assign(6, 0.0);
  t.damper = {0.005};
  t.ext = {0, 0, 0, 2047.5, 0, 0};
  t.mode = {PointMode::fixed, PointMode::free};
  for (int s = 0; s < 8; ++s)  // unused (no driven points), but a RUN's table is there
    t.drive_d.push_back(0.0), t.drive_speed.push_back(0.0);
  const AcceleratorConfig config = fixed_config(kExactFormats);
  ASSERT_EQ(config.fixed_point.format(FixedSignal::accumulator).max_raw(),
            (std::int64_t{1} << 47) - 1);  // Q12.36: 48 bits, up to 2048 - 2^-36
  const std::vector<Snapshot> run = run_datapath(t, config, 4);
  ASSERT_EQ(run.size(), 4u);
  for (std::size_t s = 0; s < run.size(); ++s) {
    SCOPED_TRACE("step " + std::to_string(s));
    ASSERT_TRUE(run[s].status.ok());
    FixedOverflowCounts want;
    want.by_signal[static_cast<int>(FixedSignal::accumulator)] = s + 1;
    EXPECT_EQ(run[s].overflows.by_signal, want.by_signal);
    // The point's internal force stays within the format: the sum, not the fabric, saturates.
    EXPECT_GT(run[s].forces[3], 1.0);
    EXPECT_LT(run[s].forces[3], 5.0);
  }
  // state: x (3) and v (3) per point; point 1's v.x after one step: the clipped sum times
  // dt / m = 1e-4 s/kg as the material format Q16.32 holds it (rounded to 2^-32). The sum
  // unclipped, about 2051 N, would give 3e-4 m/s more.
  const double dt_over_m = std::round(1e-4 * std::ldexp(1.0, 32)) * std::ldexp(1.0, -32);
  EXPECT_NEAR(run[0].state[9], 2048.0 * dt_over_m, 1e-9);
}

TEST(FixedDatapath, PointsMovingOutOfThePositionFormatSaturateAsInTheReference) {
  // Points up to 6.15 cm out in a format that holds 6.25 cm, moving at up to 5 m/s: within
  // four steps some leave it, in the node update (none at the DMA ingress).
  const Tables t = random_object(7, 7, 5.0);
  AcceleratorConfig config =
      fixed_config({"Q-3.44", "Q4.44", "Q4.44", "Q12.36", "Q12.36", "Q16.32", "Q16.32"});
  const FixedOverflowCounts counts = Reference(t, config).run(4).back().overflows;
  ASSERT_GT(counts.by_signal[static_cast<int>(FixedSignal::position)], 0u);
  expect_same_runs(t, config, 4);
}

// The object at 1.2 cm spacing; its longest elements' D set just below Q-5.44's limit of 1/64 m
// with a short L, so that their springs stretch and their dampers lengthen past the limit in
// the node update (none at the DMA ingress, and D stays below l).
Tables dampers_near_their_limit(int n) {
  Tables t = random_object(n, 8, 0.05);
  for (std::vector<double>* values : {&t.x0, &t.x, &t.damper, &t.natural_length})
    for (double& value : *values)
      value *= 1.2;
  for (std::size_t e = 0; e < t.start.size(); ++e) {
    double l = 0;
    for (int c = 0; c < 3; ++c)
      l += std::pow(t.x[3 * t.end[e] + c] - t.x[3 * t.start[e] + c], 2);
    if (std::sqrt(l) > 0.0162) {
      t.damper[e] = 1.0 / 64 - 2e-6;
      t.natural_length[e] = 1e-4;
    }
  }
  return t;
}
const std::vector<std::string> kNarrowDamperFormats = {"Q4.44",  "Q4.44",  "Q-5.44", "Q12.36",
                                                       "Q12.36", "Q16.32", "Q16.32"};

TEST(FixedDatapath, DamperLengthsLeavingTheirFormatSaturateAsInTheReference) {
  const Tables t = dampers_near_their_limit(6);
  const AcceleratorConfig config = fixed_config(kNarrowDamperFormats);
  const FixedOverflowCounts counts = Reference(t, config).run(4).back().overflows;
  ASSERT_GT(counts.by_signal[static_cast<int>(FixedSignal::damper_length)], 0u);
  expect_same_runs(t, config, 4);
}

TEST(FixedDatapath, TheFirstOverflowStopsThePassAsInTheReference) {
  const Tables t = random_object(6, 4, 0.5);
  AcceleratorConfig config =
      fixed_config({"Q4.44", "Q1.44", "Q4.44", "Q-1.40", "Q0.40", "Q16.32", "Q8.32"});
  config.fixed_point.mode.overflow = Overflow::error;
  const std::vector<Snapshot> want = Reference(t, config).run(4);
  ASSERT_EQ(want.back().status.code, ErrorCode::fixed_overflow);
  expect_same_runs(t, config, 4);
}

// The reference's first failure on a run that makes saturation an error: in `signal`, at an
// element or point before `last_chunk` (where the last of the two threads' eight chunks
// begins), so that chunks after it have run and their shares of the state must be put back.
void expect_failure_before_the_last_chunk(const Tables& t, const AcceleratorConfig& config,
                                          FixedSignal signal, ErrorSubject subject,
                                          std::uint32_t last_chunk) {
  const ComputeStatus failed = Reference(t, config).run(4).back().status;
  ASSERT_EQ(failed.code, ErrorCode::fixed_overflow);
  ASSERT_EQ(failed.detail, error_detail(signal, subject));
  ASSERT_LT(failed.index, last_chunk);
}

// On two threads the element circuits run in chunks; where many of them saturate, the counts
// are those of one circuit after the other, and where saturation is an error, the failure is
// the first in element order, not the first that a thread happened to find.
TEST(FixedDatapath, ThreadsCountAndFailAsOneCircuitAfterTheOther) {
  // 512 points and 2128 elements: on two threads eight chunks of 256 to 272 elements.
  const Tables t = random_object(8, 4, 0.5);
  ASSERT_EQ(t.start.size(), 2128u);
  AcceleratorConfig config =
      fixed_config({"Q4.44", "Q1.44", "Q4.44", "Q-1.40", "Q0.40", "Q16.32", "Q8.32"});
  config.simulation_threads = 2;
  const FixedOverflowCounts counts = Reference(t, config).run(4).back().overflows;
  ASSERT_GT(counts.by_signal[static_cast<int>(FixedSignal::force)], 100u);
  expect_same_runs(t, config, 4);
  config.fixed_point.mode.overflow = Overflow::error;
  ASSERT_NO_FATAL_FAILURE(expect_failure_before_the_last_chunk(t, config, FixedSignal::force,
                                                               ErrorSubject::element, 1856));
  expect_same_runs(t, config, 4);
}

// D's update on the threads (without the batches, which keep it on the caller's thread), its
// lengths saturating there: D after the failing element is D before the update.
TEST(FixedDatapath, ThreadsFailTheDamperUpdateAsOneElementAfterTheOther) {
  const Tables t = dampers_near_their_limit(8);  // 2128 elements
  AcceleratorConfig config = fixed_config(kNarrowDamperFormats);
  config.simulation_threads = 2;
  config.fixed_batches = FixedBatches::none;
  config.fixed_point.mode.overflow = Overflow::error;
  ASSERT_NO_FATAL_FAILURE(expect_failure_before_the_last_chunk(
      t, config, FixedSignal::damper_length, ErrorSubject::element, 1856));
  expect_same_runs(t, config, 4);
}

// The same for the node update's points (13^3 of them, enough for the threads), whose
// velocities saturate there: the positions and velocities after the failing point are those
// before the update, as one point after the other leaves them.
TEST(FixedDatapath, ThreadsFailTheNodeUpdateAsOnePointAfterTheOther) {
  Tables t = random_object(13, 4, 0.02);
  // The top held still: velocities within 3 cm/s, until the forces speed some points up.
  std::fill(t.drive_d.begin(), t.drive_d.end(), 0.0);
  std::fill(t.drive_speed.begin(), t.drive_speed.end(), 0.0);
  AcceleratorConfig config =
      fixed_config({"Q4.44", "Q-4.44", "Q4.44", "Q12.36", "Q12.36", "Q16.32", "Q16.32"});
  config.simulation_threads = 2;
  config.fixed_point.mode.overflow = Overflow::error;
  ASSERT_NO_FATAL_FAILURE(expect_failure_before_the_last_chunk(t, config, FixedSignal::velocity,
                                                               ErrorSubject::point, 1920));
  for (const FixedBatches batches : {FixedBatches::fastest, FixedBatches::none}) {
    config.fixed_batches = batches;
    expect_same_runs(t, config, 4);
  }
}

TEST(FixedDatapath, BalancedSpatialTreeAndThreadsEqualTheGeneralOperations) {
  // 16^3 points: about 19000 elements and 4096 points, enough for every pass to run on the
  // threads (from 2048 units).
  const Tables t = random_object(16, 5, 0.05);
  AcceleratorConfig config = fixed_config(kExactFormats);
  config.fabric = Fabric::spatial;
  config.adder_tree = AdderTree::balanced;
  config.simulation_threads = 2;
  expect_same_runs(t, config, 3);
}

// Random formats that hold the random object: integer bits from what each class needs
// (positions within 0.06 m, the drive's speed of 1 m/s, damper lengths within 1.5 cm, forces
// and sums within a newton, constants up to 200, intermediates up to about 100) to three more, at
// most 53 bits wide (the egress's doubles then hold every raw bit) and with at least 30 of them.
std::vector<std::string> random_formats(std::mt19937_64& rng) {
  const int needed[kFixedSignalCount] = {-2, 2, -4, 1, 2, 9, 8};
  std::vector<std::string> out;
  for (int c = 0; c < kFixedSignalCount; ++c) {
    const int m = needed[c] + static_cast<int>(rng() % 4);
    const int lowest = std::max(0, 30 - m), highest = 53 - m;
    const int n =
        lowest + static_cast<int>(rng() % static_cast<std::uint64_t>(highest - lowest + 1));
    out.push_back("Q" + std::to_string(m) + "." + std::to_string(n));
  }
  return out;
}

// The batch divides round material constants by their common power of two and shortens its
// products' shifts to match (a 64-bit material format puts 200 N/m at 2^55.6, beyond IFMA's 52
// bits). Round and unround constants, in both roundings, and a c2 at its format's minimum
// (raw INT64_MIN, whose negation the batch cannot take in int64 unscaled): the reference's
// bits, counts and failures.
TEST(FixedDatapath, RoundMaterialConstantsInAWideFormatEqualTheGeneralOperations) {
  Tables t = random_object(6, 5, 0.05);
  const std::vector<std::string> formats = {"Q4.44",  "Q4.44",  "Q4.44", "Q12.36",
                                            "Q12.36", "Q16.48", "Q16.32"};
  for (const bool at_minimum : {false, true}) {
    if (at_minimum) t.c2[1] = -32768.0;  // -2^15: the minimum of Q16.48
    for (const Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      SCOPED_TRACE(std::string(at_minimum ? "c2 at its minimum, " : "") + to_string(rounding));
      AcceleratorConfig config = fixed_config(formats);
      config.fixed_point.mode.rounding = rounding;
      expect_same_runs(t, config, 4);
    }
  }
}

// The batch takes a material product in one 64-bit multiply where the largest constant of its
// column (all elements') times the other operand's bound stays within int64. Here one material
// of three has unround constants near the top of Q10.26, and its one element, second in the
// table, spans 3 m (within Q1.29) while the others of its group rest at 1 cm: its spring
// product passes 2^64, and wrapped in int64 it would land in range unmarked. The other elements
// have 80 N/m, a constant that alone would let the products into int64: a bound taken from fewer
// than all the constants, from the positive ones, or from scaled constants taken too small,
// fails here.
TEST(FixedDatapath, MaterialProductsBeyondInt64AtTheirLargestConstantEqualTheGeneralOperations) {
  // Sixteen elements (two groups of the batch), each between two free points of its own, 1 cm
  // long and at rest but for element 1.
  Tables t = random_object(2, 12, 0.0);
  t.k1[1] = 80.0;
  t.c1[2] = 311.171;
  t.c2[2] = 401.359;
  t.points = 32;
  t.mass.assign(t.points, 1e-3);
  t.mode.assign(t.points, PointMode::free);
  t.x.clear();
  t.start.clear();
  t.end.clear();
  t.material.clear();
  for (std::uint32_t e = 0; e < 16; ++e) {
    const double far = e == 1 ? 0.9 : 0.0;
    for (const double end : {-1.0, 1.0})
      for (int c = 0; c < 3; ++c)
        t.x.push_back(c == 0 ? 0.02 * e + end * (0.005 + far) : end * far);
    t.start.push_back(2 * e);
    t.end.push_back(2 * e + 1);
    t.material.push_back(e == 1 ? 2 : 1);  // 80 N/m elsewhere: within int64 alone
  }
  t.x0 = t.x;
  t.v.assign(3 * t.points, 0.0);
  t.ext.assign(3 * t.points, 0.0);
  t.damper.assign(16, 0.004);
  t.natural_length.assign(16, 0.005);
  // The 1 um answer with a force format wide enough that a wrong spring term within
  // intermediate's range would not saturate the forces (whose marks would hide it).
  const std::vector<std::string> formats = {"Q1.29",  "Q1.23",  "Q1.36", "Q16.15",
                                            "Q20.15", "Q10.26", "Q10.28"};
  // Its spring constant of either sign: the column's largest magnitude is the negative one's.
  for (const double k1 : {509.937, -509.937})
    for (const Rounding rounding : {Rounding::nearest, Rounding::truncate}) {
      SCOPED_TRACE(std::to_string(k1) + " N/m, " + to_string(rounding));
      t.k1[2] = k1;
      AcceleratorConfig config = fixed_config(formats);
      config.fixed_point.mode.rounding = rounding;
      expect_same_runs(t, config, 3);
    }
}

// Every way the datapath computes its bits: its vector batches on or off, and every scalar
// operator on its own fastest path or forced onto its checked int64, 128-bit or general path
// where it has one. On the word-length search's answers (docs/numerics.md) and on random format
// sets, in both roundings, each gives the reference's bits, counts and failures.
TEST(FixedDatapath, EveryPathOnEveryFormatEqualsTheGeneralOperations) {
  const Tables t = random_object(6, 9, 0.05);
  std::vector<std::vector<std::string>> sets = {
      {"Q1.29", "Q1.23", "Q1.36", "Q2.15", "Q3.15", "Q10.26", "Q10.28"},
      {"Q1.39", "Q1.33", "Q1.42", "Q2.25", "Q3.25", "Q10.38", "Q10.38"}};
  std::mt19937_64 rng(2026);
  for (int n = 0; n < 5; ++n)
    sets.push_back(random_formats(rng));
  const struct {
    const char* name;
    FixedPath path;
    FixedBatches batches;
  } ways[] = {{"fastest", FixedPath::automatic, FixedBatches::fastest},
              {"avx2 batch", FixedPath::automatic, FixedBatches::avx2},
              {"scalar fastest", FixedPath::automatic, FixedBatches::none},
              {"scalar checked", FixedPath::checked, FixedBatches::none},
              {"scalar wide", FixedPath::wide, FixedBatches::none},
              {"scalar general", FixedPath::general, FixedBatches::none}};
  int set_index = 0;
  for (const auto& names : sets) {
    const Rounding rounding = set_index++ % 2 ? Rounding::truncate : Rounding::nearest;
    AcceleratorConfig config = fixed_config(names);
    config.fixed_point.mode.rounding = rounding;
    std::string label;
    for (const std::string& name : names)
      label += name + " ";
    for (const auto& way : ways) {
      SCOPED_TRACE(label + to_string(rounding) + ", " + way.name);
      config.fixed_scalar_path = way.path;
      config.fixed_batches = way.batches;
      expect_same_runs(t, config, 4);
    }
    if (HasFailure()) return;
  }
}

// accelerator.fixed_point.operators refines single operations' formats: coarser differences,
// finer squares, a coarse root and reciprocal, a wide rate, products that shift by more or less
// than the class format's. Every path gives the reference's bits, operation by operation in
// those formats, and the batches still finish most elements (they take the refined formats).
TEST(FixedDatapath, PerOperatorFormatsEqualTheGeneralOperationsOnEveryPath) {
  const Tables t = random_object(6, 11, 0.05);
  AcceleratorConfig config = fixed_config(kExactFormats);
  const std::pair<const char*, const char*> refined[] = {{"d", "Q-2.42"},
                                                         {"dv", "Q2.34"},
                                                         {"d_squared", "Q-4.50"},
                                                         {"length_squared", "Q-4.48"},
                                                         {"length", "Q-2.40"},
                                                         {"inverse_length", "Q10.30"},
                                                         {"d_dv", "Q2.36"},
                                                         {"d_dot_dv", "Q2.34"},
                                                         {"length_rate", "Q6.30"},
                                                         {"voigt_length", "Q-2.40"},
                                                         {"stretch", "Q-2.42"},
                                                         {"spring_term", "Q8.30"},
                                                         {"damping_term", "Q8.28"},
                                                         {"drive", "Q9.30"},
                                                         {"damper_rate", "Q4.40"},
                                                         {"force_magnitude", "Q10.30"},
                                                         {"force_over_length", "Q16.28"}};
  for (const auto& [name, format] : refined)
    config.fixed_point.operators[name] = FixedFormat::parse(format);
  ASSERT_EQ(total_saturations(t, config, 4), 0u);
  const struct {
    const char* name;
    FixedPath path;
    FixedBatches batches;
  } ways[] = {{"fastest", FixedPath::automatic, FixedBatches::fastest},
              {"avx2 batch", FixedPath::automatic, FixedBatches::avx2},
              {"scalar fastest", FixedPath::automatic, FixedBatches::none},
              {"scalar checked", FixedPath::checked, FixedBatches::none},
              {"scalar wide", FixedPath::wide, FixedBatches::none},
              {"scalar general", FixedPath::general, FixedBatches::none}};
  for (const Rounding rounding : {Rounding::nearest, Rounding::truncate})
    for (const auto& way : ways) {
      SCOPED_TRACE(std::string(to_string(rounding)) + ", " + way.name);
      config.fixed_point.mode.rounding = rounding;
      config.fixed_scalar_path = way.path;
      config.fixed_batches = way.batches;
      expect_same_runs(t, config, 4);
    }
  // The refinement changes the bits (else the test would not see an operator ignoring it).
  AcceleratorConfig plain = fixed_config(kExactFormats);
  EXPECT_NE(Reference(t, plain).run(2).back().forces, Reference(t, config).run(2).back().forces);
}

}  // namespace
}  // namespace rheosim::hw
