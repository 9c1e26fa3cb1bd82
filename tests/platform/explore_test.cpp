// Design-space exploration: sweep expansion and bookkeeping, resumption, failures, job lists,
// plots, the feasibility search, and the resource estimate.

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hw/resources/resource_model.hpp"
#include "platform/explore/plots.hpp"
#include "platform/explore/sweep_spec.hpp"
#include "sw/scenario/scenario_file.hpp"
#include "sw/util/format.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = RHEOSIM_EXE;

// A small, fast base: a 4x4x4 cube pressed at the top for a few milliseconds.
nlohmann::json small_base() {
  nlohmann::json doc = small_pressed_cube(0.002, 0.002);
  doc["check"] = {{"every_steps", 0}};
  return doc;
}

std::string write_sweep(const std::string& name, const nlohmann::json& sweep) {
  const std::string path = test_temp_dir() + "/" + name + ".json";
  std::ofstream(path) << sweep.dump(2);
  return path;
}

std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  return explore::read_csv_file(csv);
}

TEST(Sweep, CartesianProductAndListedPoints) {
  const std::string file =
      write_sweep("spec", {{"base", small_base()},
                           {"axes",
                            {{{"key", "accelerator.element_units"}, {"values", {2, 4, 8}}},
                             {{"keys", {"object.lattice.nx", "object.lattice.ny"}},
                              {"name", "n"},
                              {"values", {3, 5}}}}},
                           {"points",
                            {{{"partition", "hw-integrate"}},
                             {{"partition", "sw-integrate"}, {"bus.width_bytes", 32}}}}});
  const explore::SweepSpec spec = explore::read_sweep(file);
  const auto points = explore::expand_points(spec);
  ASSERT_EQ(points.size(), 2u * 3u * 2u);  // listed points crossed with the product of the axes
  // The last axis varies fastest; a linked axis sets all its keys.
  EXPECT_EQ(points[0].columns.back(), (std::pair<std::string, nlohmann::json>{"n", 3}));
  EXPECT_EQ(points[1].columns.back(), (std::pair<std::string, nlohmann::json>{"n", 5}));
  std::size_t nx = 0, ny = 0;
  for (const auto& [key, value] : points[1].settings)
    nx += key == "object.lattice.nx" && value == 5, ny += key == "object.lattice.ny" && value == 5;
  EXPECT_EQ(nx + ny, 2u);
  const auto& second = points[6].settings;  // the second listed point, first of its product
  EXPECT_NE(std::find(second.begin(), second.end(),
                      std::pair<std::string, nlohmann::json>{"partition", "sw-integrate"}),
            second.end());
  EXPECT_NE(std::find(second.begin(), second.end(),
                      std::pair<std::string, nlohmann::json>{"bus.width_bytes", 32}),
            second.end());
  std::set<std::string> ids;
  for (const auto& p : points)
    ids.insert(p.id);
  EXPECT_EQ(ids.size(), points.size()) << "every point has an identity of its own";
  // Identities depend on the settings only: the same file gives the same ids.
  EXPECT_EQ(explore::expand_points(explore::read_sweep(file))[5].id, points[5].id);
  // Bad specs name their key.
  try {
    explore::read_sweep(write_sweep(
        "empty_y",
        {{"base", small_base()},
         {"points", {{{"bus.width_bytes", 8}}}},
         {"plots",
          {{{"name", "p"}, {"title", "t"}, {"x", "a"}, {"y", nlohmann::json::array()}}}}}));
    ADD_FAILURE() << "a plot without y was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("plots[0].y"), std::string::npos) << e.what();
  }
  EXPECT_THROW(explore::read_sweep(write_sweep("none", {{"base", small_base()}})), ConfigError);
  EXPECT_THROW(explore::read_sweep(write_sweep(
                   "typo", {{"base", small_base()}, {"axis", nlohmann::json::object()}})),
               ConfigError);
}

TEST(Sweep, SetSectionReachesEveryPointsRun) {
  // `set` changes the base for all points: every run's own report must show it.
  const std::string file =
      write_sweep("set", {{"base", small_base()},
                          {"set", {{"accelerator.element_units", 3}, {"bus.width_bytes", 32}}},
                          {"axes", {{{"key", "accelerator.banks"}, {"values", {8, 16}}}}}});
  const std::string out = test_temp_dir() + "/set_out";
  const CommandResult r = run_argv({kExe, "sweep", file, "-q", "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = rows_of(out + "/results.csv");
  ASSERT_EQ(rows.size(), 3u);
  auto column = [&](const std::string& name) {
    const auto it = std::find(rows[0].begin(), rows[0].end(), name);
    EXPECT_NE(it, rows[0].end()) << "no column " << name;
    return static_cast<std::size_t>(it - rows[0].begin());
  };
  const std::size_t units = column("accelerator.element_units"), width = column("bus.width_bytes"),
                    banks = column("accelerator.banks");
  std::set<std::string> banks_seen;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][units], "3") << "point " << i;
    EXPECT_EQ(rows[i][width], "32") << "point " << i;
    banks_seen.insert(rows[i][banks]);
  }
  EXPECT_EQ(banks_seen, (std::set<std::string>{"8", "16"}));
}

