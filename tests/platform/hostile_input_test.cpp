// Hostile and careless input: nothing a user string holds reaches a shell; every
// resource is bounded and an input beyond a bound is refused with exit status 2 naming the
// culprit, within seconds; sweeps and searches are validated before anything runs and lock
// their output; feasibility verdicts are honest; outputs survive a full disk.

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "platform/explore/plots.hpp"
#include "platform/explore/sweep_spec.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kExe = RHEOSIM_EXE;

// A small, fast base: a 4x4x4 cube pressed at the top for a few milliseconds.
nlohmann::json small_base() {
  nlohmann::json doc = small_pressed_cube(0.002, 0.002);
  doc["check"] = {{"every_steps", 0}};
  return doc;
}

std::string write_json(const std::string& name, const nlohmann::json& doc) {
  const std::string path = test_temp_dir() + "/" + name + ".json";
  std::ofstream(path) << doc.dump(2);
  return path;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = test_temp_dir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// rheosim with `args`, no shell in between, and how long it took.
struct Timed {
  CommandResult result;
  double seconds = 0;
};
Timed rheosim(std::vector<std::string> args) {
  args.insert(args.begin(), kExe);
  const auto start = Clock::now();
  Timed t;
  t.result = run_argv(args);
  t.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return t;
}

bool have_gnuplot() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((dir + "/gnuplot").c_str(), X_OK) == 0) return true;
  return false;
}

std::size_t entries_in(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

// Every file under `dir` whose name marks a temporary or partial write.
std::vector<std::string> leftovers(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (contains(name, ".tmp") || contains(name, ".partial")) found.push_back(name);
  }
  return found;
}

// ---------------------------------------------------------------------------- never a shell

TEST(NeverAShell, PlotStringsAreDrawnAsTextAndNeverRun) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string marks = test_temp_dir();
  auto mark = [&](const std::string& name) { return marks + "/ran_" + name; };
  // gnuplot runs `...` inside double quotes, and a newline ends its command.
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 4}}}}},
      {"points", {{{"description", "d `touch " + mark("series") + "`"}}}},
      {"plots",
       {{{"name", "rate"},
         {"title", "rate `touch " + mark("title") + "`\nsystem('touch " + mark("newline") + "')"},
         {"x", "accelerator.element_units"},
         {"y", "timing.steps_per_s"},
         {"series", {"description"}},
         {"xlabel", "units \" `touch " + mark("xlabel") + "` ' quote"},
         {"ylabel", "rate $(touch " + mark("ylabel") + ") \\"},
         {"reference_y", 1000},
         {"reference_label", "`touch " + mark("label") + "`"}}}}};
  const std::string out = test_temp_dir() + "/plot_strings_out";
  const Timed t = rheosim({"sweep", write_json("plot_strings", sweep), "-q", "--out", out});
  ASSERT_EQ(t.result.exit_code, 0) << t.result.output;
  for (const char* name : {"series", "title", "newline", "xlabel", "ylabel", "label"})
    EXPECT_FALSE(fs::exists(mark(name))) << "gnuplot ran a command from the " << name;
  EXPECT_GT(fs::file_size(out + "/plots/rate.png"), 2000u) << "the plot is drawn all the same";
  // The strings are there, as text: in gnuplot's single quotes, where a quote is doubled (as
  // one in the temporary directory's path would be).
  const std::string script = read_text(out + "/plots/rate.gp");
  std::string title = "`touch " + mark("title") + "`";
  for (std::size_t at = 0; (at = title.find('\'', at)) != std::string::npos; at += 2)
    title.insert(at, 1, '\'');
  EXPECT_TRUE(contains(script, title)) << script;
  EXPECT_TRUE(contains(read_text(out + "/plots/rate.svg"), "touch")) << "the title is shown";
}

