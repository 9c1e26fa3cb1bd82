// Regression suites: tolerances that fail a run, baselines of the timing figures, JUnit XML,
// resumption; through the real `rheosim run` and `rheosim regress`.

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <thread>

#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hw/datapath/datapath.hpp"
#include "platform/explore/plots.hpp"
#include "platform/explore/regression_suite.hpp"
#include "platform/lockstep_checker.hpp"
#include "sw/golden/golden_model.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = RHEOSIM_EXE;

// A 4x4x4 cube on a fixed base, pressed at the top: 200 steps, a fraction of a second.
nlohmann::json small_scenario(double duration_s = 0.004) {
  nlohmann::json doc = small_pressed_cube(0.004, duration_s);
  doc["name"] = "small_cube";
  return doc;
}

struct Case {
  std::string name;
  nlohmann::json set = nlohmann::json::object();
  std::string command = "run";
};

// Writes the scenario and a suite naming it by a relative path, in a folder of their own.
std::string write_suite(const std::string& folder, const std::vector<Case>& cases,
                        const nlohmann::json& extra = nlohmann::json::object(),
                        const std::string& suite_name = "small",
                        const nlohmann::json& scenario = small_scenario()) {
  const std::string dir = test_temp_dir() + "/" + folder;
  fs::create_directories(dir);
  std::ofstream(dir + "/scenario.json") << scenario.dump(2);
  nlohmann::json suite = extra;
  suite["name"] = suite_name;
  for (const Case& c : cases)
    suite["cases"].push_back(
        {{"name", c.name}, {"scenario", "scenario.json"}, {"set", c.set}, {"command", c.command}});
  std::ofstream(dir + "/suite.json") << suite.dump(2);
  return dir + "/suite.json";
}

CommandResult regress(const std::string& suite, const std::string& out,
                      const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {kExe, "regress", suite, "--out", out};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return run_program(argv);
}

nlohmann::json read_json(const std::string& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in, nullptr, false);
}

// summary.csv as rows keyed by case name.
std::map<std::string, std::map<std::string, std::string>> summary_rows(const std::string& out) {
  const auto rows = explore::read_csv_file(out + "/summary.csv");
  std::map<std::string, std::map<std::string, std::string>> by_case;
  for (std::size_t i = 1; i < rows.size(); ++i)
    for (std::size_t c = 0; c < rows[0].size() && c < rows[i].size(); ++c)
      by_case[rows[i][0]][rows[0][c]] = rows[i][c];
  return by_case;
}

const std::vector<Case> kConfigurations = {
    {"banked_colored"},
    {"banked_input", {{"accelerator.order", "input"}}},
    {"spatial_balanced", {{"accelerator.fabric", "spatial"}}},
    {"sw_integrate", {{"partition", "sw-integrate"}}},
    {"float32", {{"accelerator.number_format", "float32"}}},
    {"golden", nlohmann::json::object(), "golden"},
};

TEST(Regress, SuitePassesAgainstItsFreshBaseline) {
  const std::string suite = write_suite("fresh", kConfigurations);
  const std::string base = test_temp_dir() + "/fresh_baseline";
  const std::string first = test_temp_dir() + "/fresh_first";
  const CommandResult update =
      regress(suite, first, {"--baseline", base, "--update-baseline", "-j", "2"});
  ASSERT_EQ(update.exit_code, 0) << update.output;
  // One baseline per case, holding the case's report figures exactly.
  for (const Case& c : kConfigurations) {
    const nlohmann::json baseline = read_json(base + "/" + c.name + ".json");
    ASSERT_TRUE(baseline.is_object()) << c.name;
    EXPECT_EQ(baseline["case"], c.name);
    const nlohmann::json& figures = baseline["figures"];
    if (c.command == "golden") {
      EXPECT_TRUE(figures.empty()) << "the golden model has no modelled timing";
      continue;
    }
    const nlohmann::json report = read_json(first + "/cases/" + c.name + "/report.json");
    ASSERT_TRUE(report.is_object()) << c.name;
    for (const std::string& key : explore::baseline_figure_keys()) {
      std::string pointer = "/" + key;
      std::replace(pointer.begin(), pointer.end(), '.', '/');
      ASSERT_TRUE(figures.contains(key)) << c.name << " " << key;
      EXPECT_EQ(figures[key], report.at(nlohmann::json::json_pointer(pointer))) << key;
    }
    EXPECT_GT(figures["hw.cycles_per_step"].get<double>(), 0.0);
  }
  // Against that baseline, in a fresh directory, every case passes.
  const std::string second = test_temp_dir() + "/fresh_second";
  const CommandResult check = regress(suite, second, {"--baseline", base, "-j", "2"});
  ASSERT_EQ(check.exit_code, 0) << check.output;
  const auto rows = summary_rows(second);
  ASSERT_EQ(rows.size(), kConfigurations.size());
  for (const auto& [name, row] : rows) {
    EXPECT_EQ(row.at("result"), "passed") << name << ": " << row.at("message");
    EXPECT_EQ(row.at("reused"), "no") << "a fresh directory runs every case";
  }
}

