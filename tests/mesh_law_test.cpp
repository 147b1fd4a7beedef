// Time-varying mesh stiffness and transmission error (mesh_law.hpp) against independent oracles:
// the closed-form monodromy of a rectangular stiffness (a product of two damped-oscillator
// exponentials), the first Mathieu instability region (DLMF §28.6 series), an integration written
// here (Boost.Odeint runge_kutta_fehlberg78 on the relative coordinate) for a Fourier stiffness,
// switch phases and counts under angle phase, the energy jump ½Δk x² at every switch, the
// quasi-static limit of a transmission error, and the law's tangents against finite differences.
#include <gtest/gtest.h>

#include "test_text.hpp"

#include <algorithm>
#include <array>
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

#include "geardyn/coordinates.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;
constexpr double kPi = 3.14159265358979323846;

// The gear pair of backlash_test.cpp: x = rb_p θ_p − rb_w θ_w, 1/m_e = rb_p²/J_p + rb_w²/J_w.
struct Pair {
  double jp = 1e-3, jw = 4e-3, rbp = 0.03, rbw = 0.06, k = 1e8, c = 0.0;
  std::string extra_mesh;   // TOML lines added to the [[mesh]] table (before its sub-tables)
  std::string mesh_tables;  // [mesh.stiffness_variation] etc.
  double tp = 0.0, tw = 0.0;
  double t_end = 1e-3, dt = 1e-5, rtol = 1e-12, atol = 1e-16;
  double x0 = 0.0, v0 = 0.0;
  std::string solver = "cvode";
  double me() const { return 1.0 / (rbp * rbp / jp + rbw * rbw / jw); }
  double wn() const { return std::sqrt(k / me()); }
  std::string toml() const {
    std::ostringstream s;
    s.precision(17);
    s << "[[rotor]]\nname = \"pinion\"\ninertia = " << jp << "\n[[rotor]]\nname = \"wheel\"\ninertia = " << jw << "\n";
    s << "[[mesh]]\nname = \"main\"\npinion = \"pinion\"\nwheel = \"wheel\"\nbase_radius_pinion = " << rbp
      << "\nbase_radius_wheel = " << rbw << "\nstiffness = " << k << "\ndamping = " << c << "\n" << extra_mesh << mesh_tables;
    if (tp != 0.0) s << "[[torque]]\nrotor = \"pinion\"\nvalue = " << tp << "\n";
    if (tw != 0.0) s << "[[torque]]\nrotor = \"wheel\"\nvalue = " << tw << "\n";
    s << "[simulation]\nt_end = " << t_end << "\ndt = " << dt << "\nrtol = " << rtol << "\natol = " << atol << "\nsolver = \""
      << solver << "\"\ninitial_state = \"deflections\"\ninitial_deflection.mesh.main = " << x0
      << "\ninitial_deflection_rate.mesh.main = " << v0 << "\n";
    return s.str();
  }
};

struct Solved {
  Model m;
  Coordinates co;
  Response r;
};

Solved solve_pair(const Pair& p) {
  Solved s{load_model_string(p.toml(), "pair.toml"), {}, {}};
  s.co = Coordinates::from_model(s.m);
  s.r = make_solver(s.m.simulation.solver)->solve(s.m, s.co, SolveRequest::make(s.m, s.co, s.m.simulation));
  return s;
}

using test::sci;

// e^{A t} of ẍ + 2ζω ẋ + ω² x = 0 (underdamped), A = [[0, 1], [−ω², −2ζω]].
std::array<double, 4> oscillator_exp(double w2, double c_over_m, double t) {
  const double w = std::sqrt(w2), zw = 0.5 * c_over_m, wd = std::sqrt(w2 - zw * zw);
  const double e = std::exp(-zw * t), cs = std::cos(wd * t), sn = std::sin(wd * t);
  return {e * (cs + zw / wd * sn), e * sn / wd, -e * w * w / wd * sn, e * (cs - zw / wd * sn)};
}
std::array<double, 2> mat_vec(const std::array<double, 4>& a, const std::array<double, 2>& v) {
  return {a[0] * v[0] + a[1] * v[1], a[2] * v[0] + a[3] * v[1]};
}