TEST(NeverAShell, OutDirectoryIsAPathNotACommand) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string mark = test_temp_dir() + "/ran_out";
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 4}}}}},
      {"plots",
       {{{"name", "rate"},
         {"title", "t"},
         {"x", "accelerator.element_units"},
         {"y", "timing.steps_per_s"}}}}};
  const std::string out =
      test_temp_dir() + "/o $(touch " + mark + ") `touch " + mark + "` \" ; touch " + mark;
  const Timed t = rheosim({"sweep", write_json("out_path", sweep), "-q", "--out", out});
  ASSERT_EQ(t.result.exit_code, 0) << t.result.output;
  EXPECT_FALSE(fs::exists(mark)) << "the --out path was run as a command";
  EXPECT_TRUE(fs::exists(out + "/plots/rate.png")) << "the plot lands in the directory named";
}

TEST(NeverAShell, EmittedJobsAreOneLinePerPointWhateverTheyHold) {
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 2}}}}},
      {"points", {{{"description", "it's \"quoted\"\nand two lines"}}}}};
  const std::string file = write_json("jobs", sweep);
  // A directory name with a line break, quotes and shell syntax in it.
  const std::string out = test_temp_dir() + "/jobs\nout 'x' $(false) `false`";
  const std::string list = test_temp_dir() + "/jobs.txt";
  const Timed t = rheosim({"sweep", file, "-q", "--out", out, "--emit-jobs", list});
  ASSERT_EQ(t.result.exit_code, 0) << t.result.output;
  const std::string commands = read_text(list);
  ASSERT_EQ(std::count(commands.begin(), commands.end(), '\n'), 2) << commands;
  // The Slurm recipe: each line on its own, given to sh. (The line number and the list's path
  // reach the outer shell as its positional parameters, not in its script.)
  for (int line = 1; line <= 2; ++line) {
    const CommandResult r = run_argv(
        {"/bin/sh", "-c", "sed -n \"${1}p\" \"$2\" | sh", "sh", std::to_string(line), list});
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  const Timed collect = rheosim({"sweep", file, "-q", "--out", out});
  ASSERT_EQ(collect.result.exit_code, 0) << collect.result.output;
  const auto rows = explore::read_csv_file(out + "/results.csv");
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t r = 1; r < rows.size(); ++r)
    EXPECT_EQ(rows[r][1], "ok") << "the job ran as written";
}

TEST(NeverAShell, KeyWithALineBreakIsRefusedNotEmitted) {
  const std::string mark = test_temp_dir() + "/ran_key";
  const nlohmann::json sweep = {{"base", small_base()},
                                {"points", {{{"time.duration_s\ntouch " + mark + " #", 0.002}}}}};
  const std::string list = test_temp_dir() + "/key_jobs.txt";
  const std::string out = test_temp_dir() + "/key_out";
  const Timed t =
      rheosim({"sweep", write_json("key", sweep), "-q", "--out", out, "--emit-jobs", list});
  EXPECT_EQ(t.result.exit_code, 2) << t.result.output;
  EXPECT_TRUE(contains(t.result.output, "unknown key")) << t.result.output;
  EXPECT_FALSE(fs::exists(list)) << "a refused sweep emits nothing";
  if (fs::exists(list)) run_argv({"/bin/sh", "-c", "sed -n 2p \"$1\" | sh", "sh", list});
  EXPECT_FALSE(fs::exists(mark));
}

// ----------------------------------------------------------------------- bounded resources

