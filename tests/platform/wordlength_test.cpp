// The word-length search (`rheosim wordlength`) and the range figures it starts from
// (`rheosim run --ranges`): the answer meets its budget on a fresh run while three fewer
// fraction bits everywhere miss it, a rerun reuses every evaluation, and bad input is refused.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "platform/explore/plots.hpp"
#include "platform/explore/wordlength.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/scenario_builder.hpp"

namespace rheosim::testing {
namespace {

// The DSP48E2 blocks (signed 27 x 18) of an a x b signed product, in the better orientation: a
// word on a P-bit port is cut into a top chunk of up to P bits and chunks of P - 1 below it.
int dsp48e2_blocks(int a, int b) {
  auto chunks = [](int bits, int port) {
    int n = 1;
    for (int rest = bits; rest > port; rest -= port - 1)
      ++n;
    return n;
  };
  return std::min(chunks(a, 27) * chunks(b, 18), chunks(b, 27) * chunks(a, 18));
}

namespace fs = std::filesystem;

const std::string kExe = RHEOSIM_EXE;
const char* const kClasses[] = {"position",    "velocity", "damper_length", "force",
                                "accumulator", "material", "intermediate"};

// A 3x3x3 cube pressed 0.5 mm in 2 ms, 100 steps: each fixed-point run takes well under a
// second.
nlohmann::json tiny_scenario() {
  nlohmann::json doc = small_pressed_cube(0.002, 0.002);
  for (const char* n : {"nx", "ny", "nz"})
    doc["object"]["lattice"][n] = 3;
  return doc;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

// "Qm.n" -> (m, n)
std::pair<int, int> parse_q(const std::string& q) {
  std::smatch m;
  EXPECT_TRUE(std::regex_match(q, m, std::regex("Q([0-9]+)\\.([0-9]+)"))) << q;
  return {std::stoi(m[1]), std::stoi(m[2])};
}

// A fresh co-simulation with the given formats (saturate, as the search ran).
nlohmann::json fixed_run(const std::string& scenario, const nlohmann::json& formats,
                         const std::string& name, int fewer_fraction_bits = 0) {
  std::vector<std::string> sets = {"accelerator.number_format=\"fixed\"",
                                   "accelerator.fixed_point.overflow=\"saturate\""};
  for (const char* c : kClasses) {
    auto [m, n] = parse_q(formats[c].get<std::string>());
    n = std::max(0, n - fewer_fraction_bits);
    sets.push_back(std::string("accelerator.fixed_point.") + c + "=\"Q" + std::to_string(m) + "." +
                   std::to_string(n) + "\"");
  }
  const CliRun r = run_rheosim("run", read_json(scenario), name, sets);
  EXPECT_TRUE(r.report.is_object()) << r.output;
  return r.report;
}

// Finished, saturated nowhere and within the budget.
bool meets(const nlohmann::json& report, double budget_m) {
  return report["status"] == "ok" && report["numerics"]["overflows"]["total"].get<int>() == 0 &&
         report["numerics"]["max_abs_position_error_m"].get<double>() <= budget_m;
}

TEST(WordLength, IntegerBitsHoldTheLargestMagnitudeWithTheMargin) {
  // Qm.n holds [-2^(m-1), 2^(m-1)): m - 1 bits above the point must exceed largest * margin.
  EXPECT_EQ(explore::integer_bits_for(0.3, 2.0), 1);    // 0.6 < 1 = 2^0
  EXPECT_EQ(explore::integer_bits_for(0.5, 2.0), 2);    // 1.0 needs 2^1
  EXPECT_EQ(explore::integer_bits_for(100.0, 2.0), 9);  // 200 < 256 = 2^8
  EXPECT_EQ(explore::integer_bits_for(100.0, 1.0), 8);  // 100 < 128 = 2^7
  EXPECT_EQ(explore::integer_bits_for(0.0, 2.0), 1);    // the sign bit alone
}

TEST(WordLength, RangesOfAFloatRunCoverTheState) {
  const nlohmann::json doc = tiny_scenario();
  const CliRun r = run_rheosim("run", doc, "ranges", {}, {"--ranges"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json& ranges = r.report["numerics"]["ranges"];
  ASSERT_TRUE(ranges.is_object()) << r.report["numerics"].dump();
  const nlohmann::json& max = ranges["max_abs"];
  const double spacing = 0.011;
  // The lattice spans 2 spacings from the origin: its far corner is a position.
  EXPECT_GE(max["position"].get<double>(), 2 * spacing * (1 - 1e-9));
  // The indenter drives its points at 0.5 mm / 2 ms = 0.25 m/s.
  EXPECT_GE(max["velocity"].get<double>(), 0.25 * (1 - 1e-9));
  // Materials: the largest of k1 = 200, c1, c2, 1/(c1 + c2), dt and dt/m = 0.02 s/kg.
  EXPECT_DOUBLE_EQ(max["material"].get<double>(), 200.0);
  EXPECT_DOUBLE_EQ(ranges["figures"]["max_dt_over_mass_s_per_kg"].get<double>(), 2e-5 / 1e-3);
  // 1/l of the shortest element, about 1/spacing (the press shortens it a little), is among
  // the intermediates.
  const double min_l = ranges["figures"]["min_element_length_m"].get<double>();
  EXPECT_GT(min_l, 0.9 * spacing);
  EXPECT_LE(min_l, spacing);
  EXPECT_DOUBLE_EQ(ranges["figures"]["max_inverse_length_per_m"].get<double>(), 1.0 / min_l);
  EXPECT_GE(max["intermediate"].get<double>(), 1.0 / min_l);
  // A point's sum of element forces is at most the sum of its elements' terms; and every
  // element was pressed, so forces are not zero.
  EXPECT_GT(max["force"].get<double>(), 0.0);
  EXPECT_GE(max["accumulator"].get<double>(), ranges["figures"]["max_internal_point_force_N"]);
  EXPECT_EQ(ranges["steps_observed"].get<int>(), r.report["steps_done"].get<int>());
  // Each refinable operation's own range, from the operator graph on the same states: 1/l is
  // the kernel's figure to the last bit (the same operations in double), a difference of
  // positions is at most the lattice's span (about 2 spacings per axis), and every operation
  // is listed.
  const nlohmann::json& ops = ranges["operators_max_abs"];
  EXPECT_EQ(ops.size(), 17u) << ops.dump();
  EXPECT_DOUBLE_EQ(ops["inverse_length"].get<double>(),
                   ranges["figures"]["max_inverse_length_per_m"].get<double>());
  EXPECT_GT(ops["d"].get<double>(), 0.5 * spacing);
  EXPECT_LT(ops["d"].get<double>(), 2.5 * spacing);
  EXPECT_LE(ops["length"].get<double>(), std::sqrt(3.0) * 2.5 * spacing);
  EXPECT_GE(ops["length"].get<double>(), min_l);
  EXPECT_LE(ops["force_over_length"].get<double>(), max["intermediate"].get<double>());
  // The element circuit's internals are measured, not just 1/l: on a lattice of 2 m spacing
  // the squared length of a face diagonal, 2 s^2 = 8 m^2, precedes its square root.
  const CliRun wide = run_rheosim("run", doc, "wide", {"object.lattice.spacing_m=2"}, {"--ranges"});
  ASSERT_EQ(wide.exit_code, 0) << wide.output;
  const nlohmann::json& wide_ranges = wide.report["numerics"]["ranges"];
  EXPECT_GE(wide_ranges["max_abs"]["intermediate"].get<double>(), 8.0 * (1 - 1e-6));
  EXPECT_LT(wide_ranges["figures"]["max_inverse_length_per_m"].get<double>(), 1.0);
  // Without --ranges the report has no such section.
  const CliRun plain = run_rheosim("run", doc, "plain");
  EXPECT_FALSE(plain.report["numerics"].contains("ranges"));
}

TEST(WordLength, AnswerMeetsTheBudgetAndThreeFewerBitsMissIt) {
  const std::string scenario = write_scenario("tiny", tiny_scenario());
  const std::string out = test_temp_dir() + "/search";
  const double budget_m = 1e-9;
  const std::vector<std::string> command = {
      kExe, "wordlength", scenario, "--budget-m", "1e-9",  "--start-fraction-bits",
      "40", "-j",         "2",      "-q",         "--out", out};
  const CommandResult first = run_argv(command);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const nlohmann::json result = read_json(out + "/wordlength.json");
  ASSERT_TRUE(result.is_object());
  EXPECT_EQ(result["budget_m"].get<double>(), budget_m);
  EXPECT_LE(result["max_abs_position_error_m"].get<double>(), budget_m);
  EXPECT_TRUE(result["resources"].contains("dsp"));

  // The answer's element-circuit products, with their widths from the answer's formats and
  // the 27 x 18 DSP blocks of each, in the better orientation.
  auto width = [&](const char* c) {
    const auto [m, n] = parse_q(result["formats"][c].get<std::string>());
    return m + n;
  };
  const int wi = width("intermediate"), wm = width("material");
  std::map<std::string, std::pair<std::string, int>> want = {
      {"d_squared", {std::to_string(wi) + "x" + std::to_string(wi), dsp48e2_blocks(wi, wi)}},
      {"spring_term", {std::to_string(wm) + "x" + std::to_string(wi), dsp48e2_blocks(wm, wi)}}};
  ASSERT_EQ(result["element_multipliers"].size(), 10u) << result["element_multipliers"].dump();
  for (const auto& m : result["element_multipliers"]) {
    const auto it = want.find(m["operation"].get<std::string>());
    if (it == want.end()) continue;
    EXPECT_EQ(m["bits"], it->second.first) << m.dump();
    EXPECT_EQ(m["dsp48e2_each"].get<int>(), it->second.second) << m.dump();
    want.erase(it);
  }
  EXPECT_TRUE(want.empty());

  // Every class's integer bits hold the float64 run's largest magnitude times the stated
  // margin (2), with a sign bit, and are the fewest that do.
  const double margin = result["integer_margin"].get<double>();
  EXPECT_EQ(margin, 2.0);
  for (const char* c : kClasses) {
    const auto [m, n] = parse_q(result["formats"][c].get<std::string>());
    const double held = margin * result["ranges"]["max_abs"][c].get<double>();
    EXPECT_GT(std::ldexp(1.0, m - 1), held) << c;
    if (m > 1) {
      EXPECT_LE(std::ldexp(1.0, m - 2), held) << c;
    }
    EXPECT_LE(m + n, 64) << c;
  }

  // A fresh run with the answer meets the budget without saturating ...
  const nlohmann::json fresh = fixed_run(scenario, result["formats"], "answer");
  EXPECT_EQ(fresh["status"], "ok");
  EXPECT_LE(fresh["numerics"]["max_abs_position_error_m"].get<double>(), budget_m);
  EXPECT_EQ(fresh["numerics"]["overflows"]["total"].get<int>(), 0);
  // ... and three fewer fraction bits in every class miss it (or saturate).
  const nlohmann::json narrower = fixed_run(scenario, result["formats"], "narrower", 3);
  EXPECT_FALSE(meets(narrower, budget_m)) << narrower["numerics"].dump();

  // Each class's bisection found the fewest bits with the others at the start: one fewer
  // misses on a fresh run (or saturates), and the answer adds no more than the joint check's
  // tightening to it.
  const int tightening = result["joint_tightening_bits"].get<int>();
  for (const char* c : kClasses) {
    const int alone = result["fewest_fraction_bits_alone"][c].get<int>();
    EXPECT_LE(parse_q(result["formats"][c].get<std::string>()).second, alone + tightening) << c;
    nlohmann::json formats = result["start_formats"];
    const int m = parse_q(formats[c].get<std::string>()).first;
    formats[c] = "Q" + std::to_string(m) + "." + std::to_string(alone);
    EXPECT_TRUE(meets(fixed_run(scenario, formats, std::string("alone_") + c), budget_m)) << c;
    if (alone == 0) continue;
    formats[c] = "Q" + std::to_string(m) + "." + std::to_string(alone - 1);
    const nlohmann::json fewer = fixed_run(scenario, formats, std::string("fewer_") + c);
    EXPECT_FALSE(meets(fewer, budget_m)) << c << ": " << fewer["numerics"].dump();
  }

  // results.csv has one row per evaluation, the answer's among them, and a plot was drawn
  // when gnuplot is there.
  const auto table = explore::read_csv_file(out + "/results.csv");
  ASSERT_GE(table.size(), 2u);
  EXPECT_EQ(table.size() - 1, result["evaluations"].get<std::size_t>());
  const auto& header = table.front();
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  ASSERT_LT(col("total_bits"), header.size());
  ASSERT_LT(col("max_abs_position_error_m"), header.size());
  ASSERT_LT(col("dsp"), header.size());
  bool answer_row = false;
  for (std::size_t r = 1; r < table.size(); ++r)
    answer_row = answer_row || table[r][col("evaluation")] == result["evaluation"];
  EXPECT_TRUE(answer_row);
  if (run_argv({"/bin/sh", "-c", "command -v gnuplot"}).exit_code == 0) {
    EXPECT_TRUE(fs::exists(out + "/plots/error_vs_total_bits.png"));
  }

  // The same command again reuses every evaluation and gives the same answer.
  const CommandResult second = run_argv(command);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  const nlohmann::json again = read_json(out + "/wordlength.json");
  EXPECT_EQ(again["runs"].get<int>(), 0);
  EXPECT_EQ(again["reused"], result["evaluations"]);
  EXPECT_EQ(again["formats"], result["formats"]);
}

TEST(WordLength, PerOperatorSearchKeepsTheBudgetAndTakesProductsOntoFewerBlocks) {
  // A budget of 10 nm: the class search leaves bits that some products need not carry (their
  // narrower candidates meet it) and others do (theirs miss), and the per-operator search
  // narrows the first kind's operands onto fewer DSP blocks.
  const std::string scenario = write_scenario("tiny", tiny_scenario());
  const std::string out = test_temp_dir() + "/per_operator";
  const double budget_m = 1e-8;
  const CommandResult r =
      run_argv({kExe, "wordlength", scenario, "--budget-m", "1e-8", "--start-fraction-bits", "40",
                "--per-operator", "-j", "2", "-q", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json result = read_json(out + "/wordlength.json");
  ASSERT_TRUE(result.is_object());
  ASSERT_TRUE(result.contains("per_operator"));
  const nlohmann::json& ops = result["operators"];
  ASSERT_FALSE(ops.empty()) << result["per_operator"].dump();

  // The answer, classes and operators, run afresh meets the budget without saturating.
  std::vector<std::string> sets = {"accelerator.number_format=\"fixed\"",
                                   "accelerator.fixed_point.overflow=\"saturate\""};
  for (const char* c : kClasses)
    sets.push_back(std::string("accelerator.fixed_point.") + c + "=\"" +
                   result["formats"][c].get<std::string>() + "\"");
  for (auto it = ops.begin(); it != ops.end(); ++it)
    sets.push_back("accelerator.fixed_point.operators." + it.key() + "=\"" +
                   it.value().get<std::string>() + "\"");
  const CliRun fresh = run_rheosim("run", read_json(scenario), "per_operator_answer", sets);
  ASSERT_EQ(fresh.exit_code, 0) << fresh.output;
  EXPECT_TRUE(meets(fresh.report, budget_m)) << fresh.report["numerics"].dump();

  // The products' blocks, from their operand widths (27 x 18 in the better orientation): d^2
  // takes d twice, whose format is its own where refined, else the intermediate class's.
  auto width_of = [&](const std::string& name) {
    const std::string q = ops.contains(name) ? ops[name].get<std::string>()
                                             : result["formats"]["intermediate"].get<std::string>();
    const auto [m, n] = parse_q(q);
    return m + n;
  };
  auto total_blocks = [&](const nlohmann::json& multipliers, const std::string& check_d) {
    int total = 0;
    for (const auto& m : multipliers) {
      int a = 0, b = 0;
      EXPECT_EQ(std::sscanf(m["bits"].get<std::string>().c_str(), "%dx%d", &a, &b), 2);
      EXPECT_EQ(m["dsp48e2_each"].get<int>(), dsp48e2_blocks(a, b)) << m.dump();
      if (!check_d.empty() && m["operation"] == "d_squared") {
        EXPECT_EQ(a, width_of(check_d));
        EXPECT_EQ(b, width_of(check_d));
      }
      total += m["count"].get<int>() * m["dsp48e2_each"].get<int>();
    }
    return total;
  };
  const int after = total_blocks(result["element_multipliers"], "d");
  const int before = total_blocks(result["per_operator"]["element_multipliers_class_formats"], "");
  EXPECT_EQ(after, result["element_multiplier_dsp48e2"].get<int>());
  EXPECT_LT(after, before);
  // Some product went down, and none went up.
  bool fewer = false;
  for (std::size_t k = 0; k < result["element_multipliers"].size(); ++k) {
    const int a = result["element_multipliers"][k]["dsp48e2_each"].get<int>();
    const int b =
        result["per_operator"]["element_multipliers_class_formats"][k]["dsp48e2_each"].get<int>();
    EXPECT_LE(a, b) << result["element_multipliers"][k].dump();
    fewer |= a < b;
  }
  EXPECT_TRUE(fewer);
  // Every kept step's format was a candidate whose run met the budget; some candidates missed
  // (the budget binds), and the one kept has the fewest blocks of those that met.
  int missed = 0;
  for (const auto& step : result["per_operator"]["steps"]) {
    for (const auto& c : step["candidates"]) {
      missed += !c["meets_budget"].get<bool>();
      if (c["meets_budget"].get<bool>()) {
        EXPECT_LE(step["dsp48e2_after"].get<int>(), c["dsp48e2"].get<int>()) << step.dump();
      }
    }
    if (step["format_after"] == step["format_before"]) continue;
    bool met = false;
    for (const auto& c : step["candidates"])
      met |= c["format"] == step["format_after"] && c["meets_budget"].get<bool>();
    EXPECT_TRUE(met) << step.dump();
  }
  EXPECT_GT(missed, 0);
}

TEST(WordLength, PerOperatorSearchRefusesOperatorFormatsGivenBeforehand) {
  nlohmann::json doc = tiny_scenario();
  doc["accelerator"]["number_format"] = "fixed";
  doc["accelerator"]["fixed_point"]["operators"]["d"] = "Q1.20";
  const std::string scenario = write_scenario("given", doc);
  const CommandResult r = run_argv({kExe, "wordlength", scenario, "--budget-m", "1e-8",
                                    "--per-operator", "-q", "--out", test_temp_dir() + "/given"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("accelerator.fixed_point.operators.d: --per-operator chooses"),
            std::string::npos)
      << r.output;
}

// Fixed-point settings with every class at n fraction bits (integer bits that hold the tiny
// scenario), saturate.
std::vector<std::string> fixed_sets(int n, const char* velocity = "Q2") {
  std::vector<std::string> sets = {"accelerator.number_format=\"fixed\"",
                                   "accelerator.fixed_point.overflow=\"saturate\""};
  const char* integer[] = {"Q2", velocity, "Q2", "Q4", "Q6", "Q10", "Q10"};
  for (int c = 0; c < 7; ++c)
    sets.push_back(std::string("accelerator.fixed_point.") + kClasses[c] + "=\"" + integer[c] +
                   "." + std::to_string(n) + "\"");
  return sets;
}

// `rheosim run --stop-beyond-position-m L` ends a run after the first lock-step check whose
// largest position error is beyond L, says so (status "stopped", the step, the error, exit
// code 3), and the step is the first: the same run cut one step earlier is within L, cut there
// beyond it. Without a miss it runs to the end; --stop-at-saturation stops at a saturation.
TEST(WordLength, RunsStopAtTheFirstStepBeyondTheLimitAndSaySo) {
  const nlohmann::json doc = tiny_scenario();
  const std::vector<std::string> sets = fixed_sets(24);
  const CliRun full = run_rheosim("run", doc, "full", sets);
  ASSERT_EQ(full.exit_code, 0) << full.output;
  const double final_error = full.report["numerics"]["max_abs_position_error_m"].get<double>();
  const int steps = full.report["steps"].get<int>();
  ASSERT_GT(final_error, 0.0);
  // A limit the run reaches part way through its first RUN command (50 steps): between its
  // error after one step and after 25.
  auto error_after = [&](int n) {
    std::vector<std::string> shorter = sets;
    shorter.push_back("time.duration_s=" + std::to_string(n * 2e-5));
    const CliRun r = run_rheosim("run", doc, "cut" + std::to_string(n), shorter);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.report["steps_done"].get<int>(), n);
    return r.report["numerics"]["max_abs_position_error_m"].get<double>();
  };
  const double first_error = error_after(1), later_error = error_after(25);
  ASSERT_LT(first_error, later_error);
  ASSERT_LE(later_error, final_error);
  const double limit = 0.5 * (first_error + later_error);
  char limit_text[32];
  std::snprintf(limit_text, sizeof limit_text, "%.17g", limit);
  const CliRun stopped =
      run_rheosim("run", doc, "stopped", sets, {"--stop-beyond-position-m", limit_text});
  EXPECT_EQ(stopped.exit_code, 3) << stopped.output;
  EXPECT_EQ(stopped.report["status"], "stopped");
  const nlohmann::json& stop = stopped.report["stop"];
  ASSERT_TRUE(stop.is_object()) << stopped.report.dump();
  EXPECT_EQ(stop["reason"], "position_error");
  EXPECT_DOUBLE_EQ(stop["limit_m"].get<double>(), limit);
  EXPECT_GT(stop["max_abs_position_error_m"].get<double>(), limit);
  EXPECT_NE(stopped.output.find("stopped early at step"), std::string::npos) << stopped.output;
  const int at = stop["step"].get<int>();
  ASSERT_GT(at, 1);
  ASSERT_LT(at, steps);
  // The device finishes its RUN command (50 steps here), then nothing more runs.
  EXPECT_GE(stopped.report["steps_done"].get<int>(), at);
  EXPECT_LT(stopped.report["steps_done"].get<int>(), steps);
  for (const int cut : {at - 1, at}) {
    const double error = error_after(cut);
    if (cut < at) {
      EXPECT_LE(error, limit) << "already beyond the limit one step earlier";
    } else {
      EXPECT_GT(error, limit);
      EXPECT_DOUBLE_EQ(error, stop["max_abs_position_error_m"].get<double>());
    }
  }
  // A limit above the largest error: the run goes to its end.
  const CliRun within = run_rheosim("run", doc, "within", sets, {"--stop-beyond-position-m", "1"});
  EXPECT_EQ(within.exit_code, 0) << within.output;
  EXPECT_EQ(within.report["status"], "ok");
  EXPECT_EQ(within.report["steps_done"].get<int>(), steps);
  // Velocities in Q-1.24 (within 0.25 m/s) saturate where the indenter drives its points at
  // 0.25 m/s: in the first step.
  const CliRun saturating =
      run_rheosim("run", doc, "saturating", fixed_sets(24, "Q-1"), {"--stop-at-saturation"});
  EXPECT_EQ(saturating.exit_code, 3) << saturating.output;
  EXPECT_EQ(saturating.report["status"], "stopped");
  EXPECT_EQ(saturating.report["stop"]["reason"], "saturation");
  EXPECT_EQ(saturating.report["stop"]["step"].get<int>(), 1);
  EXPECT_GT(saturating.report["stop"]["saturations"].get<int>(), 0);
  EXPECT_GT(saturating.report["numerics"]["overflows"]["total"].get<int>(), 0);
  // A limit that is no length is refused.
  const CliRun bad = run_rheosim("run", doc, "bad", sets, {"--stop-beyond-position-m", "-1"});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--stop-beyond-position-m"), std::string::npos) << bad.output;
}

// A budget that the first steps already miss: the search's start stops at its first step,
// the command says so (exit 1), and the evaluation's report and results.csv show the stop.
TEST(WordLength, ACandidateTheFirstStepsMissStopsThere) {
  const std::string scenario = write_scenario("tiny", tiny_scenario());
  const std::string out = test_temp_dir() + "/early";
  const CommandResult r = run_argv({kExe, "wordlength", scenario, "--budget-m", "1e-15",
                                    "--start-fraction-bits", "20", "-q", "--out", out});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("miss the budget"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopped early at step 1 of 100"), std::string::npos) << r.output;
  const auto table = explore::read_csv_file(out + "/results.csv");
  ASSERT_EQ(table.size(), 3u);  // the header, the range run, the start
  const auto& header = table.front();
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  EXPECT_EQ(table[2][col("role")], "start");
  EXPECT_EQ(table[2][col("status")], "stopped");
  EXPECT_NE(table[2][col("note")].find("stopped early at step 1"), std::string::npos);
  const nlohmann::json report =
      read_json(out + "/evaluations/" + table[2][col("evaluation")] + "/report.json");
  EXPECT_EQ(report["status"], "stopped");
  EXPECT_EQ(report["stop"]["step"].get<int>(), 1);
  EXPECT_EQ(report["stop"]["limit_m"].get<double>(), 1e-15);
  EXPECT_LT(report["steps_done"].get<int>(), report["steps"].get<int>());
}

// Candidates stopped early in a search for 1 nm settle their miss for a later one only where
// that one's budget is below the error they stopped at: a search for 1 um over the same
// evaluations reuses those and the saturated ones, and runs the others again, to the end or
// to its own stop.
TEST(WordLength, StoppedCandidatesAreReusedWhereTheySettleTheMiss) {
  const std::string scenario = write_scenario("tiny", tiny_scenario());
  const std::string out = test_temp_dir() + "/budgets";
  const auto command = [&](const std::string& budget) {
    return run_argv({kExe, "wordlength", scenario, "--start-fraction-bits", "40", "-j", "2", "-q",
                     "--out", out, "--budget-m", budget});
  };
  const CommandResult nm = command("1e-9");
  ASSERT_EQ(nm.exit_code, 0) << nm.output;
  const nlohmann::json first = read_json(out + "/wordlength.json");
  ASSERT_GT(first["stopped_early"].get<int>(), 0);
  // What each evaluation said after the first search.
  std::map<std::string, nlohmann::json> before;
  for (const auto& entry : fs::directory_iterator(out + "/evaluations"))
    before[entry.path().filename().string()] = read_json(entry.path().string() + "/report.json");
  const CommandResult um = command("1e-6");
  ASSERT_EQ(um.exit_code, 0) << um.output;
  const nlohmann::json second = read_json(out + "/wordlength.json");
  EXPECT_GT(second["reused"].get<int>(), 0);
  EXPECT_GT(second["runs"].get<int>(), 0);
  EXPECT_LE(second["max_abs_position_error_m"].get<double>(), 1e-6);
  // Every evaluation the second search asked for (its results.csv) that the first had
  // stopped: reused where that stop settles a miss of 1 um, else run again.
  const auto table = explore::read_csv_file(out + "/results.csv");
  ASSERT_GE(table.size(), 2u);
  const std::size_t id_column = static_cast<std::size_t>(
      std::find(table[0].begin(), table[0].end(), "evaluation") - table[0].begin());
  int rerun = 0, kept = 0;
  for (std::size_t row = 1; row < table.size(); ++row) {
    const std::string id = table[row][id_column];
    const auto it = before.find(id);
    if (it == before.end() || it->second["status"] != "stopped") continue;
    const nlohmann::json& report = it->second;
    const nlohmann::json now = read_json(out + "/evaluations/" + id + "/report.json");
    const bool settles = report["stop"]["reason"] == "saturation" ||
                         report["stop"]["max_abs_position_error_m"].get<double>() > 1e-6;
    if (settles) {
      EXPECT_EQ(now, report) << id << " settled the miss: reused, not run again";
      ++kept;
    } else {
      // Run again for the larger budget: to the end, or stopped beyond 1 um.
      EXPECT_NE(now, report) << id << " stopped within 1 um: it had to run again";
      EXPECT_TRUE(now["status"] == "ok" ||
                  (now["status"] == "stopped" && now["stop"]["limit_m"].get<double>() == 1e-6))
          << id << ": " << now.dump();
      ++rerun;
    }
  }
  EXPECT_GT(kept, 0);
  EXPECT_GT(rerun, 0);
}

TEST(WordLength, BadInputIsRefusedNamingTheCulprit) {
  const std::string scenario = write_scenario("tiny", tiny_scenario());
  const std::string out = test_temp_dir() + "/refused";
  for (const char* budget : {"0", "-1e-6", "nan", "inf"}) {
    const CommandResult r =
        run_argv({kExe, "wordlength", scenario, "--budget-m", budget, "--out", out});
    EXPECT_EQ(r.exit_code, 2) << budget << ": " << r.output;
    EXPECT_NE(r.output.find("--budget-m"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(out + "/evaluations")) << "nothing ran";
  // An unknown key, a key the search chooses, a missing file.
  CommandResult r = run_argv({kExe, "wordlength", scenario, "--budget-m", "1e-6", "--set",
                              "accelerator.no_such_key=1", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no_such_key"), std::string::npos) << r.output;
  r = run_argv({kExe, "wordlength", scenario, "--budget-m", "1e-6", "--set",
                "accelerator.fixed_point.force=\"Q8.8\"", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("accelerator.fixed_point.force"), std::string::npos) << r.output;
  r = run_argv(
      {kExe, "wordlength", test_temp_dir() + "/missing.json", "--budget-m", "1e-6", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  // Without the lock-step golden model there is no position error to search on.
  r = run_argv({kExe, "wordlength", scenario, "--budget-m", "1e-6", "--set", "check.every_steps=0",
                "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("check.every_steps"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out + "/wordlength.json"));
}

}  // namespace
}  // namespace rheosim::testing
