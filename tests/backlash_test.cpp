// Backlash (mesh_law.hpp) through CVODE and ARKODE against independent oracles: the closed-form
// piecewise solution of an undamped gear pair, the linear exact solver (backlash 0; a preload that
// never separates), the energy balance with either damping rule, an integration written here
// (Boost.Odeint runge_kutta_fehlberg78 on the one relative coordinate, with its own event
// location), grazing and two crossings inside one step, and CVODE against ARKODE on the paper
// model before its first separation. The oracles use the model's parameters as written below,
// never geardyn's coordinates.
#include <gtest/gtest.h>

#include "test_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

// Odeint's rkf78 copies uninitialised scratch arrays in its constructors (a false positive of GCC's
// flow analysis inside Boost, not of this file).
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/numeric/odeint.hpp>

#include "geardyn/contact_state.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// The gear pair: pinion J_p (base radius rb_p) and wheel J_w (rb_w), one mesh k, c, clearance 2b.
// The relative displacement x = rb_p θ_p − rb_w θ_w obeys m_e ẍ + F_mesh(x, ẋ) = m_e a_ext(t),
//   1/m_e = rb_p²/J_p + rb_w²/J_w,   a_ext = rb_p T_p/J_p − rb_w T_w/J_w.
struct Pair {
  double jp = 1e-3, jw = 4e-3, rbp = 0.03, rbw = 0.06, k = 1e8, c = 0.0, backlash = 100e-6;
  bool damp_apart = false;
  bool with_backlash = true;
  double tp = 0.0, tp_amp = 0.0, tp_hz = 0.0, tw = 0.0;  // pinion torque T_m + T_a sin(2π f t), wheel torque
  double t_end = 2e-3, dt = 1e-6, rtol = 1e-12, atol = 1e-16;
  std::string initial = "rest";
  double x0 = 0.0, v0 = 0.0;  // initial_state = "deflections"
  std::string solver = "cvode";

  double b() const { return 0.5 * backlash; }
  /// Tooth penetration x ∓ b on the flank in contact (contact +1, −1), 0 apart: the spring's stretch.
  double penetration(double x, double contact) const { return contact > 0 ? x - b() : contact < 0 ? x + b() : 0.0; }
  double me() const { return 1.0 / (rbp * rbp / jp + rbw * rbw / jw); }
  double wn() const { return std::sqrt(k / me()); }
  double a_ext(double t) const {
    const double Tp = tp + tp_amp * std::sin(2.0 * kPi * tp_hz * t);
    return rbp * Tp / jp - rbw * tw / jw;
  }

  std::string toml() const {
    std::ostringstream s;
    s.precision(17);
    s << "[[rotor]]\nname = \"pinion\"\ninertia = " << jp << "\n[[rotor]]\nname = \"wheel\"\ninertia = " << jw << "\n";
    s << "[[mesh]]\nname = \"main\"\npinion = \"pinion\"\nwheel = \"wheel\"\nbase_radius_pinion = " << rbp
      << "\nbase_radius_wheel = " << rbw << "\nstiffness = " << k << "\ndamping = " << c << "\n";
    if (with_backlash) s << "backlash = " << backlash << "\ndamping_in_clearance = " << (damp_apart ? "true" : "false") << "\n";
    if (tp != 0.0 || tp_amp != 0.0) {
      s << "[[torque]]\nrotor = \"pinion\"\nvalue = " << tp << "\n";
      if (tp_amp != 0.0) s << "amplitude = " << tp_amp << "\nfrequency = " << tp_hz << "\n";
    }
    if (tw != 0.0) s << "[[torque]]\nrotor = \"wheel\"\nvalue = " << tw << "\n";
    s << "[simulation]\nt_end = " << t_end << "\ndt = " << dt << "\nrtol = " << rtol << "\natol = " << atol
      << "\nsolver = \"" << solver << "\"\ninitial_state = \"" << initial << "\"\n";
    if (initial == "deflections")
      s << "initial_deflection.mesh.main = " << x0 << "\ninitial_deflection_rate.mesh.main = " << v0 << "\n";
    return s.str();
  }
  Model model() const { return load_model_string(toml(), "pair.toml"); }
};

// The Kahraman–Singh setting of data/gear_pair_backlash.toml: ζ = 0.05, mean mesh force
// T_m/rb_p = 500 N balanced by the wheel's load torque, harmonic pinion torque of amplitude `amp`
// (N·m; 60 gives F_a = 1000 N) at `ratio`·ω_n.
Pair forced_pair(double amp = 60.0, double ratio = 0.9) {
  Pair p;
  p.c = 2.0 * 0.05 * std::sqrt(p.k * p.me());
  p.tp = 15.0;
  p.tw = -30.0;
  p.tp_amp = amp;
  p.tp_hz = ratio * p.wn() / (2.0 * kPi);
  return p;
}

