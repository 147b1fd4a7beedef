// geardyn — modal superposition with closed-form per-mode responses (see modal_solver.hpp).
#include "geardyn/modal_solver.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {
namespace {

using Eigen::Index;

/// |ω² − σ²| below this share of max(ω², σ²) counts as critical damping.
constexpr double kCriticalTolerance = 1e-12;

struct HarmonicForce {
  double a = 0.0;      ///< modal amplitude (B u)_j, rad/s²
  double omega = 0.0;  ///< rad/s (> 0)
  double psi0 = 0.0;   ///< phase at the segment start, rad
};

/// One mode q̈ + c q̇ + w² q = f0 + f1 τ + Σ a sin(Ω τ + ψ0), τ = t − t0.
class Mode {
 public:
  Mode(double w, double c) : w_(w), c_(c), s_(0.5 * c) {
    const double disc = w * w - s_ * s_;
    const double scale = std::max(w * w, s_ * s_);
    if (std::abs(disc) <= kCriticalTolerance * scale) kind_ = Kind::Critical;
    else if (disc > 0) { kind_ = Kind::Under; wd_ = std::sqrt(disc); }
    else { kind_ = Kind::Over; mu_ = std::sqrt(-disc); }
  }

  void set_forcing(double f0, double f1, std::vector<HarmonicForce> h) {
    f0_ = f0;
    f1_ = f1;
    h_.clear();
    for (const HarmonicForce& x : h) {
      if (x.omega == 0.0) f0_ += x.a * std::sin(x.psi0);  // a constant
      else h_.push_back(x);
    }
  }

  /// Response at τ from (y0, v0) at τ = 0.
  void eval(double y0, double v0, double tau, double* y, double* v) const {
    double P = 0.0, Q = 0.0;
    if (kind_ == Kind::Under) phasor(tau, &P, &Q);
    eval(y0, v0, tau, P, Q, y, v);
  }

  /// The same with the underdamped free-response phasor e^{−στ}(cos ω_d τ, sin ω_d τ) = (P, Q)
  /// supplied (ignored for the other kinds): a caller stepping on a uniform grid advances it by
  /// one complex multiplication instead of exp, cos and sin.
  void eval(double y0, double v0, double tau, double P, double Q, double* y, double* v) const {
    // An undamped elastic mode takes its harmonic part from the zero-initial-condition form
    // (no cancellation near resonance); every other mode uses particular + free response.
    const bool beat = c_ == 0.0 && w_ > 0.0;
    double yp0, vp0, yp, vp;
    particular(0.0, !beat, &yp0, &vp0);
    particular(tau, !beat, &yp, &vp);
    double yh = 0.0, vh = 0.0;
    homogeneous(y0 - yp0, v0 - vp0, tau, P, Q, &yh, &vh);
    *y = yp + yh;
    *v = vp + vh;
    if (beat)
      for (const HarmonicForce& h : h_) undamped_harmonic(h, tau, y, v);
  }

  bool underdamped() const { return kind_ == Kind::Under; }

  /// e^{−στ}·cos(ω_d τ), e^{−στ}·sin(ω_d τ) (underdamped modes).
  void phasor(double tau, double* P, double* Q) const {
    const double e = std::exp(-s_ * tau);
    *P = e * std::cos(wd_ * tau);
    *Q = e * std::sin(wd_ * tau);
  }

 private:
  enum class Kind { Under, Critical, Over };