TEST(Bounded, DeepNestingIsRefusedNotACrash) {
  const std::string deep = std::string(70000, '[') + std::string(70000, ']');
  nlohmann::json scenario = small_base();
  std::string text = scenario.dump();
  text.insert(1, "\"description\": " + deep + ", ");
  const Timed file = rheosim({"golden", write_text("deep.json", text), "-q"});
  EXPECT_EQ(file.result.exit_code, 2) << file.result.output.substr(0, 500);
  EXPECT_TRUE(contains(file.result.output, "nested deeper than 64 levels"))
      << file.result.output.substr(0, 500);
  EXPECT_TRUE(contains(file.result.output, "deep.json")) << file.result.output.substr(0, 500);
  // The same as a --set value (kept under Linux's 128 KiB for one argument).
  const std::string value = std::string(50000, '[') + std::string(50000, ']');
  const Timed set = rheosim(
      {"golden", write_json("shallow", small_base()), "-q", "--set", "description=" + value});
  EXPECT_EQ(set.result.exit_code, 2) << set.result.output.substr(0, 500);
  EXPECT_TRUE(contains(set.result.output, "--set 'description=[[[")) << set.result.output;
  EXPECT_LT(set.result.output.size(), 1000u) << "the value is summarized, not repeated";
  // And in a sweep file.
  std::string sweep = nlohmann::json({{"base", small_base()}}).dump();
  sweep.insert(1, "\"points\": [{\"description\": " + deep + "}], ");
  const Timed s = rheosim({"sweep", write_text("deep_sweep.json", sweep), "-q", "--out",
                           test_temp_dir() + "/deep_out"});
  EXPECT_EQ(s.result.exit_code, 2) << s.result.output.substr(0, 500);
  EXPECT_TRUE(contains(s.result.output, "nested deeper")) << s.result.output.substr(0, 500);
}

TEST(Bounded, LatticeBeyondTheMemoryLimitIsRefusedBeforeAllocating) {
  const std::string base = write_json("base", small_base());
  auto cube = [](int n) {
    const std::string s = std::to_string(n);
    return std::vector<std::string>{"--set", "object.lattice.nx=" + s,
                                    "--set", "object.lattice.ny=" + s,
                                    "--set", "object.lattice.nz=" + s};
  };
  auto with = [&](std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  // 368^3 for the golden model and 300^3 for the co-simulation need tens of GiB.
  for (const auto& [command, n] : {std::pair<std::string, int>{"golden", 368}, {"run", 300}}) {
    const Timed t = rheosim(with({command, base, "-q", "--max-memory-mb", "4096"}, cube(n)));
    EXPECT_EQ(t.result.exit_code, 2) << command << ": " << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "object.lattice")) << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "MiB")) << "the estimate is given: " << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "4096 MiB")) << "and the limit: " << t.result.output;
    EXPECT_LT(t.seconds, 5.0) << command << " took " << t.seconds << " s to refuse";
  }
  // The option moves the limit both ways: a 12^3 cube needs a few MiB.
  const Timed low = rheosim(with({"golden", base, "-q", "--max-memory-mb", "1"}, cube(12)));
  EXPECT_EQ(low.result.exit_code, 2) << low.result.output;
  EXPECT_TRUE(contains(low.result.output, "--max-memory-mb")) << low.result.output;
  const Timed high = rheosim(with(
      {"golden", base, "-q", "--max-memory-mb", "1000", "--set", "time.duration_s=0"}, cube(12)));
  EXPECT_EQ(high.result.exit_code, 0) << high.result.output;
}

TEST(Bounded, LatticeBeyondAvailableMemoryIsRefusedByDefault) {
  std::ifstream meminfo("/proc/meminfo");
  double available_kib = 0;
  for (std::string name; meminfo >> name;) {
    double v = 0;
    meminfo >> v;
    if (name == "MemAvailable:") available_kib = v;
    meminfo.ignore(64, '\n');
  }
  // 368^3 needs well over 40 GiB (49.8 million points, 442 million elements).
  if (available_kib <= 0 || available_kib > 40.0 * 1024 * 1024)
    GTEST_SKIP() << "this machine might hold a 368^3 lattice";
  const Timed t =
      rheosim({"golden", write_json("base", small_base()), "-q", "--set", "object.lattice.nx=368",
               "--set", "object.lattice.ny=368", "--set", "object.lattice.nz=368"});
  EXPECT_EQ(t.result.exit_code, 2) << t.result.output;
  EXPECT_TRUE(contains(t.result.output, "available")) << t.result.output;
  EXPECT_LT(t.seconds, 5.0);
}

