// The material fit: the element's forward models against closed forms derived by hand, the
// measured-curve reader's refusals, and fits of synthetic noisy curves with known parameters.

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sw/fit/indentation_fit.hpp"
#include "sw/fit/measured_curve.hpp"
#include "sw/fit/three_element.hpp"
#include "sw/fit/three_element_fit.hpp"
#include "sw/scenario/config_object.hpp"

namespace rheosim {
namespace {

std::vector<double> grid(double end_s, int n) {
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    t[static_cast<std::size_t>(i)] = end_s * i / (n - 1);
  return t;
}

// Creep under a force F0 applied at t = 0 and held: model.md's closed form.
double creep_closed_form(const ThreeElementParams& p, double f0, double t) {
  return f0 / p.k1 * (1 - std::exp(-p.k1 * t / p.c1)) + f0 * t / p.c2;
}

// Force for a displacement ramp at rate r until T, then held (derived by hand from
// F = k1 u + c1 du/dt = c2 dd/dt, x = u + d): with tau = (c1 + c2)/k1,
//   t <= T: F = c2 r/(c1 + c2) (c1 + c2 (1 - exp(-t/tau)))
//   t >  T: F = c2^2 r/(c1 + c2) (1 - exp(-T/tau)) exp(-(t - T)/tau)
double ramp_hold_closed_form(const ThreeElementParams& p, double rate, double ramp_s, double t) {
  const double c = p.c1 + p.c2, tau = c / p.k1;
  if (t <= ramp_s) return p.c2 * rate / c * (p.c1 + p.c2 * (1 - std::exp(-t / tau)));
  return p.c2 * p.c2 * rate / c * (1 - std::exp(-ramp_s / tau)) * std::exp(-(t - ramp_s) / tau);
}

const ThreeElementParams kTruth{100.0, 10.0, 50.0};  // model.md's creep example

TEST(ThreeElementForward, CreepMatchesClosedForm) {
  const std::vector<double> t = grid(2.0, 201);
  const std::vector<double> force(t.size(), 1.5);
  const std::vector<double> x = displacement_from_force(kTruth, t, force);
  for (std::size_t i = 0; i < t.size(); ++i)
    EXPECT_NEAR(x[i], creep_closed_form(kTruth, 1.5, t[i]), 1e-13) << "t = " << t[i];
}

TEST(ThreeElementForward, CreepMatchesModelMdExample) {
  // model.md: initial length 1.2 m, F = 1 N; length at release (0.3 s) about 1.215502 m.
  const std::vector<double> t = grid(0.3, 31);
  const std::vector<double> x = displacement_from_force(kTruth, t, std::vector<double>(31, 1.0));
  EXPECT_NEAR(1.2 + x.back(), 1.215502, 1e-6);
}

TEST(ThreeElementForward, LockedDamperCreepsToForceOverK1) {
  // c2 -> infinity: a Voigt solid, whose creep ends at F0/k1 and never flows.
  const ThreeElementParams voigt{100.0, 10.0, 1e15};
  const std::vector<double> t = grid(5.0, 101);  // 50 Voigt time constants
  const std::vector<double> x = displacement_from_force(voigt, t, std::vector<double>(101, 2.0));
  EXPECT_NEAR(x.back(), 2.0 / 100.0, 1e-12);
  EXPECT_NEAR(x[50], 2.0 / 100.0, 1e-12);  // already settled at 2.5 s: no flow term
}

TEST(ThreeElementForward, RampHoldRelaxationMatchesClosedForm) {
  const double rate = 0.01, ramp_s = 0.4;
  const std::vector<double> t = grid(2.0, 201);  // t = 0.4 s is a sample: the corner
  std::vector<double> x;
  for (double ti : t)
    x.push_back(rate * std::min(ti, ramp_s));
  const std::vector<double> f = force_from_displacement(kTruth, t, x);
  EXPECT_EQ(f[0], 0.0);  // at rest before the first sample
  for (std::size_t i = 1; i < t.size(); ++i)
    EXPECT_NEAR(f[i], ramp_hold_closed_form(kTruth, rate, ramp_s, t[i]), 1e-13) << t[i];
}

TEST(ThreeElementForward, LockedDamperRelaxationIsAVoigtSolid) {
  // c2 -> infinity under a ramp: F = k1 x + c1 r, no relaxation in the hold.
  const ThreeElementParams voigt{100.0, 10.0, 1e15};
  const std::vector<double> t = grid(1.0, 11);
  std::vector<double> x;
  for (double ti : t)
    x.push_back(0.01 * std::min(ti, 0.5));
  const std::vector<double> f = force_from_displacement(voigt, t, x);
  EXPECT_NEAR(f[3], 100.0 * x[3] + 10.0 * 0.01, 1e-9);
  EXPECT_NEAR(f[10], 100.0 * 0.005, 1e-9);
}

TEST(ThreeElementForward, ExactForPiecewiseLinearInputsAtAnySampling) {
  // A force ramp then hold, and a displacement ramp then hold, sampled coarsely and finely:
  // an exact integrator gives the same values at the shared times.
  const std::vector<double> coarse = grid(1.0, 11), fine = grid(1.0, 1001);
  auto ramp = [](const std::vector<double>& t, double corner) {
    std::vector<double> v;
    for (double ti : t)
      v.push_back(std::min(ti, corner) / corner);
    return v;
  };
  const auto xc = displacement_from_force(kTruth, coarse, ramp(coarse, 0.3));
  const auto xf = displacement_from_force(kTruth, fine, ramp(fine, 0.3));
  const auto fc = force_from_displacement(kTruth, coarse, ramp(coarse, 0.3));
  const auto ff = force_from_displacement(kTruth, fine, ramp(fine, 0.3));
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    EXPECT_NEAR(xc[i], xf[100 * i], 1e-14 * (1 + std::abs(xf[100 * i]))) << coarse[i];
    EXPECT_NEAR(fc[i], ff[100 * i], 1e-11 * (1 + std::abs(ff[100 * i]))) << coarse[i];
  }
}

TEST(ThreeElementForward, RelaxationInvertsCreep) {
  // Drive the relaxation model with the creep model's displacement, finely sampled: the force
  // comes back as the held force (to the interpolation error of x between samples).
  const std::vector<double> t = grid(1.0, 20001);
  const std::vector<double> force(t.size(), 1.0);
  const auto x = displacement_from_force(kTruth, t, force);
  const auto f = force_from_displacement(kTruth, t, x);
  for (std::size_t i = 100; i < t.size(); i += 1000)
    EXPECT_NEAR(f[i], 1.0, 2e-3) << t[i];
}

// ---- the CSV reader ------------------------------------------------------------------------

std::string refusal(const std::string& text, std::size_t min_rows = 1) {
  try {
    parse_measured_curve(text, "data.csv", min_rows);
  } catch (const CurveError& e) {
    return e.what();
  }
  return "";
}

TEST(MeasuredCurveCsv, ReadsColumnsInAnyOrderWithExtrasAndCrlf) {
  const MeasuredCurve c = parse_measured_curve(
      "note,displacement_m, t_s ,force_N\r\na,0.5,0,1\r\nb,0.25,1e-3,+2\r\n", "d.csv", 2);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.t_s[1], 1e-3);
  EXPECT_EQ(c.force_N[1], 2.0);
  EXPECT_EQ(c.displacement_m[0], 0.5);
  EXPECT_EQ(c.line[1], 3u);
}

