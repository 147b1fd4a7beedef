// geardyn — periodic orbits by shooting (see periodic.hpp for the method).
#include "geardyn/periodic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/mesh_law.hpp"

namespace geardyn {
namespace {

constexpr double kTwoPi = 6.283185307179586;
/// The common period is searched among the first kMaxCycles multiples of the slowest period.
constexpr int kMaxCycles = 10000;
/// A ratio within this (relative) of an integer counts as one.
constexpr double kCommensurate = 1e-9;

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

struct Periodic {
  std::string what;  ///< e.g. "the harmonic torque on motor (50 Hz)"
  double period;     ///< s
};

// Everything in the model that repeats in time, each with its period; InputError for what does
// not repeat.
std::vector<Periodic> excitation_parts(const Model& m, const Coordinates& co) {
  const LoadSet loads(m);
  const std::vector<double> bps = loads.breakpoints(std::numeric_limits<double>::max());
  if (!bps.empty())
    throw InputError("periodic: the torque schedule changes at t = " + g(bps.front()) +
                     " s: a steady state needs a periodic excitation (constant and harmonic torques only)");
  Eigen::VectorXd value(static_cast<Eigen::Index>(m.rotors.size())), slope(value.size());
  loads.polynomial(0.0, value.data(), slope.data());
  for (Eigen::Index r = 0; r < slope.size(); ++r)
    if (slope[r] != 0.0)
      throw InputError("periodic: the torque on " + m.rotors[static_cast<std::size_t>(r)].name + " ramps (" +
                       g(slope[r]) + " N*m/s): a steady state needs a periodic excitation");
  std::vector<Periodic> parts;
  for (const Harmonic& h : loads.harmonics())
    if (h.omega > 0.0 && h.amplitude != 0.0)
      parts.push_back({"the harmonic torque on " + m.rotors[h.rotor].name + " (" + g(h.omega / kTwoPi) + " Hz)",
                       kTwoPi / h.omega});
  for (const Element& e : co.elems) {
    const double T = e.law->time_period();
    if (T < 0.0)
      throw InputError("periodic: " + e.label() + " is phased by a rotor angle (mesh_phase = \"angle\"): its period " +
                       "is not a time; use mesh_phase = \"frequency\" with mesh_frequency");
    if (T > 0.0) parts.push_back({e.label() + " (" + g(1.0 / T) + " Hz)", T});
  }
  return parts;
}

bool whole_multiple(double T, double Ti) {
  const double r = T / Ti;
  return std::abs(r - std::round(r)) <= kCommensurate * r && std::round(r) >= 1.0;
}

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

// The solver behind P: exact where it can represent every law, else CVODE.
SolverKind shooting_solver(const Coordinates& co, const SolveRequest& req) {
  try {
    check_solver_supports(SolverKind::Exact, co, req);
    return SolverKind::Exact;
  } catch (const InputError&) {
    return SolverKind::Cvode;
  }
}

// P: the modal state after `periods` · T from x (the rigid angles reset to 0 first).
class ShootingMap {
 public:
  ShootingMap(const Model& m, const Coordinates& co, double T, const std::vector<Eigen::Index>& idx, bool differences)
      : m_(m), co_(co), T_(T), idx_(idx) {
    SimulationSettings s = m.simulation;
    s.t_end = T;
    s.dt = T;
    req_ = SolveRequest::make(m, co, s, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * co.n)));
    req_.outputs.step_loads = false;
    req_.outputs.extrema = false;
    kind_ = shooting_solver(co, req_);
    solver_ = make_solver(kind_);
    solver_monodromy_ = !differences && solver_info(kind_).capabilities.sensitivity;
  }
  SolverKind kind() const { return kind_; }
  /// The solver gives ∂x(T)/∂x(0) itself, with saltation matrices at switches (the exact
  /// propagator's products of exponentials, CVODES forward sensitivities).
  bool solver_monodromy() const { return solver_monodromy_; }
  const char* monodromy_method() const {
    if (!solver_monodromy_) return "finite_differences";
    return kind_ == SolverKind::Exact ? "exact_propagator" : "cvodes_sensitivities";
  }
  const std::vector<Eigen::Index>& idx() const { return idx_; }