TEST(Bounded, HardwareSettingsOutsideTheirRangesAreRefused) {
  const std::string base = write_json("base", small_base());
  for (const std::string set :
       {"accelerator.adder_latency_cycles=4e9", "accelerator.pipeline_depth_cycles=100000",
        "accelerator.node_update_latency_cycles=1e6", "accelerator.clock_hz=1e300",
        "accelerator.clock_hz=1", "bus.clock_hz=1e-300", "bus.latency_cycles=1e9",
        "bus.width_bytes=1e9", "dram.read_latency_ns=1e300", "dram.write_latency_ns=1e300",
        "host.clock_hz=1e300", "host.haptic_rate_hz=1e-9", "host.quantum_s=1e300",
        "host.cycles_per_op=1e300", "trace.window_s=1e300"}) {
    // timeout: today the first of these hangs for hours.
    const CommandResult r = run_argv({"timeout", "20", kExe, "run", base, "-q", "--set", set});
    EXPECT_EQ(r.exit_code, 2) << set << ": " << r.output;
    EXPECT_TRUE(contains(r.output, set.substr(0, set.find('=')) + ": must be in ["))
        << set << ": " << r.output;
  }
}

TEST(Bounded, TimingWorkStaysSmallAtTheTopOfTheLatencyRange) {
  // Input order hazards on every element: the timing model's worst case grows with the adder
  // latency, which the range caps.
  const auto start = Clock::now();
  const Timed t =
      rheosim({"run", write_json("base", small_base()), "-q", "--set",
               "accelerator.adder_latency_cycles=1024", "--set", "accelerator.order=input", "--set",
               "accelerator.pipeline_depth_cycles=1024", "--set",
               "accelerator.node_update_latency_cycles=1024"});
  EXPECT_EQ(t.result.exit_code, 0) << t.result.output;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 20.0);
}

TEST(Bounded, NonRegularAndHugeFilesAreRefused) {
  const std::string dir = test_temp_dir();
  const std::string fifo = dir + "/fifo.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const std::string huge = dir + "/huge.json";
  { std::ofstream(huge) << "{"; }
  fs::resize_file(huge, std::uintmax_t{65} << 20);  // sparse: costs no disk
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"/dev/zero", "not a regular file"},
      {fifo, "not a regular file"},
      {dir, "is a directory"},
      {huge, "more than a configuration file may hold (64 MiB)"}};
  for (const auto& [file, message] : cases) {
    for (const char* command : {"golden", "sweep"}) {
      // timeout: today /dev/zero is read until memory runs out and a FIFO waits for a writer.
      const CommandResult r =
          run_argv({"timeout", "5", kExe, command, file, "-q", "--out", dir + "/file_out"});
      EXPECT_EQ(r.exit_code, 2) << command << " " << file << ": " << r.output;
      EXPECT_TRUE(contains(r.output, message)) << command << " " << file << ": " << r.output;
    }
  }
  // As a sweep's base, too.
  const Timed base =
      rheosim({"sweep", write_json("fifo_base", {{"base", fifo}, {"points", {{{"name", "x"}}}}}),
               "-q", "--out", dir + "/fifo_out"});
  EXPECT_EQ(base.result.exit_code, 2) << base.result.output;
  EXPECT_TRUE(contains(base.result.output, "not a regular file")) << base.result.output;
}

TEST(Bounded, RoundedIntervalsThatWouldOverflowAreRefused) {
  const std::string base = write_json("base", small_base());
  const Timed probe = rheosim({"golden", base, "-q", "--set", "output.probe_interval_s=1e300"});
  EXPECT_EQ(probe.result.exit_code, 2) << probe.result.output;
  EXPECT_TRUE(contains(probe.result.output, "output.probe_interval_s")) << probe.result.output;
  // A 1 s haptic period of 1e-20 s steps is 1e20 steps: more than an integer holds.
  const Timed haptic = rheosim({"run", base, "-q", "--set", "time.duration_s=0", "--set",
                                "time.dt_s=1e-20", "--set", "host.haptic_rate_hz=1"});
  EXPECT_EQ(haptic.result.exit_code, 2) << haptic.result.output;
  EXPECT_TRUE(contains(haptic.result.output, "host.haptic_rate_hz")) << haptic.result.output;
}

