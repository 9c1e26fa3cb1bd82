// Hostile input, second round: outputs never replace what is not ours (a device, a FIFO, a
// link's target), a run's files appear as a set or not at all, plots and fits are checked before
// they get their names, every reader is bounded, regress is a tool two people can share, and
// messages name what the user wrote. Each case runs the program as a user would.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include "platform/explore/plots.hpp"
#include "platform/explore/regression_suite.hpp"
#include "platform/explore/report_columns.hpp"
#include "platform/explore/sweep_runner.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kExe = RHEOSIM_EXE;
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitizedAddresses = true;
#else
constexpr bool kSanitizedAddresses = false;
#endif
const std::string kSource = RHEOSIM_SOURCE_DIR;

// A 4x4x4 cube pressed for two milliseconds, without the lock-step check: a run of moments.
nlohmann::json small_base() {
  nlohmann::json doc = small_pressed_cube(0.002, 0.002);
  doc["check"] = {{"every_steps", 0}};
  return doc;
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = test_temp_dir() + "/" + name;
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string write_json(const std::string& name, const nlohmann::json& doc) {
  return write_file(name + ".json", doc.dump(2));
}

// How a child runs: a file size limit (writes past it fail with EFBIG, as on a full disk), an
// address-space limit, directories put first on PATH.
struct Limits {
  rlim_t file_size_bytes = RLIM_INFINITY;
  rlim_t address_space_bytes = RLIM_INFINITY;
  std::string path_first;
};

Limits file_size_limit(rlim_t bytes) {
  Limits l;
  l.file_size_bytes = bytes;
  return l;
}
[[maybe_unused]] Limits memory_limit(rlim_t bytes) {
  Limits l;
  l.address_space_bytes = bytes;
  return l;
}
Limits gnuplot_from(const std::string& dir) {
  Limits l;
  l.path_first = dir;
  return l;
}

pid_t spawn(std::vector<std::string> args, const Limits& limits, int out_fd) {
  args.insert(args.begin(), kExe);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  if (out_fd >= 0) {
    dup2(out_fd, STDOUT_FILENO);
    dup2(out_fd, STDERR_FILENO);
  }
  std::signal(SIGXFSZ, SIG_IGN);
  if (limits.file_size_bytes != RLIM_INFINITY) {
    const rlimit l{limits.file_size_bytes, limits.file_size_bytes};
    setrlimit(RLIMIT_FSIZE, &l);
  }
  if (limits.address_space_bytes != RLIM_INFINITY) {
    const rlimit l{limits.address_space_bytes, limits.address_space_bytes};
    setrlimit(RLIMIT_AS, &l);
  }
  if (!limits.path_first.empty()) {
    const char* path = std::getenv("PATH");
    setenv("PATH", (limits.path_first + ":" + (path ? path : "/usr/bin:/bin")).c_str(), 1);
  }
  std::vector<char*> argv;
  for (std::string& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

struct Ran {
  int exit_code = -1;
  std::string output;
  double seconds = 0;
};

// rheosim with `args` (no shell), killed after `timeout_s` (exit code 128 + 9 then).
Ran rheosim(const std::vector<std::string>& args, const Limits& limits = {},
            double timeout_s = 60) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const auto start = Clock::now();
  const pid_t pid = spawn(args, limits, fds[1]);
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  Ran r;
  int status = 0;
  while (true) {
    char buffer[4096];
    ssize_t n;
    while ((n = read(fds[0], buffer, sizeof buffer)) > 0)
      r.output.append(buffer, static_cast<std::size_t>(n));
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    if (std::chrono::duration<double>(Clock::now() - start).count() > timeout_s) kill(pid, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  char buffer[4096];
  ssize_t n;
  while ((n = read(fds[0], buffer, sizeof buffer)) > 0)
    r.output.append(buffer, static_cast<std::size_t>(n));
  close(fds[0]);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Names under `dir` that only a write in progress or an abandoned set should leave.
std::vector<std::string> leftovers(const std::string& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (contains(name, ".tmp.") || contains(name, ".partial") || contains(name, "staging"))
      found.push_back(name);
  }
  return found;
}

bool is_char_device(const std::string& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

bool is_fifo(const std::string& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

bool is_link(const std::string& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

// A character device node like /dev/null (1, 3) or /dev/full (1, 7), made in a temporary
// folder: the test never points the program at the system's own nodes.
bool make_device(const std::string& path, unsigned minor) {
  return mknod(path.c_str(), S_IFCHR | 0666, makedev(1, minor)) == 0;
}

// Everything written to the FIFO `path` while `write` runs, read on a thread of its own. The
// FIFO is held open for reading and writing, so that neither side ever waits to open it, and a
// program that replaced it instead of writing to it leaves nothing rather than a hang.
std::string read_fifo_while(const std::string& path, const std::function<void()>& write) {
  const int fd = open(path.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return "";
  std::atomic<bool> done{false};
  std::string received;
  std::thread reader([&] {
    char buffer[4096];
    while (true) {
      const ssize_t n = read(fd, buffer, sizeof buffer);
      if (n > 0) {
        received.append(buffer, static_cast<std::size_t>(n));
        continue;
      }
      if (done) break;  // the writer has ended: everything it wrote was read above
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  write();
  done = true;
  reader.join();
  close(fd);
  return received;
}

// A regression suite of one golden-model case on the small base.
std::string one_case_suite(const std::string& name, const nlohmann::json& base,
                           const std::string& case_name = "small") {
  const std::string scenario = write_json(name + "_scenario", base);
  return write_json(
      name, {{"name", name},
             {"cases", {{{"name", case_name}, {"scenario", scenario}, {"command", "golden"}}}}});
}

// The single-file outputs, each as a command line that writes `path` and how its content
// begins.
struct SingleOutput {
  std::string label, option;
  std::function<std::vector<std::string>(const std::string& path, const std::string& tag)> args;
  std::string starts_with;
};

std::vector<SingleOutput> single_outputs() {
  const std::string base = write_json("single_base", small_base());
  const std::string suite = one_case_suite("single_suite", small_base());
  const std::string sweep = write_json(
      "single_sweep", {{"base", small_base()},
                       {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 2}}}}}});
  const std::string dir = test_temp_dir();
  return {
      {"run --vcd (analytic)", "--vcd",
       [=](const std::string& p, const std::string&) {
         return std::vector<std::string>{"run", base, "-q", "--vcd", p};
       },
       "$date"},
      {"run --vcd (structural)", "--vcd",
       [=](const std::string& p, const std::string&) {
         return std::vector<std::string>{
             "run", base, "-q", "--vcd", p, "--set", "accelerator.model=structural"};
       },
       "$date"},
      {"regress --junit", "--junit",
       [=](const std::string& p, const std::string& tag) {
         return std::vector<std::string>{"regress", suite, "-q", "--out", dir + "/junit_out_" + tag,
                                         "--junit", p};
       },
       "<?xml"},
      {"sweep --emit-jobs", "--emit-jobs",
       [=](const std::string& p, const std::string& tag) {
         return std::vector<std::string>{
             "sweep", sweep, "-q", "--out", dir + "/jobs_out_" + tag, "--emit-jobs", p};
       },
       kExe},
  };
}

// ------------------------------------------------------- outputs never replace what is not ours

TEST(SingleFileOutputs, DevicesAreWrittenThroughAndStayDevices) {
  if (geteuid() != 0) GTEST_SKIP() << "making device nodes (mknod) needs root";
  int n = 0;
  for (const SingleOutput& o : single_outputs()) {
    const std::string tag = std::to_string(n++);
    const std::string null_node = test_temp_dir() + "/null_" + tag;
    const std::string full_node = test_temp_dir() + "/full_" + tag;
    ASSERT_TRUE(make_device(null_node, 3) && make_device(full_node, 7));
    const Ran to_null = rheosim(o.args(null_node, tag + "n"));
    EXPECT_EQ(to_null.exit_code, 0) << o.label << ": " << to_null.output;
    EXPECT_TRUE(is_char_device(null_node)) << o.label << " replaced the device node";
    // Written through to a device that is always full: the write fails, naming it.
    const Ran to_full = rheosim(o.args(full_node, tag + "f"));
    EXPECT_TRUE(is_char_device(full_node)) << o.label << " replaced the device node";
    if (kSanitizedAddresses && o.args(full_node, tag)[0] == "run") {
      // AddressSanitizer aborts at any throw on the main stack once SystemC's coroutines have
      // run (their stacks are not announced to it, and it finds stale poison there): the
      // failure's message is checked in the plain build.
      std::printf("%s: the full device's message is not checked under AddressSanitizer\n",
                  o.label.c_str());
      continue;
    }
    EXPECT_EQ(to_full.exit_code, 1) << o.label << ": " << to_full.output;
    EXPECT_TRUE(contains(to_full.output, "'" + full_node + "': No space left on device"))
        << o.label << ": " << to_full.output;
  }
}

TEST(SingleFileOutputs, FifoIsWrittenThroughAndStaysAFifo) {
  int n = 0;
  for (const SingleOutput& o : single_outputs()) {
    const std::string tag = std::to_string(n++);
    const std::string fifo = test_temp_dir() + "/fifo_" + tag;
    ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
    Ran r;
    const std::string received = read_fifo_while(fifo, [&] { r = rheosim(o.args(fifo, tag)); });
    EXPECT_EQ(r.exit_code, 0) << o.label << ": " << r.output;
    EXPECT_EQ(received.rfind(o.starts_with, 0), 0u)
        << o.label << ": the reader got " << received.substr(0, 200);
    EXPECT_TRUE(is_fifo(fifo)) << o.label << " replaced the FIFO with a file";
  }
}

TEST(SingleFileOutputs, LinkIsFollowedAndStaysALink) {
  int n = 0;
  for (const SingleOutput& o : single_outputs()) {
    const std::string tag = std::to_string(n++);
    const std::string target = write_file("link_target_" + tag, "an earlier file\n");
    const std::string link = test_temp_dir() + "/link_" + tag;
    ASSERT_EQ(symlink(target.c_str(), link.c_str()), 0);
    // A dangling link: its target is created.
    const std::string missing = test_temp_dir() + "/created_" + tag;
    const std::string dangling = test_temp_dir() + "/dangling_" + tag;
    ASSERT_EQ(symlink(missing.c_str(), dangling.c_str()), 0);
    for (const auto& [path, written] : {std::pair{link, target}, std::pair{dangling, missing}}) {
      const Ran r = rheosim(o.args(path, tag + fs::path(path).filename().string()));
      EXPECT_EQ(r.exit_code, 0) << o.label << ": " << r.output;
      EXPECT_TRUE(is_link(path)) << o.label << " replaced the link " << path;
      EXPECT_EQ(slurp(written).rfind(o.starts_with, 0), 0u)
          << o.label << ": " << written << " holds " << slurp(written).substr(0, 100);
    }
  }
}

TEST(SingleFileOutputs, DirectoryIsRefusedBeforeAnythingRuns) {
  int n = 0;
  for (const SingleOutput& o : single_outputs()) {
    const std::string tag = std::to_string(n++);
    const std::string dir = test_temp_dir() + "/a_dir_" + tag;
    fs::create_directories(dir);
    std::vector<std::string> args = o.args(dir, tag);
    const std::string out = test_temp_dir() + "/dir_run_" + tag;
    if (args[0] == "run") args.insert(args.end(), {"--out", out});
    const Ran r = rheosim(args);
    EXPECT_EQ(r.exit_code, 2) << o.label << ": " << r.output;
    EXPECT_TRUE(contains(r.output, o.option + " '" + dir + "': it is a directory"))
        << o.label << ": " << r.output;
    // Nothing ran: no report, no case, no point.
    EXPECT_FALSE(fs::exists(out + "/report.json")) << o.label;
    EXPECT_FALSE(fs::exists(test_temp_dir() + "/junit_out_" + tag + "/summary.csv")) << o.label;
    EXPECT_FALSE(fs::exists(test_temp_dir() + "/jobs_out_" + tag + "/points")) << o.label;
  }
}

TEST(SingleFileOutputs, AFifoWhereARunsFileGoesIsRefusedUpFront) {
  const std::string out = test_temp_dir() + "/fifo_in_out";
  fs::create_directories(out);
  ASSERT_EQ(mkfifo((out + "/report.json").c_str(), 0644), 0);
  const Ran r = rheosim({"golden", write_json("fifo_member", small_base()), "-q", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--out '" + out + "': '" + out + "/report.json': it is a"))
      << r.output;
  EXPECT_TRUE(is_fifo(out + "/report.json"));
  EXPECT_FALSE(fs::exists(out + "/probe.csv")) << "nothing ran";
}

// ----------------------------------------------------------- a run's files appear as one set

// Two free points and no element: a valid object whose run writes every output it has and
// names none missing (an element table's order exists only where there are elements), while
// a run with elements writes its order.
TEST(OutputSets, AnObjectWithoutElementsCompletesWithEveryOutputItHas) {
  nlohmann::json doc = {
      {"object",
       {{"nodes", {{{"x", {0, 0, 0}}, {"mass", 0.5}}, {{"x", {1, 0, 0}}, {"mass", 2.0}}}},
        {"elements", nlohmann::json::array()}}},
      {"time", {{"dt_s", 1e-3}, {"duration_s", 0.005}}}};
  const std::string out = test_temp_dir() + "/no_elements";
  const Ran ran = rheosim({"run", write_json("no_elements", doc), "-q", "--out", out});
  EXPECT_EQ(ran.exit_code, 0) << ran.output;
  const nlohmann::json report = nlohmann::json::parse(slurp(out + "/report.json"));
  EXPECT_EQ(report["status"], "ok") << report.dump(2);
  EXPECT_FALSE(report.contains("outputs_missing")) << report.dump(2);
  EXPECT_TRUE(fs::exists(out + "/nodes_final.csv"));
  const std::string with = test_temp_dir() + "/with_elements";
  const Ran cube = rheosim({"run", write_json("with_elements", small_base()), "-q", "--out", with});
  EXPECT_EQ(cube.exit_code, 0) << cube.output;
  EXPECT_TRUE(fs::exists(with + "/element_order.csv"));
}

TEST(OutputSets, FailingRunOverAnEarlierCompleteOneLeavesOnlyItsOwnFilesAndSaysWhatIsMissing) {
  const std::string out = test_temp_dir() + "/set_out";
  nlohmann::json first = small_base();
  first["output"] = {{"frames_every_steps", 10}};  // 11 frames
  const Ran complete = rheosim({"golden", write_json("set_first", first), "-q", "--out", out});
  ASSERT_EQ(complete.exit_code, 0) << complete.output;
  ASSERT_TRUE(fs::exists(out + "/nodes_final.csv") && fs::exists(out + "/frames/frame_000010.vtu"));
  // The second run writes about 100 KB of probe.csv, past a 32 KB limit: it fails at once.
  nlohmann::json second = small_base();
  second["time"]["duration_s"] = 0.04;
  // In the legacy format: the earlier run's .vtu frames and .pvd must go too.
  second["output"] = {
      {"probe_interval_s", 2e-5}, {"frames_every_steps", 1000}, {"frame_format", "legacy"}};
  const Ran failed = rheosim({"golden", write_json("set_second", second), "-q", "--out", out},
                             file_size_limit(32768));
  EXPECT_EQ(failed.exit_code, 1) << failed.output;
  EXPECT_TRUE(contains(failed.output, "cannot write '" + out + "/probe.csv': File too large"))
      << "the file is named as the user knows it: " << failed.output;
  const nlohmann::json report = nlohmann::json::parse(slurp(out + "/report.json"));
  EXPECT_EQ(report["status"], "error");
  EXPECT_TRUE(contains(report["error"].get<std::string>(), "/probe.csv': File too large"));
  EXPECT_EQ(report["scenario_document"]["time"]["duration_s"], 0.04) << "the new run's report";
  const std::set<std::string> missing(report["outputs_missing"].begin(),
                                      report["outputs_missing"].end());
  for (const char* file : {"probe.csv", "nodes_final.csv", "elements_final.csv"}) {
    EXPECT_TRUE(missing.count(file)) << file << " not named missing: " << report.dump(2);
    EXPECT_FALSE(fs::exists(out + "/" + file)) << "the earlier run's " << file << " is left";
  }
  // The frames are this run's: the series lists every frame there, and only those.
  std::set<std::string> listed, present;
  const nlohmann::json series = nlohmann::json::parse(slurp(out + "/frames/frames.vtk.series"));
  for (const auto& f : series["files"])
    listed.insert(f["name"].get<std::string>());
  for (const auto& e : fs::directory_iterator(out + "/frames"))
    if (e.path().extension() == ".vtk") present.insert(e.path().filename().string());
  EXPECT_EQ(listed, present);
  for (const auto& e : fs::directory_iterator(out + "/frames"))
    EXPECT_TRUE(e.path().extension() == ".vtk" || e.path().filename() == "frames.vtk.series")
        << "the earlier run's " << e.path() << " is left";
  ASSERT_GE(series["files"].size(), 2u) << series.dump(2);
  EXPECT_EQ(series["files"][1]["time"], 1000 * 2e-5) << "a frame every 1000 steps: the new run's";
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
}

TEST(OutputSets, KilledRunLeavesTheEarlierSetWholeAndTheNextRunClearsItsStaging) {
  const std::string out = test_temp_dir() + "/killed_out";
  const std::string first = write_json("killed_first", small_base());
  ASSERT_EQ(rheosim({"golden", first, "-q", "--out", out}).exit_code, 0);
  const std::string before = slurp(out + "/report.json") + slurp(out + "/nodes_final.csv") +
                             slurp(out + "/probe.csv") + slurp(out + "/elements_final.csv");
  nlohmann::json longer = small_base();
  longer["time"]["duration_s"] = 100.0;  // minutes
  const pid_t pid =
      spawn({"golden", write_json("killed_long", longer), "-q", "--out", out}, {}, -1);
  // Once its probe rows are being written, kill it.
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  bool writing = false;
  while (!writing && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(out, ec))
      writing = writing || (contains(e.path().string(), "staging") &&
                            contains(e.path().filename().string(), "probe.csv"));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(writing) << "the run never started writing";
  EXPECT_EQ(slurp(out + "/report.json") + slurp(out + "/nodes_final.csv") +
                slurp(out + "/probe.csv") + slurp(out + "/elements_final.csv"),
            before)
      << "the earlier complete set was touched";
  EXPECT_FALSE(leftovers(out).empty()) << "the killed run's staging folder stays until the next";
  ASSERT_EQ(rheosim({"golden", first, "-q", "--out", out}).exit_code, 0);
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
}

// --------------------------------------------------------------- plots and fits, checked

// A gnuplot that writes `png` and `svg` as the script's images and exits 0 (gnuplot's own
// behaviour on a full disk), after `before` (shell commands).
std::string fake_gnuplot(const std::string& name, const std::string& png, const std::string& svg,
                         const std::string& before = "") {
  const std::string dir = test_temp_dir() + "/" + name;
  fs::create_directories(dir);
  const std::string script = "#!/bin/sh\nbase=\"${1%.gp}\"\n" + before + "\nprintf '" + png +
                             "' > \"$base.png\"\nprintf '" + svg + "' > \"$base.svg\"\nexit 0\n";
  write_file(name + "/gnuplot", script);
  fs::permissions(dir + "/gnuplot", fs::perms::owner_all);
  return dir;
}

// A whole PNG (signature, then the IEND chunk) and SVG, and a PNG and an SVG cut short.
const char* const kWholePng = "\\211PNG\\r\\n\\032\\n\\0\\0\\0\\0IEND\\256B`\\202";
const char* const kCutPng = "\\211PNG\\r\\n\\032\\n\\0\\0\\0\\rIHDR";
const char* const kWholeSvg = "<svg>\\n</svg>\\n";
const char* const kCutSvg = "<svg>\\n<path d=\"M 0";

// A creep curve of the three-element model (k1, c1, c2) under a 1 N step, `rows` samples
// 1e-4 s apart, its force and displacement times `scale`: the closed form x(t) = F/k1 (1 -
// exp(-k1 t / c1)) + F t / c2.
std::string creep_csv(double k1, double c1, double c2, std::size_t rows, double scale = 1.0) {
  std::string text = "t_s,force_N,displacement_m\n";
  for (std::size_t i = 0; i < rows; ++i) {
    const double t = 1e-4 * static_cast<double>(i);
    const double f = i == 0 ? 0.0 : 1.0;
    const double x = i == 0 ? 0.0 : (1 - std::exp(-k1 * t / c1)) / k1 + t / c2;
    char row[96];
    std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g\n", t, f * scale, x * scale);
    text += row;
  }
  return text;
}

std::vector<std::string> fit_args(const std::string& csv, const std::string& out) {
  return {"fit", csv, "--model", "three-element", "-q", "--out", out};
}

std::string fit_files_text(const std::string& out) {
  std::string all;
  for (const char* f : {"fit.json", "fit.csv", "material.json", "fit.dat", "fit.png", "fit.svg"})
    all += std::string(f) + ":" + slurp(out + "/" + f) + "\n";
  return all;
}

TEST(FitOutputs, CutPlotIsAFailureNamingItAndTheEarlierFitStaysWhole) {
  const std::string out = test_temp_dir() + "/fit_cut_out";
  const std::string good = fake_gnuplot("gp_good", kWholePng, kWholeSvg);
  const Ran first = rheosim(fit_args(write_file("cut_a.csv", creep_csv(200, 2, 60, 400)), out),
                            gnuplot_from(good));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string earlier = fit_files_text(out);
  for (const auto& [png, svg, file] :
       {std::tuple{kCutPng, kWholeSvg, "fit.png"}, std::tuple{kWholePng, kCutSvg, "fit.svg"}}) {
    const std::string cut = fake_gnuplot(std::string("gp_cut_") + file, png, svg);
    const Ran second = rheosim(fit_args(write_file("cut_b.csv", creep_csv(400, 1, 30, 400)), out),
                               gnuplot_from(cut));
    EXPECT_EQ(second.exit_code, 1) << second.output;
    EXPECT_TRUE(contains(second.output, "'" + out + "/" + file + "' is cut short"))
        << second.output;
    EXPECT_EQ(fit_files_text(out), earlier) << "a file of the failed fit replaced the earlier's";
    EXPECT_EQ(leftovers(out), std::vector<std::string>{});
  }
}

TEST(FitOutputs, KilledWhilePlottingLeavesTheEarlierFitWhole) {
  const std::string out = test_temp_dir() + "/fit_kill_out";
  const std::string good = fake_gnuplot("gp_good_k", kWholePng, kWholeSvg);
  ASSERT_EQ(rheosim(fit_args(write_file("kill_a.csv", creep_csv(200, 2, 60, 400)), out),
                    gnuplot_from(good))
                .exit_code,
            0);
  const std::string earlier = fit_files_text(out);
  const std::string mark = test_temp_dir() + "/plotting";
  // The mark beside the fake's folder, found from the fake's own path ($0): no path in the
  // script's text.
  const std::string slow =
      fake_gnuplot("gp_slow", kCutPng, kCutSvg,
                   "printf x > \"$base.png\"; touch \"${0%/*}/../plotting\"; exec sleep 60");
  const pid_t pid = spawn(fit_args(write_file("kill_b.csv", creep_csv(400, 1, 30, 400)), out),
                          gnuplot_from(slow), -1);
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (!fs::exists(mark) && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(fs::exists(mark)) << "the fit never reached its plot";
  EXPECT_EQ(fit_files_text(out), earlier) << "the killed fit left files beside the earlier's";
}

TEST(FitOutputs, ALongCurveIsFittedOnEveryRowAndPlottedFromFew) {
  const std::string out = test_temp_dir() + "/fit_long_out";
  const std::size_t rows = 100000;
  const Ran r = rheosim(fit_args(write_file("long.csv", creep_csv(200, 2, 60, rows)), out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json fit = nlohmann::json::parse(slurp(out + "/fit.json"));
  EXPECT_EQ(fit["data"]["samples"], rows);
  const std::string csv = slurp(out + "/fit.csv");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), rows + 1);
  if (!fs::exists(out + "/fit.dat")) GTEST_SKIP() << "gnuplot is not installed: no plot";
  const std::string dat = slurp(out + "/fit.dat");
  const auto plotted = static_cast<std::size_t>(std::count(dat.begin(), dat.end(), '\n')) - 1;
  EXPECT_LE(plotted, 3 * explore::kFitPlotBuckets + 1);
  EXPECT_GE(plotted, explore::kFitPlotBuckets);
  // Every row's SVG path costs tens of bytes: the 100000 rows were over 5 MB.
  EXPECT_LT(fs::file_size(out + "/fit.svg"), 2u << 20);
}

TEST(FitOutputs, APlotOfALongCurveKeepsEachStretchsExtremesAndWorstMisfit) {
  // A sine with a spike and an outlier of the fit.
  const std::size_t n = 50000, buckets = 100;
  std::vector<double> measured(n), fitted(n);
  for (std::size_t i = 0; i < n; ++i) {
    measured[i] = std::sin(1e-3 * static_cast<double>(i));
    fitted[i] = measured[i] + 1e-3 * std::cos(0.1 * static_cast<double>(i));
  }
  measured[12345] = 5.0;
  fitted[33333] += 2.0;
  const std::vector<std::size_t> rows = explore::plotted_rows(measured, fitted, buckets);
  EXPECT_LE(rows.size(), 3 * buckets + 1);
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end()));
  EXPECT_EQ(std::adjacent_find(rows.begin(), rows.end()), rows.end()) << "a row twice";
  EXPECT_EQ(rows.back(), n - 1);
  const std::set<std::size_t> kept(rows.begin(), rows.end());
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets, end = (b + 1) * n / buckets;
    std::size_t low = begin, high = begin, worst = begin;
    for (std::size_t i = begin; i < end; ++i) {
      if (measured[i] < measured[low]) low = i;
      if (measured[i] > measured[high]) high = i;
      if (std::abs(fitted[i] - measured[i]) > std::abs(fitted[worst] - measured[worst])) worst = i;
    }
    EXPECT_TRUE(kept.count(low) && kept.count(high) && kept.count(worst)) << "stretch " << b;
  }
  EXPECT_TRUE(kept.count(12345) && kept.count(33333));
  // A short curve is drawn whole.
  const std::vector<double> few(3 * buckets, 1.0);
  EXPECT_EQ(explore::plotted_rows(few, few, buckets).size(), few.size());
}

TEST(FitOutputs, ByteOrderMarkHugeValuesAndAFlatCurve) {
  const std::string plain = creep_csv(200, 2, 60, 400);
  const Ran a = rheosim(fit_args(write_file("plain.csv", plain), test_temp_dir() + "/plain"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const nlohmann::json pa = nlohmann::json::parse(slurp(test_temp_dir() + "/plain/fit.json"));
  // A spreadsheet's export starts with a UTF-8 byte-order mark: the same curve.
  const Ran bom =
      rheosim(fit_args(write_file("bom.csv", "\xEF\xBB\xBF" + plain), test_temp_dir() + "/bom"));
  ASSERT_EQ(bom.exit_code, 0) << bom.output;
  const nlohmann::json pb = nlohmann::json::parse(slurp(test_temp_dir() + "/bom/fit.json"));
  EXPECT_EQ(pb["parameters"], pa["parameters"]);
  // Force and displacement both 1e300 times larger: the same material (x/F is unchanged),
  // residuals 1e300 times larger and finite.
  const Ran huge = rheosim(fit_args(write_file("huge.csv", creep_csv(200, 2, 60, 400, 1e300)),
                                    test_temp_dir() + "/huge"));
  ASSERT_EQ(huge.exit_code, 0) << huge.output;
  const nlohmann::json ph = nlohmann::json::parse(slurp(test_temp_dir() + "/huge/fit.json"));
  for (const char* p : {"k1", "c1", "c2"})
    EXPECT_NEAR(
        ph["parameters"][p]["value"].get<double>() / pa["parameters"][p]["value"].get<double>(),
        1.0, 1e-6)
        << p;
  ASSERT_TRUE(ph["residual"]["rms"].is_number()) << ph["residual"].dump();
  ASSERT_TRUE(ph["residual"]["r_squared"].is_number()) << ph["residual"].dump();
  EXPECT_NEAR(ph["residual"]["rms"].get<double>() / 1e300 / pa["residual"]["rms"].get<double>(),
              1.0, 1e-3);
  EXPECT_NEAR(ph["residual"]["r_squared"].get<double>(), pa["residual"]["r_squared"].get<double>(),
              1e-9);
  EXPECT_EQ(ph["verdict"], pa["verdict"]);
  // All zero: nothing to fit, refused naming the column.
  std::string zero = "t_s,force_N,displacement_m\n";
  for (int i = 0; i < 50; ++i)
    zero += std::to_string(i * 0.01) + ",0,0\n";
  const Ran flat = rheosim(fit_args(write_file("zero.csv", zero), test_temp_dir() + "/zero"));
  EXPECT_EQ(flat.exit_code, 2) << flat.output;
  EXPECT_TRUE(contains(flat.output, "column 'displacement_m' has the same value (0) on every line"))
      << flat.output;
  EXPECT_FALSE(contains(flat.output, "good fit"));
}

TEST(SweepPlots, CutPlotIsAFailureNamingItAndLeavesNoImage) {
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 4}}}}},
      {"plots",
       {{{"name", "rate"},
         {"title", "t"},
         {"x", "accelerator.element_units"},
         {"y", "timing.steps_per_s"}}}}};
  const std::string file = write_json("cut_sweep", sweep);
  const std::string out = test_temp_dir() + "/cut_sweep_out";
  const Ran whole = rheosim({"sweep", file, "-q", "--out", out},
                            gnuplot_from(fake_gnuplot("gp_sweep_good", kWholePng, kWholeSvg)));
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  ASSERT_TRUE(fs::exists(out + "/plots/rate.png"));
  const Ran cut = rheosim({"sweep", file, "-q", "--out", out},
                          gnuplot_from(fake_gnuplot("gp_sweep_cut", kWholePng, kCutSvg)));
  EXPECT_EQ(cut.exit_code, 1) << cut.output;
  EXPECT_TRUE(contains(cut.output, "plot 'rate': '" + out + "/plots/rate.svg' is cut short"))
      << cut.output;
  EXPECT_FALSE(fs::exists(out + "/plots/rate.png")) << "an image of the earlier plot stays";
  EXPECT_FALSE(fs::exists(out + "/plots/rate.svg"));
  EXPECT_TRUE(fs::exists(out + "/plots/rate.dat") && fs::exists(out + "/plots/rate.gp"))
      << "the data and the script stay, to draw it by hand";
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
}

TEST(SweepPlots, RealGnuplotOnAFullDiskIsCaught) {
  const char* path = std::getenv("PATH");
  bool gnuplot = false;
  std::stringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');)
    gnuplot = gnuplot || access((d + "/gnuplot").c_str(), X_OK) == 0;
  if (!gnuplot) GTEST_SKIP() << "gnuplot is not installed";
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 4}}}}},
      {"plots",
       {{{"name", "rate"},
         {"title", "t"},
         {"x", "accelerator.element_units"},
         {"y", "timing.steps_per_s"}}}}};
  const std::string file = write_json("full_sweep", sweep);
  const std::string sized = test_temp_dir() + "/full_sweep_sized";
  ASSERT_EQ(rheosim({"sweep", file, "-q", "--out", sized}).exit_code, 0);
  // A limit above every file of the points and below the PNG: only the plot meets a full disk.
  std::uintmax_t largest_other = 0;
  for (const auto& e : fs::recursive_directory_iterator(sized))
    if (e.is_regular_file() && e.path().extension() != ".png" && e.path().extension() != ".svg")
      largest_other = std::max(largest_other, e.file_size());
  const std::uintmax_t png = fs::file_size(sized + "/plots/rate.png");
  if (png < largest_other + 4096) GTEST_SKIP() << "the PNG is not larger than the other files";
  const std::string out = test_temp_dir() + "/full_sweep_out";
  const Ran r =
      rheosim({"sweep", file, "-q", "--out", out}, file_size_limit((largest_other + png) / 2));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "rheosim sweep: plot 'rate': ")) << r.output;
  EXPECT_TRUE(contains(r.output, out + "/plots/rate.")) << r.output;
  EXPECT_FALSE(fs::exists(out + "/plots/rate.png")) << "a cut PNG under the final name";
}