TEST(Regress, ChangingElementUnitsFailsExactlyThatCaseNamingTheFigure) {
  const std::vector<Case> cases = {{"colored"},
                                   {"input", {{"accelerator.order", "input"}}},
                                   {"spatial", {{"accelerator.fabric", "spatial"}}}};
  const std::string suite = write_suite("units", cases);
  const std::string base = test_temp_dir() + "/units_baseline";
  const CommandResult update = regress(suite, test_temp_dir() + "/units_first",
                                       {"--baseline", base, "--update-baseline", "-j", "2"});
  ASSERT_EQ(update.exit_code, 0) << update.output;

  std::vector<Case> changed = cases;
  changed[0].set["accelerator.element_units"] = 4;  // the default is 16
  const std::string changed_suite = write_suite("units_changed", changed);
  const std::string out = test_temp_dir() + "/units_second";
  const CommandResult r = regress(changed_suite, out, {"--baseline", base, "-j", "2"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto rows = summary_rows(out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows.at("input").at("result"), "passed");
  EXPECT_EQ(rows.at("spatial").at("result"), "passed");
  const auto& failed = rows.at("colored");
  EXPECT_EQ(failed.at("result"), "failed");
  EXPECT_EQ(failed.at("failure_type"), "timing");
  EXPECT_EQ(failed.at("exit_code"), "0") << "the numerics are still within tolerance";
  // The figure, the baseline's value and the new one, as the two files hold them.
  const double before =
      read_json(base + "/colored.json")["figures"]["hw.cycles_per_step"].get<double>();
  const double after =
      read_json(out + "/cases/colored/report.json")["hw"]["cycles_per_step"].get<double>();
  EXPECT_GT(after, before) << "a quarter of the element units takes longer per step";
  const std::string expected =
      "hw.cycles_per_step: baseline " + format_double(before) + ", now " + format_double(after);
  EXPECT_NE(failed.at("message").find(expected), std::string::npos) << failed.at("message");
  EXPECT_NE(r.output.find(expected), std::string::npos) << "printed too: " << r.output;
}

// A case whose baseline is not the program's output: K = 40 elements joining disjoint pairs
// of points (2i, 2i + 1), in table order, on a banked fabric of P = 16 units, D = 64, II = 1,
// A = 14, 64 banks, Q = 4 node-update lanes of latency 40 (step_timing_test.cpp's closed
// form). No two elements share a point and the 32 points of a cycle's 16 elements lie in 32
// banks, with 32 read ports: nothing stalls. Groups of P issue each cycle, the last leaves
// its pipeline D cycles after it issued and its updates take A more, and the N = 80 points
// enter the node update Q a cycle: elements (ceil(K/P) - 1) II + D = 66, accumulate A = 14,
// node update ceil(N/Q) - 1 + 40 = 59. Nothing moves by DMA while stepping (no loads change,
// no indenter), and each RUN of a haptic period (10 steps of 1e-4 s at 1 kHz) costs five
// 32-bit register accesses (STEPS, CONTROL, IRQ_STATUS read and write, STATUS): 20 bytes per
// 10 steps. Only the host's share, the bus protocol's time, is taken from a run; the step's
// total and latency follow from the phases (within their sum's rounding).
TEST(Regress, ACaseWithAClosedFormBaselinePassesAndAChangedOneFails) {
  nlohmann::json nodes = nlohmann::json::array(), elements = nlohmann::json::array();
  for (int i = 0; i < 40; ++i) {
    nodes.push_back({{"x", {0.02 * i, 0.0, 0.0}}, {"mass", 1e-3}});
    nodes.push_back({{"x", {0.02 * i, 0.01, 0.0}}, {"mass", 1e-3}});
    elements.push_back({{"nodes", {2 * i, 2 * i + 1}},
                        {"k1", 100.0},
                        {"c1", 1.0},
                        {"c2", 10.0},
                        {"damper_share", 0.5}});
  }
  const nlohmann::json scenario = {{"name", "pairs"},
                                   {"object", {{"nodes", nodes}, {"elements", elements}}},
                                   {"time", {{"dt_s", 1e-4}, {"duration_s", 0.002}}}};
  const nlohmann::json set = {{"partition", "hw-integrate"},
                              {"accelerator.fabric", "banked"},
                              {"accelerator.order", "input"},
                              {"accelerator.element_units", 16},
                              {"accelerator.pipeline_depth_cycles", 64},
                              {"accelerator.initiation_interval", 1},
                              {"accelerator.adder_latency_cycles", 14},
                              {"accelerator.banks", 64},
                              {"accelerator.node_update_lanes", 4},
                              {"accelerator.node_update_latency_cycles", 40},
                              {"accelerator.clock_hz", 2e8},
                              {"host.haptic_rate_hz", 1000}};
  // The sum and the latency's division round; nothing else may move at all.
  const nlohmann::json rounding = {
      {"timing_tolerance", {{"hw.cycles_per_step", 1e-12}, {"timing.step_latency_s", 1e-12}}}};
  const std::string suite =
      write_suite("closed_form", {{"pairs", set}}, rounding, "closed_form", scenario);

  // The host's share, from a run of the case.
  const std::string scratch = test_temp_dir() + "/closed_form_scratch";
  const CommandResult first = regress(suite, test_temp_dir() + "/closed_form_first",
                                      {"--baseline", scratch, "--update-baseline"});
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const double host = read_json(scratch + "/pairs.json")["figures"]["hw.cycles_by_phase.host"];
  ASSERT_GT(host, 0.0);

  const double elements_cycles = (std::ceil(40.0 / 16.0) - 1) * 1 + 64;        // 66
  const double accumulate = 14, node_update = std::ceil(80.0 / 4.0) - 1 + 40;  // 59
  const double cycles = elements_cycles + accumulate + node_update + host;
  const std::map<std::string, double> closed_form = {
      {"hw.cycles_per_step", cycles},
      {"hw.cycles_by_phase.dma_in", 0.0},
      {"hw.cycles_by_phase.elements", elements_cycles},
      {"hw.cycles_by_phase.accumulate", accumulate},
      {"hw.cycles_by_phase.node_update", node_update},
      {"hw.cycles_by_phase.dma_out", 0.0},
      {"hw.cycles_by_phase.host", host},
      {"hw.stall_cycles.raw_hazard", 0.0},
      {"hw.stall_cycles.bank_conflict", 0.0},
      {"hw.stall_cycles.memory_port", 0.0},
      {"hw.stall_cycles.bus", 0.0},
      {"bus.bytes_per_step", 20.0 * 2 / 20},  // two RUNs in 20 steps
      {"timing.step_latency_s", cycles / 2e8},
  };
  nlohmann::json figures = nlohmann::json::object();
  for (const std::string& key : explore::baseline_figure_keys()) {
    const auto it = closed_form.find(key);
    if (it == closed_form.end())
      ADD_FAILURE() << key << ": a baseline figure this case has no independent value for";
    else
      figures[key] = it->second;
  }
  const std::string mine = test_temp_dir() + "/closed_form_baseline";
  fs::create_directories(mine);
  std::ofstream(mine + "/pairs.json")
      << nlohmann::json{{"case", "pairs"}, {"figures", figures}}.dump(2);

  const std::string out = test_temp_dir() + "/closed_form_check";
  const CommandResult check = regress(suite, out, {"--baseline", mine});
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_EQ(summary_rows(out).at("pairs").at("result"), "passed")
      << summary_rows(out).at("pairs").at("message");

  // Half the units: ceil(40 / 8) = 5 groups, elements 4 + 64 = 68 cycles, named as such.
  nlohmann::json fewer = set;
  fewer["accelerator.element_units"] = 8;
  const std::string changed =
      write_suite("closed_form_changed", {{"pairs", fewer}}, rounding, "closed_form", scenario);
  const std::string changed_out = test_temp_dir() + "/closed_form_changed_out";
  const CommandResult r = regress(changed, changed_out, {"--baseline", mine});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(summary_rows(changed_out)
                .at("pairs")
                .at("message")
                .find("hw.cycles_by_phase.elements: baseline 66, now 68"),
            std::string::npos)
      << summary_rows(changed_out).at("pairs").at("message");
}

TEST(Regress, StatedTimingToleranceLetsASmallChangePass) {
  const std::vector<Case> cases = {{"colored"}};
  const std::string base = test_temp_dir() + "/tol_baseline";
  ASSERT_EQ(regress(write_suite("tol", cases), test_temp_dir() + "/tol_first",
                    {"--baseline", base, "--update-baseline"})
                .exit_code,
            0);
  // 18 units instead of 16: about 11 % fewer element cycles.
  std::vector<Case> changed = cases;
  changed[0].set["accelerator.element_units"] = 18;
  nlohmann::json loose = {{"timing_tolerance", nlohmann::json::object()}};
  for (const std::string& key : explore::baseline_figure_keys())
    loose["timing_tolerance"][key] = 0.5;
  const CommandResult tolerated = regress(write_suite("tol_loose", changed, loose),
                                          test_temp_dir() + "/tol_loose_out", {"--baseline", base});
  EXPECT_EQ(tolerated.exit_code, 0) << tolerated.output;
  const CommandResult exact = regress(write_suite("tol_exact", changed),
                                      test_temp_dir() + "/tol_exact_out", {"--baseline", base});
  EXPECT_EQ(exact.exit_code, 1) << exact.output;
}

TEST(CompareFigures, EqualUnlessATolerancePermits) {
  const nlohmann::json base = {{"hw.cycles_per_step", 1000.0}, {"timing.step_latency_s", 5e-6}};
  EXPECT_TRUE(explore::compare_figures(base, base, {}).empty());
  // Floating-point noise, up to 1e-12 of the baseline, is no difference unless a tolerance
  // of 0 asks for the same bits; just beyond it is one.
  nlohmann::json one_ulp = base;
  one_ulp["timing.step_latency_s"] = std::nextafter(5e-6, 1.0);
  EXPECT_TRUE(explore::compare_figures(one_ulp, base, {}).empty());
  nlohmann::json noise = base;
  noise["hw.cycles_per_step"] = 1000.0 * (1 + 0.99e-12);
  noise["timing.step_latency_s"] = 5e-6 * (1 - 0.99e-12);
  EXPECT_TRUE(explore::compare_figures(noise, base, {}).empty());
  nlohmann::json beyond_noise = base;
  beyond_noise["timing.step_latency_s"] = 5e-6 * (1 + 1.01e-12);
  EXPECT_EQ(explore::compare_figures(beyond_noise, base, {}).size(), 1u);
  const auto exact = explore::compare_figures(one_ulp, base, {{"timing.step_latency_s", 0.0}});
  ASSERT_EQ(exact.size(), 1u) << "a tolerance of 0: one ulp is a difference";
  EXPECT_EQ(exact[0].rfind("timing.step_latency_s: baseline 5.0000000000000004e-06, now ", 0), 0u)
      << exact[0];
  nlohmann::json moved = base;
  moved["hw.cycles_per_step"] = 1005.0;
  EXPECT_TRUE(explore::compare_figures(moved, base, {{"hw.cycles_per_step", 0.01}}).empty());
  moved["hw.cycles_per_step"] = 1020.0;
  const auto beyond = explore::compare_figures(moved, base, {{"hw.cycles_per_step", 0.01}});
  ASSERT_EQ(beyond.size(), 1u);
  EXPECT_NE(beyond[0].find("baseline 1000, now 1020 (+2 %), tolerance 0.01"), std::string::npos)
      << beyond[0];
  nlohmann::json missing = base;
  missing.erase("hw.cycles_per_step");
  const auto gone = explore::compare_figures(missing, base, {});
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_NE(gone[0].find("hw.cycles_per_step: baseline 1000, missing"), std::string::npos);
}

// A change of any one figure the baseline holds is a difference, named by its key, and only
// that one: every key the comparison knows, today's and any added later.
TEST(CompareFigures, EveryBaselineFigureIsComparedAndNamed) {
  const std::vector<std::string>& keys = explore::baseline_figure_keys();
  ASSERT_GE(keys.size(), 13u);
  nlohmann::json base = nlohmann::json::object();
  for (std::size_t i = 0; i < keys.size(); ++i)
    base[keys[i]] = 1000.0 + 17.0 * static_cast<double>(i);  // distinct values
  ASSERT_TRUE(explore::compare_figures(base, base, {}).empty());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    SCOPED_TRACE(keys[i]);
    const double was = base[keys[i]].get<double>();
    nlohmann::json moved = base;
    moved[keys[i]] = was + 1.0;
    const std::vector<std::string> changed = explore::compare_figures(moved, base, {});
    ASSERT_EQ(changed.size(), 1u);
    EXPECT_EQ(
        changed[0].rfind(
            keys[i] + ": baseline " + format_double(was) + ", now " + format_double(was + 1.0), 0),
        0u)
        << changed[0];
    // Gone from the run, or new to the baseline: named too.
    nlohmann::json gone = base;
    gone.erase(keys[i]);
    const std::vector<std::string> missing = explore::compare_figures(gone, base, {});
    ASSERT_EQ(missing.size(), 1u);
    EXPECT_EQ(missing[0], keys[i] + ": baseline " + format_double(was) + ", missing in this run");
    const std::vector<std::string> unknown = explore::compare_figures(base, gone, {});
    ASSERT_EQ(unknown.size(), 1u);
    EXPECT_EQ(unknown[0], keys[i] + ": not in the baseline, now " + format_double(was));
  }
}

// The derived defaults for a scenario whose figures are known by hand: a star of five elements
// from point 0 plus two more (largest degree d = 5), the largest coordinate magnitude
// |x|max = 0.25 m (point 2's y, negative), and N = 500 steps of 2^-13 s (both exact in
// binary, so that N is exactly 500).
TEST(Tolerance, DerivedDefaultsFollowTheirFormulas) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const std::array<double, 3>& x : {std::array<double, 3>{0.02, 0.01, 0.03},
                                         {0.12, 0.01, 0.03},
                                         {0.02, -0.25, 0.03},
                                         {0.02, 0.01, 0.13},
                                         {-0.08, 0.01, 0.03},
                                         {0.02, 0.11, 0.03},
                                         {0.12, 0.11, 0.03}})
    nodes.push_back({{"x", x}, {"mass", 1e-3}});
  nlohmann::json elements = nlohmann::json::array();
  for (const std::array<int, 2>& ends :
       {std::array<int, 2>{0, 1}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 6}, {5, 6}})
    elements.push_back(
        {{"nodes", ends}, {"k1", 100.0}, {"c1", 1.0}, {"c2", 10.0}, {"damper_share", 0.5}});
  const double dt_s = std::ldexp(1.0, -13);
  const Scenario scenario =
      scenario_from_json({{"object", {{"nodes", nodes}, {"elements", elements}}},
                          {"time", {{"dt_s", dt_s}, {"duration_s", 500 * dt_s}}}});
  const double N = 500, d = 5, x_max = 0.25;
  // The unit roundoffs, from the significands' widths: 24 bits in float32, 53 in float64.
  const double u32 = std::ldexp(1.0, -24), u64 = std::ldexp(1.0, -53);

  platform::PlatformConfig config;  // the colored order: not the golden one
  for (const auto& [format, u] :
       {std::pair{hw::NumberFormat::float32, u32}, std::pair{hw::NumberFormat::float64, u64}}) {
    SCOPED_TRACE(hw::to_string(format));
    config.accelerator.number_format = format;
    const platform::NumericsLimits limits = platform::numerics_limits(scenario, config);
    EXPECT_FALSE(limits.bit_exact);
    EXPECT_EQ(limits.position_m, 2 * N * u * x_max);
    EXPECT_EQ(limits.force_rel, N * d * u);
    EXPECT_NE(limits.basis.find("N 500 steps, d 5"), std::string::npos) << limits.basis;
  }
  // One limit given: the other keeps its default.
  config.accelerator.number_format = hw::NumberFormat::float32;
  config.check.tolerance_m = 1e-9;
  platform::NumericsLimits given = platform::numerics_limits(scenario, config);
  EXPECT_EQ(given.position_m, 1e-9);
  EXPECT_EQ(given.force_rel, N * d * u32);
  config.check.tolerance_m.reset();
  config.check.force_rel_tolerance = 1e-4;
  given = platform::numerics_limits(scenario, config);
  EXPECT_EQ(given.position_m, 2 * N * u32 * x_max);
  EXPECT_EQ(given.force_rel, 1e-4);
  // The golden order in float64: bits, no tolerance.
  config.check.force_rel_tolerance.reset();
  config.accelerator.number_format = hw::NumberFormat::float64;
  config.order = ElementOrder::input;
  EXPECT_TRUE(platform::numerics_limits(scenario, config).bit_exact);
}

