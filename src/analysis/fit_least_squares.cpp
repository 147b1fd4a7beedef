// The fit's least squares on Ceres Solver: see fit_least_squares.hpp.
#include "analysis/fit_least_squares.hpp"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <exception>
#include <mutex>

#include "geardyn/error.hpp"

namespace geardyn::detail {
namespace {

/// Ceres logs through glog, which writes warnings to stderr unless told otherwise. A program that
/// has not set glog up itself gets silence; one that has keeps its own settings.
void quiet_glog() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_FATAL;
  });
}

/// Ceres' relative step for the forward differences (NumericDiffOptions' default, stated here):
/// the step in u is max(1e-6·|u|, sqrt(eps)). See fit.hpp for why forward, not central.
constexpr double kRelativeStep = 1e-6;

// Tolerances of the minimiser. Cost and step tolerances are relative; the gradient one is nearly
// off, because the gradient's scale is the data's (a noise-free fit drives the cost to ~1e-25).
constexpr double kFunctionTolerance = 1e-12;
constexpr double kParameterTolerance = 1e-10;
constexpr double kGradientTolerance = 1e-30;

}  // namespace

struct LeastSquares::Impl {
  struct Residual {
    const Impl* impl;
    bool operator()(double const* const* u, double* r) const {
      std::vector<double> v(impl->vars.size());
      for (std::size_t k = 0; k < v.size(); ++k) v[k] = impl->vars[k].value(u[0][k]);
      try {
        impl->model.residuals(v.data(), r);
        return true;
      } catch (const std::exception&) {
        impl->failure = std::current_exception();  // an unsuccessful step; rethrown by evaluate()
        return false;
      }
    }
  };

  Impl(const FitModel& m, std::vector<FitVariable> v) : model(m), vars(std::move(v)), functor{this} {
    ceres::NumericDiffOptions nd;
    nd.relative_step_size = kRelativeStep;
    auto c = std::make_unique<ceres::DynamicNumericDiffCostFunction<Residual, ceres::FORWARD>>(&functor, ceres::DO_NOT_TAKE_OWNERSHIP, nd);
    c->AddParameterBlock(static_cast<int>(vars.size()));
    c->SetNumResiduals(static_cast<int>(model.residual_count()));
    cost = std::move(c);
  }

  const FitModel& model;
  std::vector<FitVariable> vars;
  Residual functor;
  std::unique_ptr<ceres::CostFunction> cost;
  mutable std::exception_ptr failure;
};

LeastSquares::LeastSquares(const FitModel& model, std::vector<FitVariable> vars)
    : impl_(std::make_unique<Impl>(model, std::move(vars))) {
  quiet_glog();
}

LeastSquares::~LeastSquares() = default;

void LeastSquares::evaluate(const std::vector<double>& u, Eigen::VectorXd& r, Eigen::MatrixXd* J) const {
  const Eigen::Index n = impl_->model.residual_count(), p = static_cast<Eigen::Index>(u.size());
  r.resize(n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jr;
  double* jac = nullptr;
  if (J) {
    jr.resize(n, p);
    jac = jr.data();
  }
  const double* params[] = {u.data()};
  impl_->failure = nullptr;
  const bool ok = impl_->cost->Evaluate(params, r.data(), J ? &jac : nullptr);
  if (!ok) {
    if (impl_->failure) std::rethrow_exception(impl_->failure);
    throw SolverError("fit: the residuals could not be evaluated");
  }
  if (J) *J = jr;
}

MinimizeResult LeastSquares::minimize(std::vector<double> u0, int max_iterations) const {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  MinimizeResult out;
  out.u = std::move(u0);
  problem.AddResidualBlock(impl_->cost.get(), nullptr, out.u.data());
  for (std::size_t k = 0; k < impl_->vars.size(); ++k) {
    const FitVariable& v = impl_->vars[k];
    const double lo = v.log_space ? (v.lower > 0.0 ? std::log(v.lower) : -INFINITY) : v.variable(v.lower);
    const double hi = v.variable(v.upper);
    if (std::isfinite(lo)) problem.SetParameterLowerBound(out.u.data(), static_cast<int>(k), lo);
    if (std::isfinite(hi)) problem.SetParameterUpperBound(out.u.data(), static_cast<int>(k), hi);
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = kFunctionTolerance;
  so.parameter_tolerance = kParameterTolerance;
  so.gradient_tolerance = kGradientTolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.message = summary.message;
  out.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  out.residual_evaluations = summary.num_residual_evaluations;
  out.jacobian_evaluations = summary.num_jacobian_evaluations;
  if (summary.termination_type == ceres::FAILURE && impl_->failure) {
    try {
      std::rethrow_exception(impl_->failure);
    } catch (const std::exception& e) {
      out.message += std::string(" (last model error: ") + e.what() + ")";
    }
  }
  return out;
}

}  // namespace geardyn::detail
