#include "solvers/sundials/modal_ivp.hpp"

#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace geardyn::detail {

void DenseHandles::create(SUNContext ctx, sunindextype size) {
  LS.reset();
  A.reset();
  y.reset(N_VNew_Serial(size, ctx));
  tmp.reset(N_VNew_Serial(size, ctx));
  abstol.reset(N_VNew_Serial(size, ctx));
  if (!y || !tmp || !abstol) throw SolverError("N_VNew_Serial failed: out of memory");
  // The integrators clone their work vectors from y, operations table included.
  if (N_VEnableFusedOps_Serial(y.get(), SUNTRUE) != 0) throw SolverError("N_VEnableFusedOps_Serial failed");
  A.reset(SUNDenseMatrix(size, size, ctx));
  if (!A) throw SolverError("SUNDenseMatrix failed: out of memory");
  LS.reset(SUNLinSol_Dense(y.get(), A.get(), ctx));
  if (!LS) throw SolverError("SUNLinSol_Dense failed");
  n = size;
}

ModalOde::ModalOde(const Coordinates& co, const LoadSet& loads) : n(static_cast<int>(co.n)), coords(&co), laws(co) {
  const auto nn = static_cast<std::size_t>(n);
  omega2.resize(nn);
  chat.resize(nn * nn);
  for (std::size_t i = 0; i < nn; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    omega2[i] = co.rigid[i] ? 0.0 : co.omega2[ii];
    for (std::size_t j = 0; j < nn; ++j) chat[i * nn + j] = co.Chat(ii, static_cast<Eigen::Index>(j));
  }
  f0.assign(nn, 0.0);
  f1.assign(nn, 0.0);
  for (const Harmonic& h : loads.harmonics()) {
    h_omega.push_back(h.omega);
    h_phase.push_back(h.phase);
    for (std::size_t i = 0; i < nn; ++i)
      h_coef.push_back(co.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(h.rotor)) * h.amplitude);
  }
  u0_.assign(nn, 0.0);
  s0_.assign(nn, 0.0);
  modes.assign(co.elems.size(), 0);
  for (std::size_t e = 0; e < co.elems.size(); ++e) {
    const ElementLaw& law = *co.elems[e].law;
    if (!law.has_events()) continue;
    const int width = law.max_guards();
    ev_elems.push_back(e);
    ev_width.push_back(width);
    ev_base.push_back(root_count);
    root_count += 2 * width;
  }
}

bool ModalOde::linear_within_modes() const {
  for (const Element& el : coords->elems)
    if (!el.law->linear_in_mode()) return false;
  return true;
}

void ModalOde::roots(double t, const double* x, double* g) const {
  for (std::size_t k = 0; k < ev_elems.size(); ++k) {
    const std::size_t e = ev_elems[k];
    const ElementLaw& law = *coords->elems[e].law;
    const ElementState s = element_state(*coords, e, t, x, modes[e]);
    const int w = ev_width[k], active = law.guard_count(modes[e]);
    double* gk = g + ev_base[k];
    for (int i = 0; i < w; ++i) {
      gk[i] = i < active ? law.guard(modes[e], i, s) : 1.0;
      gk[w + i] = i < active ? law.guard_rate(modes[e], i, s) : 1.0;
    }
  }
}

bool ModalOde::is_guard_slot(int slot) const {
  for (std::size_t k = 0; k < ev_elems.size(); ++k) {
    const int i = slot - ev_base[k];
    if (i < 0 || i >= 2 * ev_width[k]) continue;
    return i < coords->elems[ev_elems[k]].law->guard_count(modes[ev_elems[k]]);
  }
  return false;
}

