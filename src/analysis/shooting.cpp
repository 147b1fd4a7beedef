// The shooting map (analysis/shooting.hpp).
#include "analysis/shooting.hpp"

#include <algorithm>
#include <cmath>

#include "geardyn/error.hpp"

namespace geardyn::detail {
namespace {

// The solver behind P: exact where it can represent every law, else CVODE.
SolverKind shooting_solver(const Coordinates& co, const SolveRequest& req) {
  try {
    check_solver_supports(SolverKind::Exact, co, req);
    return SolverKind::Exact;
  } catch (const InputError&) {
    return SolverKind::Cvode;
  }
}

}  // namespace

// The periodic state: elastic q and q̇, and rigid q̇ where a ground damper sees it.
std::vector<Eigen::Index> periodic_coordinates(const Coordinates& co) {
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  std::vector<Eigen::Index> idx;
  for (Eigen::Index j = 0; j < n; ++j)
    if (!co.rigid[static_cast<std::size_t>(j)]) idx.push_back(j);
  for (Eigen::Index j = 0; j < n; ++j)
    if (!co.rigid[static_cast<std::size_t>(j)] || !co.ground_rows.empty()) idx.push_back(n + j);
  return idx;
}

// The contact states each mesh's law visits on the orbit (its initial mode and every event).
std::vector<ImpactRegime> impact_regimes(const Coordinates& co, const Response& r) {
  std::vector<ImpactRegime> out;
  for (std::size_t k = 0; k < co.mesh_rows.size(); ++k) {
    const std::size_t e = co.mesh_rows[k];
    bool apart = false, back = false;
    const ElementLaw& law = *co.elems[e].law;
    auto visit = [&](int mode) {
      const int c = law.contact_of(mode);  // +1 drive, 0 apart, −1 back
      apart = apart || c == 0;
      back = back || c == -1;
    };
    if (law.has_contact()) {
      if (e < r.initial_modes.size()) visit(r.initial_modes[e]);
      for (const ModeEvent& ev : r.events)
        if (ev.element == e) visit(ev.to);
    }
    out.push_back(back ? ImpactRegime::DoubleSided : apart ? ImpactRegime::SingleSided : ImpactRegime::None);
  }
  return out;
}

ShootingMap::ShootingMap(const Model& m, const Coordinates& co, double T, bool differences)
    : m_(m), co_(co), T_(T), idx_(periodic_coordinates(co)) {
  SimulationSettings s = m.simulation;
  s.t_end = T;
  s.dt = T;
  req_ = SolveRequest::make(m, co, s, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * co.n)));
  req_.outputs.step_loads = false;
  req_.outputs.extrema = false;
  kind_ = shooting_solver(co, req_);
  solver_ = make_solver(kind_);
  solver_monodromy_ = !differences && solver_info(kind_).capabilities.sensitivity;
  // Differencing floors: 1e8 × atol for angles (modal), times the highest frequency for rates.
  fd_floor_[0] = 1e8 * m.simulation.atol;
  fd_floor_[1] = fd_floor_[0] * std::max(co.omega.maxCoeff(), 1.0);
}

const char* ShootingMap::monodromy_method() const {
  if (!solver_monodromy_) return "finite_differences";
  return kind_ == SolverKind::Exact ? "exact_propagator" : "cvodes_sensitivities";
}

Eigen::VectorXd ShootingMap::state(const Eigen::VectorXd& base, const Eigen::VectorXd& y) const {
  Eigen::VectorXd x = base;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(co_.n); ++j)
    if (co_.rigid[static_cast<std::size_t>(j)]) x[j] = 0.0;
  for (std::size_t i = 0; i < idx_.size(); ++i) x[idx_[i]] = y[static_cast<Eigen::Index>(i)];
  return x;
}

Eigen::VectorXd ShootingMap::y_of(const Eigen::VectorXd& x) const {
  Eigen::VectorXd y(static_cast<Eigen::Index>(idx_.size()));
  for (std::size_t i = 0; i < idx_.size(); ++i) y[static_cast<Eigen::Index>(i)] = x[idx_[i]];
  return y;
}

Eigen::VectorXd ShootingMap::after(const Eigen::VectorXd& x, int periods) {
  SolveRequest r = req_;
  r.x0 = x;
  if (periods != 1) {
    SimulationSettings s = req_.settings;
    s.t_end = T_ * periods;
    s.dt = T_;
    r = SolveRequest::make(m_, co_, s, x);
    r.outputs = req_.outputs;
  }
  const Response out = solver_->solve(m_, co_, r);
  if (out.final_state.size() != x.size()) throw SolverError("periodic: the solver did not reach the end of the period");
  return out.final_state;
}

Eigen::VectorXd ShootingMap::P(const Eigen::VectorXd& base, const Eigen::VectorXd& y) { return y_of(after(state(base, y), 1)); }

Eigen::VectorXd ShootingMap::P(const Eigen::VectorXd& base, const Eigen::VectorXd& y, Eigen::MatrixXd& M) {
  if (solver_monodromy_) return P_sensitivity(base, y, M);
  M = M_differences(base, y);
  return P(base, y);
}

Eigen::VectorXd ShootingMap::P_sensitivity(const Eigen::VectorXd& base, const Eigen::VectorXd& y, Eigen::MatrixXd& M) {
  SolveRequest r = req_;
  r.x0 = state(base, y);
  r.outputs.sensitivity = true;
  const Response out = solver_->solve(m_, co_, r);
  if (out.final_state.size() != r.x0.size() || out.final_sensitivity.rows() != r.x0.size())
    throw SolverError("periodic: the solver did not reach the end of the period");
  const Eigen::Index N = static_cast<Eigen::Index>(idx_.size());
  M.resize(N, N);
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < N; ++j)
      M(i, j) = out.final_sensitivity(idx_[static_cast<std::size_t>(i)], idx_[static_cast<std::size_t>(j)]);
  return y_of(out.final_state);
}

// Central differences of P, column by column: h_j = 1e-6 of the coordinate's size or of the
// largest coordinate of its kind (angles q, rates q̇), at least its floor: far enough above the
// integrator's atol that its error control stays relative (a rest orbit has no size at all).
Eigen::MatrixXd ShootingMap::M_differences(const Eigen::VectorXd& base, const Eigen::VectorXd& y) {
  const Eigen::Index N = y.size();
  const auto rate = [&](Eigen::Index j) { return idx_[static_cast<std::size_t>(j)] >= static_cast<Eigen::Index>(co_.n) ? 1 : 0; };
  double size[2] = {0.0, 0.0};
  for (Eigen::Index j = 0; j < N; ++j) size[rate(j)] = std::max(size[rate(j)], std::abs(y[j]));
  Eigen::MatrixXd M(N, N);
  for (Eigen::Index j = 0; j < N; ++j) {
    const int k = rate(j);
    const double h = std::max(1e-6 * std::max(std::abs(y[j]), size[k]), fd_floor_[k]);
    Eigen::VectorXd yp = y, ym = y;
    yp[j] += h;
    ym[j] -= h;
    M.col(j) = (P(base, yp) - P(base, ym)) / (yp[j] - ym[j]);
  }
  return M;
}

}  // namespace geardyn::detail
