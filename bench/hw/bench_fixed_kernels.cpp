// The fixed-point element circuit's pieces in isolation, per element: the AVX-512 batch (with
// and without IFMA) over a table of lattice-like elements, the datapath's whole step with each
// of its vector batches and without, and the scalar operators on each of their paths, for the
// default formats, the word-length search's answers (docs/numerics.md) and bench_fixed_formats'
// slowest random set. For finding where the co-simulation's time goes; bench_fixed_formats
// gives the whole run's figures.

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "hw/accelerator_config.hpp"
#include "hw/datapath/datapath.hpp"
#include "hw/datapath/fixed_element_batch.hpp"
#include "hw/numerics/fixed_kernels.hpp"

namespace {

using namespace rheosim::hw;
using Raw = std::int64_t;

struct FormatSet {
  const char* name;
  std::vector<std::string> formats;  // position .. intermediate
};

const FormatSet kSets[] = {
    {"default", {}},
    {"1um", {"Q1.29", "Q1.23", "Q1.36", "Q2.15", "Q3.15", "Q10.26", "Q10.28"}},
    {"1nm", {"Q1.39", "Q1.33", "Q1.42", "Q2.25", "Q3.25", "Q10.38", "Q10.38"}},
    // A random set of bench_fixed_formats whose material constants lie beyond IFMA's 52 bits
    // in the batch alone; the datapath's step scales them down (copy_element_materials).
    {"random2", {"Q7.50", "Q5.38", "Q3.52", "Q4.18", "Q4.56", "Q10.47", "Q18.42"}},
};

FixedPointConfig config_of(const FormatSet& set) {
  FixedPointConfig fx;
  for (std::size_t s = 0; s < set.formats.size(); ++s)
    fx.formats[s] = FixedFormat::parse(set.formats[s]);
  return fx;
}

// A table of elements of about 1 cm between points 3 mm apart, moving at up to 5 cm/s, with the
// default scenario's material.
struct Table {
  std::vector<Raw> x, v, k1, c1, c2, inv, natural, damper;
  std::vector<std::int32_t> start3, end3;
  FixedElementBatchData data() const {
    return {x.data(),  v.data(),  start3.data(), end3.data(),    k1.data(),
            c1.data(), c2.data(), inv.data(),    natural.data(), damper.data()};
  }
};

Table make_table(const FixedPointConfig& fx, std::size_t elements) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto in = [&](double value, FixedSignal s) {
    return fixed_from_double(value, fx.format(s), fx.mode).raw;
  };
  Table t;
  for (std::size_t e = 0; e < elements; ++e) {
    double l2 = 0, base[3], offset[3];
    for (int c = 0; c < 3; ++c) {
      base[c] = 0.05 * u(rng), offset[c] = 0.006 * u(rng) + (c == 0 ? 0.008 : 0.0);
      l2 += offset[c] * offset[c];
    }
    for (int end = 0; end < 2; ++end)
      for (int c = 0; c < 3; ++c) {
        t.x.push_back(in(base[c] + end * offset[c], FixedSignal::position));
        t.v.push_back(in(0.05 * u(rng), FixedSignal::velocity));
      }
    const double l = std::sqrt(l2);
    t.start3.push_back(static_cast<std::int32_t>(6 * e));
    t.end3.push_back(static_cast<std::int32_t>(6 * e + 3));
    t.k1.push_back(in(200.0, FixedSignal::material));
    t.c1.push_back(in(2.0, FixedSignal::material));
    t.c2.push_back(in(5.0, FixedSignal::material));
    t.inv.push_back(in(1.0 / 7.0, FixedSignal::material));
    t.natural.push_back(in(0.6 * l, FixedSignal::damper_length));
    t.damper.push_back(in(0.3 * l, FixedSignal::damper_length));
  }
  t.x.push_back(0), t.v.push_back(0);  // the value the batch loads after the last point's
  return t;
}

using Pair = unsigned (*)(const FixedElementBatchPlan&, const FixedElementBatchData&, std::size_t,
                          std::int64_t*, std::int64_t*);

