#include "backlash_problem.hpp"

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/ublas/matrix.hpp>
#include <boost/numeric/ublas/vector.hpp>

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "geardyn/mesh_law.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/solver.hpp"

#ifndef GEARDYN_BENCH_DATA_DIR
#error "GEARDYN_BENCH_DATA_DIR must name the bundled data folder"
#endif

namespace geardyn::bench {

std::string event_model_path(EventModel m) {
  return std::string(GEARDYN_BENCH_DATA_DIR) +
         (m == EventModel::Backlash ? "/paper2022_backlash.toml" : "/paper2022_mesh_stiffness.toml");
}

namespace {

// The law's data the peers and the dead-zone integrator need.
void take_law(BacklashProblem& bp, const GearMeshLaw& law, const Coordinates& co, std::size_t reference_rotor) {
  bp.k = law.linear().stiffness;
  bp.c = law.linear().damping;
  bp.half_backlash = law.half_backlash();
  bp.damping_in_clearance = law.damping_in_clearance();
  const MeshLawSpec& sp = law.spec();
  if (!sp.transmission_error.empty()) throw Error("event benchmark: transmission errors are not part of the problem");
  bp.rectangular = law.rectangular();
  if (!bp.rectangular) {
    if (sp.variation != MeshLawSpec::Stiffness::Constant) throw Error("event benchmark: only rectangular stiffness variation");
    return;
  }
  if (sp.phase != MeshLawSpec::Phase::Angle) throw Error("event benchmark: the rectangular stiffness must be under angle phase");
  const auto levels = law.rectangular_levels();
  bp.k_double = levels[0];
  bp.k_single = levels[1];
  bp.split = 2.0 * 3.14159265358979323846 * (sp.contact_ratio - 1.0);
  bp.teeth = sp.teeth_pinion;
  bp.phase_offset = sp.phase_offset;
  bp.phase_row = co.Psi.row(static_cast<Eigen::Index>(reference_rotor)).transpose();
}

double first_separation(const Response& r) {
  for (const ModeEvent& e : r.events)
    if (!e.graze && GearMeshLaw::contact(e.from) != 0 && GearMeshLaw::contact(e.to) == 0) return e.t;
  return -1.0;
}

}  // namespace

std::string full_precision(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

BacklashProblem event_problem(const EventProblemOptions& o) {
  BacklashProblem bp;
  Problem& p = bp.base;
  const std::string path = event_model_path(o.model);
  bp.model_file = path.substr(path.rfind('/') + 1);
  std::vector<Override> overrides;
  if (o.t_end > 0.0) overrides.push_back({"simulation.t_end", std::to_string(o.t_end)});
  p.model = load_model_file(path, overrides);
  p.co = Coordinates::from_model(p.model);
  p.x0 = p.co.initial_state(p.model);
  const SimulationSettings& s = p.model.simulation;
  p.grid = output_grid(s.t_end, s.dt, s.max_samples);
  p.bounds.push_back(0.0);
  for (double t : LoadSet(p.model).breakpoints(s.t_end)) p.bounds.push_back(t);
  p.bounds.push_back(s.t_end);
  if (p.co.mesh_rows.size() != 1) throw Error("event benchmark: the model must have exactly one mesh");
  bp.mesh = p.co.mesh_rows[0];
  const Element& el = p.co.elems[bp.mesh];
  const auto* law = dynamic_cast<const GearMeshLaw*>(el.law.get());
  if (!law) throw Error("event benchmark: the mesh's law is not a gear mesh law");
  bp.law = law;
  take_law(bp, *law, p.co, el.reference_rotor);
  const auto n = static_cast<Eigen::Index>(p.co.n);
  bp.G = p.co.G.row(static_cast<Eigen::Index>(bp.mesh)).transpose();
  bp.b_force = p.co.B * el.g;
  for (Eigen::Index j = 0; j < n; ++j)
    if (p.co.rigid[static_cast<std::size_t>(j)]) bp.b_force[j] = 0.0;  // as LawForcing does
  const SimulationSettings defaults;
  bp.reference_rtol = o.reference_rtol;
  const auto t0 = std::chrono::steady_clock::now();
  bp.exact_reference = o.exact_reference;
  if (o.exact_reference) {
    ExactTuning tuning;
    tuning.precision = ExactPrecision::LongDouble;
    SolveRequest req = SolveRequest::make(p.model, p.co, p.model.simulation);
    req.outputs.extrema = false;
    p.reference = ExactSolver(tuning).solve(p.model, p.co, req);
  } else {
    p.reference = run_backlash_geardyn(bp, SolverKind::Cvode, o.reference_rtol, defaults.atol);
  }
  p.exact_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bp.linear_model = load_model_file(std::string(GEARDYN_BENCH_DATA_DIR) + "/paper2022.toml",
                                    {{"simulation.t_end", full_precision(s.t_end)}, {"simulation.dt", full_precision(s.dt)}});
  bp.linear_co = Coordinates::from_model(bp.linear_model);
  if (o.model == EventModel::Backlash) {
    bp.pre_window_end = kPreWindowEnd;
  } else {
    const double sep = first_separation(p.reference);
    bp.pre_window_end = sep > 0.0 ? sep : s.t_end;
  }
  const Eigen::VectorXd F = p.reference.mesh_force.col(0);
  while (bp.pre_rows < p.grid.size() && p.grid[bp.pre_rows] <= bp.pre_window_end + 1e-12) ++bp.pre_rows;
  bp.max_ref_full = F.cwiseAbs().maxCoeff();
  bp.max_ref_pre = F.head(bp.pre_rows).cwiseAbs().maxCoeff();
  return bp;
}

const BacklashProblem& backlash_problem(double reference_rtol) {
  static const BacklashProblem p = event_problem({EventModel::Backlash, 0.0, reference_rtol});
  return p;
}

long phase_boundaries_crossed(const BacklashProblem& p, const Response& r) {
  if (!p.rectangular || r.t.size() == 0) return 0;
  const auto pin = static_cast<Eigen::Index>(p.base.co.elems[p.mesh].reference_rotor);
  const double two_pi = 2.0 * 3.14159265358979323846;
  // Boundaries 2πk and 2πk + split in (lo, hi]: floor counts of each lattice.
  const auto below = [&](double phi) {  // boundaries ≤ phi
    return std::floor(phi / two_pi) + std::floor((phi - p.split) / two_pi);
  };
  // φ from the absolute angle θ_pinion (rad) of the output, as the model file defines it; each
  // sample interval counts the boundaries between its ends, in either direction (a reversal
  // inside one 0.1 ms interval is not seen).
  long count = 0;
  double prev = p.teeth * r.theta(0, pin) + p.phase_offset;
  for (Eigen::Index i = 1; i < r.t.size(); ++i) {
    const double phi = p.teeth * r.theta(i, pin) + p.phase_offset;
    count += static_cast<long>(std::abs(below(phi) - below(prev)));
    prev = phi;
  }
  return count;
}

BacklashAccuracy backlash_accuracy(const BacklashProblem& p, const Response& r) {
  const Response& ref = p.base.reference;
  if (r.t.size() != ref.t.size() || r.mesh_force.cols() != 1) throw Error("backlash_accuracy: grids differ");
  BacklashAccuracy a;
  double full = 0.0, pre = 0.0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double d = std::abs(r.mesh_force(i, 0) - ref.mesh_force(i, 0));
    if (!(d == d)) {  // NaN: count it as a total loss
      full = pre = std::numeric_limits<double>::infinity();
      break;
    }
    full = std::max(full, d);
    if (i < p.pre_rows) pre = std::max(pre, d);
    if (a.t_diverge < 0.0 && d > kDivergeShare * p.max_ref_full) a.t_diverge = r.t[i];
  }
  a.err_full = full / p.max_ref_full;
  a.err_pre = pre / p.max_ref_pre;
  return a;
}

namespace {
SolveRequest backlash_request(const BacklashProblem& bp, double rtol, double atol, bool peaks = false) {
  const Problem& p = bp.base;
  SimulationSettings s = p.model.simulation;
  s.rtol = rtol;
  s.atol = atol;
  SolveRequest req = SolveRequest::make(p.model, p.co, s);
  req.outputs.step_loads = false;
  req.outputs.extrema = peaks;
  return req;
}
}  // namespace

Response run_backlash_geardyn(const BacklashProblem& bp, SolverKind kind, double rtol, double atol, bool peaks) {
  return make_solver(kind)->solve(bp.base.model, bp.base.co, backlash_request(bp, rtol, atol, peaks));
}

Response run_linear_counterpart_exact(const BacklashProblem& bp, bool peaks) {
  SolveRequest req = SolveRequest::make(bp.linear_model, bp.linear_co, bp.linear_model.simulation);
  req.outputs.step_loads = false;
  req.outputs.extrema = peaks;
  return make_solver(SolverKind::Exact)->solve(bp.linear_model, bp.linear_co, req);
}

Response run_backlash_arkode(const BacklashProblem& bp, ArkodeTable table, double rtol, double atol) {
  ArkodeSolver s(table);
  return s.solve(bp.base.model, bp.base.co, backlash_request(bp, rtol, atol));
}

// ---------------------------------------------------------------------------------------------
// rosenbrock4 on the dead zone inside the right-hand side.
namespace {

using uvec = boost::numeric::ublas::vector<double>;
using umat = boost::numeric::ublas::matrix<double>;

struct DeadZone {
  const BacklashProblem& bp;
  LinearOde ode;
  int n;
  std::vector<double> w, G, bf, x, f, J, df;
  long rhs = 0, jac = 0;