// ------------------------------------------------------------------------- bounded readers

TEST(BoundedReaders, FitDataThatIsNotARegularFileIsRefusedAtOnce) {
  const std::string fifo = test_temp_dir() + "/curve_fifo.csv";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const std::string huge = write_file("huge_curve.csv", "t_s,force_N,displacement_m\n");
  fs::resize_file(huge, (std::uintmax_t{1} << 30) + 1);  // sparse: costs no disk
  const std::vector<std::pair<std::string, std::string>> cases = {
      {fifo, "it is not a regular file"},
      {"/dev/zero", "it is not a regular file"},
      {test_temp_dir(), "it is a directory"},
      {huge, "it is 1073741825 bytes, more than 1 GiB"}};
  for (const auto& [file, why] : cases) {
    const Ran r = rheosim(fit_args(file, test_temp_dir() + "/bounded_fit"), {}, 10);
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.output;
    EXPECT_TRUE(contains(r.output, file + ": cannot be read: " + why)) << file << ": " << r.output;
    EXPECT_LT(r.seconds, 5.0) << file;
  }
}

TEST(BoundedReaders, BaselinesThatCannotBeComparedAreNamedWithWhy) {
  const std::string suite = one_case_suite("baseline_suite", small_base(), "case");
  struct Case {
    const char* name;
    std::function<void(const std::string& file)> make;
    std::string why;
  };
  auto text = [](const std::string& content) {
    return [content](const std::string& f) { std::ofstream(f, std::ios::binary) << content; };
  };
  const std::vector<Case> cases = {
      {"corrupt", text("{\"figures\": {"), "is not valid JSON"},
      {"empty", text(""), "is not valid JSON"},
      {"deep", text("{\"figures\": " + std::string(100000, '[') + std::string(100000, ']') + "}"),
       "nested deeper than 64 levels"},
      {"array", text("[1, 2]"), "expected a JSON object with \"figures\", got an array"},
      {"no_figures", text("{\"case\": \"case\"}"), "has no \"figures\" object"},
      {"directory", [](const std::string& f) { fs::create_directories(f); }, "is a directory"},
      {"fifo", [](const std::string& f) { mkfifo(f.c_str(), 0644); }, "not a regular file"},
      {"dev_zero", [](const std::string& f) { fs::create_symlink("/dev/zero", f); },
       "not a regular file"},
      {"nan_text", text(R"({"figures": {"hw.cycles_per_step": "NaN"}})"),
       "hw.cycles_per_step: \"NaN\" is not a number"},
      {"abc", text(R"({"figures": {"timing.step_latency_s": "abc"}})"),
       "timing.step_latency_s: \"abc\" is not a number"},
  };
  for (const Case& c : cases) {
    const std::string dir = test_temp_dir() + "/baseline_" + c.name;
    fs::create_directories(dir);
    const std::string file = dir + "/case.json";
    c.make(file);
    const Ran r =
        rheosim({"regress", suite, "-q", "--out", dir + "_out", "--baseline", dir}, {}, 20);
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_TRUE(contains(r.output, file)) << c.name << ": the file is named: " << r.output;
    EXPECT_TRUE(contains(r.output, c.why)) << c.name << ": " << r.output;
    EXPECT_FALSE(contains(r.output, "write one with --update-baseline"))
        << c.name << ": " << r.output;
    EXPECT_LT(r.output.size(), 2000u) << c.name << ": " << r.output.substr(0, 500);
  }
}