void element_batch(benchmark::State& state, const FormatSet& set, Pair pair, int stride = 16) {
  if (!fixed_element_batch_available()) return state.SkipWithError("no AVX-512 here");
  if ((pair == fixed_element_batch_pair_avx512_ifma || pair == fixed_element_batch_avx512_ifma) &&
      !fixed_element_batch_ifma_available())
    return state.SkipWithError("no AVX-512 IFMA here");
  const FixedPointConfig fx = config_of(set);
  FixedElementBatchPlan plan = make_fixed_element_batch_plan(fx);
  if (!plan.usable) return state.SkipWithError("formats not planned");
  constexpr std::size_t kElements = 8192;
  const Table t = make_table(fx, kElements);
  const FixedElementBatchData data = t.data();
  std::vector<Raw> terms(3 * kElements), rate(kElements);
  std::size_t marked = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < kElements; k += static_cast<std::size_t>(stride))
      marked += pair(plan, data, k, &terms[3 * k], &rate[k]) != 0;
    benchmark::DoNotOptimize(terms.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kElements));
  state.counters["marked_pairs"] =
      static_cast<double>(marked) / static_cast<double>(state.iterations());
}

template <FixedPath path>
void multiplier(benchmark::State& state, const FormatSet& set) {
  const FixedPointConfig fx = config_of(set);
  const FixedFormat& I = fx.format(FixedSignal::intermediate);
  FixedMultiplier m;
  try {
    m = FixedMultiplier(I, I, I, Rounding::nearest, path);
  } catch (const std::exception& e) {
    return state.SkipWithError(e.what());
  }
  std::mt19937_64 rng(2);
  std::vector<Raw> a(1024), b(1024);
  for (std::size_t j = 0; j < a.size(); ++j) {
    a[j] = fixed_from_double(0.01 * std::uniform_real_distribution<double>(-1, 1)(rng), I, {}).raw;
    b[j] = fixed_from_double(0.02 * std::uniform_real_distribution<double>(-1, 1)(rng), I, {}).raw;
  }
  for (auto _ : state) {
    bool of = false;
    Raw sum = 0;
    for (std::size_t j = 0; j < a.size(); ++j)
      sum += m(a[j], b[j], of);
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(of);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * a.size()));
}

// The batch's multiplier alone over independent vectors: the cost of one product of eight.
void batch_multiplier(benchmark::State& state, const FormatSet& set) {
  if (!fixed_element_batch_ifma_available()) return state.SkipWithError("no AVX-512 IFMA here");
  const FixedPointConfig fx = config_of(set);
  const FixedFormat& I = fx.format(FixedSignal::intermediate);
  bool usable = true;
  const FixedBatchMultiplier k = make_fixed_batch_multiplier(I, I, I, Rounding::nearest, usable);
  std::mt19937_64 rng(2);
  std::vector<Raw> a(8192), b(8192), out(8192);
  for (std::size_t j = 0; j < a.size(); ++j) {
    a[j] = fixed_from_double(0.01 * std::uniform_real_distribution<double>(-1, 1)(rng), I, {}).raw;
    b[j] = fixed_from_double(0.02 * std::uniform_real_distribution<double>(-1, 1)(rng), I, {}).raw;
  }
  for (auto _ : state) {
    unsigned marked = 0;
    for (std::size_t j = 0; j < a.size(); j += 8)
      marked |= fixed_batch_multiply_avx512_ifma(k, &a[j], &b[j], &out[j]);
    benchmark::DoNotOptimize(out.data());
    benchmark::DoNotOptimize(marked);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * a.size()));
}

