// Estimating model values from a measured response: see include/geardyn/fit.hpp. The model's
// evaluation is src/analysis/fit_model.cpp, Ceres src/analysis/fit_least_squares.cpp, the CSV
// src/analysis/fit_measurement.cpp; here: checking the input, identifiability and the statistics.
#include "geardyn/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "analysis/fit_least_squares.hpp"
#include "analysis/fit_model.hpp"
#include "geardyn/error.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

constexpr double kZ95 = 1.96;           // two-sided 95 % normal quantile
constexpr double kNullComponent = 0.05;  // a parameter takes part in a null direction above this share of it
constexpr double kAtBound = 1e-9;        // relative distance that counts as on a bound

std::string num6g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// "12 mm" → SI with the key's quantity (found from its SI unit name); a bare number is SI.
double parse_value(const std::string& text, const std::string& si_unit, const std::string& where) {
  const char* b = text.c_str();
  char* e = nullptr;
  const double v = std::strtod(b, &e);
  std::string rest(e);
  rest.erase(0, rest.find_first_not_of(" \t"));
  if (rest.empty()) return v;
  for (int q = 0; q <= static_cast<int>(Quantity::InverseTime); ++q)
    if (!si_unit.empty() && si_unit_name(static_cast<Quantity>(q)) == si_unit) {
      try {
        return parse_quantity(text, static_cast<Quantity>(q));
      } catch (const InputError& err) {
        throw InputError(where + err.what());
      }
    }
  throw InputError(where + "'" + text + "' carries a unit, but this key's quantity is not known: give the number in SI");
}

/// The parameters' guesses, bounds and fitted space, checked before any solve.
std::vector<FitEstimate> prepare_parameters(const std::string& text, const std::string& source, const FitOptions& opt,
                                            std::vector<detail::FitVariable>& vars) {
  std::vector<FitEstimate> est;
  for (const FitParameter& p : opt.parameters) {
    const std::string where = "--param " + p.key + ": ";
    check_override_key(text, source, p.key, "--param");
    for (const FitEstimate& e : est)
      if (e.key == p.key) throw InputError(where + "given twice");
    FitEstimate e;
    e.key = p.key;
    const std::optional<double> current = model_value(text, source, p.key, "--param", opt.overrides, &e.unit);
    detail::FitVariable v;
    if (!p.lower_text.empty()) v.lower = parse_value(p.lower_text, e.unit, where);
    else if (p.lower) v.lower = *p.lower;
    if (!p.upper_text.empty()) v.upper = parse_value(p.upper_text, e.unit, where);
    else if (p.upper) v.upper = *p.upper;
    if (!p.guess_text.empty()) e.guess = parse_value(p.guess_text, e.unit, where);
    else if (p.guess) e.guess = *p.guess;
    else if (current) e.guess = *current;
    else throw InputError(where + "the model gives no value here: give a guess (--param " + p.key + "=GUESS)");
    const bool given = !p.guess_text.empty() || p.guess;
    if (!(v.lower < v.upper))
      throw InputError(where + "the lower bound " + num6g(v.lower) + " must be below the upper bound " + num6g(v.upper));
    if (!(e.guess >= v.lower && e.guess <= v.upper))
      throw InputError(where + (given ? "the guess " : "the model's value ") + num6g(e.guess) + " is outside the bounds [" +
                       num6g(v.lower) + ", " + num6g(v.upper) + "]");
    v.log_space = e.guess > 0.0 && !(std::isfinite(v.lower) && v.lower < 0.0);
    if (v.log_space) {  // the default range where no (positive) bound is given (fit.hpp)
      if (!(v.lower > 0.0)) v.lower = e.guess / kFitDefaultRange;
      if (!std::isfinite(v.upper)) v.upper = e.guess * kFitDefaultRange;
    }
    e.lower = v.lower;
    e.upper = v.upper;
    if (e.guess != 0.0) v.scale = std::abs(e.guess);
    else if (std::isfinite(v.lower) || std::isfinite(v.upper))
      v.scale = std::max(std::isfinite(v.lower) ? std::abs(v.lower) : 0.0, std::isfinite(v.upper) ? std::abs(v.upper) : 0.0);
    if (!(v.scale > 0.0)) v.scale = 1.0;
    e.log_space = v.log_space;
    vars.push_back(v);
    est.push_back(e);
  }
  if (est.empty()) throw InputError("nothing to fit: give --param KEY[=GUESS][@LO:HI]");
  return est;
}