struct PairRun {
  Model m;
  Coordinates co;
  Response r;
};

PairRun solve_pair(const Pair& p, const Eigen::VectorXd* grid = nullptr) {
  PairRun run{p.model(), {}, {}};
  run.co = Coordinates::from_model(run.m);
  SolveRequest req = SolveRequest::make(run.m, run.co, run.m.simulation);
  if (grid) req.grid = *grid;
  run.r = make_solver(run.m.simulation.solver)->solve(run.m, run.co, req);
  return run;
}

std::vector<ModeEvent> switches(const Response& r) {
  std::vector<ModeEvent> out;
  for (const ModeEvent& e : r.events)
    if (!e.graze) out.push_back(e);
  return out;
}

double max_abs(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }

// A measured figure for the test's XML/JSON report (--gtest_output).
using test::sci;

// ---------------------------------------------------------------------------------------------
TEST(GearMeshLaw, LoadsGuardsAndJumpsOfEachContactState) {
  const GearMeshLaw on(1e8, 500.0, 100e-6, false), always(1e8, 500.0, 100e-6, true);
  ElementState s;
  s.deflection = 70e-6;
  s.rate = 0.2;
  s.mode = GearMeshLaw::kDrive;
  EXPECT_DOUBLE_EQ(on.load(s), 1e8 * 20e-6 + 500.0 * 0.2);
  s.mode = GearMeshLaw::kBack;
  EXPECT_DOUBLE_EQ(on.load(s), 1e8 * 120e-6 + 500.0 * 0.2);
  s.mode = GearMeshLaw::kApart;
  EXPECT_EQ(on.load(s), 0.0);
  EXPECT_DOUBLE_EQ(always.load(s), 100.0);
  EXPECT_EQ(on.tangent(s).d_deflection, 0.0);
  EXPECT_EQ(on.tangent(s).d_rate, 0.0);
  EXPECT_EQ(always.tangent(s).d_rate, 500.0);
  // Guards: drive x − b falling → apart; apart x − b rising → drive, x + b falling → back.
  EXPECT_EQ(on.guard_count(GearMeshLaw::kDrive), 1);
  EXPECT_EQ(on.guard_count(GearMeshLaw::kApart), 2);
  EXPECT_DOUBLE_EQ(on.guard(GearMeshLaw::kDrive, 0, s), 20e-6);
  EXPECT_DOUBLE_EQ(on.guard(GearMeshLaw::kApart, 1, s), 120e-6);
  EXPECT_EQ(on.guard_direction(GearMeshLaw::kDrive, 0), Crossing::Falling);
  EXPECT_EQ(on.guard_direction(GearMeshLaw::kApart, 0), Crossing::Rising);
  EXPECT_EQ(on.guard_direction(GearMeshLaw::kApart, 1), Crossing::Falling);
  EXPECT_EQ(on.guard_direction(GearMeshLaw::kBack, 0), Crossing::Rising);
  EXPECT_EQ(on.next_mode(GearMeshLaw::kApart, 0), GearMeshLaw::kDrive);
  EXPECT_EQ(on.next_mode(GearMeshLaw::kApart, 1), GearMeshLaw::kBack);
  EXPECT_EQ(on.next_mode(GearMeshLaw::kBack, 0), GearMeshLaw::kApart);
  // At contact onset (x = b) the gated damper makes the force jump by c·ẋ; the elastic part is 0.
  s.deflection = 50e-6;
  EXPECT_DOUBLE_EQ(on.jump(GearMeshLaw::kApart, GearMeshLaw::kDrive, s), 100.0);
  EXPECT_DOUBLE_EQ(always.jump(GearMeshLaw::kApart, GearMeshLaw::kDrive, s), 0.0);
  EXPECT_EQ(on.initial_mode(s), GearMeshLaw::kDrive);
  s.deflection = 0.0;
  EXPECT_EQ(on.initial_mode(s), GearMeshLaw::kApart);
  EXPECT_THROW(GearMeshLaw(1e8, 0.0, -1e-6, false), InputError);
}

