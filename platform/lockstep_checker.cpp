#include "platform/lockstep_checker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "platform/difference_scan.hpp"
#include "sw/model/element_kernel.hpp"
#include "sw/util/format.hpp"
#include "sw/util/thread_pool.hpp"

namespace rheosim::platform {

nlohmann::json NumericsSummary::to_json() const {
  nlohmann::json j = {{"checks", checks},
                      {"bit_exact", checks > 0 && bit_exact},
                      {"first_difference_step", first_difference_step},
                      {"max_abs_position_error_m", max_abs_position_error_m},
                      {"max_abs_velocity_error_m_per_s", max_abs_velocity_error_m_per_s},
                      {"max_abs_damper_length_error_m", max_abs_damper_length_error_m},
                      {"max_abs_force_error_N", max_abs_force_error_N},
                      {"max_rel_force_error", max_rel_force_error},
                      {"force_scale_N", force_scale_N}};
  if (!golden_error.empty()) j["golden_error"] = golden_error;
  j["tolerance"] = {{"bit_exact", limits.bit_exact},
                    {"position_m", limits.position_m},
                    {"force_rel", limits.force_rel},
                    {"basis", limits.basis}};
  // Nothing compared: nothing to judge.
  j["within_tolerance"] = checks > 0 ? nlohmann::json(within_tolerance) : nlohmann::json();
  if (!tolerance_failure.empty()) j["tolerance_failure"] = tolerance_failure;
  return j;
}

LockstepChecker::LockstepChecker(const Scenario& scenario, std::int64_t every_steps,
                                 unsigned threads, const NumericsLimits& limits)
    : golden_(scenario, {threads}), every_(every_steps) {
  summary_.limits = limits;
}

bool LockstepChecker::advance(std::int64_t steps_done) {
  if (!summary_.golden_error.empty()) return false;
  const auto start = std::chrono::steady_clock::now();
  try {
    while (golden_.step_index() < steps_done)
      golden_.step();
  } catch (const SimulationError& e) {
    summary_.golden_error = e.what();
  }
  golden_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary_.golden_error.empty() && every_ > 0 && steps_done % every_ == 0;
}

double LockstepChecker::element_force_magnitude_sum_N() {
  const ElementTable& table = golden_.element_table();  // the scenario's order, as x, v and D
  const double* x = golden_.positions().front().data();
  const double* v = golden_.velocities().front().data();
  const std::vector<double>& d = golden_.damper_lengths();
  magnitude_sums_.assign(3 * golden_.positions().size(), 0.0);
  for (std::size_t k = 0; k < table.size(); ++k) {
    const ElementRecord& e = table.elements[k];
    const ElementOutput out =
        evaluate_element(x + 3 * e.start, v + 3 * e.start, x + 3 * e.end, v + 3 * e.end, d[k],
                         e.natural_length, table.material_of(k));
    const double magnitude[3] = {std::abs(out.fe_x), std::abs(out.fe_y), std::abs(out.fe_z)};
    for (int c = 0; c < 3; ++c) {
      magnitude_sums_[3 * e.start + c] += magnitude[c];
      magnitude_sums_[3 * e.end + c] += magnitude[c];
    }
  }
  double largest = 0.0;
  for (const double m : magnitude_sums_)
    largest = std::max(largest, m);
  return largest;
}

namespace {

// A check every step reads both models' whole states, some 18 MB at 40^3, and took 0.36 ms a
// step there on one thread while the golden model's other thread waited (its step: 1.3 ms).
// Split over the golden model's threads (and with AVX2) the points' scan takes 0.09 instead
// of 0.12 ms, and the scan of D 0.13 instead of 0.22 ms.
// Calls part(begin, end) for pieces of [0, count), one per thread of `pool` (the whole on the
// caller without one), each but the last a multiple of 4 long, and merges what they return:
// by max and OR, which give the same for any split.
template <class Result, class Part>
Result over_pieces(ThreadPool* pool, std::size_t count, const Part& part) {
  const std::size_t pieces = pool ? pool->threads() : 1;
  const auto bound = [&](std::size_t p) {
    return p == pieces ? count : (count * p / pieces) & ~std::size_t{3};
  };
  if (pieces == 1) return part(std::size_t{0}, count);
  std::vector<Result> results(pieces);
  pool->for_each(pieces, [&](std::size_t p) { results[p] = part(bound(p), bound(p + 1)); });
  for (std::size_t p = 1; p < pieces; ++p)
    results[0].merge(results[p]);
  return results[0];
}

// Fewer values than this (1 MB an array) are compared on the calling thread: they are mostly
// in cache, and handing half to another thread costs what it saves (at 20^3, 24000 reals a
// point array, splitting made the checked run 2 % slower).
constexpr std::size_t kParallelCompareValues = 1 << 17;

}  // namespace

const std::uint32_t* LockstepChecker::golden_positions(const std::uint32_t* order,
                                                       const std::uint32_t* damper_order,
                                                       std::uint64_t layout, std::size_t elements) {
  GoldenPositions& g = golden_positions_;
  if (!g.built || g.order != order || g.damper_order != damper_order || g.layout != layout ||
      g.elements != elements) {
    const std::vector<std::uint32_t>& rank = golden_.element_rank();
    g = GoldenPositions{order, damper_order, layout, elements, true, true, {}};
    g.map.resize(elements);
    for (std::size_t j = 0; j < elements; ++j) {
      const std::size_t pos = damper_order ? damper_order[j] : j;  // table position
      g.map[j] = rank[order ? order[pos] : pos];
      g.identity = g.identity && g.map[j] == j;
    }
  }
  return g.identity ? nullptr : g.map.data();
}

bool LockstepChecker::force_beyond(double difference_N) const {
  const double scale = std::max(force_scale_N_, element_sum_scale_N_);
  return scale > 0.0 && !(difference_N / scale <= summary_.limits.force_rel);
}

void LockstepChecker::compare(const double* x, const double* v, const double* force,
                              const double* damper_length, const std::uint32_t* order,
                              const std::uint32_t* damper_order, std::uint64_t layout,
                              std::int64_t step) {
  // The golden model's own arrays where its points are numbered as ours (no copy every step);
  // D through its element ranks.
  const bool direct = golden_.points_in_caller_order();
  const MotionState& own = golden_.engine_state();
  const std::size_t n3 = 3 * own.x.size();
  const double* gx = (direct ? own.x : golden_.positions()).front().data();
  const double* gv = (direct ? own.v : golden_.velocities()).front().data();
  const double* gf =
      (direct ? golden_.engine_rates().force : golden_.internal_forces()).front().data();
  const double* gd = own.damper_length.data();
  const std::size_t elements = own.damper_length.size();
  ++summary_.checks;
  ThreadPool* pool = golden_.engine().pool();
  const PointsDifference points = over_pieces<PointsDifference>(
      n3 >= kParallelCompareValues ? pool : nullptr, n3, [&](std::size_t b, std::size_t e) {
        return points_difference_of(x + b, gx + b, v + b, gv + b, force + b, gf + b, e - b);
      });
  // This step's golden forces count in the scale their errors are judged by.
  force_scale_N_ = std::max(force_scale_N_, points.largest_golden_force);
  // The largest errors, whether any bits differ, and whether any value is beyond the limits
  // (which check_limits() then names).
  const NumericsLimits& limits = summary_.limits;
  double position_error = 0.0, velocity_error = 0.0, force_error = 0.0, damper_error = 0.0;
  bool beyond = false;  // some value is beyond the limits: check_limits() names the first
  const bool points_same = (points.position.bits | points.velocity.bits | points.force.bits) == 0;
  if (!points_same) {
    const bool not_a_number = points.position.not_a_number || points.force.not_a_number;
    position_error = points.position.largest, velocity_error = points.velocity.largest;
    force_error = points.force.largest;
    // As check_limits() judges value by value: a NaN is beyond, and the largest difference
    // is beyond exactly when one is (dividing by the scale keeps their order).
    const bool positions_beyond = not_a_number || !(position_error <= limits.position_m);
    bool forces_beyond = force_beyond(force_error);
    // A force beyond the net-force scale may still be within what reordering the sums can
    // do: judge again against the element forces' magnitudes (rare: at most until that scale
    // has grown to cover the run).
    if (forces_beyond && !positions_beyond && !limits.bit_exact && summary_.within_tolerance) {
      element_sum_scale_N_ = std::max(element_sum_scale_N_, element_force_magnitude_sum_N());
      forces_beyond = force_beyond(force_error);
    }
    beyond = positions_beyond || forces_beyond;
  }
  // Each piece's D compared (through the map `at` where the device holds D in another order);
  // any bit that differs stays set in damper_bits.
  const std::uint32_t* at = golden_positions(order, damper_order, layout, elements);
  ThreadPool* element_pool = elements >= kParallelCompareValues ? pool : nullptr;
  const ArrayDifference dampers =
      over_pieces<ArrayDifference>(element_pool, elements, [&](std::size_t b, std::size_t e) {
        ArrayDifference d;
        if (at) {
          d = mapped_difference_of(damper_length + b, gd, at + b, e - b);
        } else {
          // Both hold D in one order. Block by block: where a block's bits are equal (all of
          // them in the golden order) no value needs a look, every difference being 0, and
          // memcmp is the fastest look at the bits; a block that differs is scanned while in
          // cache. After one that differed the next is scanned at once: where the device sums
          // in an order of its own nearly every block differs, and memcmp would read it twice.
          constexpr std::size_t kBlock = 512;  // 4 KB of each
          bool differed = false;
          for (std::size_t c = b; c < e; c += kBlock) {
            const std::size_t n = std::min(kBlock, e - c);
            differed = differed || std::memcmp(damper_length + c, gd + c, n * sizeof(double)) != 0;
            if (!differed) continue;
            const ArrayDifference block = difference_of(damper_length + c, gd + c, n);
            differed = block.bits != 0;
            d.merge(block);
          }
        }
        return d;
      });
  const std::uint64_t damper_bits = dampers.bits;
  damper_error = dampers.largest;
  const bool same = points_same && damper_bits == 0;
  if (!same && summary_.bit_exact) {
    summary_.bit_exact = false;
    summary_.first_difference_step = step;
  }
  if (same) return;
  beyond |= limits.bit_exact;
  summary_.max_abs_position_error_m = std::max(summary_.max_abs_position_error_m, position_error);
  summary_.max_abs_velocity_error_m_per_s =
      std::max(summary_.max_abs_velocity_error_m_per_s, velocity_error);
  summary_.max_abs_damper_length_error_m =
      std::max(summary_.max_abs_damper_length_error_m, damper_error);
  summary_.max_abs_force_error_N = std::max(summary_.max_abs_force_error_N, force_error);
  if (force_scale_N_ > 0.0)
    summary_.max_rel_force_error =
        std::max(summary_.max_rel_force_error, force_error / force_scale_N_);
  summary_.force_scale_N = std::max(force_scale_N_, element_sum_scale_N_);
  if (!summary_.within_tolerance || !beyond) return;
  // Rare (once a run at most): the values in the scenario's numbering, to name the first.
  damper_scenario_order_.resize(elements);
  for (std::size_t j = 0; j < elements; ++j) {
    const std::size_t pos = damper_order ? damper_order[j] : j;
    damper_scenario_order_[order ? order[pos] : pos] = damper_length[j];
  }
  check_limits(x, v, force, damper_scenario_order_, step);
}

namespace {

const char* const kAxis[3] = {"x", "y", "z"};

std::string full(double v) {
  return format_double(v);
}

// "step 12, point 40 position.z: accelerator 0.0123 m, golden model 0.0124 m"
std::string point_value(std::int64_t step, std::size_t j, const char* figure, const char* unit,
                        double device, double golden) {
  return "step " + std::to_string(step) + ", point " + std::to_string(j / 3) + " " + figure + "." +
         kAxis[j % 3] + ": accelerator " + full(device) + " " + unit + ", golden model " +
         full(golden) + " " + unit;
}

bool same_bits(double p, double q) {
  return std::memcmp(&p, &q, sizeof p) == 0;
}

}  // namespace

void LockstepChecker::check_limits(const double* x, const double* v, const double* force,
                                   const std::vector<double>& damper_length, std::int64_t step) {
  const NumericsLimits& limits = summary_.limits;
  const std::size_t n3 = 3 * golden_.positions().size();
  const double* gx = golden_.positions().front().data();
  const double* gv = golden_.velocities().front().data();
  const double* gf = golden_.internal_forces().front().data();
  const std::vector<double>& gd = golden_.damper_lengths();
  std::string& failure = summary_.tolerance_failure;
  if (limits.bit_exact) {
    // Point by point, then element by element: the first value whose bits differ.
    for (std::size_t j = 0; j < n3 && failure.empty(); ++j) {
      if (!same_bits(x[j], gx[j]))
        failure = point_value(step, j, "position", "m", x[j], gx[j]);
      else if (!same_bits(v[j], gv[j]))
        failure = point_value(step, j, "velocity", "m/s", v[j], gv[j]);
      else if (!same_bits(force[j], gf[j]))
        failure = point_value(step, j, "force", "N", force[j], gf[j]);
    }
    for (std::size_t k = 0; k < damper_length.size() && failure.empty(); ++k)
      if (!same_bits(damper_length[k], gd[k]))
        failure = "step " + std::to_string(step) + ", element " + std::to_string(k) +
                  " damper_length: accelerator " + full(damper_length[k]) + " m, golden model " +
                  full(gd[k]) + " m";
    if (!failure.empty()) failure += "; bit-exact expected (the golden summation order in float64)";
  } else {
    for (std::size_t j = 0; j < n3 && failure.empty(); ++j) {
      const double position_error = std::abs(x[j] - gx[j]);
      const double scale = std::max(force_scale_N_, element_sum_scale_N_);
      const double force_error = std::abs(force[j] - gf[j]);
      if (!(position_error <= limits.position_m))
        failure = point_value(step, j, "position", "m", x[j], gx[j]) + ", difference " +
                  full(position_error) + " m > tolerance_m " + full(limits.position_m) + " m";
      else if (force_beyond(force_error))
        failure = point_value(step, j, "force", "N", force[j], gf[j]) + ", difference " +
                  full(force_error / scale) + " of the force scale " + full(scale) +
                  " N (the larger of the largest golden force and the largest sum of element "
                  "force magnitudes at a point) > force_rel_tolerance " +
                  full(limits.force_rel);
    }
  }
  if (!failure.empty()) summary_.within_tolerance = false;
}

void LockstepChecker::after_device_step(std::int64_t steps_done, const hw::DatapathView& view,
                                        const std::vector<std::uint32_t>& order) {
  if (!advance(steps_done)) return;
  compare(view.x->data(), view.v->data(), view.force->data(), view.damper_length->data(),
          order.data(), view.damper_order ? view.damper_order->data() : nullptr, view.layout,
          steps_done);
}

void LockstepChecker::after_host_step(std::int64_t steps_done, const MotionState& state,
                                      const Rates& rates) {
  if (!advance(steps_done)) return;
  compare(state.x.front().data(), state.v.front().data(), rates.force.front().data(),
          state.damper_length.data(), nullptr, nullptr, 0, steps_done);
}

double measure_golden_seconds_per_step(const Scenario& scenario, std::int64_t max_steps,
                                       unsigned threads) {
  GoldenModel golden(scenario, {threads});
  const std::int64_t steps = std::max<std::int64_t>(1, std::min(max_steps, scenario.time.steps()));
  const auto start = std::chrono::steady_clock::now();
  try {
    for (std::int64_t n = 0; n < steps; ++n)
      golden.step();
  } catch (const SimulationError&) {
    // Timing only: a run that fails part way still measured some steps.
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return seconds / static_cast<double>(std::max<std::int64_t>(1, golden.step_index()));
}

}  // namespace rheosim::platform