// Point 1 of the lattice starts at x = 0.011 m, which float32 cannot hold: after the first
// step its position differs from the golden model's by float32's rounding of 0.011, about
// 6e-11 m. Point 0, at the origin, is exact in both.
TEST(Tolerance, Float32BeyondATightToleranceExitsThreeNamingStepPointAndFigure) {
  const std::string dir = test_temp_dir() + "/float32_tight";
  const std::string scenario = test_temp_dir() + "/float32_tight.json";
  std::ofstream(scenario) << small_scenario().dump(2);
  const CommandResult r =
      run_program({kExe, "run", scenario, "-q", "--out", dir, "--set",
                   "accelerator.number_format=\"float32\"", "--set", "check.tolerance_m=1e-12"});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  const std::string named = "numerics out of tolerance: step 1, point 1 position.x: accelerator ";
  const std::size_t at = r.output.find(named);
  ASSERT_NE(at, std::string::npos) << r.output;
  const double device = std::stod(r.output.substr(at + named.size()));
  const std::size_t golden_at = r.output.find("golden model ", at);
  ASSERT_NE(golden_at, std::string::npos);
  const double golden = std::stod(r.output.substr(golden_at + 13));
  EXPECT_EQ(device, static_cast<double>(static_cast<float>(golden))) << "float32's own rounding";
  EXPECT_GT(std::abs(device - golden), 1e-12);
  const nlohmann::json report = read_json(dir + "/report.json");
  ASSERT_TRUE(report.is_object()) << "the report is kept";
  EXPECT_EQ(report["numerics"]["within_tolerance"], false);
  EXPECT_EQ(report["numerics"]["tolerance"]["position_m"], 1e-12);

  // The default tolerances let float32's rounding through.
  const CommandResult plain = run_program({kExe, "run", scenario, "-q", "--out", dir + "_default",
                                           "--set", "accelerator.number_format=\"float32\""});
  EXPECT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(read_json(dir + "_default/report.json")["numerics"]["within_tolerance"], true);

  // And in a suite the case fails as a numerics failure, naming the same place.
  const std::string suite = write_suite(
      "tight", {{"plain"},
                {"float32_tight",
                 {{"accelerator.number_format", "float32"}, {"check.tolerance_m", 1e-12}}}});
  const std::string out = test_temp_dir() + "/tight_out";
  const CommandResult s = regress(suite, out);
  EXPECT_EQ(s.exit_code, 1) << s.output;
  const auto rows = summary_rows(out);
  EXPECT_EQ(rows.at("plain").at("result"), "passed");
  EXPECT_EQ(rows.at("float32_tight").at("result"), "failed");
  EXPECT_EQ(rows.at("float32_tight").at("exit_code"), "3");
  EXPECT_EQ(rows.at("float32_tight").at("failure_type"), "numerics");
  EXPECT_NE(rows.at("float32_tight").at("message").find("step 1, point 1 position.x"),
            std::string::npos);
}