// Undamped, unloaded pair released from x(0) = A·b: a quarter of the contact period π/(2ω_n) to
// reach x = b, a free flight 2b/v across the clearance at v = (A − 1) b ω_n, half a period on the
// back flank, the flight back, a quarter period: T = (2π + 4/(A − 1))/ω_n.
TEST(BacklashCvode, UndampedReleaseFollowsTheClosedFormPiecewiseSolution) {
  for (const char* solver : {"cvode", "arkode"}) {
    SCOPED_TRACE(solver);
    Pair p;
    const double A = 3.0;
    p.initial = "deflections";
    p.x0 = A * p.b();
    p.solver = solver;
    // BDF's energy drift: 1.5e-8 at rtol 1e-11, 2.7e-9 at 1e-12, 2.0e-10 at 1e-13; ESDIRK 1.4e-12 at 1e-12.
    p.rtol = std::string(solver) == "cvode" ? 1e-13 : 1e-12;
    const PairRun run = solve_pair(p);
    const double w = p.wn(), quarter = kPi / (2.0 * w), flight = 2.0 / ((A - 1.0) * w);
    const std::vector<ModeEvent> ev = switches(run.r);
    ASSERT_GE(ev.size(), 5u);
    const int expected_to[] = {GearMeshLaw::kApart, GearMeshLaw::kBack, GearMeshLaw::kApart, GearMeshLaw::kDrive,
                               GearMeshLaw::kApart};
    const double expected_t[] = {quarter, quarter + flight, 3 * quarter + flight, 3 * quarter + 2 * flight,
                                 5 * quarter + 2 * flight};
    const double T = (2.0 * kPi + 4.0 / (A - 1.0)) / w;
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(ev[static_cast<std::size_t>(i)].to, expected_to[i]) << i;
      EXPECT_NEAR(ev[static_cast<std::size_t>(i)].t, expected_t[i], 1e-8 * T) << i;
    }
    EXPECT_NEAR((ev[4].t - ev[0].t) / T, 1.0, 1e-8);
    // Peak force k(A − 1)b on both flanks (located between samples).
    const Summary sum = summarize(run.m, run.co, run.r);
    const double peak = p.k * (A - 1.0) * p.b();
    EXPECT_NEAR(sum.meshes[0].segments[0].max / peak, 1.0, 1e-8);
    EXPECT_NEAR(sum.meshes[0].segments[0].min / peak, -1.0, 1e-8);
    // Energy: kinetic + strain = ½ k ((A − 1) b)² at every sample, through every impact.
    const double e0 = 0.5 * p.k * std::pow((A - 1.0) * p.b(), 2);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < run.r.t.size(); ++i) {
      const double x = run.r.mesh_deflection(i, 0), contact = run.r.law_outputs(i, 0);
      const double pen = p.penetration(x, contact);
      const double ke = 0.5 * (p.jp * std::pow(run.r.omega(i, 0), 2) + p.jw * std::pow(run.r.omega(i, 1), 2));
      worst = std::max(worst, std::abs(ke + 0.5 * p.k * pen * pen - e0) / e0);
    }
    EXPECT_LT(worst, 1e-9);
    RecordProperty(std::string(solver) + "_energy_error", sci(worst));
  }
}

// The same release through the exact event-driven solver: events on the exact flow, so the event
// times match the closed form to the time resolution (here ~1e-16 s; the bound 1e-12 s), in
// double and in long double, and the energy is kept through every impact.
TEST(BacklashExact, UndampedReleaseEventTimesMatchTheClosedForm) {
  for (const ExactPrecision prec : {ExactPrecision::Double, ExactPrecision::LongDouble}) {
    Pair p;
    const double A = 3.0;
    p.initial = "deflections";
    p.x0 = A * p.b();
    const Model m = load_model_string(p.toml(), "pair.toml");
    const Coordinates co = Coordinates::from_model(m);
    ExactTuning tuning;
    tuning.precision = prec;
    const Response r = ExactSolver(tuning).solve(m, co, SolveRequest::make(m, co, m.simulation));
    const double w = p.wn(), quarter = kPi / (2.0 * w), flight = 2.0 / ((A - 1.0) * w);
    const double T = (2.0 * kPi + 4.0 / (A - 1.0)) / w;
    const std::vector<ModeEvent> ev = switches(r);
    ASSERT_GE(ev.size(), 9u);
    double worst = 0.0;
    for (std::size_t i = 0; i < ev.size(); ++i) {
      // Period n, phase within it: quarter | flight | half | flight | quarter, repeating.
      const std::size_t n = i / 4, ph = i % 4;
      const double base = static_cast<double>(n) * T;
      const double within[] = {quarter, quarter + flight, 3 * quarter + flight, 3 * quarter + 2 * flight};
      const int to[] = {GearMeshLaw::kApart, GearMeshLaw::kBack, GearMeshLaw::kApart, GearMeshLaw::kDrive};
      EXPECT_EQ(ev[i].to, to[ph]) << i;
      worst = std::max(worst, std::abs(ev[i].t - (base + within[ph])));
    }
    EXPECT_LT(worst, 1e-12);
    const double e0 = 0.5 * p.k * std::pow((A - 1.0) * p.b(), 2);
    double drift = 0.0;
    for (Eigen::Index i = 0; i < r.t.size(); ++i) {
      const double pen = p.penetration(r.mesh_deflection(i, 0), r.law_outputs(i, 0));
      const double ke = 0.5 * (p.jp * std::pow(r.omega(i, 0), 2) + p.jw * std::pow(r.omega(i, 1), 2));
      drift = std::max(drift, std::abs(ke + 0.5 * p.k * pen * pen - e0) / e0);
    }
    EXPECT_LT(drift, 1e-12);
    RecordProperty(prec == ExactPrecision::Double ? "double_event_time_error_s" : "long_double_event_time_error_s", sci(worst));
  }
}

