// Design-space exploration: sweep expansion and bookkeeping, resumption, failures, job lists,
// plots, the feasibility search, and the resource estimate.

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hw/resources/resource_model.hpp"
#include "platform/explore/plots.hpp"
#include "platform/explore/sweep_spec.hpp"
#include "sw/scenario/scenario_file.hpp"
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
  const CommandResult r = run_command(kExe + " sweep " + file + " -q -j 2 --out " + out);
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
  const CommandResult r = run_command(kExe + " sweep " + file + " -q -j 2 --out " + out);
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
  const CommandResult again = run_command(kExe + " sweep " + file + " --out " + out);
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
  ASSERT_EQ(
      run_command(kExe + " sweep " + file + " -q --out " + out + " --emit-jobs " + list).exit_code,
      0);
  const std::string commands = read_text(list);
  EXPECT_EQ(std::count(commands.begin(), commands.end(), '\n'), 3);
  EXPECT_FALSE(fs::exists(out + "/results.csv")) << "emitting jobs runs nothing";
  ASSERT_EQ(run_command("sh " + list).exit_code, 0);  // as GNU parallel or Slurm would
  const CommandResult collect = run_command(kExe + " sweep " + file + " --out " + out);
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
  const CommandResult r = run_command(kExe + " sweep " + file + " -j 2 --out " + out);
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
  const CommandResult r = run_command(kExe + " feasibility " + file + " -j 2 --out " + out);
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
      run_command(kExe + " feasibility " + write_sweep("models", spec) + " -j 2 --out " + out);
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
      run_command(kExe + " feasibility " + write_sweep("mixed", spec) + " -j 2 --out " + out);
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
  const CommandResult r = run_command(kExe + " feasibility " +
                                      write_sweep("mesh_feasibility", spec) + " -j 2 --out " + out);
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
  const CommandResult refused = run_command(
      kExe + " feasibility " + write_sweep("mesh_sized", sized) + " --out " + out + "2");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("lattice_n: the base's object is a mesh"), std::string::npos)
      << refused.output;
}

TEST(Sweep, TheMeshAgainstLatticeSweepComparesBothObjects) {
  const std::string out = test_temp_dir() + "/mesh_vs_lattice";
  const CommandResult r = run_command(kExe + " sweep " + std::string(RHEOSIM_SOURCE_DIR) +
                                      "/scenarios/sweep_mesh_vs_lattice.json -q -j 2 --out " + out);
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

}  // namespace
}  // namespace rheosim::testing