TEST(MeasuredCurveCsv, RefusesAnEmptyFile) {
  EXPECT_NE(refusal("").find("data.csv: empty file"), std::string::npos) << refusal("");
  EXPECT_NE(refusal("\n\n").find("empty file"), std::string::npos);
}

TEST(MeasuredCurveCsv, RefusesADirectoryAndAMissingFile) {
  const std::string dir = ::testing::TempDir();
  for (const std::string& path : {dir, dir + "/no_such_curve.csv"}) {
    try {
      read_measured_curve(path, 6);
      ADD_FAILURE() << path << " accepted";
    } catch (const CurveError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ": cannot be read", 0), 0u) << e.what();
    }
  }
}

TEST(MeasuredCurveCsv, RefusesMissingColumnsListingNeededAndFound) {
  const std::string why = refusal("t_s,force,displacement_m\n0,1,0\n");
  EXPECT_NE(why.find("line 1"), std::string::npos) << why;
  EXPECT_NE(why.find("missing column(s) force_N;"), std::string::npos) << why;
  EXPECT_NE(why.find("found 't_s', 'force', 'displacement_m'"), std::string::npos) << why;
}

TEST(MeasuredCurveCsv, RefusesARepeatedColumn) {
  const std::string why = refusal("t_s,force_N,displacement_m,t_s\n0,1,0,0\n");
  EXPECT_NE(why.find("column 't_s' appears twice"), std::string::npos) << why;
}