// backlash = 0: the dead zone vanishes, and the law is k·x + c·ẋ on either side of x = 0. Every
// zero crossing of x is still an event (drive → apart → back in one instant), yet the response
// must be the linear model's, computed by the exact solver.
TEST(BacklashCvode, BacklashZeroEqualsTheLinearExactSolution) {
  Pair p = forced_pair();
  p.backlash = 0.0;
  p.t_end = 5e-3;
  p.dt = 5e-6;
  const PairRun bl = solve_pair(p);
  EXPECT_GT(switches(bl.r).size(), 10u);  // x does cross zero
  Pair lin = p;
  lin.with_backlash = false;
  lin.solver = "exact";
  const PairRun ex = solve_pair(lin);
  const ResponseErrors e = compare_responses(bl.r, ex.r);
  EXPECT_LT(e.mesh_force.relative(), 1e-9);
  EXPECT_LT(e.omega.relative(), 1e-9);
  RecordProperty("mesh_force_relative", sci(e.mesh_force.relative()));
}

// A mean load that always exceeds the alternating one keeps the drive flank in contact: the
// response is the linear model's with the deflection shifted by b.
TEST(BacklashCvode, PreloadThatNeverSeparatesIsTheLinearResponseShiftedByB) {
  Pair p = forced_pair(6.0, 0.3);  // F_a = 100 N against F_m = 500 N, at 0.3 ω_n: x̄ stays well above 1
  p.t_end = 5e-3;
  p.dt = 5e-6;
  p.initial = "quasi-static";
  const PairRun bl = solve_pair(p);
  EXPECT_EQ(bl.r.events.size(), 0u);
  EXPECT_DOUBLE_EQ(bl.r.mesh_deflection(0, 0), p.b() + 500.0 / p.k);
  Pair lin = p;
  lin.with_backlash = false;
  lin.solver = "exact";
  const PairRun ex = solve_pair(lin);
  const ResponseErrors e = compare_responses(bl.r, ex.r);
  EXPECT_LT(e.mesh_force.relative(), 1e-8);
  const Eigen::VectorXd shifted = bl.r.mesh_deflection.col(0).array() - p.b();
  EXPECT_LT(max_abs(shifted - ex.r.mesh_deflection.col(0)) / max_abs(ex.r.mesh_deflection.col(0)), 1e-8);
}

// ∫ f dt over samples (t_i, f_i) by piecewise quadratics through consecutive triples (exact for
// quadratics, any spacing); a lone last interval by the quadratic through the last three points.
double integrate(const std::vector<double>& t, const std::vector<double>& f) {
  const std::size_t n = t.size();
  if (n < 2) return 0.0;
  if (n == 2) return 0.5 * (t[1] - t[0]) * (f[0] + f[1]);
  auto quad = [&](std::size_t i, double a, double b) {  // ∫_a^b of the quadratic through i, i+1, i+2
    // In time relative to t_i: absolute times would cancel ~13 digits in the cubic antiderivative.
    const double t0 = 0.0, t1 = t[i + 1] - t[i], t2 = t[i + 2] - t[i];
    auto antideriv = [&](double x) {
      // Lagrange basis integrated: ∫ (x − tj)(x − tk) dx = x³/3 − (tj + tk) x²/2 + tj tk x
      auto L = [&](double tj, double tk, double ti) {
        return (x * x * x / 3.0 - (tj + tk) * x * x / 2.0 + tj * tk * x) / ((ti - tj) * (ti - tk));
      };
      return f[i] * L(t1, t2, t0) + f[i + 1] * L(t0, t2, t1) + f[i + 2] * L(t0, t1, t2);
    };
    return antideriv(b - t[i]) - antideriv(a - t[i]);
  };
  double s = 0.0;
  std::size_t i = 0;
  for (; i + 2 < n; i += 2) s += quad(i, t[i], t[i + 2]);
  if (i + 1 < n) s += quad(n - 3, t[n - 2], t[n - 1]);
  return s;
}