/// σ per column: --sigma where given (checked), else the column's RMS.
std::vector<FitColumn> prepare_columns(const Measurement& data, const FitOptions& opt) {
  std::vector<FitColumn> cols(data.columns.size());
  const bool frf = data.kind == MeasurementKind::FrequencyResponse;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    cols[c].name = data.columns[c];
    cols[c].unit = data.units[c];
    cols[c].rms_measured = frf ? std::sqrt(data.response.col(static_cast<Eigen::Index>(c)).squaredNorm() / static_cast<double>(data.rows()))
                               : std::sqrt(data.samples.col(static_cast<Eigen::Index>(c)).squaredNorm() / static_cast<double>(data.rows()));
  }
  for (const auto& [name, sigma] : opt.sigma) {
    const std::string where = "--sigma " + name + "=" + num6g(sigma) + ": ";
    std::size_t found = cols.size();
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (name == cols[c].name || (frf && name.rfind(cols[c].name + "_direct_abs_", 0) == 0)) found = c;
    if (found == cols.size()) {
      std::string names;
      for (const auto& c : cols) names += (names.empty() ? "" : ", ") + c.name;
      throw InputError(where + "no column '" + name + "' in " + data.source + " (its columns: " + names + ")");
    }
    if (!(std::isfinite(sigma) && sigma > 0.0)) throw InputError(where + "sigma must be a finite number > 0 (in the column's unit)");
    if (cols[found].sigma_given) throw InputError(where + "column '" + cols[found].name + "' is given a sigma twice");
    cols[found].sigma = sigma;
    cols[found].sigma_given = true;
  }
  for (FitColumn& c : cols) {
    if (c.sigma_given) continue;
    if (!(c.rms_measured > 0.0))
      throw InputError(data.source + ": column '" + c.name + "' is zero throughout, so it has no RMS to weigh by: give --sigma " + c.name + "=VALUE");
    c.sigma = c.rms_measured;
  }
  return cols;
}

/// What J (N × p, fitted space) says about the parameters.
struct JacobianAnalysis {
  std::vector<bool> zero;       ///< a column that is zero (relative to the largest)
  std::vector<bool> deficient;  ///< part of a direction with a relative singular value < tolerance
  double smallest_relative_singular_value = 1.0;
  Eigen::MatrixXd covariance;   ///< (JᵀJ)⁻¹ over the identified parameters, NaN elsewhere (fitted space)
  bool identified(std::size_t k) const { return !zero[k] && !deficient[k]; }
};

JacobianAnalysis analyze_jacobian(const Eigen::MatrixXd& J) {
  const Eigen::Index p = J.cols();
  JacobianAnalysis a;
  a.zero.assign(static_cast<std::size_t>(p), false);
  a.deficient.assign(static_cast<std::size_t>(p), false);
  a.covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
  const Eigen::VectorXd norms = J.colwise().norm().transpose();
  const double largest = norms.allFinite() ? norms.maxCoeff() : kNaN;
  std::vector<Eigen::Index> live;
  for (Eigen::Index k = 0; k < p; ++k) {
    a.zero[static_cast<std::size_t>(k)] = !(norms[k] > kFitSingularTolerance * largest);
    if (!a.zero[static_cast<std::size_t>(k)]) live.push_back(k);
  }
  auto scaled = [&](const std::vector<Eigen::Index>& ks) {
    Eigen::MatrixXd S(J.rows(), static_cast<Eigen::Index>(ks.size()));
    for (std::size_t i = 0; i < ks.size(); ++i) S.col(static_cast<Eigen::Index>(i)) = J.col(ks[i]) / norms[ks[i]];
    return S;
  };
  if (!live.empty()) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled(live), Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    a.smallest_relative_singular_value = s[s.size() - 1] / s[0];
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      if (s[i] >= kFitSingularTolerance * s[0]) continue;
      for (std::size_t j = 0; j < live.size(); ++j)
        if (std::abs(svd.matrixV()(static_cast<Eigen::Index>(j), i)) > kNullComponent) a.deficient[static_cast<std::size_t>(live[j])] = true;
    }
  }
  std::vector<Eigen::Index> ids;
  for (Eigen::Index k = 0; k < p; ++k)
    if (a.identified(static_cast<std::size_t>(k))) ids.push_back(k);
  if (ids.empty()) return a;
  // (JᵀJ)⁻¹ = D⁻¹ V S⁻² Vᵀ D⁻¹ on the identified columns, J_id = U S Vᵀ D (D: the column norms).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled(ids), Eigen::ComputeThinV);
  const Eigen::MatrixXd V = svd.matrixV();
  const Eigen::VectorXd inv2 = svd.singularValues().array().square().inverse();
  const Eigen::MatrixXd cn = V * inv2.asDiagonal() * V.transpose();
  for (std::size_t i = 0; i < ids.size(); ++i)
    for (std::size_t j = 0; j < ids.size(); ++j)
      a.covariance(ids[i], ids[j]) = cn(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) / (norms[ids[i]] * norms[ids[j]]);
  return a;
}

/// Refuses a fit whose parameters the data cannot see at the guess: one line naming them.
void require_identifiable(const JacobianAnalysis& a, const std::vector<FitEstimate>& est) {
  std::vector<std::string> zero, deficient;
  for (std::size_t k = 0; k < est.size(); ++k) {
    if (a.zero[k]) zero.push_back("--param " + est[k].key);
    else if (a.deficient[k]) deficient.push_back("--param " + est[k].key);
  }
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  std::string msg;
  if (!zero.empty())
    msg = list(zero) + (zero.size() == 1 ? ": does not influence the response" : ": do not influence the response");
  if (!deficient.empty()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2g", a.smallest_relative_singular_value);
    msg += (msg.empty() ? "" : "; ") + list(deficient) + ": only a combination of them influences the response (relative singular value " + b + ")";
  }
  if (!msg.empty()) throw InputError(msg + " (singular Jacobian)");
}