TEST(Sweep, FailingPointIsRecordedAndTheRestComplete) {
#if defined(__SANITIZE_ADDRESS__)
  // A run that fails in its elements (a collapse) leaves stale poison on the main stack after
  // SystemC's coroutines ran, on stacks never announced to AddressSanitizer, which then aborts
  // in the report: the failing run's report is checked in the plain build.
  GTEST_SKIP() << "a failure after SystemC's coroutines is not followed by AddressSanitizer";
#endif
  // The middle point passes every check up front and stops while it runs: pressed ten times
  // the cube's height, its elements collapse.
  const std::string file = write_sweep(
      "failing",
      {{"base", small_base()},
       {"axes",
        {{{"key", "loads.0.path"},
          {"values",
           {{{0, 0}, {0.002, 0.0005}}, {{0, 0}, {0.001, 0.5}}, {{0, 0}, {0.002, 0.001}}}}}}}});
  const std::string out = test_temp_dir() + "/failing_out";
  const CommandResult r = run_argv({kExe, "sweep", file, "-q", "-j", "2", "--out", out});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("1 point(s) failed"), std::string::npos) << r.output;
  const auto rows = rows_of(out + "/results.csv");
  ASSERT_EQ(rows.size(), 4u);  // header and three points
  int ok = 0, failed = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][1] == "ok") ++ok;
    if (rows[i][1] == "error") {
      ++failed;
      EXPECT_NE(rows[i][2].find("element"), std::string::npos) << rows[i][2];
    }
  }
  EXPECT_EQ(ok, 2);
  EXPECT_EQ(failed, 1);
}