// The pair under angle phase φ = 20 θ_pinion (+ the offset in `extra`), rectangular stiffness
// c_r = 1.6, ε = 0.3, 5 % mesh damping.
Pair angle_phase_pair(const char* solver, const std::string& extra) {
  Pair p;
  p.solver = solver;
  p.c = 2.0 * 0.05 * std::sqrt(p.k * p.me());
  p.extra_mesh = "teeth_pinion = 20\nteeth_wheel = 40\nmodule = \"3 mm\"\npressure_angle = \"20 deg\"\n" + extra;
  p.mesh_tables = "[mesh.stiffness_variation]\nkind = \"rectangular\"\ncontact_ratio = 1.6\namplitude = 0.3\n";
  return p;
}

// Frequency phase, rectangular stiffness, no backlash, no load: over each mesh period the relative
// coordinate is multiplied by e^{A_single t_s} e^{A_double t_d} (double pair first, from φ0 = 0).
TEST(MeshStiffness, RectangularMonodromyEqualsTheProductOfTheTwoExponentials) {
  for (const char* solver : {"cvode", "arkode", "exact"}) {
    SCOPED_TRACE(solver);
    Pair p;
    p.solver = solver;
    p.rtol = std::string(solver) == "cvode" ? 1e-13 : 1e-12;  // BDF restarts at order 1 at every switch
    p.c = 2.0 * 0.02 * std::sqrt(p.k * p.me());
    const double f = 0.6 * p.wn() / kPi, cr = 1.6, eps = 0.3, T = 1.0 / f;  // mesh frequency 1.2 ω_n/(2π)
    std::ostringstream mt;
    mt.precision(17);
    mt << "mesh_phase = \"frequency\"\nmesh_frequency = " << f << "\n[mesh.stiffness_variation]\nkind = \"rectangular\"\ncontact_ratio = "
       << cr << "\namplitude = " << eps << "\n";
    p.mesh_tables = mt.str();
    p.x0 = 1e-6;
    p.t_end = 5 * T;
    p.dt = T;
    const Solved s = solve_pair(p);
    const double kd = p.k * (1 + eps * (2 - cr)), ks = p.k * (1 - eps * (cr - 1));
    const auto Ed = oscillator_exp(kd / p.me(), p.c / p.me(), (cr - 1) * T);
    const auto Es = oscillator_exp(ks / p.me(), p.c / p.me(), (2 - cr) * T);
    std::array<double, 2> v{p.x0, 0.0};
    double worst = 0.0;
    for (Eigen::Index i = 1; i < s.r.t.size(); ++i) {
      v = mat_vec(Es, mat_vec(Ed, v));
      const double x = s.r.mesh_deflection(i, 0), xd = p.rbp * s.r.omega(i, 0) - p.rbw * s.r.omega(i, 1);
      worst = std::max({worst, std::abs(x - v[0]) / p.x0, std::abs(xd - v[1]) / (p.x0 * p.wn())});
    }
    // ARKODE: 1e-10. CVODE's BDF stalls near 1e-8 on this undamped oscillation whether or not the
    // stiffness switches: the same pair with a linear mesh is 1.8e-8 from the exact solution at
    // rtol 1e-12 and 8.8e-9 at 1e-13 (3 ms, no restart at all).
    EXPECT_LT(worst, std::string(solver) == "cvode" ? 2e-8 : std::string(solver) == "exact" ? 1e-12 : 1e-10);
    EXPECT_EQ(s.r.stats.switch_stops, 9);  // two per period, stop times (frequency phase); 5T is the end
    RecordProperty(std::string(solver) + "_monodromy_error", sci(worst));
  }
}