// The datapath's step (force pass and node update) on a 16^3 lattice with its edges and face
// diagonals (19 200 elements), each way it computes: its fastest vector batches, the AVX2
// ones, none (the scalar circuits).
void datapath_step(benchmark::State& state, const FormatSet& set, FixedBatches batches) {
  if (batches == FixedBatches::avx2 && !fixed_element_batch_avx2_available())
    return state.SkipWithError("no AVX2 here");
  AcceleratorConfig config;
  config.number_format = NumberFormat::fixed;
  config.fixed_point = config_of(set);
  config.fixed_batches = batches;
  const int n = 16;
  const double h = 0.01;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto id = [n](int i, int j, int k) { return static_cast<std::uint32_t>((k * n + j) * n + i); };
  std::vector<std::uint8_t> elements, points, state_bytes, damper;
  std::size_t count = 0;
  std::vector<double> x(3 * n * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const std::uint32_t p = id(i, j, k);
        const double at[3] = {i * h, j * h, k * h};
        for (int c = 0; c < 3; ++c)
          x[3 * p + c] = at[c] + 0.1 * h * u(rng);
        rheosim::device::encode(
            rheosim::device::PointTableRecord{
                1e-3,
                {at[0], at[1], at[2]},
                k == 0 ? rheosim::device::PointMode::fixed : rheosim::device::PointMode::free},
            8, points);
        rheosim::device::encode(
            rheosim::device::StateRecord{{x[3 * p], x[3 * p + 1], x[3 * p + 2]},
                                         {0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)}},
            8, state_bytes);
      }
  auto add = [&](std::uint32_t a, std::uint32_t b) {
    double l2 = 0;
    for (int c = 0; c < 3; ++c)
      l2 += (x[3 * b + c] - x[3 * a + c]) * (x[3 * b + c] - x[3 * a + c]);
    const double l = std::sqrt(l2);
    rheosim::device::encode(rheosim::device::ElementTableRecord{a, b, 0, 0.6 * l}, 8, elements);
    rheosim::device::put_real(damper, 0.3 * l, 8);
    ++count;
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (i + 1 < n) add(id(i, j, k), id(i + 1, j, k));
        if (j + 1 < n) add(id(i, j, k), id(i, j + 1, k));
        if (k + 1 < n) add(id(i, j, k), id(i, j, k + 1));
        if (i + 1 < n && j + 1 < n) add(id(i, j, k), id(i + 1, j + 1, k));
      }
  std::unique_ptr<Datapath> dp = make_fixed_datapath(config);
  dp->load_elements(elements, count);
  std::vector<std::uint8_t> materials;
  rheosim::device::encode(rheosim::device::MaterialTableRecord{200.0, 2.0, 60.0, 1.0 / 62.0}, 8,
                          materials);
  dp->load_materials(materials, 1);
  dp->load_points(points, static_cast<std::size_t>(n) * n * n);
  dp->load_state(state_bytes);
  dp->load_damper(damper);
  std::vector<std::uint8_t> external;
  for (int j = 0; j < 3 * n * n * n; ++j)
    rheosim::device::put_real(external, 0.0, 8);
  dp->load_external(external);
  const double direction[3] = {0, 0, -1};
  dp->set_constants(2e-5, 1e-4, direction);
  dp->prepare_passes();
  for (auto _ : state) {
    const ComputeStatus s = dp->force_pass();
    if (!s.ok()) return state.SkipWithError("the step failed");
    if (!dp->node_update(0, false).ok()) return state.SkipWithError("the node update failed");
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * count));
}

int register_all() {
  for (const FormatSet& set : kSets) {
    benchmark::RegisterBenchmark((std::string("ElementBatch/avx512/") + set.name).c_str(),
                                 element_batch, set, fixed_element_batch_pair_avx512, 16);
    benchmark::RegisterBenchmark((std::string("ElementBatch/avx512_ifma/") + set.name).c_str(),
                                 element_batch, set, fixed_element_batch_pair_avx512_ifma, 16);
    benchmark::RegisterBenchmark((std::string("ElementGroup/avx512_ifma/") + set.name).c_str(),
                                 element_batch, set, fixed_element_batch_avx512_ifma, 8);
    for (const auto& [name, way] :
         {std::pair<const char*, FixedBatches>{"fastest", FixedBatches::fastest},
          {"avx2", FixedBatches::avx2},
          {"scalar", FixedBatches::none}})
      benchmark::RegisterBenchmark((std::string("DatapathStep/") + name + "/" + set.name).c_str(),
                                   datapath_step, set, way);
    benchmark::RegisterBenchmark((std::string("BatchMultiplier/avx512_ifma/") + set.name).c_str(),
                                 batch_multiplier, set);
    benchmark::RegisterBenchmark((std::string("Multiplier/int64/") + set.name).c_str(),
                                 multiplier<FixedPath::int64>, set);
    benchmark::RegisterBenchmark((std::string("Multiplier/wide/") + set.name).c_str(),
                                 multiplier<FixedPath::wide>, set);
  }
  return 0;
}
const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
