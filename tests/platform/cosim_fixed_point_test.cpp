// The fixed-point datapath through the real `rheosim run`: its error against the golden model
// as the fraction bits grow, overflow in both modes, and the default formats on the shipped
// scenarios.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sw/scenario/scenario_file.hpp"
#include "tests/platform/cosim_scenarios.hpp"
#include "tests/support/rheosim_cli.hpp"

namespace rheosim::testing {
namespace {

// Every signal class with `fraction` + its offset fraction bits; the integer bits hold the
// random lattice's values (positions < 0.05 m, speeds < 1 m/s, k1 = 200 N/m, 1/l < 200 1/m).
std::vector<std::string> fixed_formats(int fraction) {
  auto q = [&](int m, int offset) {
    return "Q" + std::to_string(m) + "." + std::to_string(fraction + offset);
  };
  return {"accelerator.number_format=fixed", "accelerator.fixed_point.position=" + q(2, 0),
          "accelerator.fixed_point.velocity=" + q(4, 0),
          "accelerator.fixed_point.damper_length=" + q(2, 0),
          "accelerator.fixed_point.force=" + q(8, 0),
          "accelerator.fixed_point.accumulator=" + q(10, 0),
          // dt = 2e-5 s is a material-format constant: a few more bits keep its own rounding
          // from dominating.
          "accelerator.fixed_point.material=" + q(12, 8),
          "accelerator.fixed_point.intermediate=" + q(16, 0)};
}

double position_error(const CliRun& r) {
  return r.report["numerics"]["max_abs_position_error_m"].get<double>();
}

TEST(FixedPoint, PositionErrorHalvesWithEveryFractionBit) {
  // Rounding errors are uniform in an LSB, so each added fraction bit halves them, until the
  // golden model's own rounding (1e-17 m here) is reached, far below these formats.
  const nlohmann::json doc = random_lattice(3, 4, 4, 4, 0.01);
  std::vector<double> errors;
  for (int fraction = 22; fraction <= 34; fraction += 6) {
    const CliRun r =
        run_rheosim("run", doc, "bits_" + std::to_string(fraction), fixed_formats(fraction));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.report["numerics"]["overflows"]["total"], 0) << r.output;
    errors.push_back(position_error(r));
  }
  for (std::size_t j = 0; j + 1 < errors.size(); ++j) {
    // Six bits apart: 64x, with the spread of a maximum over a few thousand values and of the
    // rounding of constants (dt, 1/(c1 + c2)), which is fixed rather than uniform.
    const double per_bit = std::pow(errors[j] / errors[j + 1], 1.0 / 6.0);
    EXPECT_GT(per_bit, 1.6) << "from " << errors[j] << " to " << errors[j + 1];
    EXPECT_LT(per_bit, 2.8) << "from " << errors[j] << " to " << errors[j + 1];
  }
  EXPECT_GT(errors.back(), 1e-15);  // still above the golden model's rounding
}

TEST(FixedPoint, PositionsBeyondTheFormatStopTheLoadNamingSignalAndPoint) {
  // The default scenario's points reach 0.099 m; holds only |x| < 1/16 m.
  const CliRun r = run_rheosim(
      "run", read_json_file(std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json"),
      "narrow_position",
      {"accelerator.number_format=fixed", "accelerator.fixed_point.position=Q-3.52",
       "accelerator.fixed_point.overflow=error", "time.duration_s=0.001"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("fixed-point overflow of signal 'position' "
                          "(accelerator.fixed_point.position) at point "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("in step 0 (t = 0 s)"), std::string::npos) << r.output;
  EXPECT_EQ(r.report["status"], "error");
}

// A force format that holds the lattice at rest (|f| < 1/8 N) but not once the indenter moves:
// the elements at its points then carry c1 c2 / (c1 + c2) ldot = 0.19 N at 0.1 m/s. The
// indenter waits 4 ms (step 200) first.
const std::vector<std::string> kNarrowForce = {"accelerator.number_format=fixed",
                                               "accelerator.fixed_point.force=Q-2.50"};

nlohmann::json late_press() {
  nlohmann::json doc = random_lattice(5, 4, 4, 4, 0.01);
  doc["loads"][2]["path"] = {{0.0, 0.0}, {0.004, 0.0}, {0.014, 0.001}, {0.02, 0.001}};
  return doc;
}

TEST(FixedPoint, AForceBeyondItsFormatStopsTheRunNamingElementStepAndTime) {
  std::vector<std::string> sets = kNarrowForce;
  sets.push_back("accelerator.fixed_point.overflow=error");
  const CliRun r = run_rheosim("run", late_press(), "force_error", sets);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("fixed-point overflow of signal 'force' "
                          "(accelerator.fixed_point.force) at element "),
            std::string::npos)
      << r.output;
  // The step is named and is one the run reached: between its first and its last.
  const std::size_t at = r.output.find(", in step ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const long step = std::stol(r.output.substr(at + 10));
  EXPECT_GE(step, 199) << r.output;  // the indenter's first moving step, give or take one
  EXPECT_LE(step, 201) << r.output;
  char when[64];
  std::snprintf(when, sizeof when, "(t = %.9g s)", static_cast<double>(step) * 2e-5);
  EXPECT_NE(r.output.find(when), std::string::npos) << r.output;
  EXPECT_EQ(r.report["status"], "error");
}

TEST(FixedPoint, SaturationIsCountedPerSignalAndTheRunGoesOn) {
  const CliRun narrow =
      run_rheosim("run", random_lattice(5, 4, 4, 4, 0.01), "force_sat", kNarrowForce);
  const CliRun wide = run_rheosim("run", random_lattice(5, 4, 4, 4, 0.01), "force_wide",
                                  {"accelerator.number_format=fixed"});
  ASSERT_EQ(narrow.exit_code, 0) << narrow.output;
  ASSERT_EQ(wide.exit_code, 0) << wide.output;
  const nlohmann::json& counts = narrow.report["numerics"]["overflows"];
  EXPECT_GT(counts["by_signal"]["force"].get<long>(), 0);
  long sum = 0;
  for (const auto& [signal, n] : counts["by_signal"].items())
    sum += n.get<long>();
  EXPECT_EQ(counts["total"].get<long>(), sum);
  EXPECT_EQ(narrow.report["numerics"]["format"]["formats"]["force"], "Q-2.50");
  // Clipped forces move the points differently: far more error than the default formats.
  EXPECT_EQ(wide.report["numerics"]["overflows"]["total"], 0);
  EXPECT_GT(position_error(narrow), 100 * position_error(wide));
}

TEST(FixedPoint, ThreadsChangeNoBitAndNoCount) {
  // Large enough (13^3 points, over 16384 elements) for every pass to be split over threads;
  // saturating forces make the counts part of the comparison.
  nlohmann::json doc = late_press();
  doc["object"]["lattice"]["nx"] = doc["object"]["lattice"]["ny"] = doc["object"]["lattice"]["nz"] =
      13;
  doc["time"]["duration_s"] = 0.006;
  std::vector<std::string> sets = kNarrowForce;
  sets.push_back("check.every_steps=0");
  std::string first_nodes;
  nlohmann::json first_counts;
  for (const char* threads : {"1", "2", "3"}) {
    const CliRun r =
        run_rheosim("run", doc, std::string("threads_") + threads, sets, {"--threads", threads});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string nodes = read_text(r.out_dir + "/nodes_final.csv");
    const nlohmann::json counts = r.report["numerics"]["overflows"];
    ASSERT_GT(counts["total"].get<long>(), 0);
    if (first_nodes.empty()) {
      first_nodes = nodes, first_counts = counts;
      continue;
    }
    EXPECT_EQ(nodes, first_nodes) << threads << " threads";
    EXPECT_EQ(counts, first_counts) << threads << " threads";
  }
}

TEST(FixedPoint, DefaultFormatsHoldEveryShippedScenario) {
  // The first part of each scenario (its loads start within it): nothing saturates and the
  // error stays at the formats' resolution, far below a micrometre.
  for (const std::string& file :
       shipped_scenarios(std::string(RHEOSIM_SOURCE_DIR) + "/scenarios")) {
    const std::string name = std::filesystem::path(file).stem().string();
    // Loaded as the program loads it, so that a mesh file is found from the copy.
    const CliRun r = run_rheosim("run", load_scenario_document(file, {}), "default_" + name,
                                 {"accelerator.number_format=fixed", "time.duration_s=0.01"});
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.output;
    EXPECT_EQ(r.report["numerics"]["overflows"]["total"], 0) << name;
    EXPECT_LT(position_error(r), 1e-9) << name;
  }
}

// A hex two's-complement word of `width` bits, sign-extended.
std::int64_t from_hex(const std::string& hex, int width) {
  EXPECT_EQ(hex.size(), static_cast<std::size_t>((width + 3) / 4)) << hex;
  std::uint64_t bits = std::stoull(hex, nullptr, 16);
  if (width < 64 && (bits >> (width - 1)) & 1u) bits |= ~std::uint64_t{0} << width;
  return static_cast<std::int64_t>(bits);
}

// `value` (a float64 output) against the raw word it came from, of `fraction` bits: exactly
// raw * 2^-fraction where the raw word has at most 53 significant bits, otherwise the nearest
// double to it. True when float64 lost bits that the raw word keeps.
bool check_egress(double value, std::int64_t raw, int fraction, const std::string& what) {
  // value * 2^fraction is exact (a power of two) and an integer below 2^63.
  const double scaled = std::ldexp(value, fraction);
  const std::int64_t back = static_cast<std::int64_t>(scaled);
  EXPECT_EQ(static_cast<double>(back), scaled) << what;
  const std::uint64_t magnitude = raw < 0 ? 0 - static_cast<std::uint64_t>(raw) : raw;
  if (magnitude < (std::uint64_t{1} << 53)) {
    EXPECT_EQ(back, raw) << what;
    return false;
  }
  // Nearest: within half a unit of the double's last place (2^(bits - 53) raw units).
  int bits = 0;
  while (bits < 64 && (magnitude >> bits) != 0)
    ++bits;
  const std::int64_t half_ulp = std::int64_t{1} << (bits - 54);
  EXPECT_LE(std::llabs(back - raw), half_ulp) << what;
  return back != raw;
}

TEST(FixedPoint, RawStateHoldsTheDatapathWordsTheFloatOutputsRound) {
  // Positions in Q4.60: the lattice's 1-5 cm positions have 55-58 significant bits, more than
  // a double holds. Velocities and D stay in Q8.52, where the values here fit 53 bits.
  const nlohmann::json doc = random_lattice(5, 4, 3, 3, 0.004);
  const CliRun r = run_rheosim("run", doc, "raw_fixed",
                               {"accelerator.number_format=fixed",
                                "accelerator.fixed_point.position=Q4.60", "output.raw_fixed=true"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(r.report["numerics"]["overflows"]["total"], 0);
  const nlohmann::json& formats = r.report["numerics"]["raw_fixed"]["formats"];
  EXPECT_EQ(formats["x"], "Q4.60");
  EXPECT_EQ(formats["vx"], "Q8.52");
  EXPECT_EQ(formats["fx"], "Q20.44");
  EXPECT_EQ(formats["damper_length"], "Q8.52");

  const auto nodes = csv_body(r.out_dir + "/nodes_final.csv");
  const auto raw_nodes = csv_body(r.out_dir + "/nodes_final_raw.csv");
  ASSERT_EQ(raw_nodes.size(), nodes.size());
  ASSERT_EQ(nodes.size(), 4u * 3u * 3u);
  int bits_lost = 0;
  std::int64_t sum[3] = {0, 0, 0};
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    ASSERT_EQ(raw_nodes[i].size(), 10u);
    EXPECT_EQ(raw_nodes[i][0], std::to_string(i));
    for (int c = 0; c < 3; ++c) {
      bits_lost += check_egress(std::stod(nodes[i][1 + c]), from_hex(raw_nodes[i][1 + c], 64), 60,
                                "x of point " + std::to_string(i));
      EXPECT_FALSE(check_egress(std::stod(nodes[i][4 + c]), from_hex(raw_nodes[i][4 + c], 60), 52,
                                "v of point " + std::to_string(i)));
      sum[c] += from_hex(raw_nodes[i][7 + c], 64);
    }
  }
  // Float64 rounded some positions; the raw words kept the bits.
  EXPECT_GT(bits_lost, 0);
  // Internal forces come in pairs ±f e of one rounded word, summed exactly (the accumulator has
  // the force's fraction bits): over all points they cancel to the last bit.
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(sum[c], 0) << "component " << c;

  // Elements: in the scenario's order, D as elements_final.csv holds it, and the table
  // position the device kept it at, as element_order.csv lists it.
  const auto elements = csv_body(r.out_dir + "/elements_final.csv");
  const auto raw_elements = csv_body(r.out_dir + "/elements_final_raw.csv");
  const auto order = csv_body(r.out_dir + "/element_order.csv");
  ASSERT_EQ(raw_elements.size(), elements.size());
  ASSERT_EQ(order.size(), elements.size());
  std::vector<int> seen(elements.size(), 0);
  for (std::size_t k = 0; k < elements.size(); ++k) {
    EXPECT_EQ(raw_elements[k][0], std::to_string(k));
    const std::size_t position = std::stoul(raw_elements[k][1]);
    ASSERT_LT(position, order.size());
    EXPECT_EQ(order[position][0], std::to_string(position));
    EXPECT_EQ(order[position][1], std::to_string(k));
    ++seen[position];
    EXPECT_FALSE(check_egress(std::stod(elements[k][2]), from_hex(raw_elements[k][2], 60), 52,
                              "D of element " + std::to_string(k)));
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(seen.size()));
}

TEST(FixedPoint, RawStateIsRefusedOutsideFixedPoint) {
  const nlohmann::json doc = random_lattice(5, 3, 3, 3, 0.001);
  const CliRun r = run_rheosim("run", doc, "raw_float", {"output.raw_fixed=true"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("output.raw_fixed: the raw fixed-point state needs "
                          "accelerator.number_format = fixed, got float64"),
            std::string::npos)
      << r.output;
  // The host's float64 state (sw-integrate) and a table streamed through DRAM hold no raw words.
  const CliRun host = run_rheosim(
      "run", doc, "raw_host",
      {"output.raw_fixed=true", "accelerator.number_format=fixed", "partition=sw-integrate"});
  EXPECT_EQ(host.exit_code, 2) << host.output;
  EXPECT_NE(host.output.find("output.raw_fixed: with partition sw-integrate"), std::string::npos)
      << host.output;
  const CliRun streamed = run_rheosim("run", doc, "raw_streamed",
                                      {"output.raw_fixed=true", "accelerator.number_format=fixed",
                                       "accelerator.element_capacity=8"});
  EXPECT_EQ(streamed.exit_code, 2) << streamed.output;
  EXPECT_NE(streamed.output.find("elements exceed accelerator.element_capacity (8)"),
            std::string::npos)
      << streamed.output;
  const CliRun g = run_rheosim("golden", doc, "raw_golden", {"output.raw_fixed=true"});
  EXPECT_EQ(g.exit_code, 2) << g.output;
  EXPECT_NE(g.output.find("output.raw_fixed: the golden model computes in float64"),
            std::string::npos)
      << g.output;
}

}  // namespace
}  // namespace rheosim::testing