// Undamped ẍ + ω²(1 + a cos Ωt) x = 0 is Mathieu's y'' + (α − 2q cos 2τ) y = 0 with τ = Ωt/2,
// α = 4ω²/Ω², q = −αa/2. The first instability region lies between b₁(q) and a₁(q) (DLMF 28.6.2,
// 28.6.3: a₁ = 1 + q − q²/8 − q³/64 …, b₁ = 1 − q − q²/8 + q³/64 …).
TEST(MeshStiffness, FourierStiffnessGrowsInsideTheFirstMathieuRegionOnly) {
  const double a = 0.2;
  auto region = [&](double alpha) {
    const double q = std::abs(alpha * a / 2.0);
    return std::pair{1.0 - q - q * q / 8.0 + q * q * q / 64.0, 1.0 + q - q * q / 8.0 - q * q * q / 64.0};
  };
  for (double ratio : {1.0, 1.35}) {  // Ω = 2ω/ratio: α = ratio²
    SCOPED_TRACE("alpha = " + std::to_string(ratio * ratio));
    const double alpha = ratio * ratio;
    const auto [lo, hi] = region(alpha);
    const bool inside = alpha > lo && alpha < hi;
    EXPECT_EQ(inside, ratio == 1.0);
    Pair p;
    const double Omega = 2.0 * p.wn() / ratio, f = Omega / (2.0 * kPi);
    std::ostringstream mt;
    mt.precision(17);
    mt << "mesh_phase = \"frequency\"\nmesh_frequency = " << f << "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, "
       << a << ", 0]]\n";
    p.mesh_tables = mt.str();
    p.x0 = 1e-6;
    p.rtol = 1e-10;
    p.t_end = 60 * 2.0 * kPi / p.wn();
    p.dt = p.t_end / 2000;
    const Solved s = solve_pair(p);
    const double late = s.r.mesh_deflection.col(0).tail(200).cwiseAbs().maxCoeff();
    if (inside) EXPECT_GT(late / p.x0, 100.0);  // Floquet growth: μ ≈ q/2 per τ gives e^{~19} here
    else EXPECT_LT(late / p.x0, 3.0);
  }
}

// The oracle: the relative coordinate with a Fourier stiffness under frequency phase, a mean load
// and damping, integrated here with rkf78 (no events: the law is smooth).
TEST(MeshStiffness, FourierStiffnessAgreesWithAnIndependentRkf78Integration) {
  namespace odeint = boost::numeric::odeint;
  Pair p;
  p.c = 2.0 * 0.05 * std::sqrt(p.k * p.me());
  p.tp = 15.0;
  p.tw = -30.0;
  const double f = 0.7 * p.wn() / (2.0 * kPi);
  const std::vector<std::array<double, 3>> h{{1, 0.25, 0.3}, {2, 0.08, -1.0}};
  std::ostringstream mt;
  mt.precision(17);
  mt << "mesh_phase = \"frequency\"\nmesh_frequency = " << f << "\nphase_offset = 0.4\n[mesh.stiffness_variation]\nkind = \"fourier\"\n"
     << "harmonics = [[1, 0.25, 0.3], [2, 0.08, -1.0]]\n[mesh.transmission_error]\nharmonics = [[1, \"3 um\", 0.5]]\n";
  p.mesh_tables = mt.str();
  p.t_end = 3e-3;
  p.dt = 1e-6;
  for (const char* solver : {"cvode", "arkode"}) {
    SCOPED_TRACE(solver);
    Pair q = p;
    q.solver = solver;
    const Solved s = solve_pair(q);
    using State = std::array<double, 2>;
    auto k_of = [&](double phi) {
      double v = 1.0;
      for (const auto& e : h) v += e[1] * std::cos(e[0] * phi + e[2]);
      return p.k * v;
    };
    const double te = 3e-6, w = 2.0 * kPi * f;
    auto rhs = [&](const State& y, State& dy, double t) {
      const double phi = w * t + 0.4;
      const double e = te * std::cos(phi + 0.5), ed = -te * w * std::sin(phi + 0.5);
      const double F = k_of(phi) * (y[0] - e) + p.c * (y[1] - ed);
      dy[0] = y[1];
      dy[1] = (p.rbp * p.tp / p.jp - p.rbw * p.tw / p.jw) - F / p.me();
    };
    State y{0.0, 0.0};
    double worst = 0.0, peak = 0.0;
    double t = 0.0;
    auto stepper = odeint::make_controlled<odeint::runge_kutta_fehlberg78<State>>(1e-15, 1e-15);
    for (Eigen::Index i = 1; i < s.r.t.size(); ++i) {
      odeint::integrate_adaptive(stepper, rhs, y, t, s.r.t[i], 1e-8);
      t = s.r.t[i];
      const double phi = w * t + 0.4;
      const double e = te * std::cos(phi + 0.5), ed = -te * w * std::sin(phi + 0.5);
      const double F = k_of(phi) * (y[0] - e) + p.c * (y[1] - ed);
      worst = std::max(worst, std::abs(s.r.mesh_force(i, 0) - F));
      peak = std::max(peak, std::abs(F));
    }
    EXPECT_LT(worst / peak, 1e-8);
    RecordProperty(std::string(solver) + "_force_relative", sci(worst / peak));
  }
}