TEST(BoundedReaders, MemoryLimitMustBeAFiniteNumber) {
  const std::string base = write_json("memory_base", small_base());
  for (const char* value : {"nan", "inf", "0", "-1", "1e999", "abc"}) {
    const Ran r = rheosim({"golden", base, "-q", "--max-memory-mb", value});
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.output;
    EXPECT_TRUE(contains(
        r.output, "--max-memory-mb: must be a finite number > 0, got '" + std::string(value) + "'"))
        << value << ": " << r.output;
  }
}

TEST(BoundedReaders, AnAllocationThatFailsSaysMemoryRanOut) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "a sanitizer's shadow memory does not fit under an address-space limit";
#else
  // 150^3 points, allowed by --max-memory-mb, in a process that may map 1 GiB.
  const Ran r = rheosim({"golden", write_json("oom_base", small_base()), "-q", "--threads", "1",
                         "--max-memory-mb", "1e7", "--set", "object.lattice.nx=150", "--set",
                         "object.lattice.ny=150", "--set", "object.lattice.nz=150"},
                        memory_limit(rlim_t{1} << 30));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "out of memory")) << r.output;
#endif
}

// ------------------------------------------------------------------- regress as a shared tool

TEST(RegressShared, ASecondRegressOnTheSameOutIsRefusedNamingTheHolder) {
  nlohmann::json slow = small_base();
  slow["time"]["duration_s"] = 100.0;
  const std::string suite = one_case_suite("locked_suite", slow);
  const std::string out = test_temp_dir() + "/locked_regress";
  const pid_t pid = spawn({"regress", suite, "-q", "--out", out}, {}, -1);
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline && !contains(slurp(out + "/.lock"), "pid"))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const Ran second = rheosim({"regress", suite, "-q", "--out", out});
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_TRUE(contains(second.output, "in use by rheosim regress")) << second.output;
  EXPECT_TRUE(contains(second.output, "pid " + std::to_string(pid))) << second.output;
}

