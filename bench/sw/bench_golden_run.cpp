// The whole golden run against the textbook force pass, measured side by side in one process,
// for a shuffled, jittered 20^3 lattice and the ordered 40^3 press_platen (1000 steps each),
// on 1 and on all threads, each divided by the textbook loop's rate on an ordered lattice of
// the same size (bench/sw/textbook_force_pass.hpp), timed just before and after it. Two
// golden rates: "run" is the report's wall.element_evaluations_per_s (first step to outputs
// written); "whole" divides the same evaluations by the time from the scenario's load to the
// outputs written, set-up (lattice, tables, numbering) included.
//
// On a shared machine one pair can be off by a third, so each case is measured REPEATS times
// (default 5), the repeats of all cases taking turns, and the table gives each ratio's median
// with its range over the repeats.
//
//   bench_golden_run [SCENARIOS_DIR [REPEATS]]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_args.hpp"
#include "bench/sw/textbook_force_pass.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario_file.hpp"
#include "sw/util/thread_pool.hpp"

namespace {

using namespace rheosim;

double textbook_rate(int n) {
  bench::TextbookLattice t = bench::make_textbook_lattice(n);
  const auto start = std::chrono::steady_clock::now();
  int passes = 0;
  double seconds = 0.0;
  while (seconds < 1.0) {
    bench::textbook_force_pass(t);
    ++passes;
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return static_cast<double>(passes) * static_cast<double>(t.elements.size()) / seconds;
}

struct GoldenRates {
  double run = 0.0;    // the report's wall.element_evaluations_per_s: first step to outputs
  double whole = 0.0;  // the same evaluations over scenario load to outputs
};

GoldenRates golden_rates(const std::string& scenario, const std::vector<std::string>& overrides,
                         unsigned threads, const std::string& out) {
  const auto start = std::chrono::steady_clock::now();
  const nlohmann::json document = load_scenario_document(scenario, overrides);
  const ConfigObject root(document, "");
  const Scenario s = read_scenario(root);
  GoldenRunOptions options;
  options.threads = threads;
  options.out_dir = out;
  const nlohmann::json report = run_golden(s, options, document);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double run = report["wall"]["element_evaluations_per_s"].get<double>();
  const double evaluations = run * report["wall"]["seconds"].get<double>();
  return {run, evaluations / seconds};
}

}  // namespace

int run_bench(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : RHEOSIM_SCENARIOS_DIR;
  const std::string platen = dir + "/press_platen.json";
  const std::string out = (std::filesystem::temp_directory_path() / "rheosim_bench_run").string();
  const unsigned all = ThreadPool::hardware_threads();
  struct Case {
    const char* name;
    int n;
    std::vector<std::string> overrides;
  };
  const Case cases[] = {
      {"20^3 shuffled, jittered",
       20,
       {"object.lattice.nx=20", "object.lattice.ny=20", "object.lattice.nz=20",
        "object.lattice.randomize={\"seed\": 3, \"position_jitter\": 0.1, "
        "\"flip_probability\": 0.5, \"shuffle_elements\": true}",
        "time.duration_s=0.02"}},
      {"40^3 ordered press_platen",
       40,
       {"object.lattice.nx=40", "object.lattice.ny=40", "object.lattice.nz=40",
        "time.duration_s=0.02"}},
  };
  int repeats = 5;
  if (argc > 2) {
    const std::optional<long> n = rheosim::bench::whole_number(argv[2], 1, 1000);
    if (!n)
      throw std::invalid_argument(std::string("REPEATS: '") + argv[2] +
                                  "' is not a whole number from 1 to 1000");
    repeats = static_cast<int>(*n);
  }
  struct Measured {
    const Case* c;
    unsigned threads;
    std::vector<double> run, whole, textbook, run_ratio, whole_ratio;
  };
  std::vector<Measured> measured;
  for (const Case& c : cases)
    for (unsigned threads : {1u, all})
      measured.push_back({&c, threads, {}, {}, {}, {}, {}});
  for (int r = 0; r < repeats; ++r)
    for (Measured& m : measured) {
      const double before = textbook_rate(m.c->n);
      const GoldenRates golden = golden_rates(platen, m.c->overrides, m.threads, out);
      const double after = textbook_rate(m.c->n);
      const double textbook = 0.5 * (before + after);
      m.run.push_back(golden.run), m.whole.push_back(golden.whole);
      m.textbook.push_back(textbook);
      m.run_ratio.push_back(golden.run / textbook);
      m.whole_ratio.push_back(golden.whole / textbook);
    }
  std::printf("median of %d repeats; ratio ranges are min-max over the repeats\n", repeats);
  std::printf("%-26s %7s %11s %11s %11s %6s %11s %6s %11s\n", "case", "threads", "golden run",
              "whole", "textbook", "run", "", "whole", "");
  std::printf("%-26s %7s %11s %11s %11s %6s %11s %6s %11s\n", "", "", "[el/s]", "[el/s]", "[el/s]",
              "ratio", "range", "ratio", "range");
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  const auto range = [](const std::vector<double>& v) {
    const auto [low, high] = std::minmax_element(v.begin(), v.end());
    char text[32];
    std::snprintf(text, sizeof text, "%.2f-%.2f", *low, *high);
    return std::string(text);
  };
  for (const Measured& m : measured)
    std::printf("%-26s %7u %11.4g %11.4g %11.4g %6.2f %11s %6.2f %11s\n", m.c->name, m.threads,
                median(m.run), median(m.whole), median(m.textbook), median(m.run_ratio),
                range(m.run_ratio).c_str(), median(m.whole_ratio), range(m.whole_ratio).c_str());
  std::filesystem::remove_all(out);
  return 0;
}

int main(int argc, char** argv) {
  // A bad argument or an unreadable scenario ends the bench with its reason, not an abort.
  try {
    return run_bench(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr,
                 "bench_golden_run: %s\nusage: bench_golden_run [SCENARIOS_DIR [REPEATS]]\n",
                 e.what());
    return 2;
  }
}