// Input work = kinetic + strain energy + dissipation, with the dissipation c ẋ² only in contact
// (damping_in_clearance = false: the force jumps at contact onset) or always. Event times are
// added to the output grid (a second run: the output grid does not change the steps), so each
// integral is taken piecewise between events, where the integrands are smooth.
TEST(BacklashCvode, EnergyBalanceWithEitherDampingRule) {
  for (bool damp_apart : {false, true}) {
    SCOPED_TRACE(damp_apart ? "damping in clearance" : "damping in contact only");
    Pair p = forced_pair();
    p.damp_apart = damp_apart;
    p.t_end = 4e-3;
    p.dt = 1e-7;
    const PairRun first = solve_pair(p);
    std::vector<double> times(first.r.t.data(), first.r.t.data() + first.r.t.size());
    for (const ModeEvent& e : first.r.events) times.push_back(e.t);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    const Eigen::VectorXd grid = Eigen::Map<const Eigen::VectorXd>(times.data(), static_cast<Eigen::Index>(times.size()));
    const PairRun run = solve_pair(p, &grid);
    ASSERT_EQ(switches(run.r).size(), switches(first.r).size());
    ASSERT_GT(switches(run.r).size(), 4u);
    const Response& r = run.r;
    const LoadSet loads(run.m);
    // Split at events: [event_i, event_i+1] with the mode after event_i.
    std::vector<double> cuts{0.0};
    std::vector<int> modes{r.initial_modes[run.co.mesh_rows[0]]};
    for (const ModeEvent& e : switches(r)) {
      cuts.push_back(e.t);
      modes.push_back(e.to);
    }
    cuts.push_back(p.t_end);
    double work = 0.0, dissipated = 0.0;
    Eigen::Index i = 0;
    for (std::size_t seg = 0; seg + 1 < cuts.size(); ++seg) {
      std::vector<double> ts, pin, pdis;
      while (i < r.t.size() && r.t[i] < cuts[seg]) ++i;
      for (Eigen::Index j = i; j < r.t.size() && r.t[j] <= cuts[seg + 1]; ++j) {
        const Eigen::VectorXd u = loads.evaluate(r.t[j]);
        const double xd = p.rbp * r.omega(j, 0) - p.rbw * r.omega(j, 1);
        ts.push_back(r.t[j]);
        pin.push_back(u[0] * r.omega(j, 0) + u[1] * r.omega(j, 1));
        const bool damper = damp_apart || modes[seg] != GearMeshLaw::kApart;
        pdis.push_back(damper ? p.c * xd * xd : 0.0);
      }
      work += integrate(ts, pin);
      dissipated += integrate(ts, pdis);
    }
    const Eigen::Index last = r.t.size() - 1;
    const double x = r.mesh_deflection(last, 0), contact = r.law_outputs(last, 0);
    const double pen = p.penetration(x, contact);
    const double ke = 0.5 * (p.jp * std::pow(r.omega(last, 0), 2) + p.jw * std::pow(r.omega(last, 1), 2));
    double e_el = 0.0;  // the largest strain energy of the run: the normaliser
    for (Eigen::Index j = 0; j < r.t.size(); ++j) {
      const double xj = r.mesh_deflection(j, 0), cj = r.law_outputs(j, 0);
      const double pj = p.penetration(xj, cj);
      e_el = std::max(e_el, 0.5 * p.k * pj * pj);
    }
    const double residual = work - (ke + 0.5 * p.k * pen * pen + dissipated);
    EXPECT_LT(std::abs(residual) / e_el, 1e-6) << "work " << work << " J, dissipated " << dissipated << " J";
    RecordProperty(damp_apart ? "residual_always" : "residual_contact_only", sci(residual / e_el));
  }
}

// ---------------------------------------------------------------------------------------------
// The oracle: the one relative coordinate of the pair, integrated here with Boost.Odeint's
// runge_kutta_fehlberg78 (controlled, tight tolerances, steps ≤ 1/40 of the contact period) and its
// own event location: a guard sign change over an accepted step is bisected on the step length
// with fixed rkf78 steps from the step's start.
struct Oracle {
  const Pair& p;
  int mode = GearMeshLaw::kDrive;
  using State = std::array<double, 2>;
  double force(const State& y) const {
    const double b = p.b();
    switch (mode) {
      case GearMeshLaw::kDrive: return p.k * (y[0] - b) + p.c * y[1];
      case GearMeshLaw::kBack: return p.k * (y[0] + b) + p.c * y[1];
      default: return p.damp_apart ? p.c * y[1] : 0.0;
    }
  }
  void operator()(const State& y, State& dy, double t) const {
    dy[0] = y[1];
    dy[1] = p.a_ext(t) - force(y) / p.me();
  }
  // The mode a guard crossing at y leads to, or the same mode.
  int next(const State& y) const {
    const double b = p.b();
    if (mode == GearMeshLaw::kDrive && y[0] < b) return GearMeshLaw::kApart;
    if (mode == GearMeshLaw::kBack && y[0] > -b) return GearMeshLaw::kApart;
    if (mode == GearMeshLaw::kApart && y[0] > b) return GearMeshLaw::kDrive;
    if (mode == GearMeshLaw::kApart && y[0] < -b) return GearMeshLaw::kBack;
    return mode;
  }
};