TEST(Tolerance, ForceToleranceIsCheckedOnItsOwn) {
  const std::string scenario = test_temp_dir() + "/force.json";
  std::ofstream(scenario) << small_scenario().dump(2);
  // Positions may differ by a metre; float32 forces still differ by far more than 1e-12.
  const CommandResult r =
      run_program({kExe, "run", scenario, "-q", "--set", "accelerator.number_format=\"float32\"",
                   "--set", "check.tolerance_m=1", "--set", "check.force_rel_tolerance=1e-12"});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(" force."), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("> force_rel_tolerance 9.9999999999999998e-13"), std::string::npos)
      << r.output;
  // The golden order in double precision is bit-exact and passes with no tolerance at all.
  const CommandResult exact =
      run_program({kExe, "run", scenario, "-q", "--out", test_temp_dir() + "/exact", "--set",
                   "accelerator.order=\"input\""});
  EXPECT_EQ(exact.exit_code, 0) << exact.output;
  const nlohmann::json report = read_json(test_temp_dir() + "/exact/report.json");
  EXPECT_EQ(report["numerics"]["tolerance"]["bit_exact"], true);
  EXPECT_EQ(report["numerics"]["within_tolerance"], true);
}

// Where bit-exactness is expected, one ulp anywhere fails the check, naming the value.
TEST(Tolerance, BitExactCheckNamesTheFirstValueWhoseBitsDiffer) {
  const nlohmann::json doc = small_scenario();
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  platform::NumericsLimits exact;
  exact.bit_exact = true;
  platform::LockstepChecker checker(scenario, 1, 1, exact);
  GoldenModel golden(scenario);
  for (std::int64_t step = 1; step <= 3; ++step) {
    golden.step();
    MotionState state = golden.state();
    if (step == 2) state.v[7][1] = std::nextafter(state.v[7][1], 1.0);
    checker.after_host_step(step, state, golden.rates());
    EXPECT_EQ(checker.summary().within_tolerance, step < 2) << step;
  }
  const std::string& failure = checker.summary().tolerance_failure;
  EXPECT_EQ(failure.rfind("step 2, point 7 velocity.y: accelerator ", 0), 0u) << failure;
  EXPECT_NE(failure.find("bit-exact expected"), std::string::npos) << failure;
  EXPECT_EQ(checker.summary().to_json()["within_tolerance"], false);
}

// Counts the elements called `name` under `node`.
int count_elements(xmlNode* node, const char* name) {
  int n = 0;
  for (xmlNode* c = node; c; c = c->next) {
    if (c->type == XML_ELEMENT_NODE && xmlStrcmp(c->name, BAD_CAST name) == 0) ++n;
    n += count_elements(c->children, name);
  }
  return n;
}

std::string attribute(xmlNode* node, const char* name) {
  xmlChar* v = xmlGetProp(node, BAD_CAST name);
  std::string s = v ? reinterpret_cast<const char*>(v) : "";
  xmlFree(v);
  return s;
}

xmlNode* first_child(xmlNode* node, const char* name) {
  for (xmlNode* c = node->children; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE && xmlStrcmp(c->name, BAD_CAST name) == 0) return c;
  return nullptr;
}

// A device's local memories holding the golden model's state, points as flat reals; D and
// Ddot sized for the caller to fill in its own order.
struct DeviceArrays {
  std::vector<double> x, v, force, damper, rate;
};
DeviceArrays device_arrays(const GoldenModel& golden) {
  DeviceArrays a;
  const MotionState& state = golden.state();
  for (std::size_t i = 0; i < state.x.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      a.x.push_back(state.x[i][c]);
      a.v.push_back(state.v[i][c]);
      a.force.push_back(golden.rates().force[i][c]);
    }
  a.damper.assign(state.damper_length.size(), 0.0);
  a.rate.assign(state.damper_length.size(), 0.0);
  return a;
}

// The device's damper lengths arrive in its table order, not the scenario's: each is compared
// with the golden model's same element. One ulp in one element's D fails a bit-exact check
// naming that element; an offset is the reported largest D error, exactly.
TEST(Tolerance, DamperLengthsAreComparedElementByElementInTheDevicesOrder) {
  const nlohmann::json doc = small_scenario();
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  const std::size_t elements = scenario.object.element_count();
  ASSERT_GT(elements, 10u);
  std::vector<std::uint32_t> order(elements);  // table position -> scenario element
  for (std::size_t p = 0; p < elements; ++p)
    order[p] = static_cast<std::uint32_t>((p * 7 + 3) % elements);
  ASSERT_EQ(std::gcd(std::size_t{7}, elements), 1u) << "order must be a permutation";
  const std::uint32_t changed = 5;
  const std::size_t changed_at =
      static_cast<std::size_t>(std::find(order.begin(), order.end(), changed) - order.begin());
  for (const bool bit_exact : {true, false}) {
    platform::NumericsLimits limits;
    limits.bit_exact = bit_exact;
    limits.position_m = 1.0, limits.force_rel = 1.0;
    platform::LockstepChecker checker(scenario, 1, 1, limits);
    GoldenModel golden(scenario);
    double offset_m = 0.0;
    for (std::int64_t step = 1; step <= 3; ++step) {
      golden.step();
      const MotionState& state = golden.state();
      DeviceArrays a = device_arrays(golden);
      std::vector<double>&x = a.x, &v = a.v, &force = a.force, &damper = a.damper, &rate = a.rate;
      for (std::size_t p = 0; p < elements; ++p)
        damper[p] = state.damper_length[order[p]];
      if (step == 2) {
        const double d = damper[changed_at];
        damper[changed_at] = bit_exact ? std::nextafter(d, 1.0) : d + 1e-9;
        offset_m = std::abs(damper[changed_at] - d);
      }
      checker.after_device_step(step, hw::DatapathView{&x, &v, &damper, &force, &rate}, order);
      EXPECT_EQ(checker.summary().within_tolerance, !bit_exact || step < 2) << step;
      EXPECT_EQ(checker.summary().bit_exact, step < 2) << step;
    }
    const platform::NumericsSummary& summary = checker.summary();
    EXPECT_EQ(summary.max_abs_damper_length_error_m, offset_m) << bit_exact;
    EXPECT_EQ(summary.max_abs_position_error_m, 0.0) << bit_exact;
    if (bit_exact) {
      EXPECT_EQ(summary.tolerance_failure.rfind("step 2, element 5 damper_length: accelerator ", 0),
                0u)
          << summary.tolerance_failure;
    }
  }
}

