#include "solvers/exact/exact_events.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unsupported/Eigen/MatrixFunctions>

#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/solver.hpp"

namespace geardyn::detail {
namespace {

// Guards of one mode within its motion over this many ulp of t count as at zero (as ModeTracker).
constexpr double kTimeUlps = 16.0;
// A chain of instant switches at one state is short (backlash 0: drive → apart → back).
constexpr int kMaxHops = 8;
// Points per sub-step at which a suspicious guard's series is evaluated before refining.
constexpr int kProbe = 8;

template <class S>
S ulp(S t) {
  using std::abs;
  using std::nextafter;
  return nextafter(abs(t), std::numeric_limits<S>::infinity()) - abs(t);
}

void add_omegas(const std::vector<ModeAffine::Harmonic>& h, std::vector<double>& out) {
  for (const ModeAffine::Harmonic& x : h)
    if (std::find(out.begin(), out.end(), x.omega) == out.end()) out.push_back(x.omega);
}

}  // namespace

// A law's first mode_count() mode numbers represent its modes (a cycle index beyond them changes
// guard constants only).
EventLayout::EventLayout(const Model& /*m*/, const Coordinates& co) {
  if (const std::string why = solver_refusal(SolverKind::Exact, co); !why.empty()) throw InputError(why);
  for (std::size_t e = 0; e < co.elems.size(); ++e) {
    const Element& el = co.elems[e];
    if (el.law->is_linear()) continue;
    for (int mode = 0; mode < el.law->mode_count(); ++mode) {
      ModeAffine a;
      el.law->mode_affine(mode, a);
      add_omegas(a.harmonics, omegas);
      for (int i = 0; i < el.law->guard_count(mode); ++i) {
        GuardAffine g;
        el.law->guard_affine(mode, i, g);
        add_omegas(g.harmonics, omegas);
      }
    }
    elems.push_back(e);
  }
}

template <class S>
LinearState<S>::LinearState(const Model& m, const Coordinates& co, const LoadSet& loads, double dt, const LawTerms& terms)
    : sys(m, co, loads, Eigen::MatrixXd(0, static_cast<Index>(2 * co.n)), dt, terms), pattern(sys.A()) {
  const Index nz = sys.nz();
  taylor.resize(kTaylor + 1);
  taylor[0] = Mat<S>::Identity(nz, nz);
  for (int k = 1; k <= kTaylor; ++k) taylor[static_cast<std::size_t>(k)] = taylor[static_cast<std::size_t>(k - 1)] * sys.A() / static_cast<S>(k);
  const Eigen::MatrixXd Ad = sys.A().template cast<double>();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(Ad, false);
  double rho = 0.0;
  for (Index i = 0; i < es.eigenvalues().size(); ++i) rho = std::max(rho, std::abs(es.eigenvalues()[i]));
  weff = std::max(rho, 1e-12) * static_cast<double>(sys.wref());
  const Index nl = sys.nl();
  load_taylor.resize((kTaylor + 1) * nl, nz);
  for (int k = 0; k <= kTaylor; ++k) load_taylor.middleRows(k * nl, nl).noalias() = sys.R() * taylor[static_cast<std::size_t>(k)];
}

template <class S>
Mat<S> LinearState<S>::expm(S h) const {
  Mat<S> E = (sys.A() * (h * sys.wref())).exp();
  pattern.apply(E);
  return E;
}

template <class S>
EventPropagator<S>::EventPropagator(const Model& m, const Coordinates& co, const ExactOptions& opt,
                                    const Eigen::VectorXd& grid, const Eigen::VectorXd& x0, Response& r)
    : m_(m), co_(co), r_(r), loads_(m), layout_(m, co), grid_(grid, opt.dt), dt_(opt.dt), x0_(x0), modes_(co.elems.size(), 0),
      peaks_(opt.locate_peaks && co.shaft_rows.size() + co.mesh_rows.size() > 0), sens_(opt.sensitivity) {}

template <class S>
typename EventPropagator<S>::PreSwitch EventPropagator<S>::pre_switch(const Guard& g) const {
  if (!sens_) return {};
  const Index nx = cur_->sys.nx();
  return {Vec<S>((cur_->sys.A() * za_).head(nx)), Vec<S>(g.c.head(nx)), g.cA.dot(za_)};
}

template <class S>
void EventPropagator<S>::saltation(const PreSwitch& p) {
  if (!sens_ || p.rate == 0) return;  // a tangential switch has no saltation matrix
  const Vec<S> df = (cur_->sys.A() * za_).head(cur_->sys.nx()) - p.f;
  phi_ += (df / p.rate) * (p.n.transpose() * phi_);
}

template <class S>
void EventPropagator<S>::carry(const Mat<S>& E) {
  if (!sens_) return;
  const Index nx = cur_->sys.nx();
  phi_ = E.topLeftCorner(nx, nx) * phi_;
}

template <class S>
SegmentLoad EventPropagator<S>::segment_load(double t0) const {
  SegmentLoad s;
  s.t0 = t0;
  s.p0.resize(static_cast<Index>(co_.n));
  s.s.resize(static_cast<Index>(co_.n));
  loads_.polynomial(t0, s.p0.data(), s.s.data());
  return s;
}

// The linear state of the current modes: each event element's mode load, built on first use.
template <class S>
LinearState<S>& EventPropagator<S>::state() {
  // The key: every event element's mode load (a switch looks its state up; a miss builds it).
  key_.clear();
  for (const std::size_t e : layout_.elems) {
    ModeAffine a;
    co_.elems[e].law->mode_affine(modes_[e], a);
    key_.insert(key_.end(), {a.stiffness, a.damping, a.constant});
    for (const ModeAffine::Harmonic& h : a.harmonics) key_.insert(key_.end(), {h.omega, h.cos, h.sin});
  }
  auto it = states_.find(key_);
  if (it != states_.end()) return *it->second;
  LawTerms terms;
  terms.elems = layout_.elems;
  terms.omegas = layout_.omegas;
  for (const std::size_t e : layout_.elems) {
    ModeAffine a;
    co_.elems[e].law->mode_affine(modes_[e], a);
    terms.affine.push_back(std::move(a));
  }
  return *states_.emplace(key_, std::make_unique<LinearState<S>>(m_, co_, loads_, dt_, terms)).first->second;
}

// The guards of the current modes as rows on z (affine guards are linear in z: the unit state
// carries their constants), with their τ-derivatives.
template <class S>
void EventPropagator<S>::build_guards() {
  guards_.clear();
  screen_ok_ = false;
  regular_since_switch_ = 0;
  const AugmentedSystem<S>& sys = cur_->sys;
  const Exosystem& w = sys.exosystem();
  const Index n = static_cast<Index>(co_.n);
  for (std::size_t k = 0; k < layout_.elems.size(); ++k) {
    const std::size_t e = layout_.elems[k];
    const Element& el = co_.elems[e];
    const int mode = modes_[e];
    for (int i = 0; i < el.law->guard_count(mode); ++i) {
      GuardAffine ga;
      el.law->guard_affine(mode, i, ga);
      Guard g;
      g.k = k;
      g.i = i;
      g.c = Vec<S>::Zero(sys.nz());
      for (Index j = 0; j < n; ++j)
        g.c[j] = static_cast<S>(ga.deflection * co_.G(static_cast<Index>(e), j)) +
                 static_cast<S>(ga.phase) * static_cast<S>(co_.Psi(static_cast<Index>(el.reference_rotor), j));
      g.c[w.u_off] = static_cast<S>(ga.constant);
      for (const ModeAffine::Harmonic& h : ga.harmonics) {
        const Index p = w.l_off + 2 * static_cast<Index>(std::find(w.law_omega.begin(), w.law_omega.end(), h.omega) -
                                                          w.law_omega.begin());
        g.c[p] += static_cast<S>(h.sin);
        g.c[p + 1] += static_cast<S>(h.cos);
      }
      g.cA = (g.c.transpose() * sys.A()).transpose();
      g.cA2 = (g.cA.transpose() * sys.A()).transpose();
      g.sigma = el.law->guard_direction(mode, i) == geardyn::Crossing::Rising ? S(1) : S(-1);
      g.tol = el.law->graze_tolerance(mode, i);
      guards_.push_back(std::move(g));
    }
  }
}

template <class S>
Eigen::VectorXd EventPropagator<S>::modal(const Vec<S>& z) const {
  return cur_->sys.modal_state(z);
}

template <class S>
void EventPropagator<S>::record(S t, std::size_t k, int from, int to, bool graze, int guard) {
  const std::size_t e = layout_.elems[k];
  const Eigen::VectorXd x = modal(za_);
  const ElementState s = element_state(co_, e, static_cast<double>(t), x.data(), to);
  ModeEvent ev{static_cast<double>(t), e, from, to, s.deflection, s.rate, graze};
  if (guard >= 0) {
    ElementState sf = s;
    sf.mode = from;
    ev.guard = co_.elems[e].law->guard(from, guard, sf);
  }
  r_.events.push_back(ev);
  if (graze) ++r_.stats.grazes;
  else ++r_.stats.events;
}

// The element loads at the anchor, in the current modes: an extra sample for the summary's peaks
// (an event is where a load jumps).
template <class S>
void EventPropagator<S>::extra() {
  const Eigen::VectorXd x = modal(za_);
  std::vector<double> loads;
  const double t = static_cast<double>(ta_);
  for (const std::size_t e : co_.shaft_rows) loads.push_back(element_load(co_, e, t, x.data(), modes_[e]));
  for (const std::size_t e : co_.mesh_rows) loads.push_back(element_load(co_, e, t, x.data(), modes_[e]));
  r_.add_extra(t, loads.data());
}

// Extrema of the element loads inside a sub-step of scaled length hh from t0 (s): where a load's
// rate changes sign between D0 (the start) and D1 (the end), its root is refined on the load's
// Taylor series about the start state z_of() (materialised only then), and all loads there are an
// extra sample.
template <class S>
template <class ZOf>
void EventPropagator<S>::peaks(const S* D0, const S* D1, ZOf&& z_of, S hh, S t0) {
  const Index nl = cur_->sys.nl();
  changed_.clear();
  for (Index l = 0; l < nl; ++l)
    if ((D0[l] < 0 && D1[l] > 0) || (D0[l] > 0 && D1[l] < 0)) changed_.push_back(l);
  if (changed_.empty()) return;
  ly_.noalias() = cur_->load_taylor * z_of();  // rows k·nl + l
  auto series = [&](Index l, S s, S* d, S* dd) {  // L_l(s), L_l'(s), L_l''(s)
    S v = 0;
    *d = 0;
    *dd = 0;
    for (int k = kTaylor; k >= 0; --k) {
      *dd = *dd * s + *d * S(2);
      *d = *d * s + v;
      v = v * s + ly_[k * nl + l];
    }
    return v;
  };
  loads_buf_.resize(static_cast<std::size_t>(nl));
  double* loads = loads_buf_.data();
  for (const Index l : changed_) {
    S lo = 0, hi = hh, s = hh * D0[l] / (D0[l] - D1[l]), d, dd;
    const bool rising = D0[l] > 0;  // the rate falls through zero (a maximum), else rises
    for (int it = 0; it < 100 && hi - lo > ulp(t0) * cur_->sys.wref(); ++it) {
      series(l, s, &d, &dd);
      if (d == 0) break;
      ((d > 0) == rising ? lo : hi) = s;
      S next = dd != 0 ? s - d / dd : (lo + hi) / 2;
      if (!(next > lo && next < hi)) next = lo + (hi - lo) / 2;
      if (next <= lo || next >= hi || next == s) break;
      s = next;
    }
    for (Index j = 0; j < nl; ++j) loads[j] = static_cast<double>(series(j, s, &d, &dd));
    r_.add_extra(static_cast<double>(t0 + s / cur_->sys.wref()), loads);
  }
}

// The same for a sub-step from z to zend (its end, or the state at an event inside it).
template <class S>
void EventPropagator<S>::peaks(const Vec<S>& z, const Vec<S>& zend, S hh, S t0) {
  if (!peaks_) return;
  d0_.noalias() = cur_->sys.Rd() * z;
  d1_.noalias() = cur_->sys.Rd() * zend;
  peaks(d0_.data(), d1_.data(), [&]() -> const Vec<S>& { return z; }, hh, t0);
}

template <class S>
void EventPropagator<S>::store(Index k) {
  const Index n = static_cast<Index>(co_.n);
  xs_.resize(2 * n);  // modal(za_), into a kept buffer: once per sample
  for (Index i = 0; i < n; ++i) {
    xs_[i] = static_cast<double>(za_[i]);
    xs_[n + i] = static_cast<double>(za_[n + i] * cur_->sys.wref());
  }
  store_sample(co_, xs_, k, r_, static_cast<double>(grid_.tnom(k)), modes_.data());
}

// Guards of the current modes past zero at the anchor fire at once, or at zero and moving past it
// (rate, else its second derivative); repeats until none fires. True if a mode switched.
template <class S>
bool EventPropagator<S>::settle(const SegmentLoad& sl, S t) {
  bool any = false;
  for (int hop = 0; hop < kMaxHops * static_cast<int>(std::max<std::size_t>(1, layout_.elems.size())); ++hop) {
    const Guard* fire = nullptr;
    for (const Guard& g : guards_) {
      using std::abs;
      const S h0 = g.sigma * g.c.dot(za_), h1 = g.sigma * g.cA.dot(za_), h2 = g.sigma * g.cA2.dot(za_);
      const S tolx = static_cast<S>(g.tol) + static_cast<S>(kTimeUlps) * ulp(t) * abs(h1) * cur_->sys.wref();
      if (h0 > tolx || (abs(h0) <= tolx && (h1 > 0 || (h1 == 0 && h2 > 0)))) {
        fire = &g;
        break;
      }
    }
    if (!fire) break;
    const std::size_t e = layout_.elems[fire->k];
    const int from = modes_[e], to = co_.elems[e].law->next_mode(from, fire->i);
    const std::size_t k = fire->k;
    const int gi = fire->i;
    const PreSwitch pre = pre_switch(*fire);
    modes_[e] = to;
    record(t, k, from, to, false, gi);
    cur_ = &state();
    build_guards();
    za_ = cur_->sys.augment(za_.head(cur_->sys.nx()), sl, t);
    saltation(pre);
    any = true;
  }
  return any;
}

// The first crossing (σ·g turning positive) or graze of guard g on the sub-step whose Taylor
// vectors are y (z(s) = Σ y_k s^k, s in scaled time, 0 ≤ s ≤ htau); t0 the sub-step's start (s).
template <class S>
typename EventPropagator<S>::Crossing EventPropagator<S>::first_crossing(const Guard& g, const std::vector<Vec<S>>& y,
                                                                         S htau, S t0) const {
  using std::abs;
  std::vector<S> a(y.size());
  for (std::size_t k = 0; k < y.size(); ++k) a[k] = g.sigma * g.c.dot(y[k]);
  auto p = [&](S s, S& d, S& dd) {
    S v = 0;
    d = 0;
    dd = 0;
    for (std::size_t k = a.size(); k-- > 0;) {
      dd = dd * s + d * S(2);
      d = d * s + v;
      v = v * s + a[k];
    }
    return v;
  };
  const S res = ulp(t0) * cur_->sys.wref();  // the time resolution, in scaled time
  // Refines a root of f (value(s)) between lo (f ≤ 0) and hi (f > 0): bisection with Newton steps.
  auto refine = [&](S lo, S hi, bool on_rate) {
    for (int it = 0; it < 200 && hi - lo > res; ++it) {
      S d, dd;
      const S v = p(hi, d, dd);
      const S f = on_rate ? -d : v, df = on_rate ? -dd : d;
      S next = df != 0 ? hi - f / df : (lo + hi) / 2;
      if (!(next > lo && next < hi)) next = lo + (hi - lo) / 2;
      if (next <= lo || next >= hi) break;  // no representable point between them
      S d2, dd2;
      const S v2 = p(next, d2, dd2);
      const S fn = on_rate ? -d2 : v2;
      (fn > 0 ? hi : lo) = next;
    }
    return hi;
  };
  S prev_s = 0, prev_d = 0, dd = 0;
  p(S(0), prev_d, dd);  // the start counts as inside (settle decided it): only its rate matters
  for (int j = 1; j <= kProbe; ++j) {
    const S s = htau * static_cast<S>(j) / static_cast<S>(kProbe);
    S d;
    const S v = p(s, d, dd);
    if (v > 0) return {1, refine(prev_s, s, false), 0, {}};
    if (prev_d > 0 && d < 0) {  // a maximum inside: where σ·g turns back
      // on_rate: the root of −σ·ġ between prev_s (−σ·ġ < 0) and s (−σ·ġ > 0).
      const S sm = refine(prev_s, s, true);
      S dm;
      const S vm = p(sm, dm, dd);
      if (vm > 0) return {1, refine(prev_s, sm, false), 0, {}};
      if (vm > -static_cast<S>(g.tol)) return {2, sm, 0, {}};
    }
    prev_s = s;
    prev_d = d;
  }
  return {};
}

// The screen of one guard on a sub-step from its value h, rate d and second derivative a (all of
// σ·g, in scaled time) at both ends: it ends past zero, or holds a maximum (the rate turns from
// rising to falling) that a quadratic bound does not keep below zero. M is twice the larger |ḧ|
// at the ends: a sub-step spans at most π/4 of the fastest oscillation.
template <class S>
bool EventPropagator<S>::suspicious(const Guard& g, const Ends& v, S htau) {
  using std::abs;
  if (v.h1 > 0) return true;
  if (!(v.d0 > 0 && v.d1 < 0)) return false;
  const S M = S(2) * std::max(abs(v.a0), abs(v.a1));
  return !(v.h0 + v.d0 * htau + M * htau * htau / S(2) < -static_cast<S>(g.tol));
}

template <class S>
typename EventPropagator<S>::Ends EventPropagator<S>::ends(const Guard& g, const Vec<S>& z, const Vec<S>& zn) {
  return {g.sigma * g.c.dot(z), g.sigma * g.cA.dot(z), g.sigma * g.cA2.dot(z),
          g.sigma * g.c.dot(zn), g.sigma * g.cA.dot(zn), g.sigma * g.cA2.dot(zn)};
}

// The earliest crossing (else graze) among the marked guards on the sub-step [t0, t0 + htau/ω_ref]
// from z, on the sub-step's Taylor series; the state there from the same series.
template <class S>
typename EventPropagator<S>::Crossing EventPropagator<S>::look(const Vec<S>& z, S htau, S t0,
                                                               const std::vector<char>& marked) const {
  Crossing best;
  std::vector<Vec<S>> y(cur_->taylor.size());
  for (std::size_t k = 0; k < y.size(); ++k) y[k].noalias() = cur_->taylor[k] * z;
  for (std::size_t gi = 0; gi < guards_.size(); ++gi) {
    if (!marked[gi]) continue;
    Crossing c = first_crossing(guards_[gi], y, htau, t0);
    c.guard = gi;
    if (c.kind == 1 && (best.kind != 1 || c.s < best.s)) best = c;
    else if (c.kind == 2 && best.kind == 0) best = c;
  }
  if (best.kind != 0) {
    best.z = Vec<S>::Zero(z.size());
    for (std::size_t k = y.size(); k-- > 0;) best.z = best.z * best.s + y[k];
  }
  return best;
}

// The sub-step from z to zn: the screen, then a look at the suspicious guards.
template <class S>
typename EventPropagator<S>::Crossing EventPropagator<S>::scan(const Vec<S>& z, const Vec<S>& zn, S htau, S t0) {
  bool any = false;
  marks_.assign(guards_.size(), 0);
  for (std::size_t gi = 0; gi < guards_.size(); ++gi)
    if (suspicious(guards_[gi], ends(guards_[gi], z, zn), htau)) marks_[gi] = any = true;
  return any ? look(z, htau, t0, marks_) : Crossing{};
}

// The regular step in one product z ↦ screen_·z, rows (scr_ offsets):
//   guards   (guard g, sub-point i = 1 … m): σ c·Esub^i, σ cA·Esub^i, σ cA²·Esub^i;
//   anchor   (guard g): σ c, σ cA, σ cA² (the same at the step's start);
//   loads    (sub-point i, load l): R_l·A·Esub^i, then anchor: R_l·A (with locate_peaks only);
//   step     E = exp(A dt): the state at the step's end.
// Built for the current guards after a switch once they have lived through one regular step (a
// switch every sample would not repay it).
template <class S>
void EventPropagator<S>::build_screen() {
  const LinearState<S>& st = *cur_;
  const Index m = st.reg_m, ng = static_cast<Index>(guards_.size()), nz = st.sys.nz();
  const Index nl = peaks_ ? st.sys.nl() : 0;
  scr_anchor_ = 3 * m * ng;
  scr_loads_ = scr_anchor_ + 3 * ng;
  scr_d0_ = scr_loads_ + m * nl;
  scr_E_ = scr_d0_ + nl;
  screen_.resize(scr_E_ + nz, nz);
  for (Index g = 0; g < ng; ++g) {
    const Guard& gd = guards_[static_cast<std::size_t>(g)];
    for (Index i = 0; i < m; ++i) {
      const Mat<S>& P = st.reg_pow[static_cast<std::size_t>(i)];
      const Index r = 3 * (g * m + i);
      screen_.row(r).noalias() = gd.sigma * gd.c.transpose() * P;
      screen_.row(r + 1).noalias() = gd.sigma * gd.cA.transpose() * P;
      screen_.row(r + 2).noalias() = gd.sigma * gd.cA2.transpose() * P;
    }
    screen_.row(scr_anchor_ + 3 * g) = gd.sigma * gd.c.transpose();
    screen_.row(scr_anchor_ + 3 * g + 1) = gd.sigma * gd.cA.transpose();
    screen_.row(scr_anchor_ + 3 * g + 2) = gd.sigma * gd.cA2.transpose();
  }
  if (nl > 0) {
    for (Index i = 0; i < m; ++i)
      screen_.middleRows(scr_loads_ + i * nl, nl).noalias() = st.sys.Rd() * st.reg_pow[static_cast<std::size_t>(i)];
    screen_.middleRows(scr_d0_, nl) = st.sys.Rd();
  }
  screen_.middleRows(scr_E_, nz) = st.reg_E;
  screen_ok_ = true;
}

// A regular step (length dt from a sample) through the stacked screen; true if an event stopped it.
template <class S>
bool EventPropagator<S>::regular_screened(const SegmentLoad& sl, S tb) {
  const LinearState<S>& st = *cur_;
  const int mm = st.reg_m;
  const Index ng = static_cast<Index>(guards_.size()), nl = peaks_ ? st.sys.nl() : 0;
  const S H = tb - ta_, hs = H / static_cast<S>(mm), htau = hs * st.sys.wref();
  sv_.noalias() = screen_ * za_;
  prev_.resize(guards_.size());
  for (Index g = 0; g < ng; ++g) {
    const S* a = sv_.data() + scr_anchor_ + 3 * g;
    prev_[static_cast<std::size_t>(g)] = {a[0], a[1], a[2], 0, 0, 0};
  }
  auto sub_state = [&](int i) { return i == 0 ? za_ : Vec<S>(st.reg_pow[static_cast<std::size_t>(i - 1)] * za_); };
  for (int i = 0; i < mm; ++i) {
    bool any = false;
    const S* D0 = sv_.data() + (i == 0 ? scr_d0_ : scr_loads_ + (i - 1) * nl);
    const S* D1 = sv_.data() + scr_loads_ + i * nl;
    marks_.assign(guards_.size(), 0);
    for (Index g = 0; g < ng; ++g) {
      Ends& v = prev_[static_cast<std::size_t>(g)];
      const Index r = 3 * (g * mm + i);
      v.h1 = sv_[r];
      v.d1 = sv_[r + 1];
      v.a1 = sv_[r + 2];
      if (suspicious(guards_[static_cast<std::size_t>(g)], v, htau)) marks_[static_cast<std::size_t>(g)] = any = true;
    }
    const S t0 = ta_ + hs * static_cast<S>(i);
    if (any) {
      const Vec<S> z = sub_state(i);
      const Crossing c = look(z, htau, t0, marks_);
      if (c.kind == 1) peaks(z, c.z, c.s, t0);
      else if (peaks_) peaks(D0, D1, [&]() -> const Vec<S>& { return z; }, htau, t0);
      if (step_outcome(sl, c, t0)) return true;
    } else if (peaks_) {
      peaks(D0, D1, [&]() -> const Vec<S>& { return zsub_ = sub_state(i); }, htau, t0);
    }
    for (Ends& v : prev_) v = {v.h1, v.d1, v.a1, 0, 0, 0};
  }
  ++steps_;
  carry(st.reg_E);
  za_ = sv_.segment(scr_E_, st.sys.nz());  // the step's end; its exosystem part anew for tb
  st.sys.exo(sl, tb, za_.data());
  ta_ = tb;
  return false;
}

// A crossing switches there (true: the run goes on from the event); a graze is recorded.
template <class S>
bool EventPropagator<S>::step_outcome(const SegmentLoad& sl, const Crossing& c, S t0) {
  if (c.kind == 0) return false;
  const S tc = t0 + c.s / cur_->sys.wref();
  if (c.kind == 1) {
    switch_at(sl, tc, c);
    return true;
  }
  const Guard& g = guards_[c.guard];
  const std::size_t e = layout_.elems[g.k];
  const Vec<S> keep = za_;
  const S tkeep = ta_;
  za_ = cur_->sys.augment(c.z.head(cur_->sys.nx()), sl, tc);
  ta_ = tc;
  record(tc, g.k, modes_[e], modes_[e], true, -1);
  za_ = keep;
  ta_ = tkeep;
  return false;
}

// From the anchor to tb (s): true if an event stopped it there (the anchor is then the event).
template <class S>
bool EventPropagator<S>::advance(const SegmentLoad& sl, S tb, bool regular) {
  LinearState<S>& st = *cur_;
  const S H = tb - ta_;
  if (!(H > 0)) return false;
  if (regular && !st.has_regular) {
    st.reg_m = std::max(1, static_cast<int>(std::ceil(st.weff * static_cast<double>(H) / kScanPhase)));
    st.reg_E = st.expm(H);
    st.reg_sub = st.reg_m == 1 ? st.reg_E : st.expm(H / static_cast<S>(st.reg_m));
    st.reg_pow.assign(1, st.reg_sub);
    for (int i = 1; i < st.reg_m; ++i) st.reg_pow.push_back(st.reg_pow.back() * st.reg_sub);
    st.has_regular = true;
    exponentials_ += st.reg_m == 1 ? 1 : 2;
  }
  if (regular) {
    if (!screen_ok_ && ++regular_since_switch_ >= 2) build_screen();
    if (screen_ok_) return regular_screened(sl, tb);
  }
  int mm = 1;
  const Mat<S>* Esub = nullptr;
  const Mat<S>* E = nullptr;
  Mat<S> Es_own, E_own;
  if (regular) {
    mm = st.reg_m;
    Esub = &st.reg_sub;
    E = &st.reg_E;
  } else {
    mm = std::max(1, static_cast<int>(std::ceil(st.weff * static_cast<double>(H) / kScanPhase)));
    E_own = st.expm(H);
    Es_own = mm == 1 ? E_own : st.expm(H / static_cast<S>(mm));
    exponentials_ += mm == 1 ? 1 : 2;
    Esub = &Es_own;
    E = &E_own;
  }
  ++steps_;
  const S hs = H / static_cast<S>(mm), htau = hs * st.sys.wref();
  Vec<S> z = za_, zn;
  for (int i = 0; i < mm; ++i) {
    zn.noalias() = (i + 1 == mm ? *E : *Esub) * (i + 1 == mm ? za_ : z);  // the last from the anchor
    const S t0 = ta_ + hs * static_cast<S>(i);
    const Crossing c = scan(z, zn, htau, t0);
    if (c.kind == 1) peaks(z, c.z, c.s, t0);
    else peaks(z, zn, htau, t0);
    if (step_outcome(sl, c, t0)) return true;
    z = zn;
  }
  carry(*E);
  za_ = st.sys.augment(zn.head(st.sys.nx()), sl, tb);
  ta_ = tb;
  return false;
}

// A guard crossed at t (state c.z): the law switches, the new mode settles, the run goes on from there.
template <class S>
void EventPropagator<S>::switch_at(const SegmentLoad& sl, S t, const Crossing& c) {
  const Guard& g = guards_[c.guard];
  const std::size_t k = g.k, e = layout_.elems[k];
  const int gi = g.i, from = modes_[e], to = co_.elems[e].law->next_mode(from, gi);
  if (sens_) carry(cur_->expm(t - ta_));
  za_ = cur_->sys.augment(c.z.head(cur_->sys.nx()), sl, t);
  ta_ = t;
  extra();  // the loads just before the switch
  const PreSwitch pre = pre_switch(g);
  modes_[e] = to;
  record(t, k, from, to, false, gi);
  cur_ = &state();
  build_guards();
  saltation(pre);
  settle(sl, t);
  extra();  // and just after
}

// A known switch time (frequency-phase stiffness): each law's mode from t on.
template <class S>
void EventPropagator<S>::at_switch_time(const SegmentLoad& sl, S t) {
  bool any = false;
  for (std::size_t k = 0; k < layout_.elems.size(); ++k) {
    const std::size_t e = layout_.elems[k];
    const int from = modes_[e], to = co_.elems[e].law->mode_at_time(from, static_cast<double>(t));
    if (to == from) continue;
    if (!any) extra();
    modes_[e] = to;
    record(t, k, from, to, false, -1);
    any = true;
  }
  if (!any) return;
  ++r_.stats.switch_stops;
  cur_ = &state();
  build_guards();
  settle(sl, t);
  extra();
}

// Every stop of one load segment ending at t1 (s): samples, known switch times and events.
template <class S>
void EventPropagator<S>::segment(const SegmentLoad& sl, S t1, bool last, Index& k, std::size_t& sw, bool& at_sample) {
  const Index K = grid_.size();
  const S inf = std::numeric_limits<S>::infinity();
  for (;;) {
    const S tk = k + 1 < K ? grid_.tnom(k + 1) : inf;
    const S ts = sw < switch_times_.size() ? static_cast<S>(switch_times_[sw]) : inf;
    if (tk == inf && (last || ta_ >= t1)) return;  // every sample written
    S target = std::min({tk, ts, t1});
    const bool to_sample = tk <= target + grid_.tol(tk);
    if (to_sample) target = tk;
    const bool regular = to_sample && at_sample && grid_.lattice(k) && grid_.lattice(k + 1) && ts > tk + grid_.tol(tk);
    if (advance(sl, target, regular)) {
      at_sample = false;
      continue;
    }
    ta_ = target;
    at_sample = false;
    if (to_sample) {
      ++k;
      store(k);
      at_sample = true;
    }
    while (sw < switch_times_.size() && static_cast<S>(switch_times_[sw]) <= ta_ + grid_.tol(ta_)) {
      at_switch_time(sl, ta_);
      ++sw;
      at_sample = false;
    }
    if (last ? k + 1 >= K : ta_ >= t1 - grid_.tol(t1)) return;
  }
}

template <class S>
void EventPropagator<S>::run() {
  const double t_end = grid_.back();
  const std::vector<double> bps = loads_.breakpoints(t_end);
  for (const std::size_t e : layout_.elems) co_.elems[e].law->switch_times(0.0, t_end, switch_times_);
  std::sort(switch_times_.begin(), switch_times_.end());
  // Initial modes from the state, then settled.
  const Eigen::VectorXd& x0 = x0_;
  for (const std::size_t e : layout_.elems) modes_[e] = co_.elems[e].law->initial_mode(element_state(co_, e, 0.0, x0.data(), 0));
  r_.initial_modes = modes_;
  cur_ = &state();
  build_guards();
  SegmentLoad sl = segment_load(0.0);
  za_ = cur_->sys.augment(cur_->sys.scaled_state(x0), sl, S(0));
  ta_ = 0;
  if (sens_) phi_ = Mat<S>::Identity(cur_->sys.nx(), cur_->sys.nx());
  settle(sl, S(0));
  store(0);
  Index k = 0;
  std::size_t sw = 0;
  bool at_sample = true;
  for (std::size_t seg = 0; seg <= bps.size(); ++seg) {
    const bool last = seg == bps.size();
    // The last segment runs to the last sample (its nominal time, which may round above t_end).
    const S t1 = last ? std::numeric_limits<S>::infinity() : static_cast<S>(bps[seg]);
    if (seg > 0) {
      sl = segment_load(bps[seg - 1]);
      za_ = cur_->sys.augment(za_.head(cur_->sys.nx()), sl, ta_);  // the new segment's loads
      r_.stats.stop_times.push_back(bps[seg - 1]);
      ++r_.stats.restarts;
      if (peaks_) extra();  // a load step is a peak candidate
      settle(sl, ta_);
    }
    segment(sl, t1, last, k, sw, at_sample);
  }
  r_.stats.steps = steps_;
  r_.stats.matrix_exponentials = exponentials_;
  if (sens_) r_.final_sensitivity = cur_->sys.modal_sensitivity(phi_);
}

template struct LinearState<double>;
template struct LinearState<long double>;
template class EventPropagator<double>;
template class EventPropagator<long double>;

}  // namespace geardyn::detail
