// The force engine gives exactly the bits of the serial definition (scatter_element_forces,
// or a pairwise tree per point) for every number of threads and either instruction set, on
// ordered, shuffled and random tables, with its internal renumbering in play.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "sw/golden/force_pass.hpp"
#include "sw/model/force_engine.hpp"
#include "sw/model/lattice.hpp"

namespace rheosim {
namespace {

struct Problem {
  ElementTable table;
  std::vector<Vec3> x, v;
  std::vector<double> damper_length;
};

// A lattice, optionally shuffled, flipped and jittered, set moving with random velocities and
// damper lengths off their rest values so that every term is non-trivial.
Problem lattice_problem(int n, bool shuffled, std::uint64_t seed) {
  LatticeSpec spec;
  spec.nx = n, spec.ny = n + 1, spec.nz = n - 1;
  spec.point_mass_kg = 1e-3;
  spec.diagonals = Diagonals::face_and_body;
  spec.material = {200.0, 2.0, 60.0, 0.5};
  spec.regions = {{{Vec3(0, 0, 0), Vec3(0.02, 1, 1)}, Material{100.0, 1.0, 30.0, 0.4}, 2e-3}};
  if (shuffled) {
    LatticeRandomization r;
    r.seed = seed, r.position_jitter = 0.1, r.flip_probability = 0.5, r.shuffle_elements = true;
    spec.randomization = r;
  }
  const Object o = generate_lattice(spec);
  Problem p{make_element_table(o), o.position, o.velocity, o.damper_length};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Vec3& vel : p.v)
    vel = Vec3(u(rng), u(rng), u(rng));
  for (double& d : p.damper_length)
    d *= 1.0 + 0.1 * u(rng);
  return p;
}

// Random points joined by random elements (repeats, isolated points, any degree).
Problem random_problem(std::size_t points, std::size_t elements, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(points - 1));
  Problem p;
  for (std::size_t i = 0; i < points; ++i)
    p.x.emplace_back(u(rng), u(rng), u(rng)), p.v.emplace_back(u(rng), u(rng), u(rng));
  p.table.materials = {make_material_params(10.0, 1.0, 5.0), make_material_params(3.0, 0.0, 2.0)};
  while (p.table.elements.size() < elements) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    if (a == b) continue;
    const double l = (p.x[b] - p.x[a]).norm();
    p.table.elements.push_back(
        {a, b, static_cast<std::uint32_t>(p.table.elements.size() % 3 == 0), 0.4 * l});
    p.damper_length.push_back(0.5 * l);
  }
  return p;
}

struct Result {
  std::vector<Vec3> force;
  std::vector<double> rate;
  PassExtremes seen;
  std::vector<double> advanced;  // D + dt Ddot
  double advanced_sum = 0.0;
};

// A step large enough that D + dt Ddot differs from D in every element.
constexpr double kDt = 1e-3;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

Result serial(const Problem& p) {
  Result r;
  r.seen = accumulate_internal_forces(p.table, p.x, p.v, p.damper_length, r.force, r.rate);
  return r;
}

Result engine(const Problem& p, unsigned threads, bool simd, PointSumOrder order) {
  ForceEngineOptions options;
  options.threads = threads, options.allow_simd = simd, options.order = order;
  options.min_parallel_elements = 0;
  ForceEngine e(p.table, p.x.size(), options);
  EXPECT_EQ(e.threads(), threads);
  Result r;
  r.force.assign(p.x.size(), Vec3(7, 7, 7));  // every point must be written
  r.rate.assign(p.table.size(), 7.0);
  for (int repeat = 0; repeat < 2; ++repeat)  // a second evaluation must not differ
    r.seen = e.evaluate(p.x.front().data(), p.v.front().data(), p.damper_length.data(),
                        r.force.front().data(), r.rate.data());
  // The same once more with the fused damper-length update: no bit of the rest may change.
  std::vector<Vec3> force(p.x.size(), Vec3(7, 7, 7));
  std::vector<double> rate(p.table.size(), 7.0);
  r.advanced.assign(p.table.size(), 7.0);
  ForceEngine::DamperAdvance advance{kDt, r.advanced.data()};
  const PassExtremes seen =
      e.evaluate(p.x.front().data(), p.v.front().data(), p.damper_length.data(),
                 force.front().data(), rate.data(), &advance);
  r.advanced_sum = advance.sum;
  EXPECT_TRUE(same_bits(force, r.force) && same_bits(rate, r.rate) &&
              seen.min_length == r.seen.min_length)
      << "the fused update changed the pass";
  // And with the update alone, no rates kept (as a semi-implicit Euler step asks).
  std::vector<double> advanced(p.table.size(), 7.0);
  ForceEngine::DamperAdvance update_only{kDt, advanced.data()};
  force.assign(p.x.size(), Vec3(7, 7, 7));
  e.evaluate(p.x.front().data(), p.v.front().data(), p.damper_length.data(), force.front().data(),
             nullptr, &update_only);
  EXPECT_TRUE(same_bits(force, r.force) && same_bits(advanced, r.advanced))
      << "the update without rates kept differs";
  return r;
}