void ModalOde::slot_guard(int slot, double t, const double* x, double& g, double& rate) const {
  for (std::size_t k = 0; k < ev_elems.size(); ++k) {
    const int i = slot - ev_base[k];
    if (i < 0 || i >= ev_width[k]) continue;
    const std::size_t e = ev_elems[k];
    const ElementLaw& law = *coords->elems[e].law;
    const ElementState s = element_state(*coords, e, t, x, modes[e]);
    g = law.guard(modes[e], i, s);
    rate = law.guard_rate(modes[e], i, s);
    return;
  }
  g = rate = 0.0;
}

void ModalOde::root_directions(int* dir) const {
  for (std::size_t k = 0; k < ev_elems.size(); ++k) {
    const std::size_t e = ev_elems[k];
    const ElementLaw& law = *coords->elems[e].law;
    const int w = ev_width[k], active = law.guard_count(modes[e]);
    int* dk = dir + ev_base[k];
    for (int i = 0; i < w; ++i) {
      const int d = i < active ? static_cast<int>(law.guard_direction(modes[e], i)) : 0;
      dk[i] = d;
      dk[w + i] = -d;  // falling guard: its minimum (rate rising); rising guard: its maximum
    }
  }
}

// u(t) = p + s·(t − t0) + harmonics on the segment that starts at t0.
void ModalOde::set_segment(const Coordinates& co, const LoadSet& loads, double t_start) {
  loads.polynomial(t_start, u0_.data(), s0_.data());
  t0 = t_start;
  for (int i = 0; i < n; ++i) {
    double a = 0.0, b = 0.0;
    for (int j = 0; j < n; ++j) {
      a += co.B(i, j) * u0_[static_cast<std::size_t>(j)];
      b += co.B(i, j) * s0_[static_cast<std::size_t>(j)];
    }
    f0[static_cast<std::size_t>(i)] = a;
    f1[static_cast<std::size_t>(i)] = b;
  }
}

void ModalOde::rhs(double t, const double* x, double* f) const {
  const double* q = x;
  const double* v = x + n;
  const double s = t - t0;
  for (int i = 0; i < n; ++i) f[i] = v[i];
  for (int i = 0; i < n; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    double a = f0[iu] + f1[iu] * s - omega2[iu] * q[i];
    const double* ci = chat.data() + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j < n; ++j) a -= ci[j] * v[j];
    f[n + i] = a;
  }
  for (std::size_t h = 0; h < h_omega.size(); ++h) {
    const double sn = std::sin(h_omega[h] * t + h_phase[h]);
    const double* b = h_coef.data() + h * static_cast<std::size_t>(n);
    for (int i = 0; i < n; ++i) f[n + i] += b[i] * sn;
  }
  if (!laws.empty()) laws.add(*coords, t, x, f + n, modes.data());
}

void ModalOde::jacobian(double t, const double* x, double* J) const {
  const auto nn = static_cast<std::size_t>(n), N = 2 * nn;
  std::fill(J, J + N * N, 0.0);
  for (std::size_t i = 0; i < nn; ++i) {
    J[(nn + i) * N + i] = 1.0;          // ∂q̇_i/∂v_i: column n+i, row i
    J[i * N + nn + i] = -omega2[i];     // column i, row n+i
    for (std::size_t j = 0; j < nn; ++j) J[(nn + j) * N + nn + i] = -chat[i * nn + j];
  }
  if (!laws.empty()) laws.add_jacobian(*coords, t, x, J, modes.data());
}

void ModalOde::sensitivity_rhs(double t, const double* x, int ns, const double* const* S, double* const* Sdot) const {
  const auto N = static_cast<Eigen::Index>(2 * n);
  jac_.resize(static_cast<std::size_t>(N * N));
  jacobian(t, x, jac_.data());
  const Eigen::Map<const Eigen::MatrixXd> J(jac_.data(), N, N);
  for (int j = 0; j < ns; ++j)
    Eigen::Map<Eigen::VectorXd>(Sdot[j], N).noalias() = J * Eigen::Map<const Eigen::VectorXd>(S[j], N);
}