TEST(MeasuredCurveCsv, RefusesNanNamingLineAndColumn) {
  const std::string why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.1,1,0.1\n0.2,nan,0.2\n");
  EXPECT_NE(why.find("data.csv: line 4, column 'force_N': 'nan' is not a finite number"),
            std::string::npos)
      << why;
}

TEST(MeasuredCurveCsv, RefusesInfinity) {
  const std::string why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.1,1,-inf\n");
  EXPECT_NE(why.find("line 3, column 'displacement_m': '-inf' is not a finite number"),
            std::string::npos)
      << why;
}

TEST(MeasuredCurveCsv, RefusesTextAndEmptyCells) {
  std::string why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.1,1.0x,0.1\n");
  EXPECT_NE(why.find("line 3, column 'force_N': '1.0x' is not a number"), std::string::npos) << why;
  why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.1,,0.1\n");
  EXPECT_NE(why.find("line 3, column 'force_N': empty cell"), std::string::npos) << why;
}

TEST(MeasuredCurveCsv, RefusesTimeThatDoesNotIncrease) {
  std::string why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.2,1,0\n0.1,1,0\n");
  EXPECT_NE(why.find("line 4, column 't_s': time 0.1 s is not after 0.2 s on line 3"),
            std::string::npos)
      << why;
  why = refusal("t_s,force_N,displacement_m\n0,1,0\n0,1,0\n");
  EXPECT_NE(why.find("line 3, column 't_s'"), std::string::npos) << why;
}

TEST(MeasuredCurveCsv, CountsFileLinesThroughBlankLinesAndQuotedNewlines) {
  // Line 2 holds a quoted note spanning two lines, line 4 is blank: the bad value is on line 6.
  const std::string text =
      "t_s,force_N,displacement_m,note\n0,1,0,\"two\nlines\"\n\n0.1,1,0,x\n0.2,bad,0,y\n";
  const std::string why = refusal(text);
  EXPECT_NE(why.find("line 6, column 'force_N'"), std::string::npos) << why;
}

TEST(MeasuredCurveCsv, RefusesShortRows) {
  const std::string why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.1,1\n");
  EXPECT_NE(why.find("line 3: 2 cell(s), but column 'displacement_m' is cell 3"), std::string::npos)
      << why;
}

TEST(MeasuredCurveCsv, RefusesTooFewRows) {
  const std::string why = refusal("t_s,force_N,displacement_m\n0,1,0\n0.1,1,0\n", 6);
  EXPECT_NE(why.find("2 sample row(s) after the header; the fit needs at least 6"),
            std::string::npos)
      << why;
}

// ---- fits of synthetic curves ----------------------------------------------------------------

// Gaussian noise of `fraction` of the values' range, from a fixed seed.
void add_noise(std::vector<double>& v, double fraction, std::uint64_t seed) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, fraction * (*hi - *lo));
  for (double& x : v)
    x += noise(rng);
}