// The serial update D + dt Ddot of every element and the exact sum of the results.
void advance_serially(const Problem& p, Result& r) {
  r.advanced.resize(p.table.size());
  long double sum = 0.0L;
  for (std::size_t k = 0; k < p.table.size(); ++k) {
    r.advanced[k] = advance_damper_length(p.damper_length[k], r.rate[k], kDt);
    sum += r.advanced[k];
  }
  r.advanced_sum = static_cast<double>(sum);
}

// Per point, the pairwise tree over its signed terms in ascending element index.
std::vector<Vec3> balanced_reference(const Problem& p) {
  std::vector<std::vector<Vec3>> terms(p.x.size());
  for (std::size_t k = 0; k < p.table.size(); ++k) {
    const ElementRecord& e = p.table.elements[k];
    const ElementOutput out = evaluate_element(
        p.x[e.start].data(), p.v[e.start].data(), p.x[e.end].data(), p.v[e.end].data(),
        p.damper_length[k], e.natural_length, p.table.materials[e.material]);
    const Vec3 fe(out.fe_x, out.fe_y, out.fe_z);
    terms[e.start].push_back(-fe);
    terms[e.end].push_back(fe);
  }
  std::vector<Vec3> force(p.x.size(), Vec3::Zero());
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    std::vector<Vec3> level = terms[i];
    while (level.size() > 1) {
      std::vector<Vec3> next;
      for (std::size_t j = 0; j + 1 < level.size(); j += 2)
        next.push_back(level[j] + level[j + 1]);
      if (level.size() % 2) next.push_back(level.back());
      level.swap(next);
    }
    if (!level.empty()) force[i] = level[0];
  }
  return force;
}

void expect_same(const Result& got, const Result& want, const std::string& what) {
  EXPECT_TRUE(same_bits(got.force, want.force)) << what << ": forces";
  EXPECT_TRUE(same_bits(got.rate, want.rate)) << what << ": damper rates";
  EXPECT_EQ(got.seen.min_length, want.seen.min_length) << what;
  EXPECT_EQ(got.seen.min_damper_length, want.seen.min_damper_length) << what;
  EXPECT_EQ(got.seen.min_voigt_length, want.seen.min_voigt_length) << what;
  if (want.advanced.empty()) return;
  EXPECT_TRUE(same_bits(got.advanced, want.advanced)) << what << ": advanced damper lengths";
  // The sum's order is free; it must be the sum up to its rounding.
  EXPECT_NEAR(got.advanced_sum, want.advanced_sum, 1e-12 * std::abs(want.advanced_sum)) << what;
}

TEST(ForceEngine, EqualsTheSerialDefinitionBitForBit) {
  std::vector<std::pair<std::string, Problem>> problems;
  problems.emplace_back("ordered lattice", lattice_problem(6, false, 1));
  problems.emplace_back("shuffled lattice", lattice_problem(7, true, 2));
  problems.emplace_back("random table", random_problem(300, 1801, 3));
  problems.emplace_back("tiny table", random_problem(5, 3, 4));
  // Every element of the second of two materials: the pass that reads no material indices
  // must take that one's parameters.
  Problem one_material = random_problem(300, 1801, 9);
  for (ElementRecord& e : one_material.table.elements)
    e.material = 1;
  problems.emplace_back("one material of two", one_material);
  // Large and shuffled enough that the engine forms D + dt Ddot after the element pass rather
  // than in it (the small tables above take the fused path).
  problems.emplace_back("large random table", random_problem(6000, 40001, 8));
  for (const auto& [name, p] : problems) {
    Result want = serial(p);
    advance_serially(p, want);
    ASSERT_FALSE(same_bits(want.advanced, p.damper_length)) << name;
    for (unsigned threads : {1u, 2u, 3u})
      for (bool simd : {false, true})
        expect_same(engine(p, threads, simd, PointSumOrder::ascending), want,
                    name + ", " + std::to_string(threads) + " threads" + (simd ? ", simd" : ""));
  }
}

