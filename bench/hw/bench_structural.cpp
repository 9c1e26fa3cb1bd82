// Speed of the structural timing model: accelerator cycles simulated per wall second
// ("cycles_per_s") for one time step (force pass and node update) of the default scenario
// (scenarios/push_release.json, 1000 points, 7560 elements) on the default accelerator
// (16 units, D = 64, A = 14, 64 banks), in the host's colored order and in input order (RAW
// stalls every few cycles, so many more cycles to simulate), and a streaming-overlap RUN.
// Rates are per wall second (UseRealTime). The goal is 250k cycles/s.

#include <memory>

#include <benchmark/benchmark.h>
#include <systemc>

#include "hw/structural/structural_model.hpp"
#include "sw/driver/element_schedule.hpp"
#include "sw/golden/element_table.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/scenario/scenario_file.hpp"

namespace {

using namespace rheosim;

// Runs steps on an engine when asked, between sc_start() calls.
class StepDriver : public sc_core::sc_module {
 public:
  StepDriver(const sc_core::sc_module_name& name, hw::structural::ComputeEngine& engine)
      : sc_module(name), engine_(engine) {
    SC_HAS_PROCESS(StepDriver);
    SC_THREAD(run);
  }
  // One step in simulated time (with streaming overlap: a RUN of `steps_per_run` steps);
  // returns its cycles.
  std::uint64_t step() {
    go_.notify(sc_core::SC_ZERO_TIME);
    sc_core::sc_start();
    return cycles_;
  }

 private:
  void run() {
    while (true) {
      sc_core::wait(go_);
      if (steps_per_run_ > 0) {
        cycles_ = 0;
        for (const hw::StepTiming& t : engine_.run_streaming(steps_per_run_))
          cycles_ += t.step_cycles();
        continue;
      }
      const hw::StepTiming t = engine_.force_pass();
      cycles_ = t.force_pass_cycles() + engine_.node_update();
    }
  }
  hw::structural::ComputeEngine& engine_;

 public:
  std::size_t steps_per_run_ = 0;

 private:
  sc_core::sc_event go_;
  std::uint64_t cycles_ = 0;
};

struct Bench {
  std::unique_ptr<hw::structural::ComputeEngine> engine;
  std::unique_ptr<StepDriver> driver;
};

// The engines are elaborated before the first simulation starts (SystemC elaborates once):
// 0 input order, 1 colored order, 2 colored order with streaming overlap (RUNs of 50 steps,
// one haptic period of the default scenario).
Bench& bench(int which) {
  static Bench benches[3];
  static bool built = false;
  if (!built) {
    built = true;
    const nlohmann::json doc = load_scenario_document(
        std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json", {});
    const Scenario scenario = read_scenario(ConfigObject(doc, ""));
    const ElementTable table = make_element_table(scenario.object);
    hw::AcceleratorConfig config;
    config.model = hw::TimingModel::structural;
    const std::size_t points = scenario.object.node_count();
    const std::vector<std::uint32_t> order =
        colored_element_order(table.elements, points,
                              {config.element_units, config.initiation_interval,
                               config.adder_latency_cycles, config.banks});
    for (int c = 0; c < 3; ++c) {
      hw::structural::ElementEnds ends;
      for (std::size_t k = 0; k < table.elements.size(); ++k) {
        const ElementRecord& e = table.elements[c >= 1 ? order[k] : k];
        ends.emplace_back(e.start, e.end);
      }
      const std::string name = c == 2 ? "streaming" : c == 1 ? "colored" : "input";
      hw::AcceleratorConfig engine_config = config;
      if (c == 2) engine_config.overlap = hw::Overlap::streaming;
      benches[c].engine = std::make_unique<hw::structural::ComputeEngine>(
          (name + "_engine").c_str(), engine_config);
      benches[c].engine->load(std::move(ends), points);
      benches[c].driver =
          std::make_unique<StepDriver>((name + "_driver").c_str(), *benches[c].engine);
      if (c == 2) benches[c].driver->steps_per_run_ = 50;
    }
  }
  return benches[which];
}

void BM_StructuralStep(benchmark::State& state) {
  Bench& b = bench(static_cast<int>(state.range(0)));
  std::uint64_t cycles = 0, step_cycles = 0;
  for (auto _ : state) {
    step_cycles = b.driver->step();
    cycles += step_cycles;
  }
  // Per wall second: the goal is about the simulation as a user waits for it.
  state.counters["cycles_per_s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
  state.counters["cycles_per_iteration"] = static_cast<double>(step_cycles);
  const char* labels[] = {"input order", "colored order", "colored order, streaming RUN of 50"};
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_StructuralStep)->Arg(1)->Arg(0)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  bench(0);  // elaborate before anything simulates
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