  DeadZone(const BacklashProblem& p, double atol) : bp(p), ode(p.base), n(static_cast<int>(p.base.co.n)) {
    for (double a : ode.absolute_tolerances(atol)) w.push_back(a / atol);
    G.assign(bp.G.data(), bp.G.data() + n);
    bf.assign(bp.b_force.data(), bp.b_force.data() + n);
    x.resize(w.size());
    f.resize(w.size());
    df.resize(w.size());
    J.resize(w.size() * w.size());
  }
  // Contact mode from the state, as a user writes the dead zone.
  int mode_of(double delta) const {
    return delta > bp.half_backlash ? GearMeshLaw::kDrive : delta < -bp.half_backlash ? GearMeshLaw::kBack
                                                                                       : GearMeshLaw::kApart;
  }
  void unscale(const uvec& y) {
    for (std::size_t i = 0; i < w.size(); ++i) x[i] = w[i] * y[i];
  }
  double delta(const double* xx) const {
    double d = 0.0;
    for (int j = 0; j < n; ++j) d += G[static_cast<std::size_t>(j)] * xx[j];
    return d;
  }
  double delta_rate(const double* xx) const {
    double d = 0.0;
    for (int j = 0; j < n; ++j) d += G[static_cast<std::size_t>(j)] * xx[n + j];
    return d;
  }
  // The rectangular stiffness's cycle and level from the pinion angle, as a user writes it:
  // φ = z Ψ_pinion q + φ0, double pair on [2πk, 2πk + split), single pair on to 2π(k + 1).
  double phase(const double* xx) const {
    double a = 0.0;
    for (int j = 0; j < n; ++j) a += bp.phase_row[j] * xx[j];
    return bp.teeth * a + bp.phase_offset;
  }
  double level(const double* xx, int* mode = nullptr) const {
    if (!bp.rectangular) return bp.k;
    const double two_pi = 2.0 * 3.14159265358979323846, ph = phase(xx), cyc = std::floor(ph / two_pi);
    const bool dbl = ph - two_pi * cyc < bp.split;
    if (mode) *mode = (static_cast<int>(cyc) * 2 + (dbl ? GearMeshLaw::kDouble : GearMeshLaw::kSingle)) * 3 + *mode;
    return dbl ? bp.k_double : bp.k_single;
  }
  // F − k δ − c δ̇ in the state's own mode (k, c: the mesh's linear part).
  double excess(const double* xx) const {
    const double d = delta(xx), v = delta_rate(xx), ks = level(xx);
    switch (mode_of(d)) {
      case GearMeshLaw::kDrive: return (ks - bp.k) * d - ks * bp.half_backlash;
      case GearMeshLaw::kBack: return (ks - bp.k) * d + ks * bp.half_backlash;
      default: return -bp.k * d - (bp.damping_in_clearance ? 0.0 : bp.c * v);
    }
  }
  void rhs_eval(const uvec& y, uvec& dy, double t) {
    unscale(y);
    ode.rhs(t, x.data(), f.data());
    const double e = excess(x.data());
    for (int i = 0; i < n; ++i) f[static_cast<std::size_t>(n + i)] -= bf[static_cast<std::size_t>(i)] * e;
    for (std::size_t i = 0; i < w.size(); ++i) dy[i] = f[i] / w[i];
    ++rhs;
  }
  void jac_eval(const uvec& y, umat& Jy, double t, uvec& dfdt) {
    unscale(y);
    const std::size_t N = w.size(), nn = static_cast<std::size_t>(n);
    ode.jacobian_colmajor(J.data());
    // ∂excess/∂δ and ∂excess/∂δ̇: apart −k and −c (or 0); in contact k_s − k and 0 (the level's
    // jumps in φ have no derivative).
    const bool apart = mode_of(delta(x.data())) == GearMeshLaw::kApart;
    const double kx = apart ? -bp.k : level(x.data()) - bp.k, cx = apart && !bp.damping_in_clearance ? -bp.c : 0.0;
    if (kx != 0.0 || cx != 0.0)
      for (std::size_t j = 0; j < nn; ++j)
        for (std::size_t i = 0; i < nn; ++i) {
          J[j * N + nn + i] -= bf[i] * kx * G[j];
          J[(nn + j) * N + nn + i] -= bf[i] * cx * G[j];
        }
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = 0; j < N; ++j) Jy(i, j) = J[j * N + i] * w[j] / w[i];
    ode.dfdt(t, df.data());
    for (std::size_t i = 0; i < N; ++i) dfdt[i] = df[i] / w[i];
    ++jac;
  }
};

}  // namespace