  /// q̈ + w² q = a sin(Ωτ + ψ0) from q = q̇ = 0, any Ω > 0 including Ω = w:
  ///   q = a/(w+Ω) [sin ψ0 · g sin(Στ/2) + cos ψ0 · (sin(wτ)/w − g cos(Στ/2))],
  ///   Σ = Ω + w, Δ = Ω − w, g = τ·sinc(Δτ/2) (g' = cos(Δτ/2)).
  /// From a/(w²−Ω²)[sin(Ωτ+ψ0) − sin ψ0 cos wτ − (Ω/w) cos ψ0 sin wτ] with sum-to-product
  /// identities, so that the 1/(w − Ω) factor cancels analytically.
  void undamped_harmonic(const HarmonicForce& h, double tau, double* y, double* v) const {
    const double W = h.omega, S = W + w_, D = W - w_, x = 0.5 * D * tau;
    const double g = x == 0.0 ? tau : std::sin(x) / (0.5 * D), dg = std::cos(x);
    const double ss = std::sin(0.5 * S * tau), cs = std::cos(0.5 * S * tau);
    const double sp = std::sin(h.psi0), cp = std::cos(h.psi0), k = h.a / S;
    const double F1 = g * ss, dF1 = dg * ss + g * 0.5 * S * cs;
    const double F2 = std::sin(w_ * tau) / w_ - g * cs, dF2 = std::cos(w_ * tau) - dg * cs + g * 0.5 * S * ss;
    *y += k * (sp * F1 + cp * F2);
    *v += k * (sp * dF1 + cp * dF2);
  }

  void particular(double tau, bool harmonics, double* y, double* v) const {
    const double w2 = w_ * w_;
    if (w_ > 0.0) {
      const double b = f1_ / w2, a = (f0_ - c_ * b) / w2;
      *y = a + b * tau;
      *v = b;
    } else if (c_ > 0.0) {  // q̈ + c q̇ = f0 + f1 τ:  q̇_p = a + b τ
      const double b = f1_ / c_, a = (f0_ - b) / c_;
      *y = a * tau + 0.5 * b * tau * tau;
      *v = a + b * tau;
    } else {  // q̈ = f0 + f1 τ
      *y = tau * tau * (0.5 * f0_ + f1_ * tau / 6.0);
      *v = tau * (f0_ + 0.5 * f1_ * tau);
    }
    if (!harmonics) return;
    for (const HarmonicForce& h : h_) {
      const double W = h.omega, th = W * tau + h.psi0, sn = std::sin(th), cs = std::cos(th);
      const double re = w2 - W * W, im = c_ * W, d = re * re + im * im;
      // q_p = X sin θ + Y cos θ; d > 0 here (damped, or a rigid mode with Ω > 0).
      const double X = h.a * re / d, Y = -h.a * im / d;
      *y += X * sn + Y * cs;
      *v += W * (X * cs - Y * sn);
    }
  }

  /// Free response y'' + 2σ y' + w² y = 0 with y(0) = Y0, y'(0) = V0: y = e^{−στ}(Y0 C + (V0 + σY0) S),
  /// C'' = (σ² − w²) C, C(0) = 1, C'(0) = 0; S(0) = 0, S'(0) = 1.
  /// (P, Q) = e^{−στ}(cos ω_d τ, sin ω_d τ) for the underdamped kind (phasor()).
  void homogeneous(double Y0, double V0, double tau, double P, double Q, double* y, double* v) const {
    const double s = s_, W0 = V0 + s * Y0;
    switch (kind_) {
      case Kind::Under: {
        *y = Y0 * P + W0 * Q / wd_;
        *v = Y0 * (-wd_ * Q - s * P) + W0 * (P - s * Q / wd_);
        return;
      }
      case Kind::Critical: {
        const double e = std::exp(-s * tau);
        *y = e * (Y0 + W0 * tau);
        *v = e * (-s * Y0 + W0 * (1.0 - s * tau));
        return;
      }
      case Kind::Over: {
        // e^{−στ}cosh(μτ) = (E1 + E2)/2, e^{−στ}sinh(μτ)/μ = E2·expm1(2μτ)/(2μ), E1,2 = e^{−(σ∓μ)τ}.
        const double E1 = std::exp(-(s - mu_) * tau), E2 = std::exp(-(s + mu_) * tau);
        const double eC = 0.5 * (E1 + E2), eS = E2 * std::expm1(2.0 * mu_ * tau) / (2.0 * mu_);
        *y = Y0 * eC + W0 * eS;
        *v = Y0 * (mu_ * mu_ * eS - s * eC) + W0 * (eC - s * eS);
        return;
      }
    }
  }