void apply_saltation(ModalOde& ode, double t, const double* x, const std::vector<int>& before,
                     const std::vector<ModeTracker::Hop>& hops, Eigen::MatrixXd& S) {
  if (hops.empty()) return;
  const Coordinates& co = *ode.coords;
  const auto n = static_cast<Eigen::Index>(ode.n);
  const std::vector<int> after = ode.modes;
  ode.modes = before;
  Eigen::VectorXd fm(2 * n), fp(2 * n), g(2 * n);
  for (const ModeTracker::Hop& h : hops) {
    if (h.guard >= 0) {
      const ElementLaw& law = *co.elems[h.element].law;
      const ElementState s = element_state(co, h.element, t, x, h.from);
      const double rate = law.guard_rate(h.from, h.guard, s);
      const GuardGradient d = law.guard_gradient(h.from, h.guard, s);
      const auto e = static_cast<Eigen::Index>(h.element), ref = static_cast<Eigen::Index>(co.elems[h.element].reference_rotor);
      g.head(n) = d.deflection * co.G.row(e).transpose() + d.phase * co.Psi.row(ref).transpose();
      g.tail(n) = d.rate * co.G.row(e).transpose();
      ode.rhs(t, x, fm.data());
      ode.modes[h.element] = h.to;
      ode.rhs(t, x, fp.data());
      if (rate != 0.0) S += ((fp - fm) / rate) * (g.transpose() * S);
    }
    ode.modes[h.element] = h.to;
  }
  ode.modes = after;
}

ModeTracker::ModeTracker(ModalOde& ode) : ode_(ode), f_(static_cast<std::size_t>(2 * ode.n), 0.0) {
  found.assign(static_cast<std::size_t>(ode.root_count), 0);
  directions.assign(static_cast<std::size_t>(ode.root_count), 0);
}

void ModeTracker::record(double t, const double* x, std::size_t e, int from, int to, bool graze, Response& r, int guard) {
  if (track_hops && !graze) hops.push_back({e, from, to, guard});
  const ElementLaw& law = *ode_.coords->elems[e].law;
  const ElementState s = element_state(*ode_.coords, e, t, x, to);
  ModeEvent ev{t, e, from, to, s.deflection, s.rate, graze};
  if (guard >= 0) {
    ElementState sf = s;
    sf.mode = from;
    ev.guard = law.guard(from, guard, sf);
  }
  r.events.push_back(ev);
  if (graze) ++r.stats.grazes;
  else ++r.stats.events;
}

void ModeTracker::start(double t, const double* x, Response& r) {
  const Coordinates& co = *ode_.coords;
  for (std::size_t e = 0; e < co.elems.size(); ++e)
    ode_.modes[e] = co.elems[e].law->initial_mode(element_state(co, e, t, x, 0));
  r.initial_modes = ode_.modes;
  settle(t, x, r);
  ode_.root_directions(directions.data());
}

// A chain of instant switches at one state is short (backlash 0: drive → apart → back); more hops
// than this would be a law whose guards contradict each other.
constexpr int kMaxHops = 8;
// How many ulp of t an event time may be off (settle(): a guard within its motion over that is at zero).
constexpr double kTimeUlps = 16.0;