// The force scale is the largest force magnitude, whatever its sign: three points on a line,
// the middle one moving toward the third, stretch the first element and squeeze the second,
// and the middle point's force, -(f_a + f_b) along x, is the largest in magnitude.
TEST(Tolerance, TheForceScaleIsTheLargestMagnitudeOfEitherSign) {
  // Along x with point 1 in the middle, and along z with point 2 there: its force is then the
  // ninth value, past the checker's blocks of eight.
  for (const int middle : {1, 2}) {
    const int axis = middle == 1 ? 0 : 2;
    const int outer[2] = {0, 3 - middle};
    nlohmann::json nodes = nlohmann::json::array();
    for (int id = 0; id < 3; ++id) {
      const int place = id == middle ? 1 : id == outer[0] ? 0 : 2;
      nlohmann::json x = {0, 0, 0}, v = {0, 0, 0};
      x[axis] = 0.1 * place;
      if (id == middle) v[axis] = 1.0;
      nodes.push_back({{"x", x}, {"v", v}, {"mass", 1.0}});
    }
    nlohmann::json a = {{"k1", 100.0}, {"c1", 1.0}, {"c2", 10.0}, {"damper_share", 0.5}}, b = a;
    a["nodes"] = {outer[0], middle}, b["nodes"] = {middle, outer[1]};
    const nlohmann::json doc = {{"object", {{"nodes", nodes}, {"elements", {a, b}}}},
                                {"time", {{"dt_s", 1e-5}, {"duration_s", 1e-3}}}};
    const Scenario scenario = scenario_from_json(doc);
    platform::LockstepChecker checker(scenario, 1, 1, platform::NumericsLimits{});
    GoldenModel golden(scenario);
    golden.step();
    double largest = 0.0, largest_positive = 0.0;
    for (const Vec3& f : golden.rates().force)
      for (int c = 0; c < 3; ++c)
        largest = std::max(largest, std::abs(f[c])),
        largest_positive = std::max(largest_positive, f[c]);
    ASSERT_GT(largest, 1.5 * largest_positive) << "the largest force must be a negative one";
    ASSERT_EQ(std::abs(golden.rates().force[static_cast<std::size_t>(middle)][axis]), largest);
    MotionState state = golden.state();
    state.x[0].x() += 1e-15;  // a difference, so that the summary takes this check's scale
    checker.after_host_step(1, state, golden.rates());
    EXPECT_EQ(checker.summary().force_scale_N, largest) << "middle point " << middle;
  }
}

// The force scale is the largest golden force magnitude seen so far, over every check of the
// run, whatever its sign: a chain of two stretched elements from a fixed point pulls two free
// points of 1 g back, and the forces they feel swing and decay. Run as given and mirrored
// through the origin (every force then has the other sign, bit for bit), the scale after each
// step is the running largest |F| worked out here; a force difference half the tolerance of
// that scale passes long after the forces have fallen below half of it, and one of twice fails.
TEST(Tolerance, TheForceScaleIsTheLargestForceSoFarOfEitherSign) {
  bool negative_ruled = false;  // in one of the two the largest |F| is a negative force
  for (const double mirror : {1.0, -1.0}) {
    SCOPED_TRACE(mirror > 0 ? "as given" : "mirrored");
    const nlohmann::json doc = {
        {"object",
         {{"nodes",
           {{{"x", {0, 0, 0}}, {"mass", 1e-3}},
            {{"x", {0.1 * mirror, 0.05 * mirror, -0.02 * mirror}}, {"mass", 1e-3}},
            {{"x", {0.25 * mirror, 0.02 * mirror, 0.03 * mirror}}, {"mass", 1e-3}}}},
          {"elements",
           {{{"nodes", {0, 1}},
             {"k1", 100.0},
             {"c1", 0.05},
             {"c2", 2.0},
             {"natural_length", 0.06},
             {"damper_length", 0.02}},
            {{"nodes", {1, 2}},
             {"k1", 60.0},
             {"c1", 0.05},
             {"c2", 2.0},
             {"natural_length", 0.1},
             {"damper_length", 0.03}}}}}},
        {"fixed_nodes", {0}},
        {"time", {{"dt_s", 1e-5}, {"duration_s", 0.03}}}};
    const Scenario scenario = scenario_from_json(doc);
    platform::NumericsLimits limits;
    limits.position_m = 1.0, limits.force_rel = 1e-6;
    platform::LockstepChecker checker(scenario, 1, 1, limits);
    GoldenModel golden(scenario);
    double running = 0.0, running_positive = 0.0;
    std::int64_t passed_at = -1, failed_at = -1;
    const std::int64_t steps = scenario.time.steps();
    for (std::int64_t step = 1; step <= steps; ++step) {
      golden.step();
      MotionState state = golden.state();
      state.x[1].y() += 1e-12;  // a difference every check, so that each reports its scale
      Rates rates = golden.rates();
      double now = 0.0;
      for (const Vec3& f : rates.force)
        for (int c = 0; c < 3; ++c)
          now = std::max(now, std::abs(f[c])), running_positive = std::max(running_positive, f[c]);
      running = std::max(running, now);
      const bool fallen = step > steps / 3 && now < 0.5 * running;
      if (fallen && passed_at < 0) {
        passed_at = step;
        rates.force[1][0] += 0.5e-6 * running;  // within 1e-6 of the largest so far
      } else if (fallen && failed_at < 0 && step > passed_at + 100) {
        failed_at = step;
        rates.force[1][0] += 2e-6 * running;
      }
      checker.after_host_step(step, state, rates);
      const platform::NumericsSummary& summary = checker.summary();
      ASSERT_EQ(summary.force_scale_N, running) << "step " << step;
      ASSERT_EQ(summary.within_tolerance, failed_at < 0)
          << "step " << step << ": " << summary.tolerance_failure;
    }
    ASSERT_GT(passed_at, 0) << "the forces never fell below half their largest";
    ASSERT_GT(failed_at, 0) << "the forces never fell again";
    EXPECT_NE(checker.summary().tolerance_failure.find("point 1 force.x"), std::string::npos)
        << checker.summary().tolerance_failure;
    negative_ruled = negative_ruled || running_positive < running;
  }
  EXPECT_TRUE(negative_ruled);
}

// A device whose table is in the golden model's own visit order (as the float64 datapath's
// engine makes it): the checker compares D without a map, and still sees one ulp.
TEST(Tolerance, ADamperDifferenceIsSeenWhereBothHoldOneOrder) {
  const nlohmann::json doc = small_scenario();
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  platform::LockstepChecker checker(scenario, 1, 1, platform::NumericsLimits{});
  GoldenModel golden(scenario);
  const std::vector<std::uint32_t>& order = golden.engine_order().visit;  // position -> element
  for (std::int64_t step = 1; step <= 2; ++step) {
    golden.step();
    DeviceArrays a = device_arrays(golden);
    for (std::size_t p = 0; p < order.size(); ++p)
      a.damper[p] = golden.damper_lengths()[order[p]];
    if (step == 2) a.damper[3] = std::nextafter(a.damper[3], 1.0);
    checker.after_device_step(step, hw::DatapathView{&a.x, &a.v, &a.damper, &a.force, &a.rate},
                              order);
    EXPECT_EQ(checker.summary().bit_exact, step < 2) << "step " << step;
  }
  EXPECT_GT(checker.summary().max_abs_damper_length_error_m, 0.0);
}