  /// The full modal state of y on the base state x (rigid angles 0).
  Eigen::VectorXd state(const Eigen::VectorXd& base, const Eigen::VectorXd& y) const {
    Eigen::VectorXd x = base;
    for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(co_.n); ++j)
      if (co_.rigid[static_cast<std::size_t>(j)]) x[j] = 0.0;
    for (std::size_t i = 0; i < idx_.size(); ++i) x[idx_[i]] = y[static_cast<Eigen::Index>(i)];
    return x;
  }
  Eigen::VectorXd y_of(const Eigen::VectorXd& x) const {
    Eigen::VectorXd y(static_cast<Eigen::Index>(idx_.size()));
    for (std::size_t i = 0; i < idx_.size(); ++i) y[static_cast<Eigen::Index>(i)] = x[idx_[i]];
    return y;
  }
  /// The modal state after `periods` periods from x.
  Eigen::VectorXd after(const Eigen::VectorXd& x, int periods) {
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
  Eigen::VectorXd P(const Eigen::VectorXd& base, const Eigen::VectorXd& y) { return y_of(after(state(base, y), 1)); }
  /// P(y) and its monodromy ∂P/∂y from the solver's own sensitivity.
  Eigen::VectorXd P(const Eigen::VectorXd& base, const Eigen::VectorXd& y, Eigen::MatrixXd& M) {
    SolveRequest r = req_;
    r.x0 = state(base, y);
    r.outputs.sensitivity = true;
    const Response out = solver_->solve(m_, co_, r);
    if (out.final_state.size() != r.x0.size() || out.final_sensitivity.rows() != r.x0.size())
      throw SolverError("periodic: the solver did not reach the end of the period");
    const Eigen::Index N = static_cast<Eigen::Index>(idx_.size());
    M.resize(N, N);
    for (Eigen::Index i = 0; i < N; ++i)
      for (Eigen::Index j = 0; j < N; ++j) M(i, j) = out.final_sensitivity(idx_[static_cast<std::size_t>(i)], idx_[static_cast<std::size_t>(j)]);
    return y_of(out.final_state);
  }

 private:
  const Model& m_;
  const Coordinates& co_;
  double T_;
  std::vector<Eigen::Index> idx_;
  SolveRequest req_;
  SolverKind kind_;
  std::unique_ptr<Solver> solver_;
  bool solver_monodromy_ = false;
};

// Central differences of P, column by column: h_j = 1e-6 of the coordinate's size or of the
// largest coordinate of its kind (angles q, rates q̇), at least floor[kind]: far enough above the
// integrator's atol that its error control stays relative (a rest orbit has no size at all).
Eigen::MatrixXd monodromy_fd(ShootingMap& map, const Eigen::VectorXd& base, const Eigen::VectorXd& y,
                             const std::vector<bool>& is_rate, const double floor[2]) {
  const Eigen::Index N = y.size();
  double size[2] = {0.0, 0.0};
  for (Eigen::Index j = 0; j < N; ++j) size[is_rate[static_cast<std::size_t>(j)]] = std::max(size[is_rate[static_cast<std::size_t>(j)]], std::abs(y[j]));
  Eigen::MatrixXd M(N, N);
  for (Eigen::Index j = 0; j < N; ++j) {
    const int k = is_rate[static_cast<std::size_t>(j)];
    const double h = std::max(1e-6 * std::max(std::abs(y[j]), size[k]), floor[k]);
    Eigen::VectorXd yp = y, ym = y;
    yp[j] += h;
    ym[j] -= h;
    M.col(j) = (map.P(base, yp) - map.P(base, ym)) / (yp[j] - ym[j]);
  }
  return M;
}

