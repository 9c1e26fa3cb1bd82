// Figures of the performance model that follow from first principles: bytes that must cross
// the bus, what doubling the bus width or the element units buys, and the utilisation that a
// good schedule keeps.

#include <gtest/gtest.h>

#include "sw/device/device_abi.hpp"
#include "tests/platform/cosim_scenarios.hpp"
#include "tests/support/rheosim_cli.hpp"

namespace rheosim::testing {
namespace {

nlohmann::json cube(int n, double duration_s) {
  return {{"object",
           {{"lattice",
             {{"nx", n},
              {"ny", n},
              {"nz", n},
              {"spacing_m", 0.011},
              {"point_mass_kg", 1e-3},
              {"material", {{"k1", 200.0}, {"c1", 2.0}, {"c2", 60.0}}}}}}},
          {"fixed_nodes", {{"face", "z-"}}},
          {"loads", {{{"type", "gravity"}}}},
          {"time", {{"dt_s", 2e-5}, {"duration_s", duration_s}}},
          {"check", {{"every_steps", 0}}}};
}

double total_bus_bytes(const nlohmann::json& report) {
  return report["bus"]["bytes_per_step"].get<double>() * report["steps_done"].get<double>();
}

TEST(CosimPerformance, SwIntegrateMovesExactlyTheStateAndTheRates) {
  // Per step the host writes positions, velocities and Voigt fractions to DRAM and the DMA
  // reads them; the DMA writes forces and adot and the host reads them; the host starts the
  // command and acknowledges the interrupt with four 32-bit register accesses (CONTROL write,
  // IRQ_STATUS read and write, STATUS read). Setup costs the same in both runs below.
  const int n = 4;
  const double points = n * n * n, elements = 3 * 3 * 16 + 6 * 9 * 4;  // edges + face diagonals
  const unsigned real = 8;
  const double per_step = 2 * (points * device::state_record_bytes(real) + elements * real) +
                          2 * (points * 3 * real + elements * real) + 4 * 4;
  const CliRun a = run_rheosim("run", cube(n, 0.002), "short", {"partition=sw-integrate"});
  const CliRun b = run_rheosim("run", cube(n, 0.004), "long", {"partition=sw-integrate"});
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  ASSERT_EQ(a.report["lattice"]["elements"], elements);
  const double steps = b.report["steps_done"].get<double>() - a.report["steps_done"].get<double>();
  EXPECT_DOUBLE_EQ((total_bus_bytes(b.report) - total_bus_bytes(a.report)) / steps, per_step);
  // The report's own figure covers the stepping alone (set-up and read-back apart).
  EXPECT_DOUBLE_EQ(a.report["bus"]["bytes_per_step"].get<double>(), per_step);
  EXPECT_GT(a.report["bus"]["setup_bytes"].get<double>(), per_step);
  // In float32 the same tables are half as large.
  const CliRun f = run_rheosim("run", cube(n, 0.002), "short32",
                               {"partition=sw-integrate", "accelerator.number_format=float32"});
  const CliRun g = run_rheosim("run", cube(n, 0.004), "long32",
                               {"partition=sw-integrate", "accelerator.number_format=float32"});
  const double per_step_32 = 2 * (points * device::state_record_bytes(4) + elements * 4) +
                             2 * (points * 3 * 4 + elements * 4) + 4 * 4;
  EXPECT_DOUBLE_EQ((total_bus_bytes(g.report) - total_bus_bytes(f.report)) / steps, per_step_32);
}

TEST(CosimPerformance, DoublingBusWidthHalvesBusBoundTime) {
  // A transfer costs latency + ceil(bytes / width) beats; with no fixed latency anywhere, the
  // DMA phases of sw-integrate are pure beats and halve when the width doubles.
  const std::vector<std::string> common = {"partition=sw-integrate", "bus.latency_cycles=0",
                                           "dram.read_latency_ns=0", "dram.write_latency_ns=0"};
  auto with = [&](const char* width) {
    std::vector<std::string> sets = common;
    sets.push_back(std::string("bus.width_bytes=") + width);
    return run_rheosim("run", cube(8, 0.001), std::string("width") + width, sets);
  };
  const CliRun narrow = with("8"), wide = with("16");
  ASSERT_EQ(narrow.exit_code, 0) << narrow.output;
  ASSERT_EQ(wide.exit_code, 0) << wide.output;
  auto dma = [](const CliRun& r) {
    const auto& p = r.report["hw"]["cycles_by_phase"];
    return p["dma_in"].get<double>() + p["dma_out"].get<double>();
  };
  EXPECT_NEAR(dma(narrow) / dma(wide), 2.0, 0.02);
  // And the run is bus-bound: data movement outweighs the force pass.
  EXPECT_GT(dma(narrow), wide.report["hw"]["cycles_by_phase"]["elements"].get<double>());
}

TEST(CosimPerformance, DoublingElementUnitsHalvesComputeBoundElementTime) {
  // With a colored schedule and hazards that fit its slack, the element phase is
  // (ceil(K / P) - 1) II + D: doubling P halves everything but the pipeline depth.
  auto with = [&](const char* units) {
    return run_rheosim(
        "run", cube(12, 0.0004), std::string("units") + units,
        {std::string("accelerator.element_units=") + units, "accelerator.adder_latency_cycles=4",
         "accelerator.banks=256", "accelerator.pipeline_depth_cycles=50"});
  };
  const CliRun p8 = with("8"), p16 = with("16");
  ASSERT_EQ(p8.exit_code, 0) << p8.output;
  ASSERT_EQ(p16.exit_code, 0) << p16.output;
  auto issue = [](const CliRun& r) {
    return r.report["hw"]["cycles_by_phase"]["elements"].get<double>() - 50.0;
  };
  EXPECT_NEAR(issue(p8) / issue(p16), 2.0, 0.05);
}

TEST(CosimPerformance, ColoredOrderKeepsUnitsBusyOnTheLargeLattice) {
  // The issue's case: 20x20x20 with face diagonals and A = 14.
  auto with = [&](const char* order) {
    return run_rheosim(
        "run", cube(20, 0.0001), order,
        {std::string("accelerator.order=") + order, "accelerator.adder_latency_cycles=14"});
  };
  const CliRun colored = with("colored"), input = with("input");
  ASSERT_EQ(colored.exit_code, 0) << colored.output;
  ASSERT_EQ(input.exit_code, 0) << input.output;
  ASSERT_EQ(colored.report["lattice"]["elements"], 66120);
  EXPECT_GE(colored.report["hw"]["element_unit_utilization"].get<double>(), 0.95);
  EXPECT_LT(input.report["hw"]["element_unit_utilization"].get<double>(), 0.2);
  EXPECT_GT(input.report["hw"]["stall_cycles"]["raw_hazard"].get<double>(),
            10 * colored.report["hw"]["stall_cycles"]["raw_hazard"].get<double>());
}

}  // namespace
}  // namespace rheosim::testing
