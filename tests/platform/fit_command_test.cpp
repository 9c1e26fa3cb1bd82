// `rheosim fit` as a user meets it: a measured curve in, fit.json, fit.csv, the plot and a
// scenario snippet out; bad curves and option mixes refused.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/rheosim_cli.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using rheosim::testing::CommandResult;
using rheosim::testing::read_json_file;
using rheosim::testing::read_text;
using rheosim::testing::run_argv;
using rheosim::testing::test_temp_dir;

const std::string kExe = RHEOSIM_EXE;
const std::string kSource = RHEOSIM_SOURCE_DIR;

std::string temp_file(const std::string& name, const std::string& content) {
  const std::string path = test_temp_dir() + "/" + name;
  std::ofstream(path) << content;
  return path;
}

CommandResult fit(const std::string& csv, const std::string& out,
                  const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {kExe, "fit", csv, "--model", "three-element", "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_argv(args);
}

void expect_ci_holds(const nlohmann::json& parameters, const std::string& name, double truth) {
  SCOPED_TRACE(name);
  const nlohmann::json& p = parameters.at(name);
  EXPECT_TRUE(p.at("identifiable").get<bool>());
  EXPECT_LE(p.at("ci95")[0].get<double>(), truth);
  EXPECT_GE(p.at("ci95")[1].get<double>(), truth);
  EXPECT_LT(std::abs(p.at("value").get<double>() / truth - 1), 0.05);
}

bool have_gnuplot() {
  return run_argv({"/bin/sh", "-c", "command -v gnuplot"}).exit_code == 0;
}

TEST(FitCommand, ShippedCreepCurveGivesTheGeneratorsMaterial) {
  // scenarios/make_measured_creep.py drew it from k1 = 100, c1 = 10, c2 = 50 with noise.
  const std::string out = test_temp_dir() + "/creep";
  const CommandResult r = fit(kSource + "/scenarios/measured_creep.csv", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(creep, 201 samples): good fit"), std::string::npos) << r.output;
  const nlohmann::json report = read_json_file(out + "/fit.json");
  EXPECT_EQ(report.at("verdict"), "good fit");
  EXPECT_EQ(report.at("test"), "creep");
  EXPECT_TRUE(report.at("test_inferred").get<bool>());
  EXPECT_EQ(report.at("data").at("samples"), 201);
  expect_ci_holds(report.at("parameters"), "k1", 100.0);
  expect_ci_holds(report.at("parameters"), "c1", 10.0);
  expect_ci_holds(report.at("parameters"), "c2", 50.0);
  // The snippet holds the fitted values, nothing else (it must paste under material).
  const nlohmann::json material = read_json_file(out + "/material.json");
  EXPECT_EQ(material.size(), 3u);
  for (const char* k : {"k1", "c1", "c2"})
    EXPECT_EQ(material.at(k), report.at("parameters").at(k).at("value")) << k;
  // fit.csv: one row per sample, residual = fitted - measured, measured as in the input.
  const auto rows = rheosim::testing::read_text(out + "/fit.csv");
  std::istringstream lines(rows);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "t_s,measured_displacement_m,fitted_displacement_m,residual");
  int count = 0;
  while (std::getline(lines, line)) {
    double t, measured, fitted, residual;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &measured, &fitted, &residual), 4);
    EXPECT_NEAR(residual, fitted - measured, 1e-15);
    if (count == 1) {
      EXPECT_DOUBLE_EQ(t, 0.01);
      EXPECT_DOUBLE_EQ(measured, 0.0019107);  // line 3 of the shipped file
    }
    ++count;
  }
  EXPECT_EQ(count, 201);
  if (have_gnuplot()) {
    EXPECT_TRUE(std::filesystem::exists(out + "/fit.png"));
    EXPECT_TRUE(std::filesystem::exists(out + "/fit.svg"));
  }
}