TEST(ForceEngine, BalancedOrderEqualsPairwiseTreesBitForBit) {
  for (const Problem& p : {lattice_problem(5, true, 5), random_problem(200, 999, 6)}) {
    const std::vector<Vec3> want = balanced_reference(p);
    for (unsigned threads : {1u, 3u}) {
      const Result got = engine(p, threads, true, PointSumOrder::balanced);
      EXPECT_TRUE(same_bits(got.force, want)) << threads << " threads";
      EXPECT_TRUE(same_bits(got.rate, serial(p).rate));
    }
  }
}

// A caller may keep its state in the engine's own numbering (choose_engine_order) and hand
// it the table so permuted with each element's original index: every bit is still the
// original table's, in either summation order.
TEST(ForceEngine, ATablePermutedIntoItsVisitOrderSumsInTheOriginalOrder) {
  for (const Problem& p : {lattice_problem(6, true, 9), random_problem(300, 1801, 10)}) {
    const std::size_t points = p.x.size(), K = p.table.size();
    const EngineOrder order = choose_engine_order(p.table, points);
    std::vector<std::uint32_t> rank(points);
    for (std::uint32_t r = 0; r < points; ++r)
      rank[order.point[r]] = r;
    Problem q;
    q.table.materials = p.table.materials;
    for (std::uint32_t r = 0; r < points; ++r)
      q.x.push_back(p.x[order.point[r]]), q.v.push_back(p.v[order.point[r]]);
    for (std::uint32_t k : order.visit) {
      ElementRecord e = p.table.elements[k];
      e.start = rank[e.start], e.end = rank[e.end];
      q.table.elements.push_back(e);
      q.damper_length.push_back(p.damper_length[k]);
    }
    ASSERT_NE(order.visit, [&] {
      std::vector<std::uint32_t> identity(K);
      for (std::uint32_t k = 0; k < K; ++k)
        identity[k] = k;
      return identity;
    }()) << "the test needs a table the engine reorders";
    for (const PointSumOrder sums : {PointSumOrder::ascending, PointSumOrder::balanced})
      for (const auto& [threads, streamed] :
           {std::pair{1u, false}, {3u, false}, {1u, true}, {3u, true}}) {
        SCOPED_TRACE(streamed ? "D streamed past the cache" : "D stored through the cache");
        ForceEngineOptions options;
        options.threads = threads, options.order = sums, options.min_parallel_elements = 0;
        options.min_streamed_damper_bytes =
            streamed ? 0 : ForceEngineOptions{}.min_streamed_damper_bytes;
        options.summation_index = &order.visit;
        ForceEngine e(q.table, points, options);
        std::vector<Vec3> force(points);
        std::vector<double> rate(K);
        e.evaluate(q.x.front().data(), q.v.front().data(), q.damper_length.data(),
                   force.front().data(), rate.data());
        Result got;
        got.force.resize(points), got.rate.resize(K);
        for (std::uint32_t r = 0; r < points; ++r)
          got.force[order.point[r]] = force[r];
        for (std::size_t j = 0; j < K; ++j)
          got.rate[order.visit[j]] = rate[j];
        const std::vector<Vec3> want =
            sums == PointSumOrder::ascending ? serial(p).force : balanced_reference(p);
        EXPECT_TRUE(same_bits(got.force, want)) << threads << " threads";
        EXPECT_TRUE(same_bits(got.rate, serial(p).rate)) << threads << " threads";
        // In its visit order the table is visited in place, where the pass writes D + dt Ddot
        // in sequence: with the rates kept and without.
        std::vector<double> want_next(K);
        for (std::size_t j = 0; j < K; ++j)
          want_next[j] = advance_damper_length(q.damper_length[j], got.rate[order.visit[j]], kDt);
        for (const bool keep_rates : {true, false}) {
          std::vector<Vec3> updated_force(points);
          std::vector<double> next(K, 7.0);
          ForceEngine::DamperAdvance advance{kDt, next.data()};
          e.evaluate(q.x.front().data(), q.v.front().data(), q.damper_length.data(),
                     updated_force.front().data(), keep_rates ? rate.data() : nullptr, &advance);
          EXPECT_TRUE(same_bits(updated_force, force)) << threads << " threads";
          EXPECT_TRUE(same_bits(next, want_next))
              << threads << " threads, rates kept " << keep_rates;
        }
      }
  }
}