Response run_backlash_rosenbrock4(const BacklashProblem& bp, double rtol, double atol) {
  namespace odeint = boost::numeric::odeint;
  const Problem& p = bp.base;
  DeadZone dz(bp, atol);
  const std::size_t N = dz.w.size();
  auto deriv = [&](const uvec& y, uvec& dy, double t) { dz.rhs_eval(y, dy, t); };
  auto jacobi = [&](const uvec& y, umat& Jout, const double& t, uvec& dfdt) { dz.jac_eval(y, Jout, t, dfdt); };
  auto sys = std::make_pair(deriv, jacobi);
  auto stepper = odeint::make_dense_output(atol, rtol, odeint::rosenbrock4<double>());
  Response r = make_grid_response(p, "rosenbrock4_deadzone");
  uvec y(N), ys(N);
  for (std::size_t i = 0; i < N; ++i) y[i] = p.x0[static_cast<Eigen::Index>(i)] / dz.w[i];
  Eigen::VectorXd xs(static_cast<Eigen::Index>(N));
  std::vector<int> modes(p.co.elems.size(), 0);
  auto store = [&](const uvec& yy, Eigen::Index row) {
    for (std::size_t i = 0; i < N; ++i) xs[static_cast<Eigen::Index>(i)] = dz.w[i] * yy[i];
    modes[bp.mesh] = dz.mode_of(dz.delta(xs.data()));
    dz.level(xs.data(), &modes[bp.mesh]);
    store_sample(p.co, xs, row, r, p.grid[row], modes.data());
  };
  Eigen::Index row = 0;
  long steps = 0, changes = 0;
  int mode = dz.mode_of(dz.delta(p.x0.data()));
  dz.level(p.x0.data(), &mode);
  const double dt0 = 1e-6;
  for (std::size_t s = 0; s + 1 < p.bounds.size(); ++s) {
    const double ta = p.bounds[s], tb = p.bounds[s + 1];
    const bool last = s + 2 == p.bounds.size();
    dz.ode.set_segment(ta);
    stepper.initialize(y, ta, dt0);  // restart: no history across the breakpoint
    while (row < p.grid.size() && p.grid[row] <= ta) store(y, row++);
    // Odeint's integrate_times loop for a dense-output stepper, with the step ends observed.
    auto in_segment = [&](Eigen::Index i) { return p.grid[i] < tb || (last && p.grid[i] <= tb); };
    const double t_eps = 1e-12 * std::max(1.0, std::abs(tb));
    for (;;) {
      const double tc = stepper.current_time();
      while (row < p.grid.size() && in_segment(row) && p.grid[row] <= tc) {
        stepper.calc_state(p.grid[row], ys);
        store(ys, row++);
      }
      if (tb - tc <= t_eps) break;
      if (tc + stepper.current_time_step() > tb) {
        const uvec yc = stepper.current_state();
        stepper.initialize(yc, tc, tb - tc);
      }
      stepper.do_step(sys);
      ++steps;
      const uvec& yc = stepper.current_state();
      for (std::size_t i = 0; i < N; ++i) dz.x[i] = dz.w[i] * yc[i];
      int m = dz.mode_of(dz.delta(dz.x.data()));
      dz.level(dz.x.data(), &m);
      if (m != mode) ++changes;
      mode = m;
      if (steps > 50000000) throw SolverError("rosenbrock4_deadzone: more than 5e7 steps");
    }
    while (row < p.grid.size() && in_segment(row)) {  // within t_eps of tb
      stepper.calc_state(p.grid[row], ys);
      store(ys, row++);
    }
    y = stepper.current_state();
    if (s > 0) ++r.stats.restarts;
  }
  r.stats.steps = steps;
  r.stats.events = changes;
  r.stats.rhs_evals = dz.rhs;
  r.stats.jac_evals = dz.jac;
  return r;
}

}  // namespace geardyn::bench