// A ramp-hold relaxation by the closed form (see tests/sw/fit_test.cpp) with noise of 1 % of
// its peak, which is c2^2 r/(c1 + c2) (1 - exp(-T/tau)) plus c1's share at the corner.
std::string relaxation_csv(double k1, double c1, double c2) {
  const double rate = 0.08, ramp_s = 0.1, c = c1 + c2, tau = c / k1;
  std::mt19937_64 rng(21);
  const double peak = c2 * rate / c * (c1 + c2 * (1 - std::exp(-ramp_s / tau)));
  std::normal_distribution<double> noise(0.0, 0.01 * peak);
  std::string text = "t_s,displacement_m,force_N\n";
  for (int i = 0; i <= 300; ++i) {
    const double t = i * 0.003;
    const double f = t == 0        ? 0.0
                     : t <= ramp_s ? c2 * rate / c * (c1 + c2 * (1 - std::exp(-t / tau)))
                                   : c2 * c2 * rate / c * (1 - std::exp(-ramp_s / tau)) *
                                         std::exp(-(t - ramp_s) / tau);
    char row[128];
    std::snprintf(row, sizeof row, "%.4f,%.9g,%.9g\n", t, rate * std::min(t, ramp_s),
                  f + noise(rng));
    text += row;
  }
  return text;
}

