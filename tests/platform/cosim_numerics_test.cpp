// The accelerator's numbers against the golden model, through the real `rheosim run`.

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "sw/golden/element_table.hpp"
#include "sw/golden/force_pass.hpp"
#include "sw/golden/step_rules.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "tests/platform/cosim_scenarios.hpp"
#include "tests/support/rheosim_cli.hpp"

namespace rheosim::testing {
namespace {

struct Combo {
  const char* name;
  std::vector<std::string> sets;
  const char* integrator;
};

const Combo kGoldenOrderCombos[] = {
    {"hw_banked_input",
     {"partition=hw-integrate", "accelerator.fabric=banked", "accelerator.order=input"},
     "semi-implicit-euler"},
    {"hw_spatial_chain",
     {"partition=hw-integrate", "accelerator.fabric=spatial", "accelerator.adder_tree=chain",
      "accelerator.order=input"},
     "semi-implicit-euler"},
    {"sw_banked_input",
     {"partition=sw-integrate", "accelerator.fabric=banked", "accelerator.order=input"},
     "semi-implicit-euler"},
    {"sw_spatial_chain",
     {"partition=sw-integrate", "accelerator.fabric=spatial", "accelerator.adder_tree=chain",
      "accelerator.order=input"},
     "semi-implicit-euler"},
    {"sw_banked_input_rk4",
     {"partition=sw-integrate", "accelerator.fabric=banked", "accelerator.order=input"},
     "rk4"},
};

class BitExact : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(BitExact, AcceleratorEqualsGoldenModelBitForBit) {
  const auto [seed, which] = GetParam();
  const Combo& combo = kGoldenOrderCombos[which];
  nlohmann::json doc = random_lattice(seed);
  doc["time"]["integrator"] = combo.integrator;
  std::vector<std::string> sets = combo.sets;
  sets.push_back("check.every_steps=1");
  const CliRun cosim = run_rheosim("run", doc, "cosim", sets);
  ASSERT_EQ(cosim.exit_code, 0) << cosim.output;
  const auto& n = cosim.report["numerics"];
  EXPECT_EQ(n["checks"], 1500) << "every step compared";
  EXPECT_TRUE(n["bit_exact"].get<bool>()) << n.dump(2);
  EXPECT_TRUE(n["expect_bit_exact"].get<bool>()) << "the report knows the order is the golden one";
  // Independently of the checker: the final state files are identical, byte for byte.
  const CliRun golden = run_rheosim("golden", doc, "golden");
  ASSERT_EQ(golden.exit_code, 0) << golden.output;
  EXPECT_EQ(read_text(cosim.out_dir + "/nodes_final.csv"),
            read_text(golden.out_dir + "/nodes_final.csv"));
  EXPECT_EQ(read_text(cosim.out_dir + "/elements_final.csv"),
            read_text(golden.out_dir + "/elements_final.csv"));
  // The host's probe readings are the golden model's: here every haptic tick (1 ms) and every
  // load switch fall on the golden model's probe rows.
  EXPECT_EQ(read_text(cosim.out_dir + "/probe.csv"), read_text(golden.out_dir + "/probe.csv"));
}

INSTANTIATE_TEST_SUITE_P(SeedsPartitionsFabrics, BitExact,
                         ::testing::Combine(::testing::Values(1, 2, 3), ::testing::Range(0, 5)),
                         [](const auto& p) {
                           return std::string(kGoldenOrderCombos[std::get<1>(p.param)].name) +
                                  "_seed" + std::to_string(std::get<0>(p.param));
                         });

// One VTK frame as `rheosim run` writes it: its time, and the state read from the device.
struct Frame {
  double t_s = 0.0;
  std::vector<Vec3> x, v;
  std::vector<double> damper_length;
};

// Reads `count` values after the line that starts with `header` (strtod reads back the
// shortest round-trip text exactly).
std::vector<double> values_after(const std::string& text, const std::string& header,
                                 std::size_t count) {
  std::vector<double> values;
  std::size_t at = text.find("\n" + header);
  if (at == std::string::npos) return values;
  at = text.find('\n', at + 1);
  if (header.rfind("SCALARS", 0) == 0) at = text.find('\n', at + 1);  // LOOKUP_TABLE default
  const char* p = text.c_str() + at + 1;
  for (std::size_t j = 0; j < count; ++j) {
    char* end = nullptr;
    values.push_back(std::strtod(p, &end));
    if (end == p) break;
    p = end;
  }
  return values;
}

Frame read_frame(const std::string& file, std::size_t points, std::size_t elements) {
  const std::string text = read_text(file);
  Frame f;
  const std::string stamp = "rheosim t = ";
  const std::size_t t_at = text.find(stamp);
  if (t_at != std::string::npos) f.t_s = std::strtod(text.c_str() + t_at + stamp.size(), nullptr);
  const std::vector<double> x = values_after(text, "POINTS", 3 * points);
  const std::vector<double> v = values_after(text, "VECTORS velocity", 3 * points);
  f.damper_length = values_after(text, "SCALARS damper_length", elements);
  for (std::size_t i = 0; 3 * i + 2 < x.size() && 3 * i + 2 < v.size(); ++i) {
    f.x.emplace_back(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    f.v.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  }
  return f;
}

std::string text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
std::string text(const Vec3& p) {
  return "(" + text(p.x()) + ", " + text(p.y()) + ", " + text(p.z()) + ")";
}

// The first entry whose bits differ, or "".
template <class T>
std::string first_difference(const std::vector<T>& device, const std::vector<T>& golden,
                             const char* what) {
  if (device.size() != golden.size())
    return std::string(what) + ": " + std::to_string(device.size()) + " values, " +
           std::to_string(golden.size()) + " expected";
  for (std::size_t j = 0; j < device.size(); ++j)
    if (std::memcmp(&device[j], &golden[j], sizeof(T)) != 0)
      return std::string(what) + " " + std::to_string(j) + ": device " + text(device[j]) +
             ", serial " + text(golden[j]);
  return "";
}

// The lock-step comparison against the independent serial definition: the golden model and
// the float64 datapath both compute with the force engine, so a fault in it (a point's terms
// summed in another order, say) would leave them equal. Here the golden side is the golden
// model's step rules with the serial force pass (accumulate_internal_forces: +0, then each
// element's term in table order), stepped in the test; the accelerator's side is the state
// it held after every step, read from the VTK frames the run writes from the device. Every
// step's positions, velocities and damper lengths must have the serial model's bits: through
// the side force's switch at 5 ms and the indenter's moving path.
TEST(SerialGolden, EveryStepOfTheAcceleratorHasTheSerialDefinitionsBits) {
  nlohmann::json doc = random_lattice(7, 5, 4, 4, 0.008);
  doc["output"]["frames_every_steps"] = 1;
  doc["output"]["frame_format"] = "legacy";
  const CliRun cosim = run_rheosim("run", doc, "serial", kGoldenOrderCombos[0].sets);
  ASSERT_EQ(cosim.exit_code, 0) << cosim.output;
  EXPECT_TRUE(cosim.report["numerics"]["expect_bit_exact"].get<bool>());

  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  const ElementTable table = make_element_table(scenario.object);
  const std::size_t points = scenario.object.node_count(), elements = table.size();
  const std::int64_t steps = scenario.time.steps();
  ASSERT_EQ(steps, 400);
  StepRules rules(scenario);
  MotionState state = rules.initial_state();
  Rates rates;
  for (std::int64_t n = 0; n <= steps; ++n) {
    SCOPED_TRACE("after step " + std::to_string(n));
    std::string number = std::to_string(n);
    number.insert(0, 6 - number.size(), '0');  // frame numbers are zero-padded to 6 digits
    const Frame f =
        read_frame(cosim.out_dir + "/frames/frame_" + number + ".vtk", points, elements);
    ASSERT_EQ(f.t_s, scenario.time.time_of_step(n));
    ASSERT_EQ(first_difference(f.x, state.x, "position of point"), "");
    ASSERT_EQ(first_difference(f.v, state.v, "velocity of point"), "");
    ASSERT_EQ(first_difference(f.damper_length, state.damper_length, "damper length of element"),
              "");
    if (n == steps) break;
    rules.begin_step(n);
    accumulate_internal_forces(table, state.x, state.v, state.damper_length, rates.force,
                               rates.damper_rate);
    rules.semi_implicit_euler(state, rates, n);
  }
}

// Other summation orders round differently. Per step, a point's force of d terms summed in
// another order differs by at most (d - 1) u sum|terms| (u = 2^-53; d <= 18 here, and
// sum|terms| is at most a few times the largest force), which is below 1e-14 of the largest
// force; the observed relative force error must stay below 1e-12 with room for cancellation.
// Those force errors enter the velocities as dt dF / m each step and, in a damped lattice,
// grow at most linearly in velocity and quadratically in position over N steps:
// dx <= N^2 dt^2 dF / m = 1500^2 (2e-5)^2 (1e-14 x 2 N) / 1e-3 kg ~ 2e-14 m. We allow 1e-12 m.
constexpr double kReorderedForceTolerance = 1e-12;
constexpr double kReorderedPositionTolerance_m = 1e-12;

TEST(OtherOrders, ColoredScheduleStaysWithinRoundOff) {
  for (const char* partition : {"hw-integrate", "sw-integrate"}) {
    const CliRun r =
        run_rheosim("run", random_lattice(4), std::string("colored_") + partition,
                    {"accelerator.order=colored", std::string("partition=") + partition});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto& n = r.report["numerics"];
    EXPECT_EQ(n["checks"], 1500);
    EXPECT_LE(n["max_rel_force_error"].get<double>(), kReorderedForceTolerance) << partition;
    EXPECT_LE(n["max_abs_position_error_m"].get<double>(), kReorderedPositionTolerance_m)
        << partition;
  }
}

TEST(OtherOrders, BalancedAdderTreesStayWithinRoundOff) {
  const CliRun r = run_rheosim("run", random_lattice(5), "balanced",
                               {"accelerator.fabric=spatial", "accelerator.adder_tree=balanced"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& n = r.report["numerics"];
  EXPECT_FALSE(n["bit_exact"].get<bool>()) << "pairwise sums differ from sequential ones somewhere";
  EXPECT_FALSE(n["expect_bit_exact"].get<bool>());
  EXPECT_LE(n["max_rel_force_error"].get<double>(), kReorderedForceTolerance);
  EXPECT_LE(n["max_abs_position_error_m"].get<double>(), kReorderedPositionTolerance_m);
}

TEST(OtherOrders, SinglePrecisionIsMeasuredNotHidden) {
  // float32 has u = 2^-24 = 6e-8. Positions of about 0.04 m round by about 2.4e-9 m each
  // step; over 1500 steps such errors add up like a random walk to ~1e-7 m. We allow 1e-6 m,
  // and a relative force error below 1e-3 (u amplified by the cancellation in a - L/l).
  const CliRun r =
      run_rheosim("run", random_lattice(6), "float32", {"accelerator.number_format=float32"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& n = r.report["numerics"];
  EXPECT_FALSE(n["bit_exact"].get<bool>());
  EXPECT_GT(n["max_abs_position_error_m"].get<double>(), 0.0)
      << "the check must see float32 rounding";
  EXPECT_LE(n["max_abs_position_error_m"].get<double>(), 1e-6);
  EXPECT_LE(n["max_rel_force_error"].get<double>(), 1e-3);
}

}  // namespace
}  // namespace rheosim::testing