TEST(Sweep, KilledSweepResumesWithoutLosingOrRepeatingPoints) {
  nlohmann::json base = small_base();
  base["time"]["duration_s"] = 0.02;  // long enough to kill the sweep part way
  const std::string file = write_sweep(
      "resume",
      {{"base", base},
       {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 2, 3, 4, 5, 6, 7, 8}}}}}});
  const std::string out = test_temp_dir() + "/resume_out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kExe.c_str(), kExe.c_str(), "sweep", file.c_str(), "-q", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once at least two rows are in.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::size_t rows_before = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(out + "/results.csv")) rows_before = rows_of(out + "/results.csv").size() - 1;
    if (rows_before >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const auto killed = rows_of(out + "/results.csv");
  ASSERT_GE(killed.size(), 3u) << "no point finished before the kill";
  ASSERT_LT(killed.size(), 9u) << "the sweep finished before it could be killed";
  std::map<std::string, fs::file_time_type> finished;
  for (std::size_t i = 1; i < killed.size(); ++i) {
    ASSERT_EQ(killed[i].size(), killed[0].size()) << "a half-written row";
    EXPECT_EQ(killed[i][1], "ok");
    finished[killed[i][0]] = fs::last_write_time(out + "/points/" + killed[i][0] + "/report.json");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let orphans, if any, die
  const CommandResult again = run_argv({kExe, "sweep", file, "--out", out});
  ASSERT_EQ(again.exit_code, 0) << again.output;
  // A point whose run was already under way when the sweep was killed may finish on its own
  // (its process is not the sweep's to take down) and is then done too: at least the rows
  // written, and every point either reused or run, none twice.
  const std::size_t done_at = again.output.find(" already done, ");
  ASSERT_NE(done_at, std::string::npos) << again.output;
  const std::size_t number_at = again.output.rfind(' ', done_at - 1) + 1;
  const std::size_t already = std::stoul(again.output.substr(number_at, done_at - number_at));
  const std::size_t ran = std::stoul(again.output.substr(done_at + 15));
  EXPECT_GE(already, finished.size()) << again.output;
  EXPECT_EQ(already + ran, 8u) << again.output;
  const auto all = rows_of(out + "/results.csv");
  ASSERT_EQ(all.size(), 9u);
  std::set<std::string> ids;
  for (std::size_t i = 1; i < all.size(); ++i) {
    EXPECT_TRUE(ids.insert(all[i][0]).second) << "row repeated: " << all[i][0];
    EXPECT_EQ(all[i][1], "ok");
  }
  for (const auto& [id, written] : finished)
    EXPECT_EQ(fs::last_write_time(out + "/points/" + id + "/report.json"), written)
        << "point " << id << " ran again";
}

TEST(Sweep, JobListRunsElsewhereAndIsCollected) {
  const std::string file = write_sweep(
      "jobs",
      {{"base", small_base()}, {"axes", {{{"key", "bus.width_bytes"}, {"values", {8, 16, 32}}}}}});
  const std::string out = test_temp_dir() + "/jobs_out";
  const std::string list = test_temp_dir() + "/jobs.txt";
  ASSERT_EQ(run_argv({kExe, "sweep", file, "-q", "--out", out, "--emit-jobs", list}).exit_code, 0);
  const std::string commands = read_text(list);
  EXPECT_EQ(std::count(commands.begin(), commands.end(), '\n'), 3);
  EXPECT_FALSE(fs::exists(out + "/results.csv")) << "emitting jobs runs nothing";
  ASSERT_EQ(run_argv({"/bin/sh", list}).exit_code, 0);  // as GNU parallel or Slurm would
  const CommandResult collect = run_argv({kExe, "sweep", file, "--out", out});
  ASSERT_EQ(collect.exit_code, 0) << collect.output;
  EXPECT_NE(collect.output.find("3 already done, 0 run"), std::string::npos) << collect.output;
  EXPECT_EQ(rows_of(out + "/results.csv").size(), 4u);
}

TEST(Sweep, PlotsAreDrawnAndNonEmpty) {
  const std::string file =
      write_sweep("plots", {{"base", small_base()},
                            {"axes",
                             {{{"key", "accelerator.order"}, {"values", {"input", "colored"}}},
                              {{"key", "accelerator.element_units"}, {"values", {1, 4, 16}}}}},
                            {"plots",
                             {{{"name", "rate"},
                               {"title", "Step rate against units"},
                               {"x", "accelerator.element_units"},
                               {"y", "timing.steps_per_s"},
                               {"series", {"accelerator.order"}},
                               {"xlabel", "element units"},
                               {"ylabel", "steps per second [1/s]"},
                               {"logx", true}},
                              {{"name", "pareto"},
                               {"title", "Step rate against DSP blocks"},
                               {"x", "resources.dsp"},
                               {"y", "timing.steps_per_s"},
                               {"pareto", true}}}}});
  const std::string out = test_temp_dir() + "/plots_out";
  const CommandResult r = run_argv({kExe, "sweep", file, "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"rate", "pareto"}) {
    const std::string png = read_text(out + "/plots/" + name + ".png");
    const std::string svg = read_text(out + "/plots/" + name + ".svg");
    EXPECT_GT(png.size(), 2000u) << name;
    EXPECT_EQ(png.substr(1, 3), "PNG") << name;
    EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
    EXPECT_NE(svg.find("steps"), std::string::npos) << "labelled axes: " << name;
  }
  EXPECT_NE(read_text(out + "/plots/pareto.dat").find("# Pareto front"), std::string::npos);
}

TEST(Sweep, ParetoFrontKeepsOnlyUndominatedPoints) {
  const auto front =
      explore::pareto_front({{1, 1}, {2, 3}, {3, 2}, {4, 5}, {4, 4}, {5, 5}, {0.5, 0.5}});
  const std::vector<std::pair<double, double>> expected = {{0.5, 0.5}, {1, 1}, {2, 3}, {4, 5}};
  EXPECT_EQ(front, expected);
}

TEST(Feasibility, LargestLatticeMeetsTheDeadlineAndTheNextDoesNot) {
  nlohmann::json spec = {{"base", small_base()},
                         {"points", {{{"accelerator.element_units", 2}}}},
                         {"deadlines_hz", {1000}},
                         {"lattice_n", {{"min", 3}, {"max", 14}}},
                         {"cheapest_at_n", 4}};
  const std::string file = write_sweep("feasibility", spec);
  const std::string out = test_temp_dir() + "/feasibility_out";
  const CommandResult r = run_argv({kExe, "feasibility", file, "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out + "/feasibility.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  const auto& row = result["largest"][0];
  ASSERT_TRUE(row["largest_n"].is_number()) << row.dump(2);
  const int n = row["largest_n"];
  ASSERT_GT(n, 3) << "the search should find more than the smallest size";
  ASSERT_LT(n, 14) << "two element units cannot keep 14^3 in real time";
  EXPECT_EQ(row["next_n"], n + 1);
  // Check both verdicts independently with fresh runs of the sizes found.
  for (int size : {n, n + 1}) {
    nlohmann::json base = small_base();
    const auto again = run_rheosim(
        "run", base, "n" + std::to_string(size),
        {"accelerator.element_units=2", "object.lattice.nx=" + std::to_string(size),
         "object.lattice.ny=" + std::to_string(size), "object.lattice.nz=" + std::to_string(size),
         "host.haptic_rate_hz=1000", "time.duration_s=0.003"});
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(again.report["timing"]["meets_haptic_rate"].get<bool>(), size == n) << "n = " << size;
  }
  EXPECT_EQ(result["cheapest"][0]["rank"], 1);
  EXPECT_TRUE(result["cheapest"][0]["meets"].get<bool>());
}

TEST(Feasibility, EachRowNamesTheModelBehindItsTiming) {
  // An analytic configuration, the analytic model predicting an elastic design, and the
  // structural model timing it: each row says which.
  const nlohmann::json spec = {
      {"base", small_base()},
      {"points",
       {{{"accelerator.element_units", 2}},
        {{"accelerator.hazard_control", "elastic"}},
        {{"accelerator.hazard_control", "elastic"}, {"accelerator.model", "structural"}}}},
      {"deadlines_hz", {1000}},
      {"lattice_n", {{"min", 3}, {"max", 4}}},
      {"cheapest_at_n", 3}};
  const std::string out = test_temp_dir() + "/models_out";
  const CommandResult r =
      run_argv({kExe, "feasibility", write_sweep("models", spec), "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out + "/feasibility.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  ASSERT_EQ(result["largest"].size(), 3u);
  EXPECT_EQ(result["largest"][0]["timing_model"], "analytic");
  EXPECT_EQ(result["largest"][1]["timing_model"], "analytic (prediction)");
  EXPECT_EQ(result["largest"][2]["timing_model"], "structural");
  const auto table = explore::read_csv_file(out + "/cheapest.csv");
  const auto column =
      std::find(table[0].begin(), table[0].end(), "timing_model") - table[0].begin();
  ASSERT_LT(static_cast<std::size_t>(column), table[0].size());
  std::set<std::string> models;
  for (std::size_t i = 1; i < table.size(); ++i)
    models.insert(table[i][static_cast<std::size_t>(column)]);
  EXPECT_EQ(models, (std::set<std::string>{"analytic", "analytic (prediction)", "structural"}));
}

TEST(Feasibility, ListedConfigurationsMayDifferInTheirSettings) {
  const nlohmann::json spec = {
      {"base", small_base()},
      {"points", {{{"accelerator.element_units", 2}}, {{"accelerator.number_format", "float32"}}}},
      {"deadlines_hz", {1000}},
      {"lattice_n", {{"min", 3}, {"max", 5}}},
      {"cheapest_at_n", 3}};
  const std::string out = test_temp_dir() + "/mixed_out";
  const CommandResult r =
      run_argv({kExe, "feasibility", write_sweep("mixed", spec), "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto table = explore::read_csv_file(out + "/feasibility.csv");
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[0][0], "accelerator.element_units");
  EXPECT_EQ(table[0][1], "accelerator.number_format");
  EXPECT_EQ(table[1][0], "2");
  EXPECT_EQ(table[2][1], "float32");
  EXPECT_EQ(table[2][0], "") << "a setting a configuration does not have stays empty";
}

TEST(Feasibility, AMeshBaseRanksConfigurationsAtTheMesh) {
  // A mesh has a fixed size: no size search, every configuration judged at the mesh. Each
  // verdict is checked against a fresh run of that configuration at the deadline.
  const std::string bean = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/press_bean.json";
  const nlohmann::json spec = {
      {"base", bean},
      {"points", {{{"accelerator.element_units", 1}}, {{"accelerator.element_units", 16}}}},
      {"deadlines_hz", {50000}},
      {"periods", 2}};
  const std::string out = test_temp_dir() + "/mesh_feasibility_out";
  const CommandResult r = run_argv(
      {kExe, "feasibility", write_sweep("mesh_feasibility", spec), "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("for the base's mesh"), std::string::npos) << r.output;
  std::ifstream in(out + "/feasibility.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_EQ(result["object"], "mesh");
  EXPECT_TRUE(result["largest"].empty());
  EXPECT_TRUE(result["lattice_n"].is_null());
  ASSERT_EQ(result["cheapest"].size(), 2u);
  int met = 0;
  for (const auto& row : result["cheapest"]) {
    EXPECT_EQ(row["points"], 545);
    const nlohmann::json& c = row["configuration"];
    std::vector<std::string> sets = {"host.haptic_rate_hz=50000", "time.duration_s=4e-05",
                                     "check.every_steps=0"};
    for (auto it = c.begin(); it != c.end(); ++it)
      sets.push_back(it.key() + "=" + it.value().dump());
    const auto again = run_rheosim("run", load_scenario_document(bean, {}),
                                   "again" + std::to_string(row["rank"].get<int>()), sets);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(row["meets"], again.report["timing"]["meets_haptic_rate"]) << c.dump();
    met += row["meets"].get<bool>();
  }
  // A 50 kHz deadline is a 20 us period: four steps of the bean's dt = 5 us. One unit spends
  // 2965 cycles (15 us at 200 MHz) per step on the elements alone: it misses. 16 units take a
  // sixteenth of that per step: they meet it, and fit the device.
  EXPECT_EQ(met, 1);
  EXPECT_EQ(result["cheapest"][0]["configuration"]["accelerator.element_units"], 16);
  EXPECT_TRUE(result["cheapest"][0]["fits"].get<bool>());
  // A size range makes no sense for a mesh.
  nlohmann::json sized = spec;
  sized["lattice_n"] = {{"min", 3}, {"max", 5}};
  const CommandResult refused =
      run_argv({kExe, "feasibility", write_sweep("mesh_sized", sized), "--out", out + "2"});
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("lattice_n: the base's object is a mesh"), std::string::npos)
      << refused.output;
}

TEST(Sweep, TheMeshAgainstLatticeSweepComparesBothObjects) {
  const std::string out = test_temp_dir() + "/mesh_vs_lattice";
  const CommandResult r = run_argv(
      {kExe, "sweep", std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/sweep_mesh_vs_lattice.json",
       "-q", "-j", "2", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto table = rows_of(out + "/results.csv");
  ASSERT_EQ(table.size(), 13u);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(table[0].begin(), table[0].end(), name);
    EXPECT_NE(it, table[0].end()) << name;
    return static_cast<std::size_t>(it - table[0].begin());
  };
  std::map<std::string, int> kinds;
  for (std::size_t i = 1; i < table.size(); ++i) {
    EXPECT_EQ(table[i][column("status")], "ok");
    const std::string kind = table[i][column("object.kind")];
    ++kinds[kind];
    // About the same point count: 545 mesh nodes, 13 x 7 x 6 lattice points.
    EXPECT_EQ(table[i][column("lattice.nodes")], kind == "mesh" ? "545" : "546");
  }
  EXPECT_EQ(kinds, (std::map<std::string, int>{{"lattice", 6}, {"mesh", 6}}));
  // The mesh's spread of degrees reaches 22; the lattice's stops at 18.
  column("object.degree_histogram.22");
  column("object.degree_histogram.18");
}

TEST(Resources, AStreamedElementTableChargesOnlyTheLocalCapacity) {
  // Beyond element_capacity the table is streamed from DRAM each pass: its three local
  // memories (records of start, end, material and L; D; dD/dt, float64 words of 160, 64 and
  // 64 bits) hold the capacity, so they shrink by the blocks of the difference and nothing
  // else changes.
  const hw::CostTable costs = hw::CostTable::builtin();
  const hw::ObjectSize size{8000, 66120, 1, 18, 0};
  hw::AcceleratorConfig c;
  const hw::ResourceEstimate whole = hw::estimate_resources(c, size, costs);
  c.element_capacity = 1000;
  const hw::ResourceEstimate streamed = hw::estimate_resources(c, size, costs);
  const double b = costs.block_bits;
  auto blocks = [&](double elements) {
    return std::ceil(elements * 160 / b) + 2 * std::ceil(elements * 64 / b);
  };
  EXPECT_DOUBLE_EQ(whole.memories.block_ram_bits - streamed.memories.block_ram_bits,
                   (blocks(66120) - blocks(1000)) * b);
  EXPECT_EQ(whole.total.dsp, streamed.total.dsp);
  // A capacity above the table's size changes nothing.
  c.element_capacity = 70000;
  EXPECT_EQ(hw::estimate_resources(c, size, costs).memories.block_ram_bits,
            whole.memories.block_ram_bits);
}

TEST(Resources, AFiniteResultFifoIsChargedItsBlocks) {
  // F entries of an element's f e (three float64 words) and its two 32-bit point indices.
  const hw::CostTable costs = hw::CostTable::builtin();
  const hw::ObjectSize size{8000, 66120, 1, 18, 0};
  hw::AcceleratorConfig c;
  const double none = hw::estimate_resources(c, size, costs).memories.block_ram_bits;
  c.result_fifo_depth = 4096;
  const double deep = hw::estimate_resources(c, size, costs).memories.block_ram_bits;
  const double b = costs.block_bits;
  EXPECT_DOUBLE_EQ(deep - none, std::ceil(4096.0 * (3 * 64 + 64) / b) * b);
}

TEST(Resources, EstimateGrowsWithUnitsAndWordLength) {
  const hw::CostTable costs = hw::CostTable::builtin();
  const hw::ObjectSize size{8000, 66120, 1, 18, 0};
  hw::AcceleratorConfig c;
  double previous_dsp = 0, previous_lut = 0;
  for (std::uint32_t units : {1u, 2u, 4u, 8u, 16u, 32u}) {
    c.element_units = units;
    const hw::Resources r = hw::estimate_resources(c, size, costs).total;
    EXPECT_GT(r.dsp, previous_dsp) << units << " units";
    EXPECT_GT(r.lut, previous_lut) << units << " units";
    previous_dsp = r.dsp, previous_lut = r.lut;
  }
  c.element_units = 16;
  c.number_format = hw::NumberFormat::float32;
  const hw::Resources narrow = hw::estimate_resources(c, size, costs).total;
  c.number_format = hw::NumberFormat::float64;
  const hw::Resources wide = hw::estimate_resources(c, size, costs).total;
  EXPECT_GT(wide.dsp, narrow.dsp);
  EXPECT_GT(wide.lut, narrow.lut);
  EXPECT_GT(wide.ff, narrow.ff);
  EXPECT_GT(wide.block_ram_bits, narrow.block_ram_bits);
  // An element circuit is the kernel's operators at the table's prices.
  const auto ops = hw::element_circuit_operators();
  const auto& f64 = costs.operators.at("float64");
  c.element_units = 1;
  const hw::ResourceEstimate one = hw::estimate_resources(c, size, costs);
  EXPECT_DOUBLE_EQ(one.element_circuits.dsp,
                   ops.add * f64.at("add").dsp + ops.mul * f64.at("mul").dsp +
                       ops.div * f64.at("div").dsp + ops.sqrt * f64.at("sqrt").dsp +
                       ops.cmp * f64.at("cmp").dsp);
}

TEST(Resources, DeviceFitNamesTheLimitingResource) {
  const hw::CostTable costs = hw::CostTable::builtin();
  const hw::Resources& cap = costs.devices.at("xczu9eg");
  const hw::DeviceFit half =
      hw::fit_device({cap.dsp / 2, cap.lut / 4, cap.ff / 8, 0}, costs, "xczu9eg");
  EXPECT_TRUE(half.fits);
  EXPECT_EQ(half.limiting, "dsp");
  EXPECT_DOUBLE_EQ(half.worst, 0.5);
  const hw::DeviceFit over = hw::fit_device({0, cap.lut * 1.5, 0, 0}, costs, "xczu9eg");
  EXPECT_FALSE(over.fits);
  EXPECT_EQ(over.limiting, "lut");
  EXPECT_THROW(hw::fit_device({}, costs, "no-such-device"), std::invalid_argument);
}

TEST(Resources, CostTableFileOverridesTheBuiltIn) {
  const std::string path = test_temp_dir() + "/costs.json";
  std::ofstream(path)
      << R"({"operators": {"float64": {"mul": {"dsp": 4}}}, "devices": {"tiny": {"dsp": 10, "lut": 1000, "ff": 1000, "block_ram_bits": 1000}}})";
  const hw::CostTable t = hw::CostTable::from_file(path);
  EXPECT_EQ(t.operators.at("float64").at("mul").dsp, 4);
  EXPECT_EQ(t.operators.at("float64").at("mul").lut,
            hw::CostTable::builtin().operators.at("float64").at("mul").lut);
  EXPECT_EQ(t.devices.at("tiny").dsp, 10);
  std::ofstream(path) << R"({"operators": {"float64": {"mul": {"dsps": 4}}}})";
  try {
    hw::CostTable::from_file(path);
    FAIL() << "a typo in the cost table was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("operators.float64.mul.dsps"), std::string::npos)
        << e.what();
  }
}

// ------------------------------------------------------------------ plots that read at a glance

// A results.csv written here, drawn with one plot; the plot's script and data read back.
struct DrawnPlot {
  std::string script, data;
};
DrawnPlot draw_one(const std::string& name, const std::string& csv, explore::PlotSpec plot) {
  const std::string dir = test_temp_dir() + "/" + name;
  fs::create_directories(dir);
  std::ofstream(dir + "/results.csv") << csv;
  plot.name = name;
  if (plot.title.empty()) plot.title = name;
  const explore::PlotFiles files =
      explore::draw_plots({plot}, dir + "/results.csv", dir + "/plots");
  EXPECT_TRUE(files.failures.empty()) << files.failures.front();
  EXPECT_EQ(files.images.size(), 2u) << name;
  return {read_text(dir + "/plots/" + name + ".gp"), read_text(dir + "/plots/" + name + ".dat")};
}

// The numbers of a data block (gnuplot `index` i) of a .dat file, row by row.
std::vector<std::vector<double>> data_block(const std::string& data, std::size_t index) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(data);
  std::size_t block = 0;
  int blank = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) {
      if (++blank == 2) ++block, blank = 0;
      continue;
    }
    blank = 0;
    if (line[0] == '#' || block != index) continue;
    std::istringstream cells(line);
    std::vector<double> row;
    for (double v; cells >> v;)
      row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

TEST(Plots, EngineeringNotationAndLabelsWithUnits) {
  EXPECT_EQ(explore::engineering_text(1e-6, "m"), "1 µm");
  EXPECT_EQ(explore::engineering_text(2.5e3, "Hz"), "2.5 kHz");
  EXPECT_EQ(explore::engineering_text(2e-5, "s"), "20 µs");
  EXPECT_EQ(explore::engineering_text(999.96e-9, "m"), "1 µm");  // rounding carries
  EXPECT_EQ(explore::engineering_text(0.5, "m"), "500 mm");
  EXPECT_EQ(explore::engineering_text(42, "m"), "42 m");
  EXPECT_EQ(explore::engineering_text(5e4, ""), "50e3");
  EXPECT_EQ(explore::column_label("timing.step_latency_s"), "modelled step latency [s]");
  EXPECT_EQ(explore::column_label("max_abs_position_error_m"), "max abs position error [m]");
  EXPECT_EQ(explore::column_label("bus.bytes_per_step"), "bus traffic [bytes per step]");
  // A sweep's plot without labels gets these, not the raw column names.
  const nlohmann::json doc = {{"base", small_base()},
                              {"axes", {{{"key", "bus.width_bytes"}, {"values", {8, 16}}}}},
                              {"plots",
                               {{{"name", "latency"},
                                 {"title", "Step latency"},
                                 {"x", "bus.width_bytes"},
                                 {"y", "timing.step_latency_s"}}}}};
  const explore::SweepSpec spec = explore::read_sweep(write_sweep("labels", doc));
  ASSERT_EQ(spec.plots.size(), 1u);
  EXPECT_EQ(spec.plots[0].xlabel, "bus width [bytes per beat]");
  EXPECT_EQ(spec.plots[0].ylabel, "modelled step latency [s]");
}

// Step latencies of tens of µs are drawn in µs, the label says so, and the real-time line sits
// at dt, which the rows give as latency times dt / latency.
TEST(Plots, SecondsInMicrosecondsWithTheRealTimeLine) {
  const double dt = 2e-5;
  std::string csv = "status,bus.width_bytes,timing.step_latency_s,timing.realtime_factor\n";
  const std::vector<double> latencies = {8e-5, 4e-5, 3e-5, 2.5e-5};
  for (std::size_t i = 0; i < latencies.size(); ++i)
    csv += "ok," + std::to_string(8 << i) + "," + format_double(latencies[i]) + "," +
           format_double(dt / latencies[i]) + "\n";
  explore::PlotSpec plot;
  plot.x = "bus.width_bytes";
  plot.y = {"timing.step_latency_s"};
  plot.xlabel = "bus width [bytes per beat]";
  plot.ylabel = "modelled step latency [s]";
  const DrawnPlot p = draw_one("seconds", csv, plot);
  EXPECT_NE(p.script.find("set ylabel 'modelled step latency [µs]'"), std::string::npos)
      << p.script;
  const auto rows = data_block(p.data, 0);
  ASSERT_EQ(rows.size(), latencies.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_NEAR(rows[i][1], latencies[i] * 1e6, 1e-9) << i;
  EXPECT_NE(p.script.find("set arrow from graph 0, first 20 to graph 1, first 20 nohead"),
            std::string::npos)
      << p.script;
  EXPECT_NE(p.script.find("dt = 20 µs'"), std::string::npos) << p.script;
  // The line lies below every latency: the y range reaches down to it.
  const std::size_t range = p.script.find("set yrange [");
  ASSERT_NE(range, std::string::npos) << p.script;
  EXPECT_LT(std::strtod(p.script.c_str() + range + 12, nullptr), 20.0) << p.script;
}

// A resource axis gets the device's capacity (the estimate over its utilisation), named by the
// device, whose name is written as a single-quoted gnuplot string whatever it holds.
TEST(Plots, ResourceAxisShowsTheDeviceLimit) {
  std::string csv =
      "status,resources.dsp,resources.fit.utilization.dsp,resources.fit.device,"
      "timing.steps_per_s\n";
  for (double dsp : {684.0, 1368.0, 3420.0})
    csv += "ok," + format_double(dsp) + "," + format_double(dsp / 6840) + ",\"x`touch pwned`'y\"," +
           format_double(dsp * 100) + "\n";
  explore::PlotSpec plot;
  plot.x = "resources.dsp";
  plot.y = {"timing.steps_per_s"};
  plot.pareto = true;
  const DrawnPlot p = draw_one("device", csv, plot);
  EXPECT_NE(p.script.find("set arrow from first 6840, graph 0 to first 6840, graph 1 nohead"),
            std::string::npos)
      << p.script;
  EXPECT_NE(p.script.find("set label 'x`touch pwned`''y: 6840 DSP blocks'"), std::string::npos)
      << p.script;
  EXPECT_NE(p.script.find("set xrange ["), std::string::npos) << "the limit lies beyond the data";
  EXPECT_FALSE(fs::exists(test_temp_dir() + "/device/plots/pwned"));
  EXPECT_FALSE(fs::exists("pwned"));
}

// Two series with the same points: each has its own marker and size, and the later one says in
// the key that it coincides with the earlier.
TEST(Plots, CoincidingSeriesStayVisible) {
  std::string csv = "status,accelerator.order,accelerator.element_units,timing.steps_per_s\n";
  for (const char* order : {"input", "colored", "other"})
    for (int units : {1, 4, 16})
      csv += std::string("ok,") + order + "," + std::to_string(units) + "," +
             std::to_string(std::string(order) == "other" ? 7 * units : 1000 * units) + "\n";
  explore::PlotSpec plot;
  plot.x = "accelerator.element_units";
  plot.y = {"timing.steps_per_s"};
  plot.series = {"accelerator.order"};
  const DrawnPlot p = draw_one("coincide", csv, plot);
  EXPECT_NE(p.script.find("pt 7 ps 1.5 title 'order = input'"), std::string::npos) << p.script;
  EXPECT_NE(p.script.find("pt 5 ps 1.25 title 'order = colored (coincides with order = input)'"),
            std::string::npos)
      << p.script;
  EXPECT_NE(p.script.find("title 'order = other'"), std::string::npos) << p.script;
  EXPECT_EQ(p.script.find("order = other (coincides"), std::string::npos) << p.script;
  EXPECT_NE(p.script.find("with linespoints"), std::string::npos) << "a curve along the axis";
}

// Independent runs are points: a series with two runs at one x is not joined, nor is a plot
// marked as a scatter; the marked rows (the answer) are circled with their label, and the
// statuses asked for are drawn.
TEST(Plots, IndependentRunsAreNotJoinedAndTheAnswerIsMarked) {
  const std::string csv =
      "evaluation,status,meets,bits,error_m\n"
      "a,ok,true,300,1e-9\nb,ok,true,300,2e-9\nc,stopped,false,200,3e-6\nd,ok,true,250,5e-7\n"
      "e,error,false,100,1\n";
  explore::PlotSpec plot;
  plot.x = "bits";
  plot.y = {"error_m"};
  plot.series = {"meets"};
  plot.statuses = {"ok", "stopped"};
  plot.marked_column = "evaluation";
  plot.marked_value = "d";
  plot.marked_label = "answer: 250 bits";
  const DrawnPlot p = draw_one("scatter", csv, plot);
  EXPECT_EQ(p.script.find("linespoints"), std::string::npos) << p.script;
  EXPECT_NE(p.script.find("index 2 using 1:2 with points pt 6 ps 3.5 lw 2.5 lc rgb 'black' "
                          "title 'answer: 250 bits'"),
            std::string::npos)
      << p.script;
  EXPECT_EQ(data_block(p.data, 0).size(), 3u);                                        // a, b, d
  EXPECT_EQ(data_block(p.data, 1), (std::vector<std::vector<double>>{{200, 3e-6}}));  // c
  EXPECT_EQ(data_block(p.data, 2), (std::vector<std::vector<double>>{{250, 5e-7}}));  // d
  // One run per x, but marked as a scatter: still points.
  const std::string distinct = "status,bits,error_m\nok,100,1e-3\nok,200,1e-6\nok,300,1e-9\n";
  explore::PlotSpec scatter;
  scatter.x = "bits";
  scatter.y = {"error_m"};
  EXPECT_NE(draw_one("curve", distinct, scatter).script.find("linespoints"), std::string::npos);
  scatter.scatter = true;
  EXPECT_EQ(draw_one("points", distinct, scatter).script.find("linespoints"), std::string::npos);
}

}  // namespace
}  // namespace rheosim::testing