// Each parameter within `rel_error` of the truth and within 3 standard errors of it (one 95 %
// interval in twenty misses by chance, so single curves are checked at 3 sigma; the 95 %
// intervals' coverage is checked over many curves below). The interval is a normal one in
// ln p: centred on ln p, and a normal variable of deviation sigma_log leaves its half-width w
// with probability erfc(w / (sigma_log sqrt 2)) = 5 %.
void expect_recovered(const FitResult& fit, const ThreeElementParams& truth, double rel_error) {
  ASSERT_EQ(fit.parameters.size(), 3u);
  const double want[3] = {truth.k1, truth.c1, truth.c2};
  for (int j = 0; j < 3; ++j) {
    const ParameterEstimate& e = fit.parameters[static_cast<std::size_t>(j)];
    EXPECT_TRUE(e.identifiable) << e.name << ": " << e.note;
    EXPECT_LT(std::abs(e.value / want[j] - 1), rel_error) << e.name << " = " << e.value;
    EXPECT_LT(std::abs(std::log(e.value / want[j])), 3 * e.sigma_log) << e.name;
    const double below = std::log(e.value / e.ci_low), above = std::log(e.ci_high / e.value);
    EXPECT_NEAR(below, above, 1e-9) << e.name;
    EXPECT_NEAR(std::erfc(above / (e.sigma_log * std::sqrt(2.0))), 0.05, 1e-4) << e.name;
  }
  EXPECT_FALSE(fit.poor_fit) << (fit.poor_reasons.empty() ? "" : fit.poor_reasons.front());
}

MeasuredCurve creep_curve(const ThreeElementParams& p, double f0, double end_s, int n) {
  MeasuredCurve c;
  c.source = "synthetic";
  c.force_column = "force_N";
  c.t_s = grid(end_s, n);
  for (double t : c.t_s)
    c.displacement_m.push_back(creep_closed_form(p, f0, t));
  c.force_N.assign(c.t_s.size(), f0);
  c.line.assign(c.t_s.size(), 0);
  return c;
}

MeasuredCurve ramp_hold_curve(const ThreeElementParams& p, double rate, double ramp_s, double end_s,
                              int n) {
  MeasuredCurve c;
  c.source = "synthetic";
  c.force_column = "force_N";
  c.t_s = grid(end_s, n);
  for (double t : c.t_s) {
    c.displacement_m.push_back(rate * std::min(t, ramp_s));
    c.force_N.push_back(t == 0 ? 0.0 : ramp_hold_closed_form(p, rate, ramp_s, t));
  }
  c.line.assign(c.t_s.size(), 0);
  return c;
}

TEST(ThreeElementFit, RecoversCreepParametersFromNoisyCurve) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    MeasuredCurve c = creep_curve(kTruth, 1.0, 2.0, 401);
    add_noise(c.displacement_m, 0.01, seed);
    ASSERT_EQ(guess_test(c), CurveTest::creep);
    const FitResult fit = fit_three_element(CurveTest::creep, c);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_recovered(fit, kTruth, 0.05);
    // The residual is the noise: about 1 % of the range, unstructured.
    EXPECT_NEAR(fit.normalized_rms, 0.01, 0.002);
    EXPECT_FALSE(fit.structured);
  }
}

