#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace rheosim {

// A least-squares fit of positive parameters p to measured values y: minimise
// sum_i (model_i(p) - y_i)^2 over log p (so that p stays positive), with Eigen's
// Levenberg-Marquardt from several starts, and the statistics of the best optimum.
struct PositiveFitProblem {
  std::vector<std::string> names;  // one per parameter, e.g. {"k1", "c1", "c2"}
  std::vector<std::string> units;  // e.g. {"N/m", "N s/m", "N s/m"}
  // The model's values at the samples for parameters p. May throw std::exception for a p it
  // cannot evaluate (e.g. an unstable time step); LM then sees a large residual there.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& p)> model;
  Eigen::VectorXd measured;
  std::vector<Eigen::VectorXd> starts;  // initial p, each > 0
  // Each log p stays within this many natural-log units of its start's (a factor e^14, about
  // 1.2e6): beyond it the parameter is reported as at its bound, not identifiable.
  double log_bound = 14.0;
  double difference_step = 1e-5;  // finite-difference step in log p for the Jacobian
  int max_evaluations = 400;      // per start
};

struct ParameterEstimate {
  std::string name, unit;
  double value = 0;
  double sigma_log = 0;            // standard error of ln p (infinite where the data do not fix p)
  double ci_low = 0, ci_high = 0;  // 95 %: exp(ln p -/+ 1.96 sigma_log)
  bool at_bound = false;
  bool identifiable = true;
  std::string note;  // why not identifiable
};

struct FitResult {
  std::vector<ParameterEstimate> parameters;
  Eigen::VectorXd fitted, residual;  // residual = fitted - measured
  std::size_t samples = 0;
  double rss = 0, rms = 0, r_squared = 0;
  double data_range = 0;      // max - min of the measured values
  double normalized_rms = 0;  // rms / data_range
  // Wald-Wolfowitz runs test on the signs of the residuals: a fit that leaves structure has far
  // fewer sign changes than random noise; z < -3 is "structured".
  std::size_t runs = 0;
  double runs_expected = 0, runs_z = 0;
  bool structured = false;
  bool poor_fit = false;
  std::vector<std::string> poor_reasons;
  std::size_t starts_tried = 0, best_start = 0, evaluations = 0;
  std::string optimizer_status;
};

// The poor-fit criterion (docs/objects.md): R^2 below this, or normalised RMS above the
// second, or residuals structured (runs z < -3) while normalised RMS is above the third.
inline constexpr double kMinRSquared = 0.99;
inline constexpr double kMaxNormalizedRms = 0.05;
inline constexpr double kStructuredNormalizedRms = 0.01;
// A parameter is not identifiable when 1.96 sigma_log reaches 1: its linearised 95 % interval,
// p (1 -/+ 1.96 sigma_log), reaches 0, and so does that of 1/p (c2's fluidity). The data then
// exclude neither p = 0 nor p = infinity (a relative standard error of 51 % or more).
inline constexpr double kMaxIdentifiableSigmaLog = 1.0 / 1.96;

FitResult fit_positive_parameters(const PositiveFitProblem& problem);

}  // namespace rheosim