TEST(FitCommand, RelaxationCurveRecoversItsMaterial) {
  const std::string out = test_temp_dir() + "/relax";
  const CommandResult r =
      fit(temp_file("relax.csv", relaxation_csv(200, 2, 60)), out, {"--test", "relaxation"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json report = read_json_file(out + "/fit.json");
  EXPECT_EQ(report.at("verdict"), "good fit");
  EXPECT_FALSE(report.at("test_inferred").get<bool>());
  EXPECT_EQ(report.at("data").at("fitted_column"), "force_N");
  expect_ci_holds(report.at("parameters"), "k1", 200.0);
  expect_ci_holds(report.at("parameters"), "c1", 2.0);
  expect_ci_holds(report.at("parameters"), "c2", 60.0);
}

TEST(FitCommand, CurveTheModelCannotFollowIsReportedPoor) {
  std::string text = "t_s,force_N,displacement_m\n";
  for (int i = 0; i <= 200; ++i) {
    const double t = i * 0.005;
    text += std::to_string(t) + "," + std::to_string(std::sin(M_PI * t)) + "," +
            std::to_string(0.01 * t) + "\n";
  }
  const std::string out = test_temp_dir() + "/poor";
  const CommandResult r = fit(temp_file("hump.csv", text), out, {"--test", "relaxation"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("POOR FIT"), std::string::npos) << r.output;
  const nlohmann::json report = read_json_file(out + "/fit.json");
  EXPECT_EQ(report.at("verdict"), "poor fit");
  EXPECT_FALSE(report.at("poor_fit_reasons").empty());
}

TEST(FitCommand, BadCsvIsRefusedNamingTheLineAndWritesNothing) {
  const std::string out = test_temp_dir() + "/bad";
  const CommandResult r =
      fit(temp_file("bad.csv",
                    "t_s,force_N,displacement_m\n0,1,0\n0.1,1,0.001\n0.2,NaN,0.002\n"
                    "0.3,1,0.003\n0.4,1,0.004\n0.5,1,0.005\n"),
          out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.csv: line 4, column 'force_N': 'NaN' is not a finite number"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/fit.json"));
  const CommandResult missing = fit(temp_file("missing.csv", "time,force_N\n0,1\n"), out);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("missing column(s) t_s, displacement_m"), std::string::npos)
      << missing.output;
  const CommandResult absent = fit(test_temp_dir() + "/no_such.csv", out);
  EXPECT_EQ(absent.exit_code, 2);
  EXPECT_NE(absent.output.find("no_such.csv: cannot be read"), std::string::npos) << absent.output;
}

TEST(FitCommand, PlotTitleFromAHostileFileNameRunsNothing) {
  // The title names the data file; gnuplot would run `backquotes` inside double quotes.
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const std::string name = "it's `touch pwned_by_title` \"x\".csv";
  const std::string csv = temp_file(name, read_text(kSource + "/scenarios/measured_creep.csv"));
  const std::string out = test_temp_dir() + "/hostile";
  const CommandResult r = fit(csv, out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/fit.png")) << read_text(out + "/fit.log");
  EXPECT_FALSE(std::filesystem::exists(out + "/pwned_by_title"));
  EXPECT_NE(read_text(out + "/fit.gp").find("it''s"), std::string::npos);
}

TEST(FitCommand, RefusesOptionMixes) {
  const std::string csv = kSource + "/scenarios/measured_creep.csv";
  const std::string scenario = kSource + "/scenarios/push_release.json";
  const std::string out = test_temp_dir() + "/mix";
  CommandResult r = fit(csv, out, {"--test", "indentation"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--test indentation: needs --scenario"), std::string::npos) << r.output;
  r = fit(csv, out, {"--test", "creep", "--scenario", scenario});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--scenario: only an indentation curve"), std::string::npos) << r.output;
  r = fit(csv, out, {"--set", "time.duration_s=0.1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set: overrides apply to a --scenario"), std::string::npos) << r.output;
  r = run_argv({kExe, "fit", csv, "--model", "maxwell", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_argv({kExe, "--help"});
  EXPECT_NE(r.output.find("fit "), std::string::npos) << r.output;
}

// A 3x3x3 cube pressed 2 mm: the golden model's own probe.csv is the "measured" curve, fitted
// from a material twice off; the snippet then runs in the scenario it came from.
TEST(FitCommand, IndentationCurveOnAScenarioGivesBackItsMaterial) {
  const std::string scenario = temp_file("press.json", R"({
    "name": "small_press",
    "object": {"lattice": {"nx": 3, "ny": 3, "nz": 3, "spacing_m": 0.02, "diagonals": "face",
                           "total_mass_kg": 0.05,
                           "material": {"k1": 200, "c1": 2, "c2": 60, "damper_share": 0.4}}},
    "fixed_nodes": {"face": "z-"},
    "loads": [{"type": "indenter", "nodes": {"face": "z+"}, "direction": [0, 0, -1],
               "path": [[0.0, 0.0], [0.02, 0.002], [0.08, 0.002]], "release_s": 0.08}],
    "time": {"dt_s": 5e-5, "duration_s": 0.08, "integrator": "semi-implicit-euler"},
    "output": {"probe_interval_s": 0.0005}})");
  const std::string golden_out = test_temp_dir() + "/golden";
  CommandResult r = run_argv({kExe, "golden", scenario, "-q", "--out", golden_out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string out = test_temp_dir() + "/indent";
  r = fit(golden_out + "/probe.csv", out,
          {"--scenario", scenario, "--set", "object.lattice.material.k1=400", "--set",
           "object.lattice.material.c1=1", "--set", "object.lattice.material.c2=120"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json report = read_json_file(out + "/fit.json");
  EXPECT_EQ(report.at("test"), "indentation");
  EXPECT_EQ(report.at("data").at("force_column"), "reaction_force_N");
  EXPECT_EQ(report.at("verdict"), "good fit");
  // Noise-free data from the same model: the truth to many digits.
  for (const auto& [name, truth] : {std::pair{"k1", 200.0}, {"c1", 2.0}, {"c2", 60.0}})
    EXPECT_NEAR(report.at("parameters").at(name).at("value").get<double>(), truth, 1e-6 * truth)
        << name;
  EXPECT_EQ(report.at("indentation").at("samples_used"), 161);
  EXPECT_LT(report.at("indentation").at("max_displacement_mismatch_m").get<double>(), 1e-12);
  const nlohmann::json material = read_json_file(out + "/material.json");
  EXPECT_EQ(material.at("damper_share"), 0.4);
  // Pasted under object.lattice.material, it runs.
  nlohmann::json document = read_json_file(scenario);
  document["object"]["lattice"]["material"] = material;
  const std::string pasted = temp_file("pasted.json", document.dump());
  r = run_argv({kExe, "golden", pasted, "-q", "--out", test_temp_dir() + "/pasted"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace
