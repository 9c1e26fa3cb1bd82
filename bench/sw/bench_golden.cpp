// Speed of the golden model: the force pass alone and a whole semi-implicit Euler step, for
// face-diagonal cube lattices from about 1e3 to 1e5 elements. Figures are element
// evaluations per second on one core ("evals/s").

#include <benchmark/benchmark.h>

#include "sw/golden/force_pass.hpp"
#include "sw/golden/golden_model.hpp"
#include "sw/model/lattice.hpp"
#include "sw/scenario/config_object.hpp"

namespace {

using namespace rheosim;

nlohmann::json cube_document(int n) {
  return {{"object",
           {{"lattice",
             {{"nx", n},
              {"ny", n},
              {"nz", n},
              {"spacing_m", 0.01},
              {"point_mass_kg", 1e-3},
              {"material", {{"k1", 200.0}, {"c1", 2.0}, {"c2", 60.0}}}}}}},
          {"fixed_nodes", {{"face", "z-"}}},
          {"loads", {{{"type", "gravity"}}}},
          {"time", {{"dt_s", 1e-5}, {"duration_s", 1.0}}}};
}

Scenario cube_scenario(int n) {
  const nlohmann::json doc = cube_document(n);
  const ConfigObject root(doc, "");
  return read_scenario(root);
}

// Points per side: 6 -> 1.3e3 elements, 10 -> 7.6e3, 14 -> 2.2e4, 20 -> 6.6e4, 23 -> 1.0e5.
void lattice_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {6, 10, 14, 20, 23})
    b->Arg(n);
}

void BM_ForcePass(benchmark::State& state) {
  const Scenario s = cube_scenario(static_cast<int>(state.range(0)));
  const auto table = make_element_table(s.object);
  std::vector<Vec3> v(s.object.node_count(), Vec3(1e-3, -2e-3, 5e-4)), force;
  std::vector<double> damper_rate;
  for (auto _ : state) {
    benchmark::DoNotOptimize(accumulate_internal_forces(
        table, s.object.position, v, s.object.damper_length, force, damper_rate));
    benchmark::ClobberMemory();
  }
  const double k = static_cast<double>(table.size());
  state.counters["elements"] = k;
  state.counters["evals/s"] =
      benchmark::Counter(k * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ForcePass)->Apply(lattice_sizes)->Unit(benchmark::kMicrosecond);

void BM_SemiImplicitStep(benchmark::State& state) {
  const Scenario s = cube_scenario(static_cast<int>(state.range(0)));
  GoldenModel model(s);
  for (auto _ : state) {
    model.step();
    benchmark::ClobberMemory();
  }
  const double k = static_cast<double>(s.object.element_count());
  state.counters["elements"] = k;
  state.counters["evals/s"] =
      benchmark::Counter(k * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SemiImplicitStep)->Apply(lattice_sizes)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
