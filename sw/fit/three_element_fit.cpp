#include "sw/fit/three_element_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace rheosim {

const char* to_string(CurveTest test) {
  switch (test) {
    case CurveTest::creep:
      return "creep";
    case CurveTest::relaxation:
      return "relaxation";
    case CurveTest::indentation:
      return "indentation";
  }
  return "?";
}

std::string fitted_column(CurveTest test, const MeasuredCurve& curve) {
  return test == CurveTest::creep ? "displacement_m" : curve.force_column;
}

const std::vector<double>& fitted_values(CurveTest test, const MeasuredCurve& curve) {
  return test == CurveTest::creep ? curve.displacement_m : curve.force_N;
}

std::vector<double> predict_three_element(CurveTest test, const MeasuredCurve& curve,
                                          const ThreeElementParams& p) {
  if (test == CurveTest::creep) return displacement_from_force(p, curve.t_s, curve.force_N);
  return force_from_displacement(p, curve.t_s, curve.displacement_m);
}

namespace {

// Least-squares line through (t, y) over samples [first, size): slope and value at t = t0.
std::pair<double, double> line_fit(const std::vector<double>& t, const std::vector<double>& y,
                                   std::size_t first) {
  const double n = static_cast<double>(t.size() - first);
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = first; i < t.size(); ++i) {
    const double ti = t[i] - t.front();
    st += ti, sy += y[i], stt += ti * ti, sty += ti * y[i];
  }
  const double den = n * stt - st * st;
  const double slope = den > 0 ? (n * sty - st * sy) / den : 0.0;
  return {slope, (sy - slope * st) / n};
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

double spread(const std::vector<double>& v, std::size_t first, std::size_t last) {
  const auto [lo, hi] = std::minmax_element(v.begin() + first, v.begin() + last);
  return *hi - *lo;
}

std::string shortest_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::vector<Eigen::VectorXd> creep_starts(const MeasuredCurve& c) {
  const double duration = c.t_s.back() - c.t_s.front();
  const std::size_t n = c.size();
  // The held force: the mean after the first sample (the step may be there or at t0).
  const double f0 =
      std::accumulate(c.force_N.begin() + 1, c.force_N.end(), 0.0) / static_cast<double>(n - 1);
  const std::vector<double>& x = c.displacement_m;
  const double f = std::abs(f0) > 0 ? f0 : 1.0;
  const double x_end = std::abs(x.back()) > 0 ? x.back() : max_abs(x) > 0 ? max_abs(x) : 1.0;
  // Long-time behaviour: x ~ F0/k1 + F0 t/c2 over the last third.
  const auto [slope, intercept] = line_fit(c.t_s, x, 2 * n / 3);
  double k1 = intercept / f > 0 ? f / intercept : f / x_end;
  double c2 = slope / f > 0 ? f / slope : 1e3 * f * duration / x_end;
  if (!(k1 > 0) || !std::isfinite(k1)) k1 = std::abs(f / x_end);
  if (!(c2 > 0) || !std::isfinite(c2)) c2 = std::abs(1e3 * f * duration / x_end);
  std::vector<Eigen::VectorXd> starts;
  for (double tau_fraction : {0.02, 0.1, 0.3})
    for (double c2_factor : {1.0, 10.0}) {
      Eigen::VectorXd s(3);
      s << k1, k1 * tau_fraction * duration, c2 * c2_factor;
      starts.push_back(s);
    }
  return starts;
}

std::vector<Eigen::VectorXd> relaxation_starts(const MeasuredCurve& c) {
  const double duration = c.t_s.back() - c.t_s.front();
  const double x_max = spread(c.displacement_m, 0, c.size());
  const double f_max = max_abs(c.force_N);
  const double k = x_max > 0 && f_max > 0 ? f_max / x_max : 1.0;
  std::vector<Eigen::VectorXd> starts;
  // tau = (c1 + c2)/k1, the relaxation time; q = c1/(c1 + c2).
  for (double k_factor : {1.0, 3.0})
    for (double tau_fraction : {0.05, 0.3, 2.0})
      for (double q : {0.05, 0.5}) {
        const double k1 = k * k_factor, c_sum = k1 * tau_fraction * duration;
        Eigen::VectorXd s(3);
        s << k1, q * c_sum, (1 - q) * c_sum;
        starts.push_back(s);
      }
  return starts;
}

}  // namespace

CurveTest guess_test(const MeasuredCurve& c) {
  // The spread over the second half relative to the largest magnitude: near 0 for the held
  // column (a held force varies by the load cell's noise, a held displacement not at all).
  const std::size_t half = c.size() / 2;
  auto held_share = [&](const std::vector<double>& v) {
    const double largest = max_abs(v);
    return largest > 0 ? spread(v, half, c.size()) / largest : 0.0;
  };
  return held_share(c.force_N) <= held_share(c.displacement_m) ? CurveTest::creep
                                                               : CurveTest::relaxation;
}

ThreeElementParams three_element_params(const FitResult& fit) {
  ThreeElementParams p;
  for (const ParameterEstimate& e : fit.parameters) {
    if (e.name == "k1") p.k1 = e.value;
    if (e.name == "c1") p.c1 = e.value;
    if (e.name == "c2") p.c2 = e.value;
  }
  return p;
}

FitResult fit_three_element(CurveTest test, const MeasuredCurve& curve) {
  if (test == CurveTest::indentation)
    throw std::invalid_argument("fit_three_element: an indentation curve is fitted on a scenario");
  // A curve with nothing to fit, or nothing driving it, is refused rather than fitted to
  // whatever the optimizer stops at.
  const std::vector<double>& driving =
      test == CurveTest::creep ? curve.force_N : curve.displacement_m;
  const std::string fitted_name = fitted_column(test, curve);
  const std::string driving_name = test == CurveTest::creep ? curve.force_column : "displacement_m";
  const std::vector<double>& y = fitted_values(test, curve);
  if (spread(y, 0, y.size()) == 0)
    throw CurveError(curve.source + ": column '" + fitted_name + "' has the same value (" +
                     shortest_text(y.front()) + ") on every line: a " + to_string(test) +
                     " fit needs it to change");
  if (max_abs(driving) == 0)
    throw CurveError(curve.source + ": column '" + driving_name + "' is 0 on every line: a " +
                     to_string(test) + " test " +
                     (test == CurveTest::creep ? "holds a force" : "imposes a displacement") +
                     ", and this curve has none");
  PositiveFitProblem problem;
  problem.names = {"k1", "c1", "c2"};
  problem.units = {"N/m", "N s/m", "N s/m"};
  problem.measured =
      Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  problem.model = [test, &curve](const Eigen::VectorXd& p) {
    const std::vector<double> v = predict_three_element(test, curve, {p[0], p[1], p[2]});
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  problem.starts = test == CurveTest::creep ? creep_starts(curve) : relaxation_starts(curve);
  return fit_positive_parameters(problem);
}

}  // namespace rheosim