void fill_estimates(const std::vector<double>& u, const std::vector<detail::FitVariable>& vars, const JacobianAnalysis& a,
                    double scale, std::vector<FitEstimate>& est) {
  for (std::size_t k = 0; k < est.size(); ++k) {
    FitEstimate& e = est[k];
    const detail::FitVariable& v = vars[k];
    e.value = v.value(u[k]);
    auto on = [&](double b) { return std::isfinite(b) && std::abs(e.value - b) <= kAtBound * std::max(std::abs(b), std::abs(e.value)); };
    e.at_bound = on(v.lower) || on(v.upper);
    e.identified = a.identified(k);
    if (!e.identified) {
      e.standard_error = e.lower95 = e.upper95 = kNaN;
      continue;
    }
    const double se_u = std::sqrt(a.covariance(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)) * scale);
    if (v.log_space) {
      e.standard_error = e.value * se_u;  // delta method
      e.lower95 = std::exp(u[k] - kZ95 * se_u);
      e.upper95 = std::exp(u[k] + kZ95 * se_u);
    } else {
      e.standard_error = v.scale * se_u;
      e.lower95 = e.value - kZ95 * e.standard_error;
      e.upper95 = e.value + kZ95 * e.standard_error;
    }
  }
}

}  // namespace

std::string not_converged_text(const FitResult& r) {
  return "did not converge after " + std::to_string(r.iterations) + " iterations: " + r.termination;
}

FitResult fit(const std::string& text, const std::string& source, const Measurement& data, const FitOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.max_iterations < 1) throw InputError("--max-iterations " + std::to_string(opt.max_iterations) + ": must be >= 1");
  FitResult res;
  res.kind = data.kind;
  std::vector<detail::FitVariable> vars;
  res.parameters = prepare_parameters(text, source, opt, vars);
  const std::size_t p = res.parameters.size();
  if (data.rows() < static_cast<Eigen::Index>(p + 1))
    throw InputError(data.source + ": too few samples (" + std::to_string(data.rows()) + ") for " + std::to_string(p) +
                     " fitted parameter" + (p == 1 ? "" : "s") + " (at least " + std::to_string(p + 1) + ")");
  res.columns = prepare_columns(data, opt);

  std::vector<std::string> keys;
  for (const FitEstimate& e : res.parameters) keys.push_back(e.key);
  detail::FitModel model(text, source, data, opt.overrides, keys, opt.rotor);
  std::vector<double> sigma;
  for (const FitColumn& c : res.columns) sigma.push_back(c.sigma);
  model.set_sigma(sigma);
  const detail::LeastSquares ls(model, vars);

  std::vector<double> u0;
  for (std::size_t k = 0; k < p; ++k) u0.push_back(vars[k].variable(res.parameters[k].guess));
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ls.evaluate(u0, r, &J);
  require_identifiable(analyze_jacobian(J), res.parameters);
  res.rss_initial = r.squaredNorm();

  const detail::MinimizeResult mr = ls.minimize(u0, opt.max_iterations);
  res.converged = mr.converged;
  res.termination = mr.message;
  res.iterations = mr.iterations;
  res.residual_evaluations = mr.residual_evaluations;
  res.jacobian_evaluations = mr.jacobian_evaluations;
  ls.evaluate(mr.u, r, &J);

  res.residuals = static_cast<long>(r.size());
  const double n = static_cast<double>(res.residuals);
  res.rss = r.squaredNorm();
  res.rms_weighted = std::sqrt(res.rss / n);
  res.reduced_chi2 = res.rss / (n - static_cast<double>(p));
  res.covariance_scaled = !std::all_of(res.columns.begin(), res.columns.end(), [](const FitColumn& c) { return c.sigma_given; });
  res.aic = n * std::log(res.rss / n) + 2.0 * static_cast<double>(p);
  fill_estimates(mr.u, vars, analyze_jacobian(J), res.covariance_scaled ? res.reduced_chi2 : 1.0, res.parameters);

  std::vector<double> values;
  for (const FitEstimate& e : res.parameters) values.push_back(e.value);
  model.response(values.data(), res.fitted);
  for (std::size_t c = 0; c < res.columns.size(); ++c) {
    const Eigen::Index ci = static_cast<Eigen::Index>(c);
    const double ss = data.kind == MeasurementKind::TimeHistory ? (res.fitted.samples.col(ci) - data.samples.col(ci)).squaredNorm()
                                                                 : (res.fitted.response.col(ci) - data.response.col(ci)).squaredNorm();
    res.columns[c].rms_residual = std::sqrt(ss / static_cast<double>(data.rows()));
  }
  res.notes = data.notes;
  for (const auto& s : model.notes()) res.notes.push_back(s);
  res.model_solves = model.solves();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace geardyn