// The scans take values a few at a time and the rest one by one: a difference in any array,
// in the first lanes or in the odd values at the end, is reported as exactly |device -
// golden|, and a NaN position is beyond any tolerance.
TEST(Tolerance, EveryValuesDifferenceIsMeasuredWhereverItIs) {
  nlohmann::json doc = small_scenario();
  for (const char* axis : {"nx", "ny", "nz"})
    doc["object"]["lattice"][axis] = 3;  // 81 reals a point array
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  const std::size_t reals = 3 * scenario.object.node_count();
  const std::size_t elements = scenario.object.element_count();
  ASSERT_NE(reals % 4, 0u);
  ASSERT_NE(elements % 4, 0u);
  enum Array { position, velocity, force, damper, position_nan };
  for (const Array array : {position, velocity, force, damper, position_nan})
    for (const bool last : {false, true}) {
      SCOPED_TRACE(std::to_string(array) + (last ? ", last value" : ", second value"));
      platform::NumericsLimits limits;
      limits.position_m = 1.0, limits.force_rel = 1.0;
      platform::LockstepChecker checker(scenario, 1, 1, limits);
      GoldenModel golden(scenario);
      golden.step();
      DeviceArrays a = device_arrays(golden);
      const std::vector<std::uint32_t>& order = golden.engine_order().visit;
      for (std::size_t p = 0; p < order.size(); ++p)
        a.damper[p] = golden.damper_lengths()[order[p]];
      std::vector<double>& values = array == velocity ? a.v
                                    : array == force  ? a.force
                                    : array == damper ? a.damper
                                                      : a.x;
      double& value = values[last ? values.size() - 1 : 1];
      const double golden_value = value;
      value = array == position_nan ? std::nan("") : value + 1e-9;
      checker.after_device_step(1, hw::DatapathView{&a.x, &a.v, &a.damper, &a.force, &a.rate},
                                order);
      const platform::NumericsSummary& summary = checker.summary();
      EXPECT_FALSE(summary.bit_exact);
      if (array == position_nan) {
        EXPECT_FALSE(summary.within_tolerance) << "a NaN position passed";
        continue;
      }
      const double offset = std::abs(value - golden_value);
      EXPECT_EQ(summary.max_abs_position_error_m, array == position ? offset : 0.0);
      EXPECT_EQ(summary.max_abs_velocity_error_m_per_s, array == velocity ? offset : 0.0);
      EXPECT_EQ(summary.max_abs_force_error_N, array == force ? offset : 0.0);
      EXPECT_EQ(summary.max_abs_damper_length_error_m, array == damper ? offset : 0.0);
      EXPECT_TRUE(summary.within_tolerance);
    }
}

// On a large object checked on two threads, a difference in the last point's velocity, in the
// last element's D (held in the golden model's order, and reversed), and a NaN in the last
// point's position are seen, each measured exactly: the scans reach the arrays' ends, also
// where their lengths are no multiple of the four values a share is rounded to, and every
// share's figures are merged (a checker that split them over the threads once took only the
// first share's result, and failed this).
TEST(Tolerance, DifferencesInTheLastThreadsShareAreSeen) {
  nlohmann::json doc = small_scenario();
  // 132k reals a point array and 378k elements: just above the checker's threshold for
  // splitting a scan (2^17 values), which a smaller lattice would not reach.
  doc["object"]["lattice"]["nx"] = 37;
  doc["object"]["lattice"]["ny"] = 35;
  doc["object"]["lattice"]["nz"] = 34;
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  ASSERT_GT(3 * scenario.object.node_count(), std::size_t{1} << 17);
  ASSERT_NE(3 * scenario.object.node_count() % 4, 0u);
  ASSERT_NE(scenario.object.element_count() % 4, 0u);
  GoldenModel golden(scenario, {2});
  ASSERT_EQ(golden.engine().threads(), 2u);
  golden.step();
  const std::vector<std::uint32_t>& order = golden.engine_order().visit;  // position -> element
  const std::size_t elements = order.size();
  std::vector<std::uint32_t> reversed(elements);  // the device's entry j -> table position
  for (std::size_t j = 0; j < elements; ++j)
    reversed[j] = static_cast<std::uint32_t>(elements - 1 - j);
  enum Changed { velocity, damper, damper_reversed, position_nan };
  for (const Changed c : {velocity, damper, damper_reversed, position_nan}) {
    SCOPED_TRACE(c);
    platform::NumericsLimits limits;
    limits.position_m = 1.0, limits.force_rel = 1.0;
    platform::LockstepChecker checker(scenario, 1, 2, limits);
    DeviceArrays a = device_arrays(golden);
    const std::vector<std::uint32_t>* held = c == damper_reversed ? &reversed : nullptr;
    for (std::size_t j = 0; j < elements; ++j)
      a.damper[j] = golden.damper_lengths()[order[held ? reversed[j] : j]];
    double& value = c == velocity ? a.v.back() : c == position_nan ? a.x.back() : a.damper.back();
    const double golden_value = value;
    value = c == position_nan ? std::nan("") : value + 1e-9;
    const double offset = std::abs(value - golden_value);
    checker.after_device_step(
        1, hw::DatapathView{&a.x, &a.v, &a.damper, &a.force, &a.rate, held, 1}, order);
    const platform::NumericsSummary& summary = checker.summary();
    EXPECT_FALSE(summary.bit_exact);
    if (c == position_nan) {
      EXPECT_FALSE(summary.within_tolerance) << "a NaN position passed";
      continue;
    }
    EXPECT_EQ(summary.max_abs_velocity_error_m_per_s, c == velocity ? offset : 0.0);
    EXPECT_EQ(summary.max_abs_damper_length_error_m, c == velocity ? 0.0 : offset);
    EXPECT_TRUE(summary.within_tolerance);
  }
}

// A datapath may hold D in an order of its own (its engine's visit order) and change it when
// its tables are loaded again; the checker maps each D to the golden model's anew whenever
// the view's layout changes, even in the same vector.
TEST(Tolerance, TheCheckerFollowsADatapathThatReordersItsDamperLengths) {
  const nlohmann::json doc = small_scenario();
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  const std::size_t elements = scenario.object.element_count();
  ASSERT_EQ(std::gcd(std::size_t{7}, elements), 1u);
  ASSERT_EQ(std::gcd(std::size_t{11}, elements), 1u);
  std::vector<std::uint32_t> order(elements);  // table position -> scenario element
  for (std::size_t p = 0; p < elements; ++p)
    order[p] = static_cast<std::uint32_t>((p * 7 + 3) % elements);
  platform::LockstepChecker checker(scenario, 1, 1, platform::NumericsLimits{});
  GoldenModel golden(scenario);
  std::vector<std::uint32_t> held(elements);  // the datapath's entry j -> table position
  for (std::int64_t step = 1; step <= 4; ++step) {
    golden.step();
    // A new arrangement every other step, in the same vector.
    const std::size_t stride = step <= 2 ? 1 : 11;
    for (std::size_t j = 0; j < elements; ++j)
      held[j] =
          static_cast<std::uint32_t>((j * stride + static_cast<std::size_t>(step / 3)) % elements);
    const MotionState& state = golden.state();
    DeviceArrays a = device_arrays(golden);
    for (std::size_t j = 0; j < elements; ++j)
      a.damper[j] = state.damper_length[order[held[j]]];
    hw::DatapathView view{&a.x,
                          &a.v,
                          &a.damper,
                          &a.force,
                          &a.rate,
                          &held,
                          static_cast<std::uint64_t>(step <= 2 ? 1 : 2)};
    checker.after_device_step(step, view, order);
    EXPECT_TRUE(checker.summary().bit_exact) << "step " << step;
    EXPECT_EQ(checker.summary().max_abs_damper_length_error_m, 0.0) << "step " << step;
  }
  EXPECT_EQ(checker.summary().checks, 4);
}