TEST(ThreeElementFit, ConfidenceIntervalsHaveTheirCoverage) {
  // Over 2000 noisy creep curves, the number of 95 % intervals that hold the truth is
  // binomial (n = 2000, p = 0.95: 1900 expected, standard deviation 9.7). It must lie in
  // [1851, 1943]: with 95 % intervals each bound fails with probability below 1e-6 (exact
  // binomial tails: P(X < 1851) = 9.6e-7, P(X > 1943) = 6.9e-7), so one of the six (three
  // parameters) below 6e-6; 90 % intervals pass the lower bound with probability 4.6e-5 and
  // 99 % ones the upper with 8e-12. (The curves' seeds are fixed: the probabilities are those
  // of a choice of seeds.) The reported standard errors must also match the actual scatter of
  // the estimates within 10 % (the ratio's own scatter over 2000 curves is about 1.6 %).
  // About a second.
  const int curves = 2000;
  const double want[3] = {kTruth.k1, kTruth.c1, kTruth.c2};
  int inside[3] = {0, 0, 0};
  double scatter[3] = {0, 0, 0}, reported[3] = {0, 0, 0};
  for (int seed = 0; seed < curves; ++seed) {
    MeasuredCurve c = creep_curve(kTruth, 1.0, 2.0, 201);
    add_noise(c.displacement_m, 0.01, 100 + static_cast<std::uint64_t>(seed));
    const FitResult fit = fit_three_element(CurveTest::creep, c);
    for (int j = 0; j < 3; ++j) {
      const ParameterEstimate& e = fit.parameters[static_cast<std::size_t>(j)];
      inside[j] += e.ci_low <= want[j] && want[j] <= e.ci_high;
      scatter[j] += std::pow(std::log(e.value / want[j]), 2);
      reported[j] += e.sigma_log * e.sigma_log;
    }
  }
  for (int j = 0; j < 3; ++j) {
    SCOPED_TRACE("parameter " + std::to_string(j));
    EXPECT_GE(inside[j], 1851);
    EXPECT_LE(inside[j], 1943);
    const double ratio = std::sqrt(scatter[j] / reported[j]);
    EXPECT_GT(ratio, 0.9);
    EXPECT_LT(ratio, 1.1);
  }
}

TEST(ThreeElementFit, RecoversRelaxationParametersFromNoisyRampHold) {
  const ThreeElementParams truth{200.0, 2.0, 60.0};  // push_release.json's material
  for (std::uint64_t seed : {4u, 5u, 6u}) {
    MeasuredCurve c = ramp_hold_curve(truth, 0.08, 0.1, 1.0, 501);
    add_noise(c.force_N, 0.01, seed);
    ASSERT_EQ(guess_test(c), CurveTest::relaxation);
    const FitResult fit = fit_three_element(CurveTest::relaxation, c);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_recovered(fit, truth, 0.05);
  }
}

TEST(ThreeElementFit, NoFlowLeavesC2NotIdentifiable) {
  // A Voigt solid's creep: the damper never moves, so no value of c2 above some bound is
  // excluded. k1 and c1 are still fixed.
  MeasuredCurve c = creep_curve({100.0, 10.0, 1e12}, 1.0, 2.0, 401);
  add_noise(c.displacement_m, 0.01, 7);
  const FitResult fit = fit_three_element(CurveTest::creep, c);
  EXPECT_FALSE(fit.poor_fit);
  EXPECT_TRUE(fit.parameters[0].identifiable);
  EXPECT_NEAR(fit.parameters[0].value, 100.0, 5.0);
  EXPECT_TRUE(fit.parameters[1].identifiable);
  EXPECT_FALSE(fit.parameters[2].identifiable) << fit.parameters[2].value;
  EXPECT_NE(fit.parameters[2].note.find("acts as infinite"), std::string::npos)
      << fit.parameters[2].note;
}

TEST(ThreeElementFit, BarelyFlowingCreepLeavesC2NotIdentifiable) {
  // c2 = 4e4 N s/m: 2 s of 1 N flow 5e-5 m, half the noise. The optimum is finite (its log
  // interval spans a factor of only about 5 either way) but the data do not exclude
  // c2 = infinity: flagged, not printed as a value.
  MeasuredCurve c = creep_curve({100.0, 10.0, 4e4}, 1.0, 2.0, 401);
  add_noise(c.displacement_m, 0.01, 7);
  const FitResult fit = fit_three_element(CurveTest::creep, c);
  EXPECT_TRUE(fit.parameters[0].identifiable);
  EXPECT_TRUE(fit.parameters[1].identifiable);
  const ParameterEstimate& c2 = fit.parameters[2];
  EXPECT_FALSE(c2.at_bound);
  EXPECT_FALSE(c2.identifiable);
  EXPECT_GE(1.96 * c2.sigma_log, 1.0);
  EXPECT_LT(1.96 * c2.sigma_log, std::log(10.0));  // a width rule of a factor 10 would pass it
  EXPECT_NE(c2.note.find("exclude neither 0 nor infinity"), std::string::npos) << c2.note;
}