TEST(RegressShared, ACaseThatFailedForAnOutsideReasonRunsAgain) {
  nlohmann::json base = small_base();
  base["time"]["duration_s"] = 0.04;
  base["output"] = {{"probe_interval_s", 2e-5}};  // about 100 KB of probe.csv
  const std::string suite = one_case_suite("retry_suite", base);
  const std::string out = test_temp_dir() + "/retry_out";
  // A full disk for the case's files (32 KB), not for regress's own small ones.
  const Ran full = rheosim({"regress", suite, "-q", "--out", out}, file_size_limit(32768));
  ASSERT_EQ(full.exit_code, 1) << full.output;
  ASSERT_TRUE(contains(full.output, "File too large")) << full.output;
  const Ran again = rheosim({"regress", suite, "--out", out});
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(contains(again.output, "earlier run")) << again.output;
  // And a case that passed is reused.
  const Ran third = rheosim({"regress", suite, "--out", out});
  EXPECT_EQ(third.exit_code, 0) << third.output;
  EXPECT_TRUE(contains(third.output, "(1 from an earlier run)")) << third.output;
}

TEST(RegressShared, ACaseNameTooLongForAFileIsNamedAsTheCulprit) {
  const std::string suite = one_case_suite("long_name_suite", small_base(), std::string(300, 'x'));
  const Ran r = rheosim({"regress", suite, "-q", "--out", test_temp_dir() + "/long_name_out"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "cases[0].name: 'xxx")) << r.output;
  EXPECT_TRUE(contains(r.output, "is 300 bytes long, more than a case name may be (200)"))
      << r.output;
  EXPECT_FALSE(contains(r.output, "File name too long")) << r.output;
  EXPECT_LT(r.output.size(), 600u) << r.output;
}