// ---------------------------------------------------------------------------------- sweeps

TEST(SweepInput, WholeNumbersWrittenAsDecimalsAreOnePoint) {
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {4, 4.0, 8, 8.0}}}}}};
  const std::string file = write_json("whole", sweep);
  std::set<std::string> ids;
  for (const auto& p : explore::expand_points(explore::read_sweep(file)))
    ids.insert(p.id);
  EXPECT_EQ(ids.size(), 2u);
  const std::string out = test_temp_dir() + "/whole_out";
  const Timed t = rheosim({"sweep", file, "-q", "--out", out});
  ASSERT_EQ(t.result.exit_code, 0) << t.result.output;
  EXPECT_EQ(explore::read_csv_file(out + "/results.csv").size(), 3u);
  EXPECT_EQ(entries_in(out + "/points"), 2u);
}

TEST(SweepInput, HugeValueIsRefusedUpFrontAndSummarized) {
  const nlohmann::json sweep = {{"base", small_base()},
                                {"points", {{{"description", std::string(200000, 'x')}}}}};
  const std::string out = test_temp_dir() + "/huge_out";
  const Timed t = rheosim({"sweep", write_json("huge_value", sweep), "-q", "--out", out});
  EXPECT_EQ(t.result.exit_code, 2) << t.result.output.substr(0, 400);
  EXPECT_TRUE(contains(t.result.output, "description")) << t.result.output.substr(0, 400);
  EXPECT_TRUE(contains(t.result.output, "bytes")) << t.result.output.substr(0, 400);
  EXPECT_LT(t.result.output.size(), 1000u) << "the value is summarized, not repeated";
  EXPECT_EQ(entries_in(out + "/points"), 0u);
}

TEST(SweepInput, EveryPointIsValidatedBeforeAnyRuns) {
  struct Case {
    const char* name;
    nlohmann::json sweep;
    const char* culprit;
  };
  nlohmann::json bad_base = small_base();
  bad_base["time"]["dt_s"] = -1;
  const std::vector<Case> cases = {
      {"value",
       {{"base", small_base()},
        {"axes", {{{"key", "accelerator.element_units"}, {"values", {2, 4, 0}}}}}},
       "accelerator.element_units"},
      {"typo_in_set",
       {{"base", small_base()},
        {"set", {{"accelerator.ordr", "input"}}},
        {"axes", {{{"key", "accelerator.element_units"}, {"values", {2, 4}}}}}},
       "accelerator.ordr: unknown key (did you mean 'order'?)"},
      {"typo_in_point",
       {{"base", small_base()}, {"points", {{{"bus.width_bytes", 8}}, {{"bus.widht_bytes", 8}}}}},
       "bus.widht_bytes: unknown key"},
      {"base", {{"base", bad_base}, {"points", {{{"bus.width_bytes", 8}}}}}, "time.dt_s"},
      {"rk4_on_hardware",
       {{"base", small_base()}, {"points", {{{"time.integrator", "rk4"}}}}},
       "time.integrator"}};
  for (const Case& c : cases) {
    const std::string out = test_temp_dir() + "/validate_" + c.name;
    const Timed t = rheosim({"sweep", write_json(c.name, c.sweep), "-q", "--out", out});
    EXPECT_EQ(t.result.exit_code, 2) << c.name << ": " << t.result.output;
    EXPECT_TRUE(contains(t.result.output, c.culprit)) << c.name << ": " << t.result.output;
    EXPECT_EQ(entries_in(out + "/points"), 0u) << c.name << ": nothing ran";
  }
  // A feasibility search as well.
  const nlohmann::json search = {{"base", small_base()},
                                 {"points", {{{"accelerator.element_unit", 2}}}},
                                 {"deadlines_hz", {1000}},
                                 {"lattice_n", {{"min", 3}, {"max", 5}}}};
  const std::string out = test_temp_dir() + "/validate_feasibility";
  const Timed t = rheosim({"feasibility", write_json("search_typo", search), "-q", "--out", out});
  EXPECT_EQ(t.result.exit_code, 2) << t.result.output;
  EXPECT_TRUE(contains(t.result.output, "accelerator.element_unit: unknown key"))
      << t.result.output;
  EXPECT_EQ(entries_in(out + "/evaluations"), 0u);
}