TEST(ThreeElementFit, ForceThatRisesThenFallsUnderSteadyPushIsAPoorFit) {
  // A displacement growing at a constant rate: the three-element force can only rise toward
  // c2 r. A force that rises and falls back (a hump) cannot be followed.
  MeasuredCurve c;
  c.source = "hump";
  c.force_column = "force_N";
  c.t_s = grid(1.0, 201);
  for (double t : c.t_s) {
    c.displacement_m.push_back(0.01 * t);
    c.force_N.push_back(std::sin(M_PI * t));
  }
  c.line.assign(c.t_s.size(), 0);
  add_noise(c.force_N, 0.01, 8);
  const FitResult fit = fit_three_element(CurveTest::relaxation, c);
  EXPECT_TRUE(fit.poor_fit);
  EXPECT_FALSE(fit.poor_reasons.empty());
}

TEST(ThreeElementFit, OscillatingCreepIsAPoorFit) {
  // Under a held force the element creeps monotonically; a displacement oscillating about a
  // rising line is structure the model cannot follow.
  MeasuredCurve c = creep_curve(kTruth, 1.0, 2.0, 401);
  for (std::size_t i = 0; i < c.size(); ++i)
    c.displacement_m[i] += 0.002 * std::sin(2 * M_PI * 3 * c.t_s[i]);
  add_noise(c.displacement_m, 0.002, 9);
  const FitResult fit = fit_three_element(CurveTest::creep, c);
  EXPECT_TRUE(fit.poor_fit);
  EXPECT_TRUE(fit.structured);
}

// ---- indentation on a small lattice ------------------------------------------------------------

// A 3x3x3 cube pressed 2 mm on its top face in 20 ms and held for 60 ms: about 1600 steps of
// 27 points, a few milliseconds per golden run.
nlohmann::json small_indentation_scenario(double k1, double c1, double c2) {
  nlohmann::json s = nlohmann::json::parse(R"({
    "name": "small_press",
    "object": {"lattice": {"nx": 3, "ny": 3, "nz": 3, "spacing_m": 0.02, "diagonals": "face",
                           "total_mass_kg": 0.05,
                           "material": {"k1": 1, "c1": 1, "c2": 1, "damper_share": 0.5}}},
    "fixed_nodes": {"face": "z-"},
    "loads": [{"type": "indenter", "nodes": {"face": "z+"}, "direction": [0, 0, -1],
               "path": [[0.0, 0.0], [0.02, 0.002], [0.08, 0.002]], "release_s": 0.08}],
    "time": {"dt_s": 5e-5, "duration_s": 0.08, "integrator": "semi-implicit-euler"}
  })");
  nlohmann::json& m = s["object"]["lattice"]["material"];
  m["k1"] = k1, m["c1"] = c1, m["c2"] = c2;
  return s;
}

// The "measured" curve of an indentation: the golden model's indenter force on the scenario
// at the true material (group `group` of a mesh), with 1 % noise, and the indenter's path (a
// ramp to `press_m` over 20 ms, then held).
MeasuredCurve golden_indentation_curve(const nlohmann::json& at_truth,
                                       const ThreeElementParams& truth, double end_s, int samples,
                                       double press_m, std::uint64_t seed,
                                       const std::string& group = "") {
  MeasuredCurve c;
  c.source = "golden";
  c.force_column = "reaction_force_N";
  c.t_s = grid(end_s, samples);
  c.force_N = simulate_indenter_force(at_truth, truth, c.t_s, group);
  for (double t : c.t_s)
    c.displacement_m.push_back(press_m * std::min(t, 0.02) / 0.02);
  c.line.assign(c.t_s.size(), 0);
  add_noise(c.force_N, 0.01, seed);
  return c;
}