TEST(RegressShared, ALockThatIsNotARegularFileIsRefusedAndNotWrittenThrough) {
  const std::string suite = one_case_suite("lock_link_suite", small_base());
  const std::string out = test_temp_dir() + "/lock_link_out";
  fs::create_directories(out);
  const std::string victim = write_file("lock_victim.txt", "someone's file\n");
  fs::create_symlink(victim, out + "/.lock");
  const Ran linked = rheosim({"regress", suite, "-q", "--out", out});
  EXPECT_EQ(linked.exit_code, 2) << linked.output;
  EXPECT_TRUE(contains(linked.output, "its .lock is a symbolic link")) << linked.output;
  EXPECT_EQ(slurp(victim), "someone's file\n") << "the holder's note went through the link";
  fs::remove(out + "/.lock");
  ASSERT_EQ(mkfifo((out + "/.lock").c_str(), 0644), 0);
  const Ran fifo = rheosim({"regress", suite, "-q", "--out", out}, {}, 20);
  EXPECT_EQ(fifo.exit_code, 2) << fifo.output;
  EXPECT_TRUE(contains(fifo.output, "its .lock is not a regular file")) << fifo.output;
}

TEST(SweepRetry, APointAFullDiskStoppedRunsAgainWithRetryFailed) {
  nlohmann::json base = small_base();
  base["time"]["duration_s"] = 0.04;
  base["output"] = {{"probe_interval_s", 2e-5}};  // about 100 KB of probe.csv per point
  const std::string file = write_json(
      "retry_sweep", {{"base", base}, {"command", "golden"}, {"points", {{{"description", "x"}}}}});
  const std::string out = test_temp_dir() + "/retry_sweep_out";
  const Ran full = rheosim({"sweep", file, "-q", "--out", out}, file_size_limit(32768));
  ASSERT_EQ(full.exit_code, 1) << full.output;
  auto status = [&] { return explore::read_csv_file(out + "/results.csv").at(1).at(1); };
  EXPECT_EQ(status(), "error");
  EXPECT_TRUE(contains(slurp(out + "/results.csv"), "File too large"));
  const Ran again = rheosim({"sweep", file, "-q", "--out", out, "--retry-failed"});
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(status(), "ok");
}