// The visit order depends on the elements, not on the order a table lists them in: a device's
// table and the scenario's are visited in the same sequence, so their D arrays line up.
TEST(ForceEngine, TheVisitSequenceDoesNotDependOnTheTablesOrder) {
  const Problem p = lattice_problem(6, false, 11);
  const std::size_t K = p.table.size();
  std::vector<std::uint32_t> listed(K);  // the shuffled table's entry j is element listed[j]
  for (std::uint32_t k = 0; k < K; ++k)
    listed[k] = k;
  std::shuffle(listed.begin(), listed.end(), std::mt19937_64(12));
  ElementTable shuffled;
  shuffled.materials = p.table.materials;
  for (std::uint32_t k : listed)
    shuffled.elements.push_back(p.table.elements[k]);
  const EngineOrder original = choose_engine_order(p.table, p.x.size());
  const EngineOrder other = choose_engine_order(shuffled, p.x.size());
  EXPECT_EQ(other.point, original.point);
  std::vector<std::uint32_t> sequence;
  for (std::uint32_t j : other.visit)
    sequence.push_back(listed[j]);
  EXPECT_EQ(sequence, original.visit);
}

// The serial definition written out here, apart from the product's serial pass: every point's
// force starts at +0 and takes its elements' terms in ascending table index, -f e where the
// point is the element's start and +f e where it is its end.
Result ascending_reference(const Problem& p) {
  Result r;
  r.force.assign(p.x.size(), Vec3::Zero());
  r.rate.resize(p.table.size());
  for (std::size_t k = 0; k < p.table.size(); ++k) {
    const ElementRecord& e = p.table.elements[k];
    const ElementOutput out = evaluate_element(
        p.x[e.start].data(), p.v[e.start].data(), p.x[e.end].data(), p.v[e.end].data(),
        p.damper_length[k], e.natural_length, p.table.materials[e.material]);
    for (int c = 0; c < 3; ++c) {
      const double term = c == 0 ? out.fe_x : c == 1 ? out.fe_y : out.fe_z;
      r.force[e.start][c] = r.force[e.start][c] - term;
      r.force[e.end][c] = r.force[e.end][c] + term;
    }
    r.rate[k] = out.damper_rate;
  }
  return r;
}

// Another state of the same table: new velocities and damper lengths, so that every term of
// a pass differs from the previous pass's (a term left over from it is then seen).
void restir(Problem& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Vec3& vel : p.v)
    vel = Vec3(u(rng), u(rng), u(rng));
  for (std::size_t k = 0; k < p.table.size(); ++k)
    p.damper_length[k] = (0.45 + 0.1 * u(rng)) *
                         (p.x[p.table.elements[k].end] - p.x[p.table.elements[k].start]).norm();
}

// Evaluates `states` states of p one after the other on one fresh engine and expects each
// pass's forces and rates to be the reference's, bit for bit.
void expect_passes_equal_reference(Problem p, const ForceEngineOptions& options, int states,
                                   const std::string& what) {
  ForceEngine e(p.table, p.x.size(), options);
  ASSERT_EQ(e.threads(), options.threads) << what;
  for (int s = 0; s < states; ++s) {
    if (s > 0) restir(p, 1000 + static_cast<std::uint64_t>(s));
    const Result want = ascending_reference(p);
    std::vector<Vec3> force(p.x.size(), Vec3(7, 7, 7));
    std::vector<double> rate(p.table.size(), 7.0);
    e.evaluate(p.x.front().data(), p.v.front().data(), p.damper_length.data(), force.front().data(),
               rate.data());
    EXPECT_TRUE(same_bits(force, want.force)) << what << ", pass " << s << ": forces";
    EXPECT_TRUE(same_bits(rate, want.rate)) << what << ", pass " << s << ": damper rates";
  }
}