TEST(SweepInput, HugeSweepIsRefusedUnlessAskedAndCreatesNothing) {
  std::vector<int> thousand(1000);
  for (int i = 0; i < 1000; ++i)
    thousand[static_cast<std::size_t>(i)] = i + 1;
  const nlohmann::json sweep = {{"base", small_base()},
                                {"axes",
                                 {{{"key", "accelerator.element_units"}, {"values", thousand}},
                                  {{"key", "accelerator.banks"}, {"values", thousand}}}}};
  const std::string out = test_temp_dir() + "/million_out";
  // timeout: today this creates half a million folders a minute before running any point.
  const auto start = Clock::now();
  const CommandResult r =
      run_argv({"timeout", "20", kExe, "sweep", write_json("million", sweep), "-q", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "1000000 points")) << r.output;
  EXPECT_TRUE(contains(r.output, "--max-points")) << r.output;
  EXPECT_EQ(entries_in(out + "/points"), 0u);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 10.0);
}

TEST(SweepInput, PointFoldersAppearWhenTheirPointsStart) {
  nlohmann::json base = small_base();
  base["time"]["duration_s"] = 0.02;
  const nlohmann::json sweep = {
      {"base", base},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 2, 3, 4, 5, 6, 7, 8}}}}}};
  const std::string file = write_json("lazy", sweep);
  const std::string out = test_temp_dir() + "/lazy_out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kExe.c_str(), kExe.c_str(), "sweep", file.c_str(), "-q", "-j", "1", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Once the first point is in, at most that one and the one running have folders.
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  std::size_t rows = 0;
  while (Clock::now() < deadline && rows < 1) {
    if (fs::exists(out + "/results.csv"))
      rows = explore::read_csv_file(out + "/results.csv").size() - 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::size_t folders = entries_in(out + "/points");
  const auto done = explore::read_csv_file(out + "/results.csv").size() - 1;
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_GE(done, 1u) << "no point finished";
  ASSERT_LT(done, 8u) << "the sweep finished before it could be looked at";
  EXPECT_LE(folders, done + 2) << "folders of points that have not started";
}

TEST(SweepInput, SecondSweepIntoTheSameOutIsRefusedNamingTheHolder) {
  nlohmann::json base = small_base();
  base["time"]["duration_s"] = 0.02;
  const nlohmann::json sweep = {
      {"base", base},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 2, 3, 4, 5, 6, 7, 8}}}}}};
  const std::string file = write_json("locked", sweep);
  const std::string out = test_temp_dir() + "/locked_out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kExe.c_str(), kExe.c_str(), "sweep", file.c_str(), "-q", "-j", "1", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the first sweep holds the directory (its lock names it).
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline && !contains(read_text(out + "/.lock"), "pid"))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const Timed second = rheosim({"sweep", file, "-q", "--out", out});
  int status = 0;
  const bool first_still_running = waitpid(pid, &status, WNOHANG) == 0;
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(first_still_running) << "the first sweep ended before the second started";
  EXPECT_EQ(second.result.exit_code, 2) << second.result.output;
  EXPECT_TRUE(contains(second.result.output, "in use by rheosim sweep")) << second.result.output;
  EXPECT_TRUE(contains(second.result.output, "pid " + std::to_string(pid))) << second.result.output;
}

