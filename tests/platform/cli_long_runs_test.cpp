// Long runs as a user meets them: progress on standard error, probe.csv growing while the run
// goes, and SIGINT or SIGTERM stopping `run` and `golden` at the end of a step with a complete
// set of outputs whose report says "interrupted".

#include <charconv>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sw/golden/golden_model.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;

// A child running the program without a shell, its output (both streams) in `log`.
struct Child {
  pid_t pid = -1;
  std::string log;
};

Child spawn(const std::vector<std::string>& args, const std::string& log) {
  Child c{-1, log};
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  c.pid = fork();
  if (c.pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return c;
}

// Its exit status as a shell reports it; -1 if it had not ended within `timeout`.
int wait_for(const Child& c, std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(c.pid, SIGKILL);
  waitpid(c.pid, nullptr, 0);
  return -1;
}

// The staging folder's probe.csv of a run writing to `out` ("" while there is none).
std::string live_probe(const std::string& out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec))
    if (e.path().filename().string().rfind(".rheosim-staging-", 0) == 0 &&
        fs::exists(e.path() / "probe.csv"))
      return (e.path() / "probe.csv").string();
  return "";
}

std::size_t complete_lines(const std::string& path) {
  const std::string text = read_text(path);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Waits until the live probe.csv of `out` has at least `rows` rows besides its header; false
// when it has not within `timeout`.
bool wait_for_rows(const std::string& out, std::size_t rows,
                   std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    const std::string probe = live_probe(out);
    if (!probe.empty() && complete_lines(probe) >= rows + 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

std::vector<std::vector<double>> numeric_rows(const std::string& path) {
  std::vector<std::vector<double>> rows;
  for (const std::vector<std::string>& cells : csv_body(path)) {
    std::vector<double> row;
    for (const std::string& cell : cells)
      row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

// A small pressed cube that runs far longer than any test waits.
nlohmann::json endless_cube() {
  nlohmann::json doc = small_pressed_cube(0.002, 1e4);
  doc["output"] = {{"frames_every_steps", 1000}};
  return doc;
}

struct Interruption {
  const char* command;
  int signal;
  int exit_code;
  const char* name;
};

// Named in test listings as "golden SIGINT", not as the struct's bytes.
void PrintTo(const Interruption& i, std::ostream* os) {
  *os << i.command << " " << i.name;
}

class Interrupted : public ::testing::TestWithParam<Interruption> {};

// The run is stopped by the signal at the end of a step, and what it leaves is the complete
// set of a run that ended there: its final state is the golden model's after exactly that many
// steps (computed here, independently of the program), its probe and frames end there, and
// its report says so.
TEST_P(Interrupted, AtTheEndOfAStepWithACompleteSetMarkedInterrupted) {
  const Interruption& p = GetParam();
  nlohmann::json doc = endless_cube();
  // The golden summation order in float64: the accelerator's state is the golden model's.
  doc["accelerator"] = {{"order", "input"}};
  const std::string file = write_scenario("endless", doc);
  const std::string out = test_temp_dir() + "/out";
  const Child child =
      spawn({RHEOSIM_EXE, p.command, file, "-q", "--out", out}, test_temp_dir() + "/log.txt");
  // probe.csv grows in the staging folder while the run goes: rows appear long before the end.
  ASSERT_TRUE(wait_for_rows(out, 3)) << read_text(child.log);
  ASSERT_EQ(kill(child.pid, p.signal), 0);
  const int code = wait_for(child);
  EXPECT_EQ(code, p.exit_code) << read_text(child.log);

  ASSERT_TRUE(fs::exists(out + "/report.json")) << read_text(child.log);
  const nlohmann::json report = read_json_file(out + "/report.json");
  EXPECT_EQ(report["status"], "interrupted");
  EXPECT_EQ(report["interrupted_by"], p.name);
  EXPECT_FALSE(report.contains("outputs_missing")) << report.dump(2);
  const std::int64_t done = report["steps_done"].get<std::int64_t>();
  EXPECT_GT(done, 0);
  EXPECT_LT(done, report["steps"].get<std::int64_t>());
  EXPECT_EQ(live_probe(out), "") << "the staging folder is left";

  nlohmann::json physics = doc;
  physics.erase("accelerator");  // the golden model's reader knows only its own sections
  const Scenario scenario = scenario_from_json(physics);
  const double dt = scenario.time.dt_s;
  // probe.csv ends with the sample at the step the run stopped at.
  const auto probe = numeric_rows(out + "/probe.csv");
  ASSERT_GE(probe.size(), 3u);
  EXPECT_EQ(probe.back()[0], scenario.time.time_of_step(done));
  // The frames: one every 1000 steps and one at the stop, in the collection.
  const std::string pvd = read_text(out + "/frames/frames.pvd");
  const std::size_t frames = static_cast<std::size_t>(done / 1000) + 1 + (done % 1000 != 0);
  std::size_t listed = 0;
  for (std::size_t at = pvd.find("<DataSet"); at != std::string::npos;
       at = pvd.find("<DataSet", at + 1))
    ++listed;
  EXPECT_EQ(listed, frames) << pvd;
  char stop[32];
  *std::to_chars(stop, stop + sizeof stop - 1, scenario.time.time_of_step(done)).ptr = '\0';
  EXPECT_NE(pvd.find("timestep=\"" + std::string(stop) + "\""), std::string::npos)
      << "no frame at the stop, t = " << static_cast<double>(done) * dt << ": " << pvd;
  if (std::string(p.command) == "run") {
    EXPECT_EQ(report["numerics"]["checks"].get<std::int64_t>(), done)
        << "the lock-step check covers every step done";
  }

  // The final state is the golden model's after `done` steps, bit for bit.
  GoldenModel model(scenario);
  while (model.step_index() < done)
    model.step();
  const auto nodes = numeric_rows(out + "/nodes_final.csv");
  ASSERT_EQ(nodes.size(), scenario.object.node_count());
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(nodes[i][1 + c], model.positions()[i][c]) << "point " << i;
      ASSERT_EQ(nodes[i][4 + c], model.velocities()[i][c]) << "point " << i;
    }
}

INSTANTIATE_TEST_SUITE_P(SignalsAndCommands, Interrupted,
                         ::testing::Values(Interruption{"golden", SIGINT, 130, "SIGINT"},
                                           Interruption{"golden", SIGTERM, 143, "SIGTERM"},
                                           Interruption{"run", SIGINT, 130, "SIGINT"},
                                           Interruption{"run", SIGTERM, 143, "SIGTERM"}),
                         [](const ::testing::TestParamInfo<Interruption>& param) {
                           return std::string(param.param.command) + "_" + param.param.name;
                         });

// Stopped by the user after its numbers left their tolerance: the signal's exit code (the user
// asked it to stop), the tolerance's message still printed.
TEST(LongRuns, AnInterruptedRunOutOfToleranceExitsWithTheSignalsCode) {
  nlohmann::json doc = endless_cube();
  const std::string file = write_scenario("endless_tight", doc);
  const std::string out = test_temp_dir() + "/tight";
  const Child child =
      spawn({RHEOSIM_EXE, "run", file, "-q", "--out", out, "--set",
             "accelerator.number_format=\"float32\"", "--set", "check.tolerance_m=1e-12"},
            test_temp_dir() + "/tight.txt");
  ASSERT_TRUE(wait_for_rows(out, 3)) << read_text(child.log);
  ASSERT_EQ(kill(child.pid, SIGINT), 0);
  EXPECT_EQ(wait_for(child), 130) << read_text(child.log);
  EXPECT_NE(read_text(child.log).find("numerics out of tolerance"), std::string::npos)
      << read_text(child.log);
  EXPECT_EQ(read_json_file(out + "/report.json")["status"], "interrupted");
}

// probe.csv is flushed as the run goes (at least once a second, and a co-simulation's at every
// haptic period), so that a long run can be followed in its staging folder: the rows there
// grow between two looks, and are whole lines.
TEST(LongRuns, ProbeGrowsInTheStagingFolderAsTheRunGoes) {
  for (const char* command : {"golden", "run"}) {
    // Rows a few times a wall second (a row a second of modelled time, and in the co-simulation
    // a haptic period as long): a 64 KiB buffer would take minutes to fill, so rows seen within
    // seconds were flushed.
    nlohmann::json doc = endless_cube();
    doc["output"]["probe_interval_s"] = 1.0;
    doc["host"] = {{"haptic_rate_hz", 1}};
    const std::string file = write_scenario(std::string("endless_") + command, doc);
    const std::string out = test_temp_dir() + "/grow_" + command;
    const Child child = spawn({RHEOSIM_EXE, command, file, "-q", "--out", out},
                              test_temp_dir() + "/grow_" + command + ".txt");
    ASSERT_TRUE(wait_for_rows(out, 2, std::chrono::seconds(20)))
        << command << ": " << read_text(child.log);
    const std::string probe = live_probe(out);
    const std::size_t first = complete_lines(probe);
    ASSERT_TRUE(wait_for_rows(out, first + 2, std::chrono::seconds(20)))
        << command << ": no more rows after " << first;
    const std::string text = read_text(probe);
    EXPECT_EQ(text.substr(0, text.find('\n')), "t_s,displacement_m,reaction_force_N");
    kill(child.pid, SIGTERM);
    EXPECT_EQ(wait_for(child), 143) << read_text(child.log);
  }
}

// Off a terminal, `run` and `golden` print a progress line every --progress seconds on
// standard error: steps done of all, simulated time, time left. The counts grow, and the
// simulated time is the steps times dt.
TEST(LongRuns, ProgressLinesOffATerminal) {
  for (const char* command : {"golden", "run"}) {
    // Long enough for several lines 10 ms apart: 1e5 golden steps, 1e4 co-simulated.
    const bool golden = std::string(command) == "golden";
    const long long steps = golden ? 100000 : 10000;
    nlohmann::json doc = small_pressed_cube(0.002, static_cast<double>(steps) * 2e-5);
    const std::string file = write_scenario(std::string("progress_") + command, doc);
    const CommandResult r = run_program({RHEOSIM_EXE, command, file, "--progress", "0.01"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string label = golden ? "golden" : "co-sim";
    std::istringstream lines(r.output);
    long long last = 0;
    int count = 0;
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind(label + ": step ", 0) != 0) continue;
      long long done = 0, total = 0;
      double percent = 0, simulated = 0;
      ASSERT_EQ(std::sscanf(line.c_str() + label.size(), ": step %lld of %lld (%lf %%), %lf s",
                            &done, &total, &percent, &simulated),
                4)
          << line;
      EXPECT_EQ(total, steps) << line;
      EXPECT_GE(done, last) << line;
      EXPECT_NEAR(simulated, static_cast<double>(done) * 2e-5, 1e-9) << line;
      EXPECT_NE(line.find(" left"), std::string::npos) << line;
      EXPECT_EQ(line.find("e+"), std::string::npos) << "no exponent: " << line;
      last = done;
      ++count;
    }
    EXPECT_GE(count, 2) << command << ": " << r.output;
    // --progress 0 and -q print none.
    for (const std::vector<std::string>& quiet :
         {std::vector<std::string>{RHEOSIM_EXE, command, file, "--progress", "0"},
          std::vector<std::string>{RHEOSIM_EXE, command, file, "-q"}}) {
      const CommandResult q = run_program(quiet);
      EXPECT_EQ(q.output.find(label + ": step"), std::string::npos) << q.output;
    }
  }
}

}  // namespace
}  // namespace rheosim::testing