// The contact states each mesh's law visits on the orbit (its initial mode and every event).
std::vector<ImpactRegime> regimes(const Coordinates& co, const Response& r) {
  std::vector<ImpactRegime> out;
  for (std::size_t k = 0; k < co.mesh_rows.size(); ++k) {
    const std::size_t e = co.mesh_rows[k];
    bool apart = false, back = false;
    auto visit = [&](int mode) {
      const int c = GearMeshLaw::contact_state(mode);
      apart = apart || c == GearMeshLaw::kApart;
      back = back || c == GearMeshLaw::kBack;
    };
    if (dynamic_cast<const GearMeshLaw*>(co.elems[e].law.get())) {
      if (e < r.initial_modes.size()) visit(r.initial_modes[e]);
      for (const ModeEvent& ev : r.events)
        if (ev.element == e) visit(ev.to);
    }
    out.push_back(back ? ImpactRegime::DoubleSided : apart ? ImpactRegime::SingleSided : ImpactRegime::None);
  }
  return out;
}

}  // namespace

const char* regime_name(ImpactRegime r) {
  switch (r) {
    case ImpactRegime::None: return "none";
    case ImpactRegime::SingleSided: return "single_sided";
    case ImpactRegime::DoubleSided: return "double_sided";
  }
  return "?";
}

double excitation_period(const Model& m, const Coordinates& co) {
  const std::vector<Periodic> parts = excitation_parts(m, co);
  if (parts.empty())
    throw InputError("periodic: nothing in the model is periodic in time (no harmonic torque, no frequency-phase mesh "
                     "law): there is no period to look for");
  double slowest = 0.0;
  for (const Periodic& p : parts) slowest = std::max(slowest, p.period);
  for (int k = 1; k <= kMaxCycles; ++k) {
    const double T = slowest * k;
    if (std::all_of(parts.begin(), parts.end(), [&](const Periodic& p) { return whole_multiple(T, p.period); }))
      return T;
  }
  std::string list;
  for (const Periodic& p : parts) list += (list.empty() ? "" : ", ") + p.what;
  throw InputError("periodic: the excitation has no common period within " + std::to_string(kMaxCycles) +
                   " cycles of the slowest (" + list + "): give --period");
}

void check_period(const Model& m, const Coordinates& co, double period) {
  if (!(period > 0.0) || !std::isfinite(period))
    throw InputError("periodic: --period = " + g(period) + ": must be a positive time");
  for (const Periodic& p : excitation_parts(m, co))
    if (!whole_multiple(period, p.period))
      throw InputError("periodic: --period = " + g(period) + " s is not a whole multiple of the period of " + p.what +
                       " (" + g(p.period) + " s)");
}

Eigen::VectorXd start_from_response(const Model& m, const Coordinates& co, const Response& r, double period,
                                    double* row_time) {
  if (r.rotors.size() != m.rotors.size())
    throw InputError("periodic: the start state has " + std::to_string(r.rotors.size()) + " rotors, the model " +
                     std::to_string(m.rotors.size()));
  for (std::size_t j = 0; j < m.rotors.size(); ++j)
    if (r.rotors[j] != m.rotors[j].name)
      throw InputError("periodic: the start state's rotor " + std::to_string(j + 1) + " is '" + r.rotors[j] +
                       "', the model's '" + m.rotors[j].name + "'");
  Eigen::Index best = -1;
  double off_best = 0.1;  // of a period
  for (Eigen::Index i = r.t.size() - 1; i >= 0; --i) {
    const double c = r.t[i] / period, off = std::abs(c - std::round(c));
    if (off < off_best - 1e-12) {
      best = i;
      off_best = off;
    }
    if (off_best < 1e-9 || r.t[i] < r.t[r.t.size() - 1] - 2.0 * period) break;  // the latest period is enough
  }
  if (best < 0)
    throw InputError("periodic: no row of the start state lies within a tenth of a period (" + g(period) +
                     " s) of a whole multiple of it");
  if (row_time) *row_time = r.t[best];
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(co.Psi);
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  Eigen::VectorXd x(2 * n);
  x.head(n) = lu.solve(Eigen::VectorXd(r.theta.row(best).transpose()));
  x.tail(n) = lu.solve(Eigen::VectorXd(r.omega.row(best).transpose()));
  return x;
}