struct OracleResult {
  std::vector<double> x, force, event_t;
};

OracleResult run_oracle(const Pair& p, const Eigen::VectorXd& grid) {
  namespace odeint = boost::numeric::odeint;
  using State = Oracle::State;
  Oracle sys{p};
  odeint::runge_kutta_fehlberg78<State> fixed;
  auto controlled = odeint::make_controlled<odeint::runge_kutta_fehlberg78<State>>(1e-14, 1e-14);
  const double h_max = 2.0 * kPi / p.wn() / 40.0;
  State y{p.b(), 0.0};  // rest: x = +b on the drive flank
  double t = 0.0, h = 1e-8;
  OracleResult out;
  Eigen::Index next_out = 0;
  auto advance = [&](const State& y0, double t0, double dt) {
    State z = y0;
    if (dt > 0.0) fixed.do_step(std::ref(sys), z, t0, dt);
    return z;
  };
  while (next_out < grid.size()) {
    State y1 = y;
    double t1 = t, step = std::min(h, h_max);
    if (controlled.try_step(std::ref(sys), y1, t1, step) != odeint::success) {
      h = step;
      continue;
    }
    h = step;  // the suggested next step
    const double dt_taken = t1 - t;
    if (sys.next(y1) != sys.mode) {  // bisect the crossing on [0, dt_taken]
      double lo = 0.0, hi = dt_taken;
      for (int it = 0; it < 200 && hi - lo > 1e-17; ++it) {
        const double mid = 0.5 * (lo + hi);
        (sys.next(advance(y, t, mid)) != sys.mode ? hi : lo) = mid;
      }
      t1 = t + hi;
      y1 = advance(y, t, hi);
    }
    while (next_out < grid.size() && grid[next_out] <= t1) {
      const State z = advance(y, t, grid[next_out] - t);
      out.x.push_back(z[0]);
      out.force.push_back(sys.force(z));
      ++next_out;
    }
    const int to = sys.next(y1);
    if (to != sys.mode) {
      out.event_t.push_back(t1);
      sys.mode = to;
    }
    y = y1;
    t = t1;
  }
  return out;
}

