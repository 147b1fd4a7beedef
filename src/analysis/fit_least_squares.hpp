// Private: the fit's least squares (fit.hpp) on Ceres Solver — the fitted space, Levenberg–
// Marquardt with bounds, and the residuals' Jacobian by forward differences in that space.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "analysis/fit_model.hpp"

namespace geardyn::detail {

/// How one fitted value maps to the minimiser's variable u: value = e^u (log space) or
/// scale·u (linear; scale = |guess|, so that a unit step in u is a relative change of one in
/// either space).
struct FitVariable {
  bool log_space = false;
  double scale = 1.0;  ///< linear space: SI per unit of u
  double lower = -std::numeric_limits<double>::infinity();  ///< bounds on the value, SI
  double upper = std::numeric_limits<double>::infinity();
  double value(double u) const { return log_space ? std::exp(u) : scale * u; }
  double variable(double v) const { return log_space ? std::log(v) : v / scale; }
  /// d value / du at u.
  double derivative(double u) const { return log_space ? std::exp(u) : scale; }
};

struct MinimizeResult {
  std::vector<double> u;   ///< the optimum, fitted space
  bool converged = false;  ///< Ceres' CONVERGENCE
  std::string message;     ///< Ceres' termination message
  int iterations = 0;      ///< successful + unsuccessful steps
  int residual_evaluations = 0, jacobian_evaluations = 0;  ///< Ceres' counts
};

class LeastSquares {
 public:
  LeastSquares(const FitModel& model, std::vector<FitVariable> vars);
  ~LeastSquares();
  LeastSquares(const LeastSquares&) = delete;
  LeastSquares& operator=(const LeastSquares&) = delete;

  /// The weighted residuals at u and, if J is not null, their Jacobian (N × p, fitted space) by
  /// the minimiser's own forward differences. Rethrows what the model threw.
  void evaluate(const std::vector<double>& u, Eigen::VectorXd& r, Eigen::MatrixXd* J) const;
  /// Levenberg–Marquardt from u0 within the variables' bounds.
  MinimizeResult minimize(std::vector<double> u0, int max_iterations) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geardyn::detail