  double w_, c_, s_;
  Kind kind_ = Kind::Under;
  double wd_ = 0.0, mu_ = 0.0;
  double f0_ = 0.0, f1_ = 0.0;
  std::vector<HarmonicForce> h_;
};


}  // namespace

Eigen::VectorXd modal_damping_coefficients(const Model& /*m*/, const Coordinates& co, const ModalTuning& opt) {
  const Index n = static_cast<Index>(co.n);
  if (opt.damping == ModalDamping::Ratios && opt.damping_ratios.size() != co.n)
    throw InputError("modal solver: " + std::to_string(opt.damping_ratios.size()) + " damping ratios given, the model has " +
                     std::to_string(co.n) + " modes");
  Eigen::VectorXd c(n);
  for (Index j = 0; j < n; ++j) {
    const bool rigid = co.rigid[static_cast<std::size_t>(j)];
    if (rigid) {
      c[j] = co.Chat(j, j);  // exactly 0 without a ground damper (coordinates.hpp)
    } else if (opt.damping == ModalDamping::Ratios) {
      const double z = opt.damping_ratios[static_cast<std::size_t>(j)];
      if (!(std::isfinite(z) && z >= 0.0))
        throw InputError("modal solver: damping ratio of mode " + std::to_string(j + 1) + " must be finite and >= 0, got " +
                         std::to_string(z));
      c[j] = 2.0 * z * co.omega[j];
    } else {
      c[j] = co.Chat(j, j);
    }
  }
  return c;
}