// A point's internal force is a sum of element forces that may nearly cancel; reordering it
// moves it by up to about d u times the sum of their magnitudes. Here point 1 sits between two
// stretched elements whose ends are fixed: its net force is zero, each end's is one element's
// f, and point 1's sum of magnitudes is 2 f. A force difference of 1.5 f times the tolerance
// passes (beyond it relative to the largest net force, within it relative to 2 f); one of 3 f
// times it fails.
TEST(Tolerance, ForceDifferencesAreJudgedAgainstTheElementForcesAtAPoint) {
  const nlohmann::json doc = nlohmann::json::parse(R"({
    "object": {"nodes": [{"x": [0, 0, 0], "mass": 0.01}, {"x": [0.1, 0, 0], "mass": 0.01},
                         {"x": [0.2, 0, 0], "mass": 0.01}],
               "elements": [{"nodes": [0, 1], "k1": 40, "c1": 6, "c2": 20, "natural_length": 0.08,
                             "damper_length": 0.01},
                            {"nodes": [1, 2], "k1": 40, "c1": 6, "c2": 20, "natural_length": 0.08,
                             "damper_length": 0.01}]},
    "fixed_nodes": [0, 2],
    "time": {"dt_s": 1e-5, "duration_s": 0.001}})");
  const ConfigObject root(doc, "");
  const Scenario scenario = read_scenario(root);
  platform::NumericsLimits limits;
  limits.position_m = std::numeric_limits<double>::infinity();
  limits.force_rel = 1e-6;
  platform::LockstepChecker checker(scenario, 1, 1, limits);
  GoldenModel golden(scenario);
  for (std::int64_t step = 1; step <= 3; ++step) {
    golden.step();
    Rates rates = golden.rates();
    const double f_N = std::abs(rates.force[0][0]);  // the end's net force: one element's f
    ASSERT_GT(f_N, 0.0);
    ASSERT_EQ(rates.force[1][0], 0.0) << "the middle point's forces cancel exactly";
    if (step == 2) rates.force[1][0] += 1.5e-6 * f_N;
    if (step == 3) rates.force[1][0] += 3e-6 * f_N;
    checker.after_host_step(step, golden.state(), rates);
    const platform::NumericsSummary& summary = checker.summary();
    EXPECT_EQ(summary.within_tolerance, step < 3) << step << " " << summary.tolerance_failure;
    if (step == 2) {
      EXPECT_GT(summary.max_rel_force_error, limits.force_rel);
      // The scale is taken at the golden model's state after the step: close to 2 f.
      EXPECT_NEAR(summary.force_scale_N, 2.0 * f_N, 1e-3 * f_N);
    }
  }
  EXPECT_EQ(checker.summary().tolerance_failure.rfind("step 3, point 1 force.x: ", 0), 0u)
      << checker.summary().tolerance_failure;
}

TEST(Junit, ParsesAsXmlWithTheRightCountsAndEveryNameIntact) {
  const std::string suite_name = "suite <&> \"quoted\" 'single' ]]>";
  const std::string passing = "passes <1> & \"2\"";
  const std::string failing = "fails 'float32' \xC3\xA9";  // é
  const std::string control = std::string("bell\x07") + "here";
  const std::string suite = write_suite(
      "junit",
      {{passing},
       {failing, {{"accelerator.number_format", "float32"}, {"check.tolerance_m", 1e-12}}},
       {control, nlohmann::json::object(), "golden"}},
      nlohmann::json::object(), suite_name);
  const std::string junit = test_temp_dir() + "/junit.xml";
  const CommandResult r = regress(suite, test_temp_dir() + "/junit_out", {"--junit", junit});
  EXPECT_EQ(r.exit_code, 1) << r.output;

  // libxml2 without recovery: any error and there is no document.
  xmlDoc* doc = xmlReadFile(junit.c_str(), nullptr, XML_PARSE_NONET);
  ASSERT_NE(doc, nullptr) << read_text(junit);
  xmlNode* root = xmlDocGetRootElement(doc);
  ASSERT_NE(root, nullptr);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(root->name)), "testsuites");
  EXPECT_EQ(attribute(root, "tests"), "3");
  EXPECT_EQ(attribute(root, "failures"), "1");
  xmlNode* testsuite = first_child(root, "testsuite");
  ASSERT_NE(testsuite, nullptr);
  EXPECT_EQ(attribute(testsuite, "name"), suite_name);
  EXPECT_EQ(attribute(testsuite, "tests"), "3");
  EXPECT_EQ(attribute(testsuite, "failures"), "1");
  EXPECT_EQ(count_elements(root, "testcase"), 3);
  EXPECT_EQ(count_elements(root, "failure"), 1);
  std::map<std::string, xmlNode*> cases;
  for (xmlNode* c = testsuite->children; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE) cases[attribute(c, "name")] = c;
  ASSERT_EQ(cases.count(passing), 1u);
  ASSERT_EQ(cases.count(failing), 1u);
  // A control character is not allowed in XML 1.0, even as a reference: it becomes U+FFFD.
  EXPECT_EQ(cases.count("bell\xEF\xBF\xBDhere"), 1u);
  EXPECT_EQ(first_child(cases[passing], "failure"), nullptr);
  xmlNode* failure = first_child(cases[failing], "failure");
  ASSERT_NE(failure, nullptr);
  EXPECT_EQ(attribute(failure, "type"), "numerics");
  EXPECT_NE(attribute(failure, "message").find("step 1, point 1 position.x"), std::string::npos);
  xmlFreeDoc(doc);
}

// Every case's testcase element carries that case's own verdict, failure type and message:
// with the failing case first, last, or two failing cases apart (a verdict taken from the
// case at the other end of the list shows in each).
TEST(Junit, EveryCaseCarriesItsOwnVerdictAndMessage) {
  struct Verdict {
    bool passed;
    const char* type;
    const char* message;
  };
  const std::vector<std::vector<Verdict>> layouts = {
      {{false, "numerics", "first fails"}, {true, "", ""}, {true, "", ""}},
      {{true, "", ""}, {true, "", ""}, {false, "timing", "last fails"}},
      {{false, "run", "run stopped here"},
       {true, "", ""},
       {true, "", ""},
       {false, "crash", "exited with code 139"}},
  };
  for (std::size_t l = 0; l < layouts.size(); ++l) {
    SCOPED_TRACE("layout " + std::to_string(l));
    const std::vector<Verdict>& verdicts = layouts[l];
    explore::RegressionSuite suite;
    suite.name = "verdicts";
    for (std::size_t i = 0; i < verdicts.size(); ++i) {
      explore::RegressionCase c;
      c.name = "case " + std::to_string(i);
      suite.cases.push_back(c);
    }
    explore::RegressSummary summary;
    for (std::size_t i = 0; i < verdicts.size(); ++i) {
      explore::CaseResult r;
      r.regression_case = &suite.cases[i];
      r.passed = verdicts[i].passed;
      r.failure_type = verdicts[i].type;
      r.message = verdicts[i].message;
      r.seconds = 0.5 * static_cast<double>(i + 1);
      summary.cases.push_back(r);
      (r.passed ? summary.passed : summary.failed) += 1;
    }
    const std::string xml = explore::junit_xml(suite, summary);
    xmlDoc* doc = xmlReadMemory(xml.data(), static_cast<int>(xml.size()), "junit.xml", "UTF-8",
                                XML_PARSE_NONET);
    ASSERT_NE(doc, nullptr) << xml;
    xmlNode* testsuite = first_child(xmlDocGetRootElement(doc), "testsuite");
    ASSERT_NE(testsuite, nullptr) << xml;
    std::size_t i = 0;
    for (xmlNode* c = testsuite->children; c; c = c->next) {
      if (c->type != XML_ELEMENT_NODE) continue;
      ASSERT_LT(i, verdicts.size()) << xml;
      EXPECT_EQ(attribute(c, "name"), "case " + std::to_string(i));
      const char* const seconds[] = {"0.500", "1.000", "1.500", "2.000"};
      EXPECT_EQ(attribute(c, "time"), seconds[i]);
      xmlNode* failure = first_child(c, "failure");
      if (verdicts[i].passed) {
        EXPECT_EQ(failure, nullptr) << "case " << i << " passed\n" << xml;
      } else {
        ASSERT_NE(failure, nullptr) << "case " << i << " failed\n" << xml;
        EXPECT_EQ(attribute(failure, "type"), verdicts[i].type) << "case " << i;
        EXPECT_EQ(attribute(failure, "message"), verdicts[i].message) << "case " << i;
        xmlChar* text = xmlNodeGetContent(failure);
        EXPECT_EQ(std::string(reinterpret_cast<const char*>(text)), verdicts[i].message);
        xmlFree(text);
      }
      ++i;
    }
    EXPECT_EQ(i, verdicts.size());
    xmlFreeDoc(doc);
  }
}

