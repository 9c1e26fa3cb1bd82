// Speed of the structural model: accelerator cycles simulated per wall second ("cycles_per_s")
// for RUN steps (force pass and node update) of the default scenario (scenarios/push_release.json,
// 1000 points, 7560 elements) on the default accelerator (16 units, D = 64, A = 14, 64 banks,
// float64), one thread, with the blocks carrying the numbers: under scoreboard and elastic
// control in the host's colored order, in input order (RAW refusals every few cycles, so many
// more cycles to simulate), with a one-entry result FIFO, and a streaming-overlap RUN. Rates are
// per wall second (UseRealTime). The goal is 300k cycles/s for scoreboard and elastic control on
// the colored default. Beside them, fixed point at its default formats (D = 195 from the
// schedule) with the datapath's C++ element circuit and with the emitted circuit compiled by
// Verilator in every unit (accelerator.element_circuit = "verilated"; skipped when built without
// Verilator), so that the cost of simulating the RTL reads as a ratio of the same run.

#include <memory>

#include <benchmark/benchmark.h>
#include <systemc>

#include "hw/datapath/circuits.hpp"
#include "hw/datapath/datapath.hpp"
#include "hw/structural/compute_engine.hpp"
#include "hw/verilated/verilated_element_circuit.hpp"
#include "sw/device/device_abi.hpp"
#include "sw/driver/element_schedule.hpp"
#include "sw/golden/element_table.hpp"
#include "sw/golden/step_rules.hpp"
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
  std::size_t steps_per_run = 0;

 private:
  void run() {
    while (true) {
      sc_core::wait(go_);
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      if (steps_per_run > 0)
        engine_.run_streaming(steps_per_run, false, false, nullptr);
      else
        engine_.run_step(0, false, false);
      cycles_ = static_cast<std::uint64_t>(
          (sc_core::sc_time_stamp() - start) / engine_.clock.period() + 0.5);
    }
  }
  hw::structural::ComputeEngine& engine_;
  sc_core::sc_event go_;
  std::uint64_t cycles_ = 0;
};

struct Bench {
  std::unique_ptr<hw::Datapath> datapath;
  std::unique_ptr<hw::structural::ComputeEngine> engine;
  std::unique_ptr<StepDriver> driver;
  const char* label = "";
};

// The default scenario's tables as the driver would write them, in `order`.
std::unique_ptr<hw::Datapath> loaded(const Scenario& scenario, const ElementTable& table,
                                     const std::vector<std::uint32_t>& order,
                                     const hw::AcceleratorConfig& config) {
  using namespace device;
  const std::size_t n = scenario.object.node_count();
  std::vector<std::uint8_t> elements, materials, points, state, damper, external, probes;
  const MotionState initial = StepRules(scenario).initial_state();
  for (std::uint32_t k : order) {
    const ElementRecord& e = table.elements[k];
    encode(ElementTableRecord{e.start, e.end, e.material, e.natural_length}, 8, elements);
    put_real(damper, initial.damper_length[k], 8);
  }
  for (const MaterialParams& m : table.materials)
    encode(MaterialTableRecord{m.k1, m.c1, m.c2, m.inv_c1_plus_c2}, 8, materials);
  for (std::size_t i = 0; i < n; ++i) {
    PointTableRecord p;
    p.mass_kg = scenario.object.mass_kg[i];
    StateRecord s;
    for (int c = 0; c < 3; ++c) {
      p.x0[c] = s.x[c] = initial.x[i][c];
      s.v[c] = initial.v[i][c];
      put_real(external, 0.0, 8);
    }
    encode(p, 8, points);
    encode(s, 8, state);
  }
  std::unique_ptr<hw::Datapath> d = hw::make_datapath(config);
  d->load_points(points, n);
  d->load_elements(elements, order.size());
  d->load_materials(materials, table.materials.size());
  d->load_state(state);
  d->load_damper(damper);
  d->load_external(external);
  d->load_probe_list(probes, 0);
  const double direction[3] = {0, 0, -1};
  d->set_constants(scenario.time.dt_s, 1e-9, direction);
  return d;
}