// Many small random tables (any degree, repeats, isolated points) split over 2, 3 and 5
// threads: the chunks are a few elements long, so the groups of points whose terms lie in one
// chunk and those that straddle two are decided at every kind of boundary.
TEST(ForceEngine, SmallRandomTablesOnSeveralThreadsEqualTheSerialSum) {
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    std::mt19937_64 rng(seed);
    const std::size_t points = 2 + rng() % 47, elements = 1 + rng() % 64;
    const Problem p = random_problem(points, elements, seed);
    for (unsigned threads : {2u, 3u, 5u})
      for (bool simd : {false, true}) {
        ForceEngineOptions options;
        options.threads = threads, options.allow_simd = simd, options.min_parallel_elements = 0;
        expect_passes_equal_reference(
            p, options, 2,
            "seed " + std::to_string(seed) + " (" + std::to_string(points) + " points, " +
                std::to_string(elements) + " elements), " + std::to_string(threads) + " threads" +
                (simd ? ", simd" : ""));
      }
  }
}

// A table the engine visits as given (summation_index the identity, points in its order):
// points 0-3 (the first of the groups of four points the gather sums together) have exactly
// two terms, at positions p - 1 and p, and p is moved across every position near each place
// where the table is split between threads (K c / T), so that for one p the group's last
// term is the first of a chunk. Every other position holds a group of points of its own (near
// the split) or a chain of elements (far from it), so that no other group straddles the
// split: a term the wrong chunk reads is then overwritten in that chunk's ring of terms by the
// time it is read, rather than kept until the pass ends.
TEST(ForceEngine, AGroupWhoseLastTermOpensAChunkEqualsTheSerialSum) {
  // Chunks of about 10000 elements or more, several times the ring of a table like this.
  constexpr std::size_t K = 4 * 12288;
  constexpr std::size_t kWindow = 4;  // positions either side of K c / T
  for (unsigned threads : {2u, 3u, 5u})
    for (unsigned c = 1; c < threads; ++c) {
      const std::size_t split = K * c / threads;
      for (std::size_t p = split - kWindow; p < split + kWindow; ++p) {
        Problem q;
        q.table.materials = {make_material_params(10.0, 1.0, 5.0),
                             make_material_params(3.0, 0.5, 2.0)};
        std::uint32_t next_point = 4;
        auto add = [&](std::uint32_t a, std::uint32_t b) {
          q.table.elements.push_back(
              {a, b, static_cast<std::uint32_t>(q.table.elements.size() % 2), 0.0});
        };
        std::uint32_t chain = 0;  // the chain's last point, 0: none yet
        for (std::size_t k = 0; k < K; ++k) {
          if (k == p - 1) {
            add(0, 1);
          } else if (k == p) {
            add(2, 3);
          } else if (k + 2 * kWindow >= split && k < split + 2 * kWindow) {
            next_point = (next_point + 3) / 4 * 4;  // a group of its own
            add(next_point, next_point + 1);
            next_point += 4;
            chain = 0;
          } else {
            // A chain: each point in two consecutive elements, its group in a few.
            if (chain == 0) chain = next_point++;
            add(chain, next_point);
            chain = next_point++;
          }
        }
        std::mt19937_64 rng(p);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (std::uint32_t i = 0; i < next_point; ++i)
          q.x.emplace_back(u(rng), u(rng), u(rng)), q.v.emplace_back(u(rng), u(rng), u(rng));
        for (ElementRecord& e : q.table.elements) {
          const double l = (q.x[e.end] - q.x[e.start]).norm();
          e.natural_length = 0.4 * l;
          q.damper_length.push_back(0.5 * l);
        }
        std::vector<std::uint32_t> identity(K);
        for (std::uint32_t k = 0; k < K; ++k)
          identity[k] = k;
        ForceEngineOptions options;
        options.threads = threads, options.min_parallel_elements = 0;
        options.summation_index = &identity, options.points_in_engine_order = true;
        expect_passes_equal_reference(q, options, 3,
                                      std::to_string(threads) +
                                          " threads, terms of points 0-3 at " +
                                          std::to_string(p - 1) + " and " + std::to_string(p));
      }
    }
}

TEST(ForceEngine, OrdersDifferWhereRoundingDoes) {
  // Not a tautology: on a random table some point's sum must round differently in the two
  // orders, or the balanced test above would not tell them apart.
  const Problem p = random_problem(50, 600, 7);
  EXPECT_FALSE(same_bits(engine(p, 1, true, PointSumOrder::balanced).force, serial(p).force));
}

}  // namespace
}  // namespace rheosim