TEST(IndentationFit, RecoversTheScenarioMaterialFromAStartTwiceOff) {
  const ThreeElementParams truth{200.0, 2.0, 60.0};
  const MeasuredCurve c = golden_indentation_curve(
      small_indentation_scenario(truth.k1, truth.c1, truth.c2), truth, 0.08, 161, 0.002, 10);
  const nlohmann::json start =
      small_indentation_scenario(2 * truth.k1, 0.5 * truth.c1, 2 * truth.c2);
  const IndentationFit r = fit_indentation(start, c);
  EXPECT_EQ(r.samples_used, c.size());
  EXPECT_EQ(r.samples_beyond, 0u);
  EXPECT_EQ(r.damper_share, 0.5);
  EXPECT_LT(r.max_displacement_mismatch_m, 1e-12);
  expect_recovered(r.fit, truth, 0.05);
}

// The 2 x 1 x 1 box of tests/sw/meshes (groups "soft" and "hard", "base" and "top"), 2 cm a
// unit, pressed 1 mm from the top; `soft` is the material of the soft half.
nlohmann::json mesh_indentation_scenario(const ThreeElementParams& soft) {
  nlohmann::json s = nlohmann::json::parse(R"({
    "name": "small_mesh_press",
    "object": {"mesh": {"file": "", "scale_m": 0.02, "elements": "edges", "density_kg_m3": 1e5,
                        "materials": {"soft": {"k1": 1, "c1": 1, "c2": 1, "damper_share": 0.5},
                                      "hard": {"k1": 400, "c1": 4, "c2": 100,
                                               "damper_share": 0.5}}}},
    "fixed_nodes": {"group": "base"},
    "loads": [{"type": "indenter", "nodes": {"group": "top"}, "direction": [0, 0, -1],
               "path": [[0.0, 0.0], [0.02, 0.001], [0.12, 0.001]], "release_s": 0.12}],
    "time": {"dt_s": 2e-5, "duration_s": 0.12}
  })");
  s["object"]["mesh"]["file"] = std::string(RHEOSIM_SOURCE_DIR) + "/tests/sw/meshes/box_tet.msh";
  nlohmann::json& m = s["object"]["mesh"]["materials"]["soft"];
  m["k1"] = soft.k1, m["c1"] = soft.c1, m["c2"] = soft.c2;
  return s;
}

TEST(IndentationFit, RecoversOneMaterialGroupOfAMesh) {
  // A hold of about one flow time constant (c1 + c2) / k1 = 0.11 s: c2 shows.
  const ThreeElementParams truth{200.0, 2.0, 20.0};
  const MeasuredCurve c = golden_indentation_curve(mesh_indentation_scenario(truth), truth, 0.12,
                                                   121, 0.001, 11, "soft");
  const nlohmann::json start =
      mesh_indentation_scenario({2 * truth.k1, 0.5 * truth.c1, 2 * truth.c2});
  const IndentationFit r = fit_indentation(start, c, "soft");
  EXPECT_EQ(r.material_key, "object.mesh.materials.soft");
  expect_recovered(r.fit, truth, 0.05);
  // Two materials and none named: refused, naming both.
  try {
    fit_indentation(start, c);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hard, soft"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fit_indentation(start, c, "firm"), ConfigError);
}

TEST(IndentationFit, RefusesAScenarioWithoutIndenter) {
  nlohmann::json s = small_indentation_scenario(200, 2, 60);
  s["loads"] = nlohmann::json::array();
  MeasuredCurve c = creep_curve(kTruth, 1.0, 0.05, 11);
  try {
    fit_indentation(s, c);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no indenter"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rheosim
