// The force pass alone: the textbook baseline (bench/sw/textbook_force_pass.hpp), the serial
// definition the golden model used to run (scatter_element_forces) and the engine on 1 and 2
// threads, scalar and AVX2, for face-diagonal cubes from 10^3 to 40^3 points. "evals/s" is
// element evaluations per second.

#include <benchmark/benchmark.h>

#include "bench/sw/textbook_force_pass.hpp"
#include "sw/golden/force_pass.hpp"
#include "sw/model/force_engine.hpp"
#include "sw/model/lattice.hpp"

namespace {

using namespace rheosim;

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {10, 20, 40})
    b->Arg(n);
}

void rate(benchmark::State& state, std::size_t elements) {
  state.counters["elements"] = static_cast<double>(elements);
  state.counters["evals/s"] =
      benchmark::Counter(static_cast<double>(elements) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_Textbook(benchmark::State& state) {
  bench::TextbookLattice t = bench::make_textbook_lattice(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    bench::textbook_force_pass(t);
    benchmark::ClobberMemory();
  }
  rate(state, t.elements.size());
}
BENCHMARK(BM_Textbook)->Apply(sizes)->Unit(benchmark::kMicrosecond);

struct Case {
  Object object;
  ElementTable table;
  std::vector<Vec3> v;
  std::vector<double> damper_rate;
  std::vector<Vec3> force;
};

Case make_case(int n) {
  LatticeSpec spec;
  spec.nx = spec.ny = spec.nz = n;
  spec.spacing_m = 0.01;
  spec.point_mass_kg = 1e-3;
  spec.material = {200.0, 2.0, 60.0, 0.5};
  Case c{generate_lattice(spec), {}, {}, {}, {}};
  c.table = make_element_table(c.object);
  c.v.assign(c.object.node_count(), Vec3(1e-3, -2e-3, 5e-4));
  c.damper_rate.resize(c.table.size());
  c.force.resize(c.object.node_count());
  return c;
}

void BM_Scatter(benchmark::State& state) {
  Case c = make_case(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(accumulate_internal_forces(
        c.table, c.object.position, c.v, c.object.damper_length, c.force, c.damper_rate));
    benchmark::ClobberMemory();
  }
  rate(state, c.table.size());
}
BENCHMARK(BM_Scatter)->Apply(sizes)->Unit(benchmark::kMicrosecond);

// Args: n, threads, SIMD allowed.
void BM_Engine(benchmark::State& state) {
  Case c = make_case(static_cast<int>(state.range(0)));
  ForceEngineOptions options;
  options.threads = static_cast<unsigned>(state.range(1));
  options.allow_simd = state.range(2) != 0;
  ForceEngine engine(c.table, c.object.node_count(), options);
  for (auto _ : state) {
    benchmark::DoNotOptimize(engine.evaluate(c.object.position.front().data(), c.v.front().data(),
                                             c.object.damper_length.data(), c.force.front().data(),
                                             c.damper_rate.data()));
    benchmark::ClobberMemory();
  }
  rate(state, c.table.size());
  state.SetLabel(std::string(engine.uses_simd() ? "avx2" : "scalar") + ", " +
                 std::to_string(engine.threads()) + " threads");
}
BENCHMARK(BM_Engine)->ArgsProduct({{10, 20, 40}, {1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
