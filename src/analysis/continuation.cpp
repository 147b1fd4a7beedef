// Pseudo-arclength continuation with bifurcation detection (analysis/continuation.hpp, frc.hpp).
#include "analysis/continuation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <complex>
#include <cstdio>

#include "geardyn/error.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn::detail {
namespace {

constexpr double kCosMaxTurn = 0.8660254037844387;  // cos 30°: a sharper turn of the tangent halves the step
constexpr double kGrow = 1.5, kShrink = 0.5, kSlow = 0.7;
constexpr int kEasy = 2, kHard = 5;                 // corrector iterations that grow / slow the step
constexpr int kMaxRefine = 60;
constexpr double kJoin = 0.05;   // distance to a chord, over its length, at which a point lies on it
constexpr double kRadius = 3.0;
constexpr double kIntegratorFactor = 10.0;  // corrector tolerance over the integrator's rtol
// The state's scale follows the orbit: rescaled when the largest scaled coordinate leaves this band.
constexpr double kRescaleHigh = 2.0, kRescaleLow = 0.5;  // a corrector iterate further than this × the step from its predictor fails

double flip_test(const Eigen::MatrixXd& M) {
  return (M + Eigen::MatrixXd::Identity(M.rows(), M.cols())).determinant();
}

// Π_{i<j}(μ_i μ_j − 1): zero when a pair's product is 1 (a complex pair on the unit circle).
double ns_test(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  std::complex<double> p = 1.0;
  for (Eigen::Index i = 0; i < mu.size(); ++i)
    for (Eigen::Index j = i + 1; j < mu.size(); ++j) p *= mu[i] * mu[j] - 1.0;
  return p.real();
}

bool complex_pair_on_circle(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  for (Eigen::Index i = 0; i < mu.size(); ++i)
    if (std::abs(mu[i].imag()) > 1e-6 && std::abs(std::abs(mu[i]) - 1.0) < 1e-3) return true;
  return false;
}

std::string num10g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

Continuation::Continuation(Family& f, const FrcOptions& o, const Eigen::VectorXd& u0) : f_(f), o_(o), w_(scales(f, u0)) {
  const FrcParameter& p = f.parameter();
  L_ = std::abs(p.to - p.from);
  h0_ = 1.0 / p.points;
  hmax_ = 2.0 / p.points;
  N_ = w_.size();
  // An integrator's P is only as good as its tolerance: the corrector asks for ten times that.
  Family::Member& a = f.at(p.from);
  tol_ = a.map->kind() == SolverKind::Exact ? o.tolerance : std::max(o.tolerance, kIntegratorFactor * a.model.simulation.rtol);
}

double Continuation::lambda_of(const Eigen::VectorXd& z) const {
  const FrcParameter& p = f_.parameter();
  const double lambda = z[z.size() - 1] * L_, snap = 1e-12 * L_;
  for (const double bound : {p.from, p.to})
    if (std::abs(lambda - bound) <= snap) return bound;
  return lambda;
}

Continuation::Eval Continuation::evaluate(const Eigen::VectorXd& z) {
  const Eigen::VectorXd u = z.head(N_).cwiseProduct(w_);
  const double lambda = lambda_of(z);
  Eval e;
  Eigen::MatrixXd Fu;
  e.G = f_.F(u, lambda, &Fu, &e.M).cwiseQuotient(w_);
  e.J.resize(N_, N_ + 1);
  e.J.leftCols(N_) = w_.cwiseInverse().asDiagonal() * Fu * w_.asDiagonal();
  e.J.col(N_) = f_.F_lambda(u, lambda).cwiseQuotient(w_) * L_;
  return e;
}

Eigen::VectorXd Continuation::tangent(const Eigen::MatrixXd& J, const Eigen::VectorXd& prev) const {
  Eigen::MatrixXd A(N_ + 1, N_ + 1);
  A.topRows(N_) = J;
  A.row(N_) = prev.transpose();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(N_ + 1);
  e[N_] = 1.0;
  Eigen::VectorXd t = A.fullPivLu().solve(e);
  t.normalize();
  return t.dot(prev) < 0.0 ? Eigen::VectorXd(-t) : t;
}

bool Continuation::correct(const Eigen::VectorXd& zp, const Eigen::VectorXd& tau, ArcPoint& p, double radius) {
  Eigen::VectorXd z = zp;
  try {
    for (int it = 0; it <= o_.max_corrector_iterations; ++it) {
      const Eval e = evaluate(z);
      if (!e.G.allFinite()) return false;
      if (e.G.cwiseAbs().maxCoeff() <= tol_) {
        p.z = z;
        p.M = e.M;
        p.tangent = tangent(e.J, tau);
        p.lambda = lambda_of(z);
        p.u = z.head(N_).cwiseProduct(w_);
        p.iterations = it;
        return p.tangent.allFinite();
      }
      Eigen::MatrixXd A(N_ + 1, N_ + 1);
      A.topRows(N_) = e.J;
      A.row(N_) = tau.transpose();
      Eigen::VectorXd rhs(N_ + 1);
      rhs.head(N_) = -e.G;
      rhs[N_] = -tau.dot(z - zp);
      const Eigen::VectorXd d = A.fullPivLu().solve(rhs);
      if (!d.allFinite()) return false;
      z += d;
      if ((z - zp).norm() > radius) return false;
    }
  } catch (const Error&) {  // a solver failure, or an iterate the model file refuses (a negative frequency)
    return false;
  }
  return false;
}

bool Continuation::at_arclength(const ArcPoint& p, double s, ArcPoint& q) {
  return correct(p.z + s * p.tangent, p.tangent, q, kRadius * std::abs(s) + 1e-9);
}

bool Continuation::at_lambda(const ArcPoint& p, double lambda, ArcPoint& q) {
  // Predictor along the tangent to λ, then the corrector with λ held (constraint e_λ).
  const double s = (lambda / L_ - p.z[N_]) / p.tangent[N_];
  Eigen::VectorXd e = Eigen::VectorXd::Zero(N_ + 1);
  e[N_] = 1.0;
  Eigen::VectorXd zp = p.z + s * p.tangent;
  zp[N_] = lambda / L_;
  if (!correct(zp, e, q, kRadius * std::abs(s) + 1e-9)) return false;
  q.tangent = q.tangent.dot(p.tangent) < 0.0 ? Eigen::VectorXd(-q.tangent) : q.tangent;
  return true;
}

FrcPoint Continuation::describe(const ArcPoint& p, const char* kind, int id, const char* type) {
  Family::Member& m = f_.at(p.lambda);
  PeriodicOrbit orb;
  orb.period_s = m.period;
  orb.x0 = f_.state(p.u, p.lambda);
  orb.solver = m.map->kind();
  orb.stability_tolerance = PeriodicOptions{}.stability_tolerance;
  orb.monodromy = p.M;
  describe_orbit(m.model, m.co, orb, o_.samples);
  FrcPoint fp;
  fp.kind = kind;
  fp.params = {p.lambda};
  fp.branch = id;
  fp.type = type;
  fp.stable = orb.stable;
  fp.max_abs_multiplier = orb.max_abs_multiplier;
  fp.multipliers = orb.multipliers;
  fp.outputs = output_extents(m.model, m.co, orb.orbit);
  fp.regime = orb.regime;
  return fp;
}

std::vector<ImpactRegime> Continuation::regimes(const ArcPoint& p) {
  Family::Member& m = f_.at(p.lambda);
  SimulationSettings s = m.model.simulation;
  s.t_end = s.dt = m.period;
  SolveRequest req = SolveRequest::make(m.model, m.co, s, f_.state(p.u, p.lambda));
  req.outputs.step_loads = req.outputs.extrema = false;
  return impact_regimes(m.co, make_solver(m.map->kind())->solve(m.model, m.co, req));
}

template <class Test>
void Continuation::refine(const ArcPoint& a, double h, double fa, double fb, Test&& test, const char* type, int id,
                          FrcResult& out, bool (*accept)(const Eigen::MatrixXd&)) {
  double sa = 0.0, sb = h, la = a.lambda, lb = 0.0;
  ArcPoint q, best;
  if (!at_arclength(a, h, best)) return;
  lb = best.lambda;
  int side = 0;
  for (int it = 0; it < kMaxRefine && sb - sa > 1e-14 * h; ++it) {
    double s = (sa * fb - sb * fa) / (fb - fa);
    if (!(s > sa && s < sb)) s = 0.5 * (sa + sb);
    if (!at_arclength(a, s, q)) break;
    const double fs = test(q);
    best = q;
    if (fs == 0.0) {
      la = lb = q.lambda;
      break;
    }
    if ((fs < 0.0) == (fa < 0.0)) {
      sa = s;
      fa = fs;
      la = q.lambda;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      sb = s;
      fb = fs;
      lb = q.lambda;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  if (accept && !accept(best.M)) return;
  FrcPoint fp = describe(best, "bifurcation", id, type);
  fp.refinement = std::abs(lb - la);
  if (fp.refinement > o_.bifurcation_tolerance * reference(best.lambda))
    out.notes.push_back(std::string(type) + " at " + num10g(best.lambda) + ": refined only to " + num10g(fp.refinement));
  out.points.push_back(std::move(fp));
}

Continuation::Graze Continuation::refine_grazing(const ArcPoint& a, const ArcPoint& b, double h,
                                                  const std::vector<ImpactRegime>& ra) {
  Graze g;
  double sb = h, la = a.lambda, lb = b.lambda;
  ArcPoint q;
  g.last = a;
  g.past = b;
  for (int it = 0; it < kMaxRefine; ++it) {
    const double s = 0.5 * (g.s_last + sb);
    if (!at_arclength(a, s, q)) break;
    if (regimes(q) == ra) {
      g.s_last = s;
      la = q.lambda;
      g.last = q;
    } else {
      sb = s;
      lb = q.lambda;
      g.past = q;
    }
    if (std::abs(lb - la) <= o_.bifurcation_tolerance * reference(la)) break;
  }
  g.refinement = std::abs(lb - la);
  return g;
}

void Continuation::detect(const ArcPoint& a, const ArcPoint& b, double h, int id, FrcResult& out, bool& grazed, ArcPoint& past) {
  // A grazing point first: across it M jumps (the damper acts only in contact), so the smooth
  // tests look only at the stretch before it, and the branch past it takes over from there.
  const std::vector<ImpactRegime> ra = regimes(a), rb = regimes(b);
  grazed = ra != rb;
  Graze g;
  if (grazed) g = refine_grazing(a, b, h, ra);
  const ArcPoint& e = grazed ? g.last : b;
  const double he = grazed ? g.s_last : h;
  if (he > 0.0) {
    const double ta = a.tangent[N_], tb = e.tangent[N_];
    if (ta * tb < 0.0) refine(a, he, ta, tb, [&](const ArcPoint& q) { return q.tangent[N_]; }, "fold", id, out);
    const double pa = flip_test(a.M), pb = flip_test(e.M);
    if (pa * pb < 0.0) refine(a, he, pa, pb, [](const ArcPoint& q) { return flip_test(q.M); }, "flip", id, out);
    const double na = ns_test(a.M), nb = ns_test(e.M);
    // A product μ_i μ_j = 1 of two real multipliers (a neutral saddle) is no bifurcation: the
    // refined point must have a complex pair on the unit circle.
    if (na * nb < 0.0)
      refine(a, he, na, nb, [](const ArcPoint& q) { return ns_test(q.M); }, "neimark_sacker", id, out, complex_pair_on_circle);
  }
  if (!grazed) return;
  // The branch ends on the last orbit before the regime changes; the grazing point is that orbit.
  if (g.last.lambda != a.lambda) {
    out.points.push_back(describe(g.last, "continuation", id));
    remember(id, g.last);
  }
  FrcPoint fp = describe(g.last, "bifurcation", id, "grazing");
  fp.refinement = g.refinement;
  out.points.push_back(std::move(fp));
  past = g.past;
}

Eigen::VectorXd Continuation::scaled(const Eigen::VectorXd& v) const {
  Eigen::VectorXd z(N_ + 1);
  z.head(N_) = v.head(N_).cwiseQuotient(w_);
  z[N_] = v[N_] / L_;
  return z;
}

void Continuation::remember(int id, const ArcPoint& p) {
  Eigen::VectorXd v(N_ + 1);
  v.head(N_) = p.u;
  v[N_] = p.lambda;
  visited_.emplace_back(id, v);
}

Eigen::VectorXd Continuation::scales(Family& f, const Eigen::VectorXd& u) {
  const double omega = std::max(f.at(f.parameter().from).co.omega.maxCoeff(), 1.0);
  double size = 0.0;
  for (Eigen::Index i = 0; i < u.size(); ++i) size = std::max(size, std::abs(u[i]) / (f.is_rate(i) ? omega : 1.0));
  if (!(size > 0.0)) size = 1.0;
  Eigen::VectorXd w(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) w[i] = f.is_rate(i) ? omega * size : size;
  return w;
}

void Continuation::rescale(ArcPoint& p) {
  const double big = p.z.head(N_).cwiseAbs().maxCoeff();
  if (big < kRescaleHigh && big > kRescaleLow) return;
  const Eigen::VectorXd w = scales(f_, p.u);
  Eigen::VectorXd t = p.tangent;
  t.head(N_) = t.head(N_).cwiseProduct(w_).cwiseQuotient(w);
  w_ = w;
  p.z.head(N_) = p.u.cwiseQuotient(w_);
  p.tangent = t.normalized();
}

int Continuation::joins(const Eigen::VectorXd& z, int id) const {
  for (std::size_t k = 0; k < visited_.size(); ++k) {
    const int b = visited_[k].first;
    if (b == id) continue;
    const Eigen::VectorXd v = scaled(visited_[k].second);
    if ((v - z).norm() < 1e-9) return b;
    if (k + 1 == visited_.size() || visited_[k + 1].first != b) continue;
    const Eigen::VectorXd c = scaled(visited_[k + 1].second) - v;  // the chord to the branch's next point
    const double len = c.norm(), t = std::clamp((z - v).dot(c) / (len * len), 0.0, 1.0);
    if ((v + t * c - z).norm() < kJoin * len) return b;
  }
  return -1;
}

bool Continuation::branch(ArcPoint p, int id, FrcResult& out, ArcPoint& restart) {
  const FrcParameter& par = f_.parameter();
  const double lo = std::min(par.from, par.to), hi = std::max(par.from, par.to), slack = 1e-12 * L_;
  out.points.push_back(describe(p, "continuation", id));
  remember(id, p);
  double h = h0_;
  for (int count = 0;; ++count) {
    if (count >= o_.max_points_per_branch) {
      out.notes.push_back("branch " + std::to_string(id) + " stopped after " + std::to_string(count) + " points");
      return false;
    }
    ArcPoint q;
    if (!at_arclength(p, h, q) || q.tangent.dot(p.tangent) < kCosMaxTurn) {
      h *= kShrink;
      if (h < 1e-6 * h0_) {
        out.notes.push_back("branch " + std::to_string(id) + " ended at " + par.key + " = " +
                            value_with_unit(p.lambda, par.unit) + ": the corrector failed at every step down to 1e-6 of the first");
        return false;
      }
      continue;
    }
    if (q.lambda < lo - slack || q.lambda > hi + slack) {  // the branch leaves the range: end on its bound
      ArcPoint e;
      if (at_lambda(p, q.lambda < lo ? lo : hi, e)) {
        bool grazed = false;
        ArcPoint past;
        detect(p, e, p.tangent.dot(e.z - p.z), id, out, grazed, past);
        out.points.push_back(describe(e, "continuation", id));
        remember(id, e);
      }
      return false;
    }
    bool grazed = false;
    ArcPoint past;
    detect(p, q, h, id, out, grazed, past);
    if (grazed) {  // the next branch starts on the first orbit past the grazing point
      restart = past;
      return true;
    }
    out.points.push_back(describe(q, "continuation", id));
    remember(id, q);
    if (const int other = joins(q.z, id); other >= 0) {
      out.notes.push_back("branch " + std::to_string(id) + " joins branch " + std::to_string(other) + " at " + par.key +
                          " = " + value_with_unit(q.lambda, par.unit));
      return false;
    }
    if (o_.progress) o_.progress("continuation", std::abs(q.lambda - par.from) / L_);
    p = q;
    rescale(p);
    if (q.iterations <= kEasy) h = std::min(h * kGrow, hmax_);
    else if (q.iterations >= kHard) h *= kSlow;
  }
}

void Continuation::run(const std::vector<Start>& starts, FrcResult& out) {
  const FrcParameter& par = f_.parameter();
  int id = 0;
  for (const Start& st : starts) {
    Eigen::VectorXd z0(N_ + 1);
    z0.head(N_) = st.u0.cwiseQuotient(w_);
    z0[N_] = st.lambda0 / L_;
    if (joins(z0, id) >= 0) continue;  // already on a followed branch
    Eigen::VectorXd dir = Eigen::VectorXd::Zero(N_ + 1);
    dir[N_] = st.up ? 1.0 : -1.0;
    ArcPoint p;
    if (!correct(z0, dir, p, std::numeric_limits<double>::infinity())) {
      const std::string what = "the start orbit at " + par.key + " = " + value_with_unit(st.lambda0, par.unit) +
                               " does not converge under the continuation's corrector";
      if (&st == &starts.front()) throw SolverError("frc: " + what);
      out.notes.push_back(what + ": no branch from there");  // the first start's branches stand
      continue;
    }
    for (; id < o_.max_branches;) {
      ArcPoint next;
      const bool more = branch(p, id++, out, next);
      if (!more) break;
      p = next;
    }
  }
  out.branches = id;
}

}  // namespace geardyn::detail