TEST(Junit, EscapingKeepsAnyBytesParseable) {
  std::string nasty = "a<b>&c\"d'e\x01\x1F\x7F]]>";
  nasty += "\xFF\xC3";                       // malformed UTF-8, a truncated sequence
  nasty += "\xED\xA0\x80";                   // an encoded surrogate
  nasty += "\xE2\x82\xAC \xF0\x9F\x98\x80";  // euro sign, an emoji: kept
  const std::string xml =
      "<r a=\"" + explore::xml_escape(nasty) + "\">" + explore::xml_escape(nasty) + "</r>";
  xmlDoc* doc =
      xmlReadMemory(xml.data(), static_cast<int>(xml.size()), "mem.xml", "UTF-8", XML_PARSE_NONET);
  ASSERT_NE(doc, nullptr) << xml;
  xmlNode* root = xmlDocGetRootElement(doc);
  const std::string value = attribute(root, "a");
  EXPECT_EQ(value.rfind("a<b>&c\"d'e", 0), 0u) << value;
  EXPECT_NE(value.find("\xE2\x82\xAC \xF0\x9F\x98\x80"), std::string::npos);
  xmlChar* text = xmlNodeGetContent(root);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(text)), value);
  xmlFree(text);
  xmlFreeDoc(doc);
}

TEST(Regress, KilledRegressResumesWithoutRepeatingFinishedCases) {
  std::vector<Case> cases;
  for (int units = 1; units <= 8; ++units)
    cases.push_back({"units_" + std::to_string(units), {{"accelerator.element_units", units}}});
  const std::string suite =
      write_suite("resume", cases, nlohmann::json::object(), "resume", small_scenario(0.05));
  const std::string out = test_temp_dir() + "/resume_out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kExe.c_str(), kExe.c_str(), "regress", suite.c_str(), "-q", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once at least two cases are in.
  auto finished_cases = [&] {
    std::map<std::string, fs::file_time_type> done;
    for (const Case& c : cases) {
      const std::string result = out + "/cases/" + c.name + "/result.json";
      if (fs::exists(result))
        done[c.name] = fs::last_write_time(out + "/cases/" + c.name + "/report.json");
    }
    return done;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline && finished_cases().size() < 2)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const auto finished = finished_cases();
  ASSERT_GE(finished.size(), 2u) << "no case finished before the kill";
  ASSERT_LT(finished.size(), cases.size()) << "the suite finished before it could be killed";
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let orphans, if any, die

  const CommandResult again = regress(suite, out);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("(" + std::to_string(finished.size()) + " from an earlier run)"),
            std::string::npos)
      << again.output;
  const auto rows = summary_rows(out);
  ASSERT_EQ(rows.size(), cases.size());
  for (const auto& [name, row] : rows) {
    EXPECT_EQ(row.at("result"), "passed") << name;
    EXPECT_EQ(row.at("reused"), finished.count(name) ? "yes" : "no") << name;
  }
  for (const auto& [name, written] : finished)
    EXPECT_EQ(fs::last_write_time(out + "/cases/" + name + "/report.json"), written)
        << name << " ran again";

  // A case whose inputs changed is run again, not reused.
  std::vector<Case> edited = cases;
  edited[0].set["accelerator.element_units"] = 9;
  const std::string edited_suite =
      write_suite("resume", edited, nlohmann::json::object(), "resume", small_scenario(0.05));
  const CommandResult third = regress(edited_suite, out);
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_EQ(summary_rows(out).at("units_1").at("reused"), "no");
  EXPECT_EQ(summary_rows(out).at("units_2").at("reused"), "yes");
}

TEST(Regress, BadSuiteOrInputExitsTwoNamingTheCulprit) {
  struct Bad {
    nlohmann::json suite;
    std::string named;
  };
  const nlohmann::json good_case = {{"name", "c"}, {"scenario", "scenario.json"}};
  std::vector<Bad> bad = {
      {{{"cases", {{{"name", "c"}, {"scenario", "scenario.json"}, {"sett", {}}}}}},
       "cases[0].sett"},
      {{{"cases",
         {{{"name", "typo"},
           {"scenario", "scenario.json"},
           {"set", {{"accelerator.element_unitz", 4}}}}}}},
       "element_unitz"},
      {{{"cases", {{{"name", "gone"}, {"scenario", "missing.json"}}}}}, "missing.json"},
      {{{"cases", {good_case, good_case}}}, "'c' names two cases"},
      {{{"cases", {good_case}}, {"timing_tolerance", {{"hw.cycles", 0.1}}}},
       "timing_tolerance.hw.cycles: is not a timing figure"},
      {{{"cases", nlohmann::json::array()}}, "cases"},
  };
  const std::string dir = test_temp_dir() + "/bad";
  fs::create_directories(dir);
  std::ofstream(dir + "/scenario.json") << small_scenario().dump(2);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const std::string file = dir + "/suite" + std::to_string(i) + ".json";
    std::ofstream(file) << bad[i].suite.dump(2);
    const CommandResult r = regress(file, dir + "/out" + std::to_string(i));
    EXPECT_EQ(r.exit_code, 2) << bad[i].suite.dump() << "\n" << r.output;
    EXPECT_NE(r.output.find(bad[i].named), std::string::npos) << r.output;
  }
  // A case with no baseline fails (the others may pass); it is not bad input.
  const std::string file = dir + "/nobase.json";
  std::ofstream(file) << nlohmann::json{{"cases", {good_case}}}.dump(2);
  fs::create_directories(dir + "/empty_baseline");
  const CommandResult r =
      regress(file, dir + "/nobase_out", {"--baseline", dir + "/empty_baseline"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no baseline"), std::string::npos) << r.output;
  const CommandResult no_dir = regress(file, dir + "/nodir_out", {"--update-baseline"});
  EXPECT_EQ(no_dir.exit_code, 2) << no_dir.output;
  EXPECT_NE(no_dir.output.find("--baseline"), std::string::npos) << no_dir.output;
}

TEST(ShippedSuite, EveryCaseHasACommittedBaselineWithItsFigures) {
  const std::string dir = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios";
  const explore::RegressionSuite suite =
      explore::read_regression_suite(dir + "/regression_suite.json");
  ASSERT_GE(suite.cases.size(), 8u);
  std::size_t with_timing = 0;
  for (const explore::RegressionCase& c : suite.cases) {
    const nlohmann::json baseline =
        read_json(dir + "/regression_baseline/" + c.file_stem + ".json");
    ASSERT_TRUE(baseline.is_object()) << c.name;
    EXPECT_EQ(baseline["case"], c.name);
    if (c.command == "run") {
      ++with_timing;
      EXPECT_EQ(baseline["figures"].size(), explore::baseline_figure_keys().size()) << c.name;
    }
  }
  EXPECT_GE(with_timing, 7u);
}

}  // namespace
}  // namespace rheosim::testing