bool ModeTracker::settle(double t, const double* x, Response& r) {
  const Coordinates& co = *ode_.coords;
  bool any = false;
  for (const std::size_t e : ode_.ev_elems) {
    const ElementLaw& law = *co.elems[e].law;
    for (int hop = 0; hop < kMaxHops; ++hop) {
      const int m = ode_.modes[e];
      const ElementState s = element_state(co, e, t, x, m);
      int fire = -1;
      for (int i = 0; i < law.guard_count(m) && fire < 0; ++i) {
        const Crossing dir = law.guard_direction(m, i);
        if (dir == Crossing::Either) continue;
        const double sign = dir == Crossing::Rising ? 1.0 : -1.0;
        // Within the graze tolerance the guard counts as zero (a state on a contact surface holds
        // it only to rounding): then where it is heading decides. So it does within what the guard
        // moves in kTimeUlps ulp of t: an event time is located only to that (root polishing on
        // the dense output), and a fast guard (a mesh phase at 1e5 rad/s, late in a run) moves
        // more than its graze tolerance in one ulp of t.
        double g = law.guard(m, i, s);
        const double rate = law.guard_rate(m, i, s);
        const double ulp_t = std::nextafter(std::abs(t), HUGE_VAL) - std::abs(t);
        if (std::abs(g) <= law.graze_tolerance(m, i) + kTimeUlps * ulp_t * std::abs(rate)) g = rate;
        if (g == 0.0) {
          // Touching zero at rest: the guard's acceleration decides (guards affine in the
          // deflection: guard_rate of a state whose rate is the deflection's acceleration).
          ode_.rhs(t, x, f_.data());
          ElementState a = s;
          a.rate = co.G.row(static_cast<Eigen::Index>(e)).dot(
              Eigen::Map<const Eigen::VectorXd>(f_.data() + ode_.n, ode_.n));
          g = law.guard_rate(m, i, a);
        }
        if (sign * g > 0.0) fire = i;
      }
      if (fire < 0) break;
      const int to = law.next_mode(m, fire);
      ode_.modes[e] = to;
      record(t, x, e, m, to, false, r, fire);
      any = true;
    }
  }
  if (any) ode_.root_directions(directions.data());
  return any;
}

bool ModeTracker::on_root(double t, const double* x, const int* root_info, Response& r) {
  const Coordinates& co = *ode_.coords;
  ++r.stats.root_returns;
  bool any = false;
  for (std::size_t k = 0; k < ode_.ev_elems.size(); ++k) {
    const std::size_t e = ode_.ev_elems[k];
    const ElementLaw& law = *co.elems[e].law;
    const int m = ode_.modes[e], w = ode_.ev_width[k], active = law.guard_count(m);
    const int* fk = root_info + ode_.ev_base[k];
    int fire = -1;
    for (int i = 0; i < active && fire < 0; ++i)
      if (fk[i] != 0) fire = i;
    if (fire >= 0) {
      // A crossing located while the guard moves against its direction is rounding noise of a
      // state that sits on the surface (x = b to the last bit at the rest state): no switch.
      const ElementState s = element_state(co, e, t, x, m);
      const double rate = law.guard_rate(m, fire, s);
      const Crossing d = law.guard_direction(m, fire);
      if ((d == Crossing::Falling && rate > 0.0) || (d == Crossing::Rising && rate < 0.0)) {
        fire = -1;
        any = true;  // restart all the same: CVODE refuses a root function that stays at zero
      }
    }
    if (fire >= 0) {
      const int to = law.next_mode(m, fire);
      ode_.modes[e] = to;
      record(t, x, e, m, to, false, r, fire);
      any = true;
      continue;
    }
    // An extremum of a guard: a graze if it only touches zero (a crossing is caught by settle()).
    const ElementState s = element_state(co, e, t, x, m);
    for (int i = 0; i < active; ++i) {
      if (fk[w + i] == 0) continue;
      const double g = law.guard(m, i, s);
      const Crossing d = law.guard_direction(m, i);
      const bool past = (d == Crossing::Rising && g > 0.0) || (d == Crossing::Falling && g < 0.0);
      if (!past && std::abs(g) <= law.graze_tolerance(m, i)) {
        record(t, x, e, m, m, true, r);
        break;
      }
    }
  }
  if (settle(t, x, r)) any = true;
  if (any) ode_.root_directions(directions.data());
  return any;
}

void ModeTracker::switch_times(double t0, double t1, std::vector<double>& out) const {
  for (const std::size_t e : ode_.ev_elems) ode_.coords->elems[e].law->switch_times(t0, t1, out);
}