// The bundled Kahraman–Singh pair (damping everywhere) and the same pair with the damper only in
// contact: geardyn's CVODE and ARKODE against the oracle, sample by sample.
TEST(BacklashOracle, ForcedGearPairAgreesWithAnIndependentRkf78Integration) {
  for (bool damp_apart : {true, false}) {
    SCOPED_TRACE(damp_apart ? "damping everywhere" : "damping in contact only");
    Pair p = forced_pair();
    p.damp_apart = damp_apart;
    p.tp_hz = 1921.78;  // the bundled file's rounded 0.9 ω_n/(2π)
    // With the damper only in contact the impacts amplify differences: between CVODE (rtol 1e-13)
    // and ARKODE the event times differ by 1e-15 s at the first events, 1e-13 s at 5 ms and 3e-11 s
    // at 10 ms (36 events), while ARKODE stays within 1e-13 s of this oracle. That run is compared
    // over its first 6 ms; the continuous one (damping everywhere) over 10 ms.
    p.t_end = damp_apart ? 10e-3 : 6e-3;
    p.dt = 5e-6;
    const PairRun cv = solve_pair(p);
    const OracleResult o = run_oracle(p, cv.r.t);
    ASSERT_EQ(static_cast<Eigen::Index>(o.force.size()), cv.r.t.size());
    for (const char* solver : {"cvode", "arkode"}) {
      SCOPED_TRACE(solver);
      Pair q = p;
      q.solver = solver;
      q.rtol = 1e-13;
      const PairRun run = solve_pair(q);
      double worst = 0.0, peak = 0.0;
      for (Eigen::Index i = 0; i < run.r.t.size(); ++i) {
        worst = std::max(worst, std::abs(run.r.mesh_force(i, 0) - o.force[static_cast<std::size_t>(i)]));
        peak = std::max(peak, std::abs(o.force[static_cast<std::size_t>(i)]));
      }
      EXPECT_LT(worst / peak, 1e-7);
      const std::vector<ModeEvent> ev = switches(run.r);
      ASSERT_EQ(ev.size(), o.event_t.size());
      for (std::size_t k = 0; k < ev.size(); ++k) EXPECT_NEAR(ev[k].t, o.event_t[k], 1e-10) << k;
      RecordProperty(std::string(solver) + (damp_apart ? "_always" : "_contact") + "_force_relative",
                     sci(worst / peak));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Free flight under a constant pinion torque: ẍ = a = rb_p T/J_p, so x(t) = x0 + v0 t + a t²/2
// turns at x_min = x0 − v0²/(2a). With v0 chosen so that x_min = −b + miss, the back flank is just
// missed (miss > 0), just touched (0) or grazed by a dip of 1 pm (miss < 0, two crossings 0.5 µs
// apart inside one step of a flight that BDF integrates exactly in a few long steps).
TEST(BacklashCvode, GrazingIsReportedAndTwoCrossingsInsideOneStepAreCaught) {
  struct Case {
    double miss;  // m
    const char* expect;
  };
  for (const Case c : {Case{1e-9, "miss"}, Case{1e-12, "graze"}, Case{0.0, "graze or crossing"}, Case{-1e-12, "crossing"}}) {
    for (const char* solver : {"cvode", "arkode"}) {
      SCOPED_TRACE(std::string(solver) + ", x_min = -b + " + std::to_string(c.miss) + " m");
      Pair p;
      p.solver = solver;
      p.tp = 1.0;
      const double a = p.rbp * p.tp / p.jp;
      p.initial = "deflections";
      p.x0 = 0.0;
      p.v0 = -std::sqrt(2.0 * a * (p.x0 + p.b() - c.miss));
      const double t_turn = -p.v0 / a;
      p.t_end = 1.5 * t_turn;  // before the drive flank is reached
      p.dt = p.t_end / 100;
      p.rtol = 1e-10;
      const PairRun run = solve_pair(p);
      const std::vector<ModeEvent> ev = switches(run.r);
      long grazes = 0;
      for (const ModeEvent& e : run.r.events)
        if (e.graze) {
          ++grazes;
          EXPECT_NEAR(e.t, t_turn, 1e-9 * t_turn);
        }
      const std::string what = c.expect;
      if (what == "miss") {
        EXPECT_EQ(ev.size(), 0u);
        EXPECT_EQ(grazes, 0);
      } else if (what == "graze") {
        EXPECT_EQ(ev.size(), 0u);
        EXPECT_EQ(grazes, 1);
      } else if (what == "crossing") {
        ASSERT_EQ(ev.size(), 2u);
        EXPECT_EQ(ev[0].to, GearMeshLaw::kBack);
        EXPECT_EQ(ev[1].to, GearMeshLaw::kApart);
        EXPECT_NEAR(0.5 * (ev[0].t + ev[1].t), t_turn, 1e-6 * t_turn);
      } else {
        EXPECT_TRUE(grazes == 1 || ev.size() == 2u) << grazes << " grazes, " << ev.size() << " events";
      }
      EXPECT_LT(run.r.stats.steps, 200);  // the flight is a quadratic: few, long steps
    }
  }
}

// The paper's chain with 100 µm backlash: CVODE and ARKODE integrate the same smooth system until
// the first separation (just after the motor torque drops at 2 s) and must agree there.
TEST(BacklashPaper, CvodeAndArkodeAgreeUpToTheFirstSeparation) {
  const Model m = load_model_file(kData + "/paper2022_backlash.toml", {{"simulation.t_end", "2.05"}});
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const Response cv = make_solver(SolverKind::Cvode)->solve(m, co, req);
  const Response ak = make_solver(SolverKind::Arkode)->solve(m, co, req);
  ASSERT_FALSE(switches(cv).empty());
  ASSERT_FALSE(switches(ak).empty());
  const double t_sep = switches(cv)[0].t;
  EXPECT_EQ(switches(cv)[0].from, GearMeshLaw::kDrive);
  EXPECT_EQ(switches(cv)[0].to, GearMeshLaw::kApart);
  EXPECT_GT(t_sep, 2.0);
  EXPECT_LT(t_sep, 2.01);
  EXPECT_NEAR(switches(ak)[0].t, t_sep, 1e-9);
  double diff = 0.0, peak = 0.0;
  for (Eigen::Index i = 0; i < cv.t.size() && cv.t[i] < t_sep; ++i) {
    diff = std::max(diff, std::abs(cv.mesh_force(i, 0) - ak.mesh_force(i, 0)));
    peak = std::max(peak, std::abs(cv.mesh_force(i, 0)));
  }
  EXPECT_LT(diff / peak, 1e-6);
  RecordProperty("mesh_force_relative_before_separation", sci(diff / peak));
  // The rest state sits on the contact surface to the last bit: no solver and no tolerance may see
  // a separation in that rounding (CVODE at rtol 1e-11 once did, at t = 2e-9 s with ẋ = 1.7e-13 m/s).
  Model tight = m;
  tight.simulation.rtol = 1e-11;
  const Response cv11 = make_solver(SolverKind::Cvode)->solve(tight, co, SolveRequest::make(tight, co, tight.simulation));
  ASSERT_FALSE(switches(cv11).empty());
  EXPECT_NEAR(switches(cv11)[0].t, t_sep, 1e-8);
  // The rest state puts the teeth on the drive flank with zero force.
  EXPECT_DOUBLE_EQ(cv.mesh_deflection(0, 0), 50e-6);
  EXPECT_EQ(cv.mesh_force(0, 0), 0.0);
  EXPECT_EQ(cv.law_outputs(0, 0), 1.0);
}

// Initial states with a clearance: quasi-static on the flank that carries the load; listed
// deflections; a closed loop that cannot take them is refused.
TEST(BacklashInitialState, QuasiStaticPicksTheLoadedFlankAndLoopsAreRefused) {
  Pair p;
  p.tp = -15.0;
  p.tw = 30.0;  // the wheel drives: the back flank carries 500 N
  p.initial = "quasi-static";
  const PairRun run = solve_pair(p);
  EXPECT_NEAR(run.r.mesh_deflection(0, 0), -p.b() - 500.0 / p.k, 1e-15);
  EXPECT_EQ(run.r.law_outputs(0, 0), -1.0);
  EXPECT_NEAR(run.r.mesh_force(0, 0), -500.0, 1e-9);

  const std::string loop =
      "[[rotor]]\nname = \"a\"\ninertia = 1\n[[rotor]]\nname = \"b\"\ninertia = 1\n[[rotor]]\nname = \"c\"\ninertia = 1\n"
      "[[shaft]]\nname = \"ab\"\nfrom = \"a\"\nto = \"b\"\nstiffness = 10\n"
      "[[shaft]]\nname = \"bc\"\nfrom = \"b\"\nto = \"c\"\nstiffness = 10\n"
      "[[shaft]]\nname = \"ca\"\nfrom = \"c\"\nto = \"a\"\nstiffness = 10\n"
      "[simulation]\ninitial_state = \"deflections\"\ninitial_deflection.shaft.ab = \"0.001 rad\"\n";
  const Model m = load_model_string(loop, "loop.toml");
  const Coordinates co = Coordinates::from_model(m);
  try {
    co.initial_state(m);
    FAIL() << "a loop took an inconsistent twist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot all hold at once"), std::string::npos) << e.what();
  }
  // Consistent twists around the loop are taken as given.
  const Model ok = load_model_string(loop + "initial_deflection.shaft.bc = \"0.001 rad\"\ninitial_deflection.shaft.ca = \"-0.002 rad\"\n",
                                     "loop.toml");
  const Coordinates co2 = Coordinates::from_model(ok);
  const Eigen::VectorXd x = co2.initial_state(ok);
  const Eigen::VectorXd d = co2.G * x.head(3);
  EXPECT_NEAR(d[0], 1e-3, 1e-15);
  EXPECT_NEAR(d[1], 1e-3, 1e-15);
  EXPECT_NEAR(d[2], -2e-3, 1e-15);
}

// --set reaches the new keys, nested tables by dotted path included.
TEST(BacklashModelFile, OverridesReachBacklashAndNestedInitialDeflections) {
  const Model m = load_model_file(kData + "/gear_pair_backlash.toml",
                                  {{"mesh.main.backlash", "200 um"},
                                   {"mesh.main.damping_in_clearance", "false"},
                                   {"simulation.initial_state", "deflections"},
                                   {"simulation.initial_deflection.mesh.main", "30 um"},
                                   {"simulation.initial_deflection_rate.mesh.main", "0.5 m/s"}});
  const auto* law = dynamic_cast<const GearMeshLaw*>(m.meshes[0].law.get());
  ASSERT_NE(law, nullptr);
  EXPECT_DOUBLE_EQ(law->half_backlash(), 100e-6);
  EXPECT_FALSE(law->damping_in_clearance());
  EXPECT_DOUBLE_EQ(m.simulation.initial_deflection.at("mesh.main"), 30e-6);
  EXPECT_DOUBLE_EQ(m.simulation.initial_deflection_rate.at("mesh.main"), 0.5);
  const Coordinates co = Coordinates::from_model(m);
  const Eigen::VectorXd x = co.initial_state(m);
  EXPECT_NEAR(co.G.row(static_cast<Eigen::Index>(co.mesh_rows[0])).dot(x.head(2)), 30e-6, 1e-18);
  EXPECT_NEAR(co.G.row(static_cast<Eigen::Index>(co.mesh_rows[0])).dot(x.tail(2)), 0.5, 1e-14);
  // A linear mesh becomes a backlash mesh by --set, and the key names the element at fault.
  const Model paper = load_model_file(kData + "/paper2022.toml", {{"mesh.main.backlash", "0.1 mm"}});
  EXPECT_TRUE(has_backlash(paper));
  try {
    load_model_file(kData + "/gear_pair_backlash.toml",
                    {{"simulation.initial_state", "deflections"}, {"simulation.initial_deflection.mesh.nope", "1 um"}});
    FAIL() << "an unknown mesh was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.initial_deflection.mesh.nope"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no mesh named 'nope'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geardyn
