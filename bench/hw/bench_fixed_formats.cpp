// The fixed-point co-simulation's wall time per step against float64's, side by side, for the
// default formats, the word-length search's two answers (docs/numerics.md) and five random
// format sets that hold the scenario (seeded), on one thread and on two.
//
// Each measurement is a whole `rheosim run` of the scenario's first DURATION seconds with the
// lock-step check on (its default), run as a process of its own (SystemC elaborates once per
// process); the figure per step is the report's stepping window, wall.seconds less
// wall.setup_seconds, over the steps done. The cases take turns, a fixed-point run and its
// float64 run back to back, REPEATS times, and the table gives each case's medians and the range
// of its ratios: on a shared machine one pair can be far off. A run that does not finish, or
// that saturates, is reported as such: its format set does not hold the scenario.
//
//   bench_fixed_formats [REPEATS [DURATION_S [SCENARIO [RHEOSIM]]]]
//
// RHEOSIM: another build's executable to time (default: this build's).

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_args.hpp"

extern char** environ;

namespace {

const char* const kClasses[] = {"position",    "velocity", "damper_length", "force",
                                "accumulator", "material", "intermediate"};

struct FormatSet {
  std::string name;
  std::vector<std::string> formats;  // per class; empty: the defaults
};

// The 1 um answer's formats (the fewest bits that hold the default scenario's whole run at
// that error) are the floor of the random sets: integer bits from its m to eight more, fraction
// bits from its n to what the 64 bits leave.
const int kAnswerIntegerBits[] = {1, 1, 1, 2, 3, 10, 10};
const int kAnswerFractionBits[] = {29, 23, 36, 15, 15, 26, 28};

std::vector<FormatSet> format_sets() {
  std::vector<FormatSet> sets = {
      {"default formats", {}},
      {"1 um answer", {"Q1.29", "Q1.23", "Q1.36", "Q2.15", "Q3.15", "Q10.26", "Q10.28"}},
      {"1 nm answer", {"Q1.39", "Q1.33", "Q1.42", "Q2.25", "Q3.25", "Q10.38", "Q10.38"}},
  };
  std::mt19937_64 rng(2027);
  for (int s = 1; s <= 5; ++s) {
    FormatSet set{"random " + std::to_string(s), {}};
    for (int c = 0; c < 7; ++c) {
      const int m = kAnswerIntegerBits[c] + static_cast<int>(rng() % 9);
      const int lowest = std::min(kAnswerFractionBits[c], 64 - m), highest = std::min(63, 64 - m);
      const int n =
          lowest + static_cast<int>(rng() % static_cast<std::uint64_t>(highest - lowest + 1));
      set.formats.push_back("Q" + std::to_string(m) + "." + std::to_string(n));
    }
    sets.push_back(set);
  }
  return sets;
}

struct Run {
  bool ok = false;      // finished, saturated nowhere
  double per_step = 0;  // stepping window over steps done [s]
  double whole = 0;     // the process, start to exit [s]
  std::string why;      // when not ok
};

// One `rheosim run` as a process of its own (fork and exec, no shell).
Run run_rheosim(const std::vector<std::string>& args, const std::string& out) {
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&files, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::filesystem::remove_all(out);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  Run r;
  if (posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&files);
    r.why = "cannot start " + args[0];
    return r;
  }
  posix_spawn_file_actions_destroy(&files);
  int status = 0;
  waitpid(pid, &status, 0);
  r.whole = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ifstream in(out + "/report.json");
  const nlohmann::json report = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  if (!report.is_object()) {
    r.why = "no report (exit status " + std::to_string(WEXITSTATUS(status)) + ")";
    return r;
  }
  const double steps = report["steps_done"].get<double>();
  const nlohmann::json& wall = report["wall"];
  r.per_step =
      (wall["seconds"].get<double>() - wall["setup_seconds"].get<double>()) / std::max(1.0, steps);
  const nlohmann::json& overflows = report["numerics"]["overflows"];
  const auto saturated = overflows.is_object() ? overflows.value("total", 0) : 0;
  r.ok = report["status"] == "ok" && saturated == 0;
  if (!r.ok)
    r.why = report["status"] != "ok" ? report.value("error", std::string("failed"))
                                     : std::to_string(saturated) + " saturated results";
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

// A bad argument ends the bench with its reason and the usage.
int refuse(const std::string& why) {
  std::fprintf(stderr,
               "bench_fixed_formats: %s\nusage: bench_fixed_formats [REPEATS [DURATION_S "
               "[SCENARIO [RHEOSIM]]]]\n",
               why.c_str());
  return 2;
}

int main(int argc, char** argv) {
  int repeats = 3;
  if (argc > 1) {
    const std::optional<long> n = rheosim::bench::whole_number(argv[1], 1, 1000);
    if (!n)
      return refuse(std::string("REPEATS: '") + argv[1] + "' is not a whole number from 1 to 1000");
    repeats = static_cast<int>(*n);
  }
  const std::string duration = argc > 2 ? argv[2] : "0.1";
  if (argc > 2 && !rheosim::bench::positive_number(argv[2]))
    return refuse(std::string("DURATION_S: '") + argv[2] + "' is not a positive number");
  const std::string scenario = argc > 3 ? argv[3] : RHEOSIM_SCENARIOS_DIR "/push_release.json";
  const std::string exe = argc > 4 ? argv[4] : RHEOSIM_EXE;
  if (!std::filesystem::is_regular_file(scenario))
    return refuse("SCENARIO: '" + scenario + "' is not a readable file");
  if (access(exe.c_str(), X_OK) != 0) return refuse("RHEOSIM: '" + exe + "' is not executable");
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("rheosim_bench_fixed_formats_" + std::to_string(getpid())))
                              .string();
  struct Case {
    const FormatSet* set;
    unsigned threads;
    std::vector<double> fixed, float64, ratio, whole_ratio;
    std::string failure;
  };
  const std::vector<FormatSet> sets = format_sets();
  std::vector<Case> cases;
  for (const FormatSet& set : sets)
    for (unsigned threads : {1u, 2u})
      cases.push_back({&set, threads, {}, {}, {}, {}, {}});
  auto command = [&](const Case& c, bool fixed) {
    std::vector<std::string> a = {exe,         "run",
                                  scenario,    "-q",
                                  "--out",     out,
                                  "--threads", std::to_string(c.threads),
                                  "--set",     "time.duration_s=" + duration};
    a.push_back("--set");
    a.push_back(std::string("accelerator.number_format=") + (fixed ? "fixed" : "float64"));
    if (fixed)
      for (std::size_t k = 0; k < c.set->formats.size(); ++k) {
        a.push_back("--set");
        a.push_back(std::string("accelerator.fixed_point.") + kClasses[k] + "=" +
                    c.set->formats[k]);
      }
    return a;
  };
  for (int r = 0; r < repeats; ++r)
    for (Case& c : cases) {
      if (!c.failure.empty()) continue;
      const Run fixed = run_rheosim(command(c, true), out);
      const Run float64 = run_rheosim(command(c, false), out);
      if (!fixed.ok || !float64.ok) {
        c.failure = !fixed.ok ? "fixed: " + fixed.why : "float64: " + float64.why;
        continue;
      }
      c.fixed.push_back(fixed.per_step), c.float64.push_back(float64.per_step);
      c.ratio.push_back(fixed.per_step / float64.per_step);
      c.whole_ratio.push_back(fixed.whole / float64.whole);
    }
  std::filesystem::remove_all(out);
  std::printf("%s, first %s s, lock-step check on; medians of %d pairs, ratio ranges min-max\n",
              scenario.c_str(), duration.c_str(), repeats);
  std::printf("%-16s %7s %13s %13s %7s %11s %7s  %s\n", "format set", "threads", "fixed [us]",
              "float64 [us]", "ratio", "range", "whole", "formats");
  for (const Case& c : cases) {
    std::string formats;
    for (const std::string& f : c.set->formats)
      formats += (formats.empty() ? "" : " ") + f;
    if (formats.empty())
      formats = "Q8.52 x, v, D; Q20.44 force, sum; Q24.40 material, intermediate";
    if (!c.failure.empty()) {
      std::printf("%-16s %7u  does not hold the scenario: %s  (%s)\n", c.set->name.c_str(),
                  c.threads, c.failure.c_str(), formats.c_str());
      continue;
    }
    const auto [low, high] = std::minmax_element(c.ratio.begin(), c.ratio.end());
    char range[32];
    std::snprintf(range, sizeof range, "%.2f-%.2f", *low, *high);
    std::printf("%-16s %7u %13.1f %13.1f %7.2f %11s %7.2f  %s\n", c.set->name.c_str(), c.threads,
                1e6 * median(c.fixed), 1e6 * median(c.float64), median(c.ratio), range,
                median(c.whole_ratio), formats.c_str());
  }
  return 0;
}