// Angle phase: the pinion spins up under a constant torque; every rectangular switch is a located
// root, polished onto its boundary (the event keeps the guard's value there), and the switches
// number the boundaries the phase crossed.
TEST(MeshStiffness, AnglePhaseSwitchesLandOnTheirBoundariesAndAreAllCounted) {
  for (const char* solver : {"cvode", "arkode"}) {
    SCOPED_TRACE(solver);
    Pair p = angle_phase_pair(solver, "");
    p.tp = 12.0;
    p.rtol = 1e-10;
    p.t_end = 0.05;
    p.dt = 1e-4;
    const Solved s = solve_pair(p);
    // The base radii given take precedence over the teeth, which give the phase: φ = 20 θ_pinion.
    const double phi_end = 20.0 * s.r.theta(s.r.t.size() - 1, 0);
    ASSERT_GT(phi_end, 40.0 * kPi);  // at least 20 mesh cycles
    const double split = 2.0 * kPi * 0.6;
    long boundaries = 0;
    for (long k = 0; 2.0 * kPi * k <= phi_end; ++k) {
      if (k > 0) ++boundaries;                              // 2πk (φ starts at 0, on a boundary)
      if (2.0 * kPi * k + split <= phi_end) ++boundaries;  // 2πk + 2π(c_r − 1)
    }
    long switches = 0;
    double worst = 0.0;
    for (const ModeEvent& e : s.r.events) {
      if (e.graze) continue;
      ++switches;
      worst = std::max(worst, std::abs(e.guard));
    }
    EXPECT_EQ(switches, boundaries);
    // |guard| at the restart is a few ulp of φ (φ ≤ phi_end).
    const double ulp = std::nextafter(phi_end, 1e300) - phi_end;
    EXPECT_LE(worst, 8 * ulp) << worst / ulp << " ulp";
    RecordProperty(std::string(solver) + "_worst_guard_rad", sci(worst));
  }
}