// ----------------------------------------------------------------------------- feasibility

TEST(FeasibilityVerdict, RateAboveTheReportsMaximumIsNotMet) {
  // dt = 2e-5 s: at most one new state every 20 us, 50 kHz.
  const CliRun r = run_rheosim("run", small_base(), "fast_rate", {"host.haptic_rate_hz=2e5"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& timing = r.report["timing"];
  EXPECT_LE(timing["max_haptic_rate_hz"].get<double>(), 5e4 * (1 + 1e-12));
  EXPECT_FALSE(timing["meets_haptic_rate"].get<bool>()) << timing.dump(2);
  const nlohmann::json search = {{"base", small_base()},
                                 {"points", {{{"accelerator.element_units", 16}}}},
                                 {"deadlines_hz", {2e5}},
                                 {"lattice_n", {{"min", 3}, {"max", 4}}},
                                 {"cheapest_at_n", 3}};
  const std::string out = test_temp_dir() + "/fast_out";
  const Timed t = rheosim({"feasibility", write_json("fast", search), "-q", "--out", out});
  EXPECT_EQ(t.result.exit_code, 0) << t.result.output;
  std::ifstream in(out + "/feasibility.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_TRUE(result["largest"][0]["largest_n"].is_null()) << result["largest"].dump(2);
  EXPECT_FALSE(result["cheapest"][0]["meets"].get<bool>());
}

TEST(FeasibilityVerdict, EveryRunFailingIsAFailedSearch) {
  nlohmann::json base = small_base();
  // Pressed ten times its height: elements collapse in every run, at every size.
  base["loads"][0]["path"] = {{0, 0}, {0.001, 0.5}};
  const nlohmann::json search = {{"base", base},
                                 {"points", {{{"accelerator.element_units", 4}}}},
                                 {"deadlines_hz", {1000}},
                                 {"lattice_n", {{"min", 3}, {"max", 4}}},
                                 {"cheapest_at_n", 3}};
  const Timed t = rheosim({"feasibility", write_json("failing", search), "-q", "--out",
                           test_temp_dir() + "/failing_out"});
  EXPECT_EQ(t.result.exit_code, 1) << t.result.output;
  EXPECT_TRUE(contains(t.result.output, "runs failed")) << t.result.output;
}

TEST(FeasibilityVerdict, CheapestAtNIsChecked) {
  for (const nlohmann::json& n :
       {nlohmann::json(-5), nlohmann::json(1), nlohmann::json(1000), nlohmann::json(1e12)}) {
    const nlohmann::json search = {{"base", small_base()},
                                   {"points", {{{"accelerator.element_units", 4}}}},
                                   {"deadlines_hz", {1000}},
                                   {"lattice_n", {{"min", 3}, {"max", 4}}},
                                   {"cheapest_at_n", n}};
    const std::string out = test_temp_dir() + "/cheapest_" + n.dump();
    const Timed t = rheosim({"feasibility", write_json("cheapest", search), "-q", "--out", out});
    EXPECT_EQ(t.result.exit_code, 2) << n << ": " << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "cheapest_at_n")) << n << ": " << t.result.output;
    EXPECT_EQ(entries_in(out + "/evaluations"), 0u);
  }
}

TEST(FeasibilityVerdict, ValuesWithQuotesAndCommasKeepTheirColumns) {
  const std::string tricky = "say \"hi\", then\nleave";
  const nlohmann::json search = {{"base", small_base()},
                                 {"points", {{{"description", tricky}}}},
                                 {"deadlines_hz", {1000}},
                                 {"lattice_n", {{"min", 3}, {"max", 4}}},
                                 {"cheapest_at_n", 3}};
  const std::string out = test_temp_dir() + "/quoted_out";
  const Timed t = rheosim({"feasibility", write_json("quoted", search), "-q", "--out", out});
  ASSERT_EQ(t.result.exit_code, 0) << t.result.output;
  for (const char* table : {"feasibility.csv", "cheapest.csv"}) {
    const auto rows = explore::read_csv_file(out + "/" + table);
    ASSERT_EQ(rows.size(), 2u) << table;
    ASSERT_EQ(rows[1].size(), rows[0].size()) << table << ": a value split its row";
    const auto column = std::find(rows[0].begin(), rows[0].end(), "description") - rows[0].begin();
    ASSERT_LT(static_cast<std::size_t>(column), rows[0].size()) << table;
    EXPECT_EQ(rows[1][static_cast<std::size_t>(column)], tricky) << table;
  }
}

// --------------------------------------------------------------------------------- outputs

TEST(Outputs, FullDiskLeavesNoPartialFileAndNamesIt) {
  nlohmann::json base = small_base();
  base["time"]["duration_s"] = 0.04;              // 2000 steps,
  base["output"] = {{"probe_interval_s", 2e-5}};  // a probe row each: ~100 KB of probe.csv
  const std::string file = write_json("full_disk", base);
  const std::string out = test_temp_dir() + "/full_disk_out";
  // A file size limit fails writes as a full disk does (SIGXFSZ ignored, EFBIG returned). The
  // shell sets the limit; the program and its arguments reach it as positional parameters.
  const CommandResult r = run_argv({"/bin/sh", "-c", "trap '' XFSZ; ulimit -f 64; exec \"$@\"",
                                    "sh", kExe, "golden", file, "-q", "--out", out});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "cannot write '" + out + "/probe.csv': File too large"))
      << r.output;
  EXPECT_EQ(leftovers(out), std::vector<std::string>{}) << "temporary or partial files left";
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string text = read_text(e.path().string());
    EXPECT_TRUE(text.empty() || text.back() == '\n' || text.back() == '}') << e.path() << " is cut";
  }
}