Response run_modal(const Model& m, const Coordinates& co, const SolveRequest& req, const ModalTuning& opt) {
  const Index n = static_cast<Index>(co.n);
  const Eigen::VectorXd& x0 = req.x0;
  std::size_t rigid_count = 0;
  for (bool r : co.rigid) rigid_count += r ? 1 : 0;
  const std::size_t keep = opt.modes == 0 ? co.n : opt.modes;
  if (keep > co.n || keep < rigid_count)
    throw InputError("modal solver: modes = " + std::to_string(opt.modes) + " must be between the number of rigid-body modes (" +
                     std::to_string(rigid_count) + ") and the number of modes (" + std::to_string(co.n) + ")");
  const Eigen::VectorXd cj = modal_damping_coefficients(m, co, opt);
  const Eigen::VectorXd& grid = req.grid;
  Response r = make_response(m, co, "modal", grid.size());
  const auto start = std::chrono::steady_clock::now();
  r.t = grid;
  const LoadSet loads(m);
  const std::vector<double> bps = loads.breakpoints(grid[grid.size() - 1]);
  const std::vector<Harmonic>& harm = loads.harmonics();

  std::vector<Mode> modes;
  for (Index j = 0; j < static_cast<Index>(keep); ++j) modes.emplace_back(co.omega[j], cj[j]);
  // Free-response phasors of the underdamped modes at the current sample, and for one step dt.
  std::vector<double> phP(keep, 0.0), phQ(keep, 0.0), stepP(keep, 1.0), stepQ(keep, 0.0);
  for (std::size_t j = 0; j < keep; ++j)
    if (modes[j].underdamped()) modes[j].phasor(req.settings.dt, &stepP[j], &stepQ[j]);
  Eigen::VectorXd y = x0.head(n), v = x0.tail(n);  // state at the segment start
  Eigen::VectorXd x(2 * n), p(n), s(n), u(n), du(n), f(n), df(n);
  auto discarded = [&](double t) {  // quasi-static (or zero) state of the discarded modes
    if (keep == co.n) return;
    if (opt.static_correction) {
      loads.evaluate(t, u.data());
      loads.derivative(t, du.data());
      f.noalias() = co.B * u;  // preallocated: this runs once per sample
      df.noalias() = co.B * du;
      for (Index j = static_cast<Index>(keep); j < n; ++j) {
        x[j] = f[j] / co.omega2[j];
        x[n + j] = df[j] / co.omega2[j];
      }
    } else {
      for (Index j = static_cast<Index>(keep); j < n; ++j) x[j] = x[n + j] = 0.0;
    }
  };

  Index k = 0;
  for (std::size_t seg = 0; seg <= bps.size(); ++seg) {
    const double t0 = seg == 0 ? 0.0 : bps[seg - 1];
    const double t1 = seg < bps.size() ? bps[seg] : std::numeric_limits<double>::infinity();
    loads.polynomial(t0, p.data(), s.data());
    const Eigen::VectorXd f0 = co.B * p, f1 = co.B * s;
    for (Index j = 0; j < static_cast<Index>(keep); ++j) {
      std::vector<HarmonicForce> hf;
      for (const Harmonic& h : harm)
        hf.push_back({co.B(j, static_cast<Index>(h.rotor)) * h.amplitude, h.omega, h.omega * t0 + h.phase});
      modes[static_cast<std::size_t>(j)].set_forcing(f0[j], f1[j], std::move(hf));
    }
    // Samples in [t0, t1) (all remaining ones on the last segment). On the uniform part of the
    // grid each underdamped mode's phasor advances by one complex multiplication with its value
    // for one step dt, re-anchored to the closed form every kAnchor samples: round-off stays at a
    // few kAnchor·ε instead of growing with the sample count, for 1/kAnchor of the exp/sin/cos.
    constexpr Index kAnchor = 64;
    const Index k_first = k;
    for (; k < grid.size() && grid[k] < t1; ++k) {
      const double tau = grid[k] - t0;
      const bool anchor = (k - k_first) % kAnchor == 0 || std::abs(grid[k] - grid[k - 1] - req.settings.dt) > 1e-9 * req.settings.dt;
      for (Index j = 0; j < static_cast<Index>(keep); ++j) {
        const Mode& md = modes[static_cast<std::size_t>(j)];
        double& P = phP[static_cast<std::size_t>(j)];
        double& Q = phQ[static_cast<std::size_t>(j)];
        if (md.underdamped()) {
          if (anchor) {
            md.phasor(tau, &P, &Q);
          } else {  // (P + iQ)·(sP + i sQ)
            const double sP = stepP[static_cast<std::size_t>(j)], sQ = stepQ[static_cast<std::size_t>(j)];
            const double nP = P * sP - Q * sQ;
            Q = P * sQ + Q * sP;
            P = nP;
          }
        }
        if (k == 0 && seg == 0) {  // the initial state itself
          x[j] = y[j];
          x[n + j] = v[j];
        } else {
          md.eval(y[j], v[j], tau, P, Q, &x[j], &x[n + j]);
        }
      }
      if (k == 0) {  // the sample at t = 0 is the given initial state, discarded modes included
        for (Index j = static_cast<Index>(keep); j < n; ++j) { x[j] = x0[j]; x[n + j] = x0[n + j]; }
      } else {
        discarded(grid[k]);
      }
      store_sample(co, x, k, r, grid[k]);
    }
    if (seg < bps.size()) {  // advance the kept modes to the breakpoint
      for (Index j = 0; j < static_cast<Index>(keep); ++j) {
        double yy, vv;
        modes[static_cast<std::size_t>(j)].eval(y[j], v[j], t1 - t0, &yy, &vv);
        y[j] = yy;
        v[j] = vv;
      }
      r.stats.stop_times.push_back(t1);
      ++r.stats.restarts;
    }
  }
  r.stats.steps = static_cast<long>(grid.size());
  r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Response ModalSolver::run(const Model& m, const Coordinates& co, const SolveRequest& req) {
  return run_modal(m, co, req, tuning_);
}

Response solve_modal(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ModalOptions& opt) {
  ModalSolver s(opt);
  return s.solve(m, co, SolveRequest::make(m, co, opt, x0));
}

Response solve_modal(const Model& m, const Coordinates& co, const ModalOptions& opt) {
  ModalSolver s(opt);
  return s.solve(m, co, SolveRequest::make(m, co, opt));
}

Response solve_modal(const Model& m, const Coordinates& co) {
  return solve_modal(m, co, ModalOptions::from_settings(m.simulation));
}

}  // namespace geardyn
