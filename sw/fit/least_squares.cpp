#include "sw/fit/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include <unsupported/Eigen/LevenbergMarquardt>

namespace rheosim {

namespace {

std::string shortest(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// The objective in log parameters, residuals divided by the data's range (so the optimizer's
// tolerances mean the same for metres and newtons). Log parameters outside the box around the
// start are clamped: the residual is flat there, and the parameter shows as at its bound.
struct LogResidual : Eigen::DenseFunctor<double> {
  const PositiveFitProblem& problem;
  Eigen::VectorXd lower, upper;
  double scale;
  double failed_residual;
  mutable std::size_t evaluations = 0;

  LogResidual(const PositiveFitProblem& pr, const Eigen::VectorXd& start_log, double range)
      : DenseFunctor(static_cast<int>(start_log.size()), static_cast<int>(pr.measured.size())),
        problem(pr),
        lower(start_log.array() - pr.log_bound),
        upper(start_log.array() + pr.log_bound),
        scale(1.0 / range),
        // A model that cannot be evaluated at p counts as missing every sample by ten ranges.
        failed_residual(10.0) {}

  Eigen::VectorXd clamp(const Eigen::VectorXd& log_p) const {
    return log_p.cwiseMax(lower).cwiseMin(upper);
  }

  int operator()(const Eigen::VectorXd& log_p, Eigen::VectorXd& fvec) const {
    ++evaluations;
    try {
      const Eigen::VectorXd predicted = problem.model(clamp(log_p).array().exp().matrix());
      if (predicted.size() != problem.measured.size())
        throw std::logic_error("model returned the wrong number of values");
      fvec = (predicted - problem.measured) * scale;
      if (!fvec.allFinite()) fvec.setConstant(failed_residual);
    } catch (const std::logic_error&) {
      throw;
    } catch (const std::exception&) {
      fvec.setConstant(problem.measured.size(), failed_residual);
    }
    return 0;
  }

  // Forward differences in log p: one model run per parameter.
  int df(const Eigen::VectorXd& log_p, Eigen::MatrixXd& fjac) const {
    Eigen::VectorXd f0(values()), f1(values());
    (*this)(log_p, f0);
    fjac.resize(values(), inputs());
    for (int j = 0; j < inputs(); ++j) {
      Eigen::VectorXd shifted = log_p;
      shifted[j] += problem.difference_step;
      (*this)(shifted, f1);
      fjac.col(j) = (f1 - f0) / problem.difference_step;
    }
    return 0;
  }
};

const char* status_text(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall:
      return "converged (relative reduction of the sum of squares below ftol)";
    case RelativeErrorTooSmall:
      return "converged (relative change of the parameters below xtol)";
    case RelativeErrorAndReductionTooSmall:
      return "converged (parameters and sum of squares both settled)";
    case CosinusTooSmall:
      return "converged (residual orthogonal to the Jacobian)";
    case TooManyFunctionEvaluation:
      return "stopped: evaluation limit reached";
    case FtolTooSmall:
    case XtolTooSmall:
    case GtolTooSmall:
      return "stopped: no further improvement possible at machine precision";
    default:
      return "stopped: improper input";
  }
}

// Wald-Wolfowitz runs test on the signs of r (exact zeros left out).
void runs_test(const Eigen::VectorXd& r, FitResult& result) {
  std::size_t positive = 0, negative = 0, runs = 0;
  int last = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const int sign = r[i] > 0 ? 1 : r[i] < 0 ? -1 : 0;
    if (sign == 0) continue;
    (sign > 0 ? positive : negative)++;
    if (sign != last) ++runs;
    last = sign;
  }
  result.runs = runs;
  const double n1 = static_cast<double>(positive), n2 = static_cast<double>(negative);
  const double n = n1 + n2;
  if (n1 == 0 || n2 == 0 || n < 3) {
    result.runs_expected = 1;
    // All residuals of one sign: systematic offset, unless they are all exactly zero.
    result.runs_z = n >= 3 ? -std::numeric_limits<double>::infinity() : 0.0;
    return;
  }
  const double mean = 2 * n1 * n2 / n + 1;
  const double variance = (mean - 1) * (mean - 2) / (n - 1);
  result.runs_expected = mean;
  result.runs_z = variance > 0 ? (static_cast<double>(runs) - mean) / std::sqrt(variance) : 0.0;
}

}  // namespace