// ------------------------------------------------------------------ messages that say the truth

TEST(TruthfulMessages, AcceleratorRangesStateTheRangeThatIsChecked) {
  const std::string base = write_json("ranges_base", small_base());
  for (const char* key :
       {"element_units", "pipeline_depth_cycles", "initiation_interval", "adder_latency_cycles",
        "banks", "result_fifo_depth", "node_update_lanes", "node_update_latency_cycles",
        "point_capacity", "element_capacity", "material_capacity", "drive_capacity_steps",
        "dma_burst_bytes", "node_read_ports"}) {
    const std::string k = std::string("accelerator.") + key;
    const Ran below = rheosim({"resources", base, "--set", k + "=-1"});
    // "KEY: must be in [LO, HI], got -1"
    const std::size_t at = below.output.find(k + ": must be in [");
    ASSERT_NE(at, std::string::npos) << k << ": " << below.output;
    const std::size_t open = below.output.find('[', at), comma = below.output.find(", ", open),
                      close = below.output.find(']', comma);
    const std::string lo = below.output.substr(open + 1, comma - open - 1);
    const std::string top = below.output.substr(comma + 2, close - comma - 2);
    const long long hi = std::stoll(top);
    // The stated top is accepted as far as the range goes, one more is refused by it.
    const Ran at_top = rheosim({"resources", base, "--set", k + "=" + std::to_string(hi)});
    EXPECT_FALSE(contains(at_top.output, k + ": must be in [")) << k << ": " << at_top.output;
    const Ran above = rheosim({"resources", base, "--set", k + "=" + std::to_string(hi + 1)});
    EXPECT_EQ(above.exit_code, 2) << k;
    EXPECT_TRUE(contains(
        above.output, k + ": must be in [" + lo + ", " + top + "], got " + std::to_string(hi + 1)))
        << k << ": " << above.output;
  }
}