bool ModeTracker::at_time(double t, const double* x, Response& r) {
  const Coordinates& co = *ode_.coords;
  bool any = false;
  for (const std::size_t e : ode_.ev_elems) {
    const int from = ode_.modes[e], to = co.elems[e].law->mode_at_time(from, t);
    if (to == from) continue;
    ode_.modes[e] = to;
    record(t, x, e, from, to, false, r);
    any = true;
  }
  if (any) ode_.root_directions(directions.data());
  return any;
}

void throw_solver_error(const char* function, const std::string& flag_name, double t, const ModalOde& d,
                        const char* hint) {
  std::ostringstream os;
  os.precision(17);
  os << function << " failed with " << flag_name << " at t = " << t << " s";
  if (!d.message.empty()) os << ": " << d.message;
  if (!d.rhs_error.empty()) os << " (right-hand side: " << d.rhs_error << ")";
  os << "; hint: " << hint;
  throw SolverError(os.str());
}

LoadMap::LoadMap(const Coordinates& co) {
  const int n = static_cast<int>(co.n);
  elems = co.shaft_rows;
  elems.insert(elems.end(), co.mesh_rows.begin(), co.mesh_rows.end());
  rows = static_cast<int>(elems.size());
  cols = 2 * n;
  linear = first_nonlinear_element(co) == nullptr;
  if (!linear) return;
  a.assign(static_cast<std::size_t>(rows * cols), 0.0);
  for (int r = 0; r < rows; ++r) linear_load_row(co, elems[static_cast<std::size_t>(r)], a.data() + r * cols);
}

}  // namespace geardyn::detail

using geardyn::detail::ModalOde;

namespace {

// The CVRhsFn / ARKLsJacFn contract: no exception crosses into C; what was thrown is kept for the
// solver's message and the callback returns -1.
template <class F>
int guarded(void* user_data, F&& f) noexcept {
  try {
    f(*static_cast<ModalOde*>(user_data));
    return 0;
  } catch (const std::exception& e) {
    try {
      static_cast<ModalOde*>(user_data)->rhs_error = e.what();
    } catch (...) {
    }
    return -1;
  } catch (...) {
    return -1;
  }
}

}  // namespace

extern "C" int geardyn_modal_ode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  return guarded(user_data, [&](const ModalOde& d) { d.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)); });
}

extern "C" int geardyn_modal_ode_roots(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
  return guarded(user_data, [&](const ModalOde& d) { d.roots(t, N_VGetArrayPointer(y), g); });
}

extern "C" int geardyn_modal_ode_sens(int ns, sunrealtype t, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot,
                                      void* user_data, N_Vector, N_Vector) {
  return guarded(user_data, [&](const ModalOde& d) {
    constexpr int kMax = 64;
    const double* S[kMax];
    double* Sd[kMax];
    for (int j0 = 0; j0 < ns; j0 += kMax) {
      const int m = std::min(kMax, ns - j0);
      for (int j = 0; j < m; ++j) {
        S[j] = N_VGetArrayPointer(yS[j0 + j]);
        Sd[j] = N_VGetArrayPointer(ySdot[j0 + j]);
      }
      d.sensitivity_rhs(t, N_VGetArrayPointer(y), m, S, Sd);
    }
  });
}

extern "C" int geardyn_modal_ode_jac(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* user_data, N_Vector,
                                     N_Vector, N_Vector) {
  // Dense, column-major.
  return guarded(user_data, [&](const ModalOde& d) { d.jacobian(t, N_VGetArrayPointer(y), SM_DATA_D(J)); });
}

#if SUNDIALS_VERSION_MAJOR < 7
extern "C" void geardyn_modal_ode_err_handler(int, const char*, const char*, char* msg, void* user_data) {
  try {
    static_cast<ModalOde*>(user_data)->message = msg ? msg : "";
  } catch (...) {
  }
}
#endif