FitResult fit_positive_parameters(const PositiveFitProblem& problem) {
  const Eigen::Index n = problem.measured.size();
  const Eigen::Index p = static_cast<Eigen::Index>(problem.names.size());
  if (problem.starts.empty()) throw std::invalid_argument("fit: no start given");
  if (n <= p) throw std::invalid_argument("fit: fewer samples than parameters + 1");
  const double range = problem.measured.maxCoeff() - problem.measured.minCoeff();
  // Residuals are divided by the range before they are squared, so that a curve of 1e300 N
  // has finite sums of squares. A range beyond a double (values of both signs near 1.8e308)
  // is taken in units of the largest magnitude.
  const double largest = problem.measured.cwiseAbs().maxCoeff();
  double scale_range = range > 0 ? range : largest > 0 ? largest : 1.0;
  if (!std::isfinite(scale_range)) {
    const Eigen::VectorXd in_units = problem.measured / largest;
    scale_range = (in_units.maxCoeff() - in_units.minCoeff()) * largest;
    if (!std::isfinite(scale_range)) scale_range = std::numeric_limits<double>::max();
  }

  FitResult result;
  result.samples = static_cast<std::size_t>(n);
  result.data_range = range;
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_log;
  Eigen::VectorXd best_start_log;
  for (std::size_t s = 0; s < problem.starts.size(); ++s) {
    const Eigen::VectorXd& start = problem.starts[s];
    if (start.size() != p || !(start.array() > 0).all() || !start.allFinite())
      throw std::invalid_argument("fit: a start is not a positive vector of the parameters");
    Eigen::VectorXd log_p = start.array().log();
    LogResidual functor(problem, log_p, scale_range);
    Eigen::LevenbergMarquardt<LogResidual> lm(functor);
    lm.setMaxfev(problem.max_evaluations);
    const auto status = lm.minimize(log_p);
    log_p = functor.clamp(log_p);
    Eigen::VectorXd f(n);
    functor(log_p, f);
    result.evaluations += functor.evaluations;
    ++result.starts_tried;
    const double cost = f.squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best_log = log_p;
      best_start_log = start.array().log();
      result.best_start = s;
      result.optimizer_status = status_text(status);
    }
  }

  // Statistics at the best optimum, with central differences for the Jacobian.
  LogResidual functor(problem, best_start_log, scale_range);
  Eigen::VectorXd f(n);
  functor(best_log, f);
  result.residual = f / functor.scale;
  result.fitted = problem.measured + result.residual;
  // Sums of squares in units of the range (f is the residual so scaled): finite whatever the
  // data's magnitude. rss itself, in the data's units squared, may be beyond a double.
  const double rss_scaled = f.squaredNorm();
  result.rss = rss_scaled / (functor.scale * functor.scale);
  result.rms = std::sqrt(rss_scaled / static_cast<double>(n)) / functor.scale;
  const Eigen::ArrayXd scaled = problem.measured.array() * functor.scale;
  const double tss_scaled = (scaled - scaled.mean()).square().sum();
  result.r_squared = tss_scaled > 0 ? 1.0 - rss_scaled / tss_scaled : 0.0;
  result.normalized_rms =
      range > 0 ? std::sqrt(rss_scaled / static_cast<double>(n)) * (scale_range / range)
                : (rss_scaled == 0 ? 0.0 : 1.0);
  runs_test(result.residual, result);

  // Of the scaled residual by ln p: cov(ln p) = s^2 (J^T J)^-1 is the same in any unit of the
  // residual, and stays finite.
  Eigen::MatrixXd jacobian(n, p);
  for (Eigen::Index j = 0; j < p; ++j) {
    const double h = problem.difference_step;
    Eigen::VectorXd up = best_log, down = best_log, f_up(n), f_down(n);
    up[j] += h;
    down[j] -= h;
    functor(up, f_up);
    functor(down, f_down);
    jacobian.col(j) = (f_up - f_down) / (2 * h);
  }
  result.evaluations += functor.evaluations;
  const double s2 = rss_scaled / static_cast<double>(n - p);
  // cov(ln p) = s^2 (J^T J)^-1, through the eigen-decomposition of J^T J: directions whose
  // curvature is below 1e-12 of the largest are not fixed by the data; every parameter with a
  // share in one of them has an unbounded interval.
  const Eigen::MatrixXd jtj = jacobian.transpose() * jacobian;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(jtj);
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const Eigen::MatrixXd& vectors = eigen.eigenvectors();
  const double lambda_max = std::max(lambda.maxCoeff(), 0.0);
  Eigen::VectorXd variance = Eigen::VectorXd::Zero(p);
  std::vector<bool> free_direction(static_cast<std::size_t>(p), false);
  for (Eigen::Index k = 0; k < p; ++k) {
    const bool flat = !(lambda[k] > 1e-12 * lambda_max) || lambda_max == 0;
    for (Eigen::Index j = 0; j < p; ++j) {
      const double share = vectors(j, k) * vectors(j, k);
      if (flat && share > 1e-3)
        free_direction[static_cast<std::size_t>(j)] = true;
      else if (!flat)
        variance[j] += share / lambda[k];
    }
  }
  for (Eigen::Index j = 0; j < p; ++j) {
    ParameterEstimate e;
    e.name = problem.names[static_cast<std::size_t>(j)];
    e.unit = j < static_cast<Eigen::Index>(problem.units.size())
                 ? problem.units[static_cast<std::size_t>(j)]
                 : "";
    e.value = std::exp(best_log[j]);
    e.sigma_log = free_direction[static_cast<std::size_t>(j)]
                      ? std::numeric_limits<double>::infinity()
                      : std::sqrt(s2 * variance[j]);
    e.ci_low = std::exp(best_log[j] - 1.96 * e.sigma_log);
    e.ci_high = std::exp(best_log[j] + 1.96 * e.sigma_log);
    const double margin = 1e-3;
    e.at_bound =
        best_log[j] <= functor.lower[j] + margin || best_log[j] >= functor.upper[j] - margin;
    if (e.at_bound) {
      e.identifiable = false;
      e.note = std::string("ran to the search bound (a factor ") +
               (best_log[j] > best_start_log[j] ? "above" : "below") +
               " about 1e6 of its start): the data do not fix it; it acts as " +
               (best_log[j] > best_start_log[j] ? "infinite" : "zero");
    } else if (!std::isfinite(e.sigma_log)) {
      e.identifiable = false;
      e.note = "the data do not change with it (flat direction of the sum of squares)";
    } else if (e.sigma_log >= kMaxIdentifiableSigmaLog) {
      e.identifiable = false;
      e.note = "relative standard error " + std::to_string(static_cast<int>(100 * e.sigma_log)) +
               " % (51 % or more): the data exclude neither 0 nor infinity; 95 % interval in log "
               "space [" +
               shortest(e.ci_low) + ", " + shortest(e.ci_high) + "]";
    }
    result.parameters.push_back(e);
  }

  result.structured = result.runs_z < -3.0;
  if (range == 0)
    result.poor_reasons.push_back(
        "the measured values do not vary: a constant curve fixes no parameter");
  if (result.r_squared < kMinRSquared && range != 0)
    result.poor_reasons.push_back("R^2 below 0.99: the model explains too little of the curve");
  if (result.normalized_rms > kMaxNormalizedRms)
    result.poor_reasons.push_back("RMS residual above 5 % of the data range");
  if (result.structured && result.normalized_rms > kStructuredNormalizedRms)
    result.poor_reasons.push_back(
        "residuals structured (runs test z < -3) and RMS above 1 % of the data range: the "
        "curve has a shape the model cannot follow");
  result.poor_fit = !result.poor_reasons.empty();
  return result;
}

}  // namespace rheosim