// Late and fast: a spin-up at t = 100 s with φ ≈ 5.4e5 rad and φ̇ up to 2e5 rad/s. An event time is
// known only to an ulp of t (1.4e-14 s here), in which φ moves 2.8e-9 rad: more than a fixed phase
// tolerance. The boundary just crossed must not fire back (a switch there and back at one instant);
// every switch is a boundary crossed, once.
TEST(MeshStiffness, LateFastSwitchesNeverFireBack) {
  for (const char* solver : {"cvode", "arkode"}) {
    SCOPED_TRACE(solver);
    Pair p = angle_phase_pair(solver, "phase_offset = 540000.3\n");
    p.rtol = 1e-9;
    p.t_end = 100.03;
    p.dt = 1e-3;
    // At rest until 100 s, then 3.4 kN·m on the pinion: ω_pinion ≈ 6e3 rad/s at the end.
    const std::string toml = p.toml() + "[[torque]]\nrotor = \"pinion\"\nschedule = [[0.0, 0.0], [100.0, 3400.0]]\n";
    Solved s{load_model_string(toml, "late.toml"), {}, {}};
    s.co = Coordinates::from_model(s.m);
    s.r = make_solver(s.m.simulation.solver)->solve(s.m, s.co, SolveRequest::make(s.m, s.co, s.m.simulation));
    const Eigen::Index last = s.r.t.size() - 1;
    ASSERT_GT(s.r.omega(last, 0), 3e3);
    const double phi0 = 540000.3, phi1 = 20.0 * s.r.theta(last, 0) + phi0, split = 2.0 * kPi * 0.6;
    const auto below = [&](double phi) { return std::floor(phi / (2.0 * kPi)) + std::floor((phi - split) / (2.0 * kPi)); };
    const long boundaries = static_cast<long>(below(phi1) - below(phi0));
    ASSERT_GT(boundaries, 500);
    long switches = 0, instant = 0;
    for (std::size_t i = 0; i < s.r.events.size(); ++i) {
      if (s.r.events[i].graze) continue;
      ++switches;
      if (i > 0 && s.r.events[i].t - s.r.events[i - 1].t < 1e-9) ++instant;  // a switch back at once
    }
    EXPECT_EQ(instant, 0);
    EXPECT_EQ(switches, boundaries);
  }
}

// Undamped, unloaded, frequency phase: kinetic + strain energy is constant between switches and
// jumps by ½ (k_after − k_before)(x ∓ b)² at each one (the parametric work of the stiffness change;
// 0 while the teeth are apart). Without backlash (b = 0) and with a clearance the pair crosses
// (elastic impacts: no damper, so contact changes conserve the energy).
TEST(MeshStiffness, EnergyJumpsByTheParametricWorkAtEverySwitch) {
  for (const double backlash : {0.0, 3e-6})
  for (const char* solver : {"cvode", "arkode"}) {
  SCOPED_TRACE(std::string(solver) + (backlash > 0 ? " with backlash" : ""));
  Pair p;
  p.solver = solver;
  const double f = 0.37 * p.wn() / (2.0 * kPi), cr = 1.55, eps = 0.4, b = 0.5 * backlash;
  std::ostringstream mt;
  mt.precision(17);
  if (backlash > 0) mt << "backlash = " << backlash << "\n";
  mt << "mesh_phase = \"frequency\"\nmesh_frequency = " << f << "\n[mesh.stiffness_variation]\nkind = \"rectangular\"\ncontact_ratio = " << cr
     << "\namplitude = " << eps << "\n";
  p.mesh_tables = mt.str();
  p.x0 = b + 2e-6;
  p.t_end = 12.0 / f;
  p.dt = 0.01 / f;
  p.rtol = 1e-13;
  const Solved s = solve_pair(p);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(s.r.law_columns.begin(), s.r.law_columns.end(), name);
    EXPECT_NE(it, s.r.law_columns.end()) << name;
    return static_cast<Eigen::Index>(it - s.r.law_columns.begin());
  };
  const Eigen::Index kcol = column("mesh_stiffness_main_N_m"), ccol = backlash > 0 ? column("mesh_contact_main") : -1;
  // The spring's stretch x ∓ b on the flank in contact (+1 drive, −1 back), 0 apart.
  const auto stretch = [&](double x, int contact) { return contact > 0 ? x - b : contact < 0 ? x + b : 0.0; };
  const double kd = p.k * (1 + eps * (2 - cr)), ks = p.k * (1 - eps * (cr - 1));
  auto energy = [&](Eigen::Index i) {
    const int c = ccol < 0 ? 1 : static_cast<int>(s.r.law_outputs(i, ccol));
    const double u = stretch(s.r.mesh_deflection(i, 0), c), k = s.r.law_outputs(i, kcol);
    return 0.5 * (p.jp * std::pow(s.r.omega(i, 0), 2) + p.jw * std::pow(s.r.omega(i, 1), 2)) + 0.5 * k * u * u;
  };
  // The switches as the event log has them: time, deflection, modes before and after.
  double predicted = 0.5 * kd * 4e-12, worst = 0.0;
  std::size_t ev = 0, switches = 0, contact_changes = 0;
  const double e0 = predicted;
  for (Eigen::Index i = 0; i < s.r.t.size(); ++i) {
    while (ev < s.r.events.size() && s.r.events[ev].t <= s.r.t[i]) {
      const ModeEvent& e = s.r.events[ev++];
      if (e.graze) continue;
      const auto* law = dynamic_cast<const GearMeshLaw*>(s.co.elems[e.element].law.get());
      if (GearMeshLaw::contact(e.from) != GearMeshLaw::contact(e.to)) {
        ++contact_changes;  // no damper: an impact or a separation does no work
        continue;
      }
      ++switches;
      const double kf = law->stiffness(e.from, 0.0), kt = law->stiffness(e.to, 0.0);
      EXPECT_TRUE((kf == kd && kt == ks) || (kf == ks && kt == kd));
      const double u = stretch(e.deflection, GearMeshLaw::contact(e.from));
      predicted += 0.5 * (kt - kf) * u * u;
    }
    // A sample exactly at a switch time carries the stiffness before it: skip those.
    if (ev > 0 && s.r.events[ev - 1].t == s.r.t[i]) continue;
    worst = std::max(worst, std::abs(energy(i) - predicted) / e0);
  }
  EXPECT_EQ(switches, 23u);  // 12 periods: 2 switches each, the one at t_end not taken
  if (backlash > 0) {
    EXPECT_GT(contact_changes, 4u);  // the teeth part and meet again
  }
  // CVODE's BDF drifts on the undamped oscillation itself (see the monodromy test).
  EXPECT_LT(worst, std::string(solver) == "cvode" ? 1e-7 : 1e-8);
  RecordProperty(std::string(solver) + (backlash > 0 ? "_backlash" : "") + "_energy_error", sci(worst));
  }
}