// The engines are elaborated before the first simulation starts (SystemC elaborates once).
Bench& bench(int which) {
  // Never destroyed: a verilated circuit must not outlive Verilator's static context.
  static Bench* const benches = new Bench[8];
  static bool built = false;
  if (!built) {
    built = true;
    const nlohmann::json doc = load_scenario_document(
        std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json", {});
    const Scenario scenario = read_scenario(ConfigObject(doc, ""));
    const ElementTable table = make_element_table(scenario.object);
    const std::size_t points = scenario.object.node_count();
    hw::AcceleratorConfig config;
    config.model = hw::TimingModel::structural;
    const std::vector<std::uint32_t> colored =
        colored_element_order(table.elements, points,
                              {config.element_units, config.initiation_interval,
                               config.adder_latency_cycles, config.banks});
    std::vector<std::uint32_t> input(table.elements.size());
    for (std::size_t k = 0; k < input.size(); ++k)
      input[k] = static_cast<std::uint32_t>(k);
    struct Variant {
      const char* label;
      hw::HazardControl control;
      bool colored;
      std::uint32_t fifo;
      std::size_t steps_per_run;
      hw::ElementCircuit circuit = hw::ElementCircuit::model;
      bool fixed = false;
    } variants[8] = {
        {"scoreboard, colored order", hw::HazardControl::scoreboard, true, 0, 0},
        {"elastic, colored order", hw::HazardControl::elastic, true, 0, 0},
        {"scoreboard, input order", hw::HazardControl::scoreboard, false, 0, 0},
        {"elastic, input order", hw::HazardControl::elastic, false, 0, 0},
        {"elastic, colored order, one-entry FIFOs", hw::HazardControl::elastic, true, 1, 0},
        {"scoreboard, colored order, streaming RUN of 50", hw::HazardControl::scoreboard, true, 0,
         50},
        {"fixed point, scoreboard, colored order, C++ element circuit",
         hw::HazardControl::scoreboard, true, 0, 0, hw::ElementCircuit::model, true},
        {"fixed point, scoreboard, colored order, verilated element circuit",
         hw::HazardControl::scoreboard, true, 0, 0, hw::ElementCircuit::verilated, true},
    };
    hw::verilated::install();
    for (int v = 0; v < 8; ++v) {
      if (variants[v].circuit == hw::ElementCircuit::verilated && !hw::verilated::available())
        continue;
      hw::AcceleratorConfig c = config;
      if (variants[v].fixed) {
        // The configuration the verilated circuit was built for, so both run at its D.
        c = hw::verilated::built_configuration();
        c.element_circuit = variants[v].circuit;
      }
      c.hazard_control = variants[v].control;
      c.result_fifo_depth = variants[v].fifo;
      if (variants[v].steps_per_run > 0) c.overlap = hw::Overlap::streaming;
      const std::vector<std::uint32_t>& order = variants[v].colored ? colored : input;
      Bench& b = benches[v];
      b.label = variants[v].label;
      b.datapath = loaded(scenario, table, order, c);
      const std::string name = "engine_" + std::to_string(v);
      b.engine = std::make_unique<hw::structural::ComputeEngine>(name.c_str(), c);
      hw::structural::ElementEnds ends;
      for (std::uint32_t k : order)
        ends.emplace_back(table.elements[k].start, table.elements[k].end);
      b.engine->load(b.datapath->circuits(), std::move(ends), points);
      b.driver = std::make_unique<StepDriver>(("driver_" + std::to_string(v)).c_str(), *b.engine);
      b.driver->steps_per_run = variants[v].steps_per_run;
    }
  }
  return benches[which];
}

void BM_StructuralStep(benchmark::State& state) {
  Bench& b = bench(static_cast<int>(state.range(0)));
  if (!b.engine) {
    state.SkipWithError("rheosim was built without Verilator");
    return;
  }
  std::uint64_t cycles = 0, step_cycles = 0;
  for (auto _ : state) {
    step_cycles = b.driver->step();
    cycles += step_cycles;
  }
  // Per wall second: the goal is about the simulation as a user waits for it.
  state.counters["cycles_per_s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
  state.counters["cycles_per_iteration"] = static_cast<double>(step_cycles);
  state.SetLabel(b.label);
}
BENCHMARK(BM_StructuralStep)->DenseRange(0, 7)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  bench(0);  // elaborate before anything simulates
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