TEST(Outputs, UnwritableTraceIsBadInputBeforeAnythingRuns) {
  const std::string blocker = write_text("trace_blocker", "not a directory");
  const std::string vcd = blocker + "/trace.vcd";
  const std::string base = write_json("trace_base", small_base());
  for (const char* model : {"analytic", "structural"}) {
    const Timed t = rheosim(
        {"run", base, "-q", "--vcd", vcd, "--set", std::string("accelerator.model=") + model});
    EXPECT_EQ(t.result.exit_code, 2) << model << ": " << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "--vcd '" + vcd + "'")) << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "Not a directory")) << t.result.output;
  }
}

TEST(Outputs, UnwritableOutIsBadInputBeforeAnythingRuns) {
  const std::string blocker = write_text("a_file", "not a directory");
  const std::string out = blocker + "/out";
  const std::string base = write_json("base", small_base());
  const nlohmann::json sweep = {{"base", small_base()}, {"points", {{{"bus.width_bytes", 8}}}}};
  const nlohmann::json search = {{"base", small_base()},
                                 {"points", {{{"accelerator.element_units", 4}}}},
                                 {"deadlines_hz", {1000}},
                                 {"lattice_n", {{"min", 3}, {"max", 4}}}};
  const std::vector<std::vector<std::string>> commands = {
      {"golden", base, "-q", "--out", out},
      {"run", base, "-q", "--out", out},
      {"sweep", write_json("sweep", sweep), "-q", "--out", out},
      {"feasibility", write_json("search", search), "-q", "--out", out}};
  for (const auto& args : commands) {
    const Timed t = rheosim(args);
    EXPECT_EQ(t.result.exit_code, 2) << args[0] << ": " << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "--out '" + out + "'")) << t.result.output;
    EXPECT_TRUE(contains(t.result.output, "Not a directory")) << t.result.output;
  }
}

}  // namespace
}  // namespace rheosim::testing