PeriodicOrbit find_periodic(const Model& m, const Coordinates& co, const PeriodicOptions& o) {
  if (o.subharmonic < 1) throw InputError("periodic: --subharmonic = " + std::to_string(o.subharmonic) + ": must be >= 1");
  if (o.max_iterations < 1 || !(o.tolerance > 0.0) || !(o.stability_tolerance >= 0.0) || o.samples < 2)
    throw InputError("periodic: bad shooting options (iterations >= 1, tolerance > 0, samples >= 2)");
  double T = o.period;
  if (T > 0.0) check_period(m, co, T);
  else T = excitation_period(m, co);
  T *= o.subharmonic;
  PeriodicOrbit orb;
  orb.period_s = T;
  orb.stability_tolerance = o.stability_tolerance;
  const std::vector<Eigen::Index> idx = periodic_coordinates(co);
  orb.coordinates = idx;
  ShootingMap map(m, co, T, idx, o.finite_differences);
  orb.solver = map.kind();
  Eigen::VectorXd base = o.x0.size() ? o.x0 : co.initial_state(m);
  if (base.size() != static_cast<Eigen::Index>(2 * co.n)) throw InputError("periodic: the start state has the wrong length");
  if (!o.x0.size()) base = map.after(base, o.transient_periods);  // settle first
  Eigen::VectorXd y = map.y_of(base);
  // A floor for the residual's scale and the differencing step: the start's own size.
  const double floor = std::max(y.cwiseAbs().maxCoeff(), 1e-300);
  orb.monodromy_method = map.monodromy_method();
  // Differencing floors: 1e8 × atol for angles (modal), times the highest frequency for rates.
  std::vector<bool> is_rate;
  for (const Eigen::Index c : idx) is_rate.push_back(c >= static_cast<Eigen::Index>(co.n));
  const double fd_floor[2] = {1e8 * m.simulation.atol, 1e8 * m.simulation.atol * std::max(co.omega.maxCoeff(), 1.0)};
  for (int it = 0;; ++it) {
    const double scale = std::max(y.cwiseAbs().maxCoeff(), floor);
    Eigen::VectorXd r;
    if (map.solver_monodromy()) {
      r = map.P(base, y, orb.monodromy) - y;
    } else {
      r = map.P(base, y) - y;
      orb.monodromy = monodromy_fd(map, base, y, is_rate, fd_floor);
    }
    orb.residual = r.cwiseAbs().maxCoeff();
    if (orb.residual <= o.tolerance * scale) {
      orb.newton_iterations = it;
      break;
    }
    if (it == o.max_iterations)
      throw SolverError("periodic: Newton did not converge in " + std::to_string(it) + " iterations: residual " +
                        g(orb.residual) + " against " + g(o.tolerance * scale) + " (max |P(y) - y|)");
    const Eigen::MatrixXd J = orb.monodromy - Eigen::MatrixXd::Identity(y.size(), y.size());
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    if (!lu.isInvertible())
      throw SolverError("periodic: M - I is singular at iteration " + std::to_string(it) +
                        " (a multiplier at +1: a fold or a free motion); residual " + g(orb.residual));
    y -= lu.solve(r);
  }
  orb.x0 = map.state(base, y);
  const Eigen::EigenSolver<Eigen::MatrixXd> es(orb.monodromy, false);
  orb.multipliers = es.eigenvalues();
  std::sort(orb.multipliers.data(), orb.multipliers.data() + orb.multipliers.size(),
            [](const std::complex<double>& a, const std::complex<double>& b) { return std::abs(a) > std::abs(b); });
  orb.max_abs_multiplier = orb.multipliers.size() ? std::abs(orb.multipliers[0]) : 0.0;
  orb.stable = orb.max_abs_multiplier < 1.0 - o.stability_tolerance;
  // The orbit's samples and peaks, from x0 over one orbit period.
  SimulationSettings s = m.simulation;
  s.t_end = T;
  s.dt = T / o.samples;
  const SolveRequest req = SolveRequest::make(m, co, s, orb.x0);
  orb.orbit = make_solver(orb.solver)->solve(m, co, req);
  orb.regime = regimes(co, orb.orbit);
  return orb;
}

}  // namespace geardyn