// A transmission error against a very stiff mesh and a heavy pinion: the wheel follows the
// imposed error, δ = rb_p θ_p − rb_w θ_w → e(φ), up to the slow excitation's tiny dynamics.
TEST(TransmissionError, AStiffMeshMakesTheWheelFollowTheImposedError) {
  Pair p;
  p.jp = 10.0;  // heavy pinion: it barely moves
  p.k = 1e12;
  p.c = 2.0 * 0.2 * std::sqrt(p.k * p.me());
  const double f = 50.0, e1 = 5e-6;
  std::ostringstream mt;
  mt.precision(17);
  mt << "mesh_phase = \"frequency\"\nmesh_frequency = " << f << "\n[mesh.transmission_error]\nharmonics = [[1, \"5 um\", 0], [3, \"1 um\", 1.0]]\n";
  p.mesh_tables = mt.str();
  p.x0 = e1 + 1e-6 * std::cos(1.0);  // start on the error: x = δ − e(0) = 0
  p.t_end = 0.04;
  p.dt = 1e-5;
  p.rtol = 1e-10;
  const Solved s = solve_pair(p);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < s.r.t.size(); ++i) {
    const double phi = 2.0 * kPi * f * s.r.t[i];
    const double e = e1 * std::cos(phi) + 1e-6 * std::cos(3.0 * phi + 1.0);
    worst = std::max(worst, std::abs(s.r.mesh_deflection(i, 0) - e) / e1);
    EXPECT_NEAR(s.r.law_outputs(i, 0), e, 1e-15 * e1);  // the transmission_error column
  }
  EXPECT_LT(worst, 1e-3);
  RecordProperty("delta_minus_e_relative", sci(worst));
}