TEST(TruthfulMessages, OptionBoundsSayWhatIsAllowed) {
  const nlohmann::json sweep = {{"base", small_base()}, {"points", {{{"bus.width_bytes", 8}}}}};
  const nlohmann::json search = {{"base", small_base()},
                                 {"points", {{{"accelerator.element_units", 4}}}},
                                 {"deadlines_hz", {1000}},
                                 {"lattice_n", {{"min", 3}, {"max", 4}}}};
  for (const auto& [command, file] :
       {std::pair{"sweep", write_json("bound_sweep", sweep)},
        std::pair{"feasibility", write_json("bound_search", search)}}) {
    const Ran r = rheosim(
        {command, file, "-q", "--out", test_temp_dir() + "/bound_out", "--max-points", "0"});
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "--max-points: must be a finite number > 0, got '0'"))
        << command << ": " << r.output;
    EXPECT_FALSE(contains(r.output, "17976931348623157")) << command << ": " << r.output;
  }
}

TEST(TruthfulMessages, MeshValuesAtTheEdgeOfADoubleAreBlamedOnTheKeyWritten) {
  const std::string scenario = kSource + "/scenarios/press_bean.json";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"object.mesh.density_kg_m3=1e-320", "object.mesh.density_kg_m3: "},
      {"object.mesh.scale_m=1e300", "object.mesh.scale_m: "},
      {"object.mesh.scale_m=1e-200", "object.mesh.scale_m: "}};
  for (const auto& [set, culprit] : cases) {
    const Ran r = rheosim({"golden", scenario, "-q", "--set", set});
    EXPECT_EQ(r.exit_code, 2) << set << ": " << r.output;
    EXPECT_TRUE(contains(r.output, culprit)) << set << ": " << r.output;
    EXPECT_FALSE(contains(r.output, "object.nodes")) << set << ": " << r.output;
    EXPECT_FALSE(contains(r.output, "degenerate")) << set << ": " << r.output;
  }
}

