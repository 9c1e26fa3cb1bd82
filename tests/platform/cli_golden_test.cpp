// The `rheosim golden` command as a user meets it: exit codes, messages, files.

#include <filesystem>
#include <fstream>
#include <future>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/rheosim_cli.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using rheosim::testing::run_argv;

const std::string kExe = RHEOSIM_EXE;
const std::string kScenarios = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios";

std::string temp_file(const std::string& name, const std::string& content) {
  const std::string path = rheosim::testing::test_temp_dir() + "/" + name;
  std::ofstream(path) << content;
  return path;
}

const char* kExample =
    R"({"object": {"nodes": [{"x": [0,0,0], "v": [0,0,0], "mass": 1.0}, {"x": [0.9,0,0], "mass": 0.002}],
  "elements": [{"nodes": [0,1], "k1": 40, "c1": 6, "c2": 20, "natural_length": 0.75}]},
  "fixed_nodes": [0],
  "loads": [{"type": "force", "nodes": [1], "force": [0.5,0,0], "start_s": 0, "end_s": 0.4}],
  "time": {"dt_s": 2e-6, "duration_s": 1.2, "integrator": "semi-implicit-euler"}})";

TEST(CliGolden, RunsTheIssueExampleAndWritesItsFiles) {
  const std::string out = rheosim::testing::test_temp_dir() + "/cli_example";
  std::filesystem::remove_all(out);
  const auto r = run_argv({kExe, "golden", temp_file("example.json", kExample), "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("600000 of 600000 steps"), std::string::npos) << r.output;
  for (const char* f : {"nodes_final.csv", "elements_final.csv", "probe.csv", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
}

TEST(CliGolden, OverridesApplyFromTheCommandLine) {
  const std::string out = rheosim::testing::test_temp_dir() + "/cli_set";
  const auto r = run_argv({kExe, "golden", temp_file("example.json", kExample), "--set",
                           "time.dt_s=1e-5", "--set", "time.duration_s=0.5", "-q", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");  // quiet
  std::ifstream in(out + "/report.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_EQ(report["steps"], 50000);
  EXPECT_EQ(report["time"]["dt_s"], 1e-5);
}

TEST(CliGolden, BadInputExitsWithTwoAndNamesTheKey) {
  const std::string file = temp_file("example.json", kExample);
  auto r = run_argv({kExe, "golden", file, "--set", "time.dtt_s=1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("time.dtt_s: unknown key (did you mean 'dt_s'?)"), std::string::npos)
      << r.output;
  r = run_argv({kExe, "golden", file, "--set", "object.elements.0.c2=0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("object.elements[0]: c2 must be > 0"), std::string::npos) << r.output;
  r = run_argv({kExe, "golden", "/nonexistent.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot read '/nonexistent.json'"), std::string::npos) << r.output;
  r = run_argv({kExe, "golden", temp_file("broken.json", "{\"object\": ")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not valid JSON"), std::string::npos) << r.output;
  r = run_argv({kExe, "golden"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(CliGolden, FailedRunExitsWithOneAndSaysWhy) {
  const char* head_on =
      R"({"object": {"nodes": [{"x": [0,0,0], "v": [1,0,0], "mass": 1}, {"x": [0.1,0,0], "v": [-1,0,0], "mass": 1}],
    "elements": [{"nodes": [0,1], "k1": 0.001, "c1": 0.001, "c2": 0.001, "damper_share": 0.5}]},
    "time": {"dt_s": 1e-4, "duration_s": 1}, "limits": {"min_length_ratio": 0.5}})";
  const auto r = run_argv({kExe, "golden", temp_file("head_on.json", head_on)});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("run stopped: element 0 (points 0 -> 1) collapsed"), std::string::npos)
      << r.output;
}

TEST(CliGolden, EveryShippedScenarioIsAccepted) {
  const std::vector<std::string> scenarios = rheosim::testing::shipped_scenarios(kScenarios);
  for (const std::string& file : scenarios) {
    const auto r = run_argv({kExe, "golden", file, "-q", "--set", "time.duration_s=0.002"});
    EXPECT_EQ(r.exit_code, 0) << file << "\n" << r.output;
  }
  EXPECT_GE(scenarios.size(), 3u);
}

TEST(CliGolden, DefaultScenarioShowsReturnAndResidual) {
  // The indenter summary of a shipped scenario, run as a user would. The three runs are
  // independent processes: they run side by side (one thread each), which halves the time
  // this test takes on two cores without shortening any run.
  auto indenter_of = [](const std::string& name) {
    const std::string out = rheosim::testing::test_temp_dir() + "/cli_" + name;
    return std::async(std::launch::async, [name, out] {
      const auto r = run_argv({kExe, "golden", kScenarios + "/" + name + ".json", "-q", "--threads",
                               "1", "--out", out});
      EXPECT_EQ(r.exit_code, 0) << r.output;
      std::ifstream in(out + "/report.json");
      return nlohmann::json::parse(in)["indenter"];
    });
  };
  auto default_run = indenter_of("push_release");
  auto viscoelastic_run = indenter_of("push_release_viscoelastic");
  auto flowing_run = indenter_of("push_release_flowing");
  const auto ind = default_run.get();
  const double press = ind["max_displacement_m"], ret = ind["return_displacement_m"],
               residual = ind["residual_displacement_m"];
  // Rheological: a real share of the dent comes back and a real share stays.
  EXPECT_GT(ret, 0.2 * press);
  EXPECT_GT(residual, 0.2 * press);
  // The companions show the limits.
  const auto ve = viscoelastic_run.get();
  EXPECT_LT(ve["residual_displacement_m"].get<double>(),
            0.02 * ve["max_displacement_m"].get<double>());
  const auto fl = flowing_run.get();
  EXPECT_GT(fl["residual_displacement_m"].get<double>(),
            0.95 * fl["max_displacement_m"].get<double>());
}

}  // namespace

namespace {

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(CliGolden, ThreadCountChangesNoBitOfTheOutputs) {
  // 14^3 points give 23k elements, above the engine's threshold for threads; shuffled and
  // jittered, so the engine renumbers and reorders.
  const std::vector<std::string> common = {
      kExe,
      "golden",
      kScenarios + "/press_platen.json",
      "-q",
      "--set",
      "object.lattice.nx=14",
      "--set",
      "object.lattice.ny=14",
      "--set",
      "object.lattice.nz=14",
      "--set",
      "time.duration_s=0.0006",
      "--set",
      "object.lattice.randomize={\"seed\": 5, \"position_jitter\": 0.1,"
      " \"shuffle_elements\": true}"};
  std::string outputs[2];
  for (unsigned threads : {1u, 2u}) {
    const std::string out =
        rheosim::testing::test_temp_dir() + "/threads_" + std::to_string(threads);
    std::vector<std::string> args = common;
    args.insert(args.end(), {"--threads", std::to_string(threads), "--out", out});
    const auto r = run_argv(args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(out + "/report.json");
    const nlohmann::json report = nlohmann::json::parse(in);
    EXPECT_EQ(report["wall"]["threads"], threads);
    outputs[threads - 1] = file_text(out + "/nodes_final.csv") +
                           file_text(out + "/elements_final.csv") + file_text(out + "/probe.csv");
  }
  EXPECT_GT(outputs[0].size(), 100000u);
  EXPECT_TRUE(outputs[0] == outputs[1]) << "the outputs differ between 1 and 2 threads";
}

}  // namespace