// Rest and quasi-static placement under angle phase with a transmission error and backlash: the
// edge x = δ − e(z θ_p) = ±b moves with the pinion angle the placement sets, so the placement is a
// fixed point. At rest the teeth touch with zero force; quasi-static, the mesh force is the static
// load Coordinates::quasi_static_loads gives (its rigid-body acceleration share).
TEST(TransmissionError, PlacementPutsTheTeethOnTheErrorShiftedFlank) {
  for (const char* state : {"rest", "quasi-static"}) {
    SCOPED_TRACE(state);
    Pair p;
    p.extra_mesh = "teeth_pinion = 20\nteeth_wheel = 40\nmodule = \"3 mm\"\nbacklash = \"0.1 mm\"\n";
    p.mesh_tables = "[mesh.transmission_error]\nharmonics = [[1, \"20 um\", 0.4], [2, \"5 um\", 1.0]]\n";
    p.tp = 30.0;
    std::string toml = p.toml();
    const std::string key = "initial_state = \"deflections\"";
    toml.replace(toml.find(key), std::string::npos, std::string("initial_state = \"") + state + "\"\n");
    const Model m = load_model_string(toml, "pair.toml");
    const Coordinates co = Coordinates::from_model(m);
    const Eigen::VectorXd x0 = co.initial_state(m, m.simulation);
    const auto& law = dynamic_cast<const GearMeshLaw&>(*co.elems[0].law);
    const ElementState s = element_state(co, 0, 0.0, x0.data(), law.initial_mode(element_state(co, 0, 0.0, x0.data())));
    const double theta_p = co.Psi.row(0).dot(x0.head(static_cast<Eigen::Index>(co.n)));
    const double phi = 20.0 * theta_p;
    const double e = 20e-6 * std::cos(phi + 0.4) + 5e-6 * std::cos(2.0 * phi + 1.0);
    const double x = s.deflection - e;  // the law's own x, written out here
    const double F = std::string(state) == "rest" ? 0.0 : co.quasi_static_loads(LoadSet(m).evaluate(0.0))[0];
    EXPECT_NE(theta_p, 0.0);  // the placement turned the pinion: the fixed point matters
    EXPECT_NEAR(x - 0.5e-4, F / p.k, 1e-12 * 0.5e-4);
    EXPECT_NEAR(law.load(s), F, 1e-9 * std::max(1.0, std::abs(F)));
  }
}

// The law's tangent against central differences of its load, for every dependence a Jacobian
// needs: deflection, rate, the reference angle and its rate (angle phase), time (frequency phase).
TEST(MeshLawTangent, MatchesFiniteDifferencesUnderEitherPhase) {
  for (bool angle : {true, false}) {
    SCOPED_TRACE(angle ? "angle phase" : "frequency phase");
    MeshLawSpec sp;
    sp.stiffness = 2e8;
    sp.damping = 900.0;
    sp.clearance = true;
    sp.backlash = 80e-6;
    sp.phase = angle ? MeshLawSpec::Phase::Angle : MeshLawSpec::Phase::Frequency;
    sp.teeth_pinion = 18;
    sp.mesh_frequency_hz = 1500.0;
    sp.phase_offset = 0.3;
    sp.variation = MeshLawSpec::Stiffness::Fourier;
    sp.stiffness_harmonics = {{1, 0.2, 0.1}, {2, 0.05, 1.2}};
    sp.transmission_error = {{1, 4e-6, 0.7}, {3, 1e-6, -0.4}};
    const GearMeshLaw law(sp);
    ElementState s;
    s.deflection = 95e-6;
    s.rate = 0.03;
    s.t = 1.3e-3;
    s.phase = 12.345;
    s.phase_rate = 150.0;
    s.mode = GearMeshLaw::kDrive;
    const Tangent d = law.tangent(s);
    auto fd = [&](double ElementState::*field, double h) {
      ElementState a = s, b = s;
      a.*field -= h;
      b.*field += h;
      return (law.load(b) - law.load(a)) / (2 * h);
    };
    EXPECT_NEAR(d.d_deflection, fd(&ElementState::deflection, 1e-9), 1e-6 * std::abs(d.d_deflection));
    EXPECT_NEAR(d.d_rate, fd(&ElementState::rate, 1e-6), 1e-6 * std::abs(d.d_rate));
    if (angle) {
      const double dp = fd(&ElementState::phase, 1e-7), dr = fd(&ElementState::phase_rate, 1e-3);
      EXPECT_NEAR(d.d_phase, dp, 1e-5 * std::abs(dp));
      EXPECT_NEAR(d.d_phase_rate, dr, 1e-5 * std::abs(dr));
      EXPECT_EQ(d.d_time, 0.0);
    } else {
      const double dt = fd(&ElementState::t, 1e-10);
      EXPECT_NEAR(d.d_time, dt, 1e-5 * std::abs(dt));
      EXPECT_EQ(d.d_phase, 0.0);
    }
  }
}