// "line L, column C" of the first `nth` occurrence of `needle` in `text`.
std::string position_of(const std::string& text, const std::string& needle, int nth) {
  std::size_t at = text.find(needle);
  for (int i = 1; i < nth; ++i)
    at = text.find(needle, at + 1);
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  const auto start = text.rfind('\n', at);
  const auto column = at - (start == std::string::npos ? 0 : start + 1) + 1;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

TEST(TruthfulMessages, AKeyGivenTwiceIsRefusedNamingBothPlaces) {
  const std::string scenario = small_base().dump(2);
  // "time" twice at the top; "nx" twice in object.lattice.
  std::string twice_top = scenario;
  twice_top.insert(twice_top.rfind('}'),
                   ",\n  \"time\": {\"dt_s\": 1e-5, \"duration_s\": 0.001}\n");
  std::string twice_nested = scenario;
  twice_nested.insert(twice_nested.find("\"nx\""), "\"nx\": 5,\n      ");
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {twice_top, "\"time\"", "key \"time\" appears twice in the top-level object"},
      {twice_nested, "\"nx\"", "key \"nx\" appears twice in 'object.lattice'"}};
  int n = 0;
  for (const auto& [text, key, what] : cases) {
    const std::string file = write_file("twice_" + std::to_string(n++) + ".json", text);
    const Ran r = rheosim({"golden", file, "-q"});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "'" + file + "' is not accepted: " + what + ": at " +
                                       position_of(text, key, 1) + " and at " +
                                       position_of(text, key, 2)))
        << r.output;
  }
  // An escaped spelling is the same key; and in a --set value too.
  const Ran set =
      rheosim({"golden", write_json("twice_set", small_base()), "-q", "--set",
               "output={\"probe_interval_s\": 1e-4, \"probe_interval\\u005fs\": 2e-4}"});
  EXPECT_EQ(set.exit_code, 2) << set.output;
  EXPECT_TRUE(contains(set.output, "key \"probe_interval_s\" appears twice")) << set.output;
}

TEST(TruthfulMessages, APlotColumnResultsWillNotHaveIsFoundBeforeAnyPointRuns) {
  const nlohmann::json sweep = {
      {"base", small_base()},
      {"axes", {{{"key", "accelerator.element_units"}, {"values", {1, 4}}}}},
      {"plots",
       {{{"name", "rate"},
         {"title", "t"},
         {"x", "accelerator.element_units"},
         {"y", "timing.steps_per_sec"}}}}};
  const std::string out = test_temp_dir() + "/typo_plot_out";
  const Ran r = rheosim({"sweep", write_json("typo_plot", sweep), "-q", "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "plots[0] ('rate'): y 'timing.steps_per_sec' is not a column "
                       "results.csv will have (did you mean 'timing.steps_per_s'?)"))
      << r.output;
  EXPECT_FALSE(fs::exists(out + "/points")) << "a point ran first";
}

// The plot check must never refuse a column a report has: the reports of many configurations,
// flattened as results.csv's columns are, hold only columns report_columns knows.
TEST(TruthfulMessages, ReportColumnsHoldEveryFigureOfTheReports) {
#if defined(__SANITIZE_ADDRESS__)
  // A run that fails in its elements (a collapse) leaves stale poison on the main stack after
  // SystemC's coroutines ran, on stacks never announced to AddressSanitizer, which then aborts
  // in the report: the failing run's report is checked in the plain build.
  GTEST_SKIP() << "a failure after SystemC's coroutines is not followed by AddressSanitizer";
#endif
  const std::string bean = kSource + "/scenarios/press_bean.json";
  const std::string cube = write_json("columns_cube", small_base());
  nlohmann::json collapsing = small_base();
  collapsing["loads"][0]["path"] = {{0, 0}, {0.001, 0.5}};
  const std::string collapse = write_json("columns_collapse", collapsing);
  const std::vector<std::vector<std::string>> runs = {
      {"golden", cube, "--set", "output.frames_every_steps=50"},
      {"golden", bean, "--set", "time.duration_s=0.0002"},
      {"golden", collapse},
      {"run", cube, "--set", "check.every_steps=1"},
      {"run", bean, "--set", "time.duration_s=0.0002", "--set", "accelerator.number_format=fixed",
       "--ranges"},
      {"run", cube, "--set", "accelerator.model=structural", "--set",
       "accelerator.result_fifo_depth=4"},
      {"run", cube, "--set", "partition=sw-integrate", "--set", "accelerator.fabric=spatial"},
      {"run", collapse}};
  int n = 0;
  for (std::vector<std::string> args : runs) {
    const std::string out = test_temp_dir() + "/columns_" + std::to_string(n++);
    args.insert(args.begin() + 2, {"-q", "--out", out});
    rheosim(args);
    ASSERT_TRUE(fs::exists(out + "/report.json")) << args[0] << " " << args[1];
    std::vector<std::pair<std::string, nlohmann::json>> figures;
    explore::flatten_report(nlohmann::json::parse(slurp(out + "/report.json")), "", figures);
    for (const auto& [key, _] : figures)
      EXPECT_TRUE(explore::is_report_column(args[0], key))
          << args[0] << " report of " << args[1] << ": " << key
          << " is not in platform/explore/report_columns.cpp";
  }
  EXPECT_FALSE(explore::is_report_column("run", "timing.steps_per_sec"));
  EXPECT_FALSE(explore::is_report_column("golden", "timing.steps_per_s"));
  EXPECT_FALSE(explore::is_report_column("run", "hw.stall_cycles"));
}

}  // namespace
}  // namespace rheosim::testing