// The contact ratio from the tooth geometry: ε_α of 18/34 teeth, module 3, 20°, h_a = 1 is 1.6052.
TEST(MeshStiffness, GeometricContactRatioOfThePaperPair) {
  const Model m = load_model_file(kData + "/paper2022_mesh_stiffness.toml");
  const auto* law = dynamic_cast<const GearMeshLaw*>(m.meshes[0].law.get());
  ASSERT_NE(law, nullptr);
  // Independent arithmetic: r = z m/2, r_a = r + m, r_b = r cos α, a = r1 + r2.
  const double mm = 3e-3, al = 20.0 * kPi / 180.0, r1 = 27e-3, r2 = 51e-3;
  const double eps = (std::sqrt(std::pow(r1 + mm, 2) - std::pow(r1 * std::cos(al), 2)) +
                      std::sqrt(std::pow(r2 + mm, 2) - std::pow(r2 * std::cos(al), 2)) - (r1 + r2) * std::sin(al)) /
                     (kPi * mm * std::cos(al));
  EXPECT_NEAR(law->spec().contact_ratio, eps, 1e-12);
  EXPECT_NEAR(law->spec().contact_ratio, 1.60517, 1e-5);
  const auto lv = law->rectangular_levels();
  EXPECT_NEAR(lv[1] / law->spec().stiffness, 0.688, 1e-3);  // ISO 6336-1 single pair: 1/(0.75 ε + 0.25)
}

// The bundled run-up with backlash and a rectangular stiffness under angle phase: CVODE and
// ARKODE before the first separation (at 0.526 s), every stiffness switch a
// located root in both.
TEST(MeshStiffnessPaper, CvodeAndArkodeAgreeBeforeTheFirstSeparation) {
  const Model m = load_model_file(kData + "/paper2022_mesh_stiffness.toml", {{"simulation.t_end", "0.2"}});
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const Response cv = make_solver(SolverKind::Cvode)->solve(m, co, req);
  const Response ak = make_solver(SolverKind::Arkode)->solve(m, co, req);
  EXPECT_EQ(cv.stats.events, ak.stats.events);
  EXPECT_GT(cv.stats.events, 100);
  for (const ModeEvent& e : cv.events) EXPECT_EQ(GearMeshLaw::contact(e.to), 1) << e.t;  // no separation yet
  double diff = 0.0, peak = 0.0;
  for (Eigen::Index i = 0; i < cv.t.size(); ++i) {
    diff = std::max(diff, std::abs(cv.mesh_force(i, 0) - ak.mesh_force(i, 0)));
    peak = std::max(peak, std::abs(cv.mesh_force(i, 0)));
  }
  EXPECT_LT(diff / peak, 1e-6);
  RecordProperty("mesh_force_relative", sci(diff / peak));
}

}  // namespace
}  // namespace geardyn
