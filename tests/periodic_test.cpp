// Periodic orbits by shooting (periodic.hpp), against independent answers: the FRF's complex
// amplitude for a linear model, a long transient's converged end for the forced backlash pair.
#include <gtest/gtest.h>

#include "test_text.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <sstream>
#include <iomanip>

#include "geardyn/error.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

const std::string kPair = std::string(GEARDYN_DATA_DIR) + "/gear_pair_backlash.toml";

using test::sci;

using test::slurp;

// The bundled Kahraman-Singh pair without its clearance: a linear pair under T_m + T_a sin(Ωt).
std::string linear_pair() {
  std::string t = slurp(kPair);
  for (const char* key : {"\nbacklash = \"100 um\"", "\ndamping_in_clearance = true"}) {
    const std::size_t at = t.find(key);
    t.erase(at, t.find('\n', at + 1) - at);
  }
  return t;
}

TEST(ExcitationPeriod, IsTheCommonPeriodOfTheHarmonics) {
  const Model m = load_model_string(linear_pair(), "pair.toml");
  const Coordinates co = Coordinates::from_model(m);
  EXPECT_NEAR(excitation_period(m, co), 1.0 / 1921.78, 1e-18);
  // A second harmonic at 3/2 of the first: the common period is two of the first's cycles.
  const Model m2 = load_model_string(linear_pair() + "\n[[torque]]\nrotor = \"wheel\"\namplitude = \"1 N*m\"\nfrequency = \"2882.67 Hz\"\n", "p2.toml");
  EXPECT_NEAR(excitation_period(m2, Coordinates::from_model(m2)), 2.0 / 1921.78, 1e-15);
}

TEST(ExcitationPeriod, RefusesWhatIsNotPeriodicInTime) {
  auto refuses = [](const std::string& text, const std::string& what) {
    const Model m = load_model_string(text, "x.toml");
    try {
      excitation_period(m, Coordinates::from_model(m));
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  };
  refuses(linear_pair() + "\n[[torque]]\nrotor = \"wheel\"\namplitude = \"1 N*m\"\nfrequency = \"2717.8 Hz\"\n", "no common period");
  std::string still = linear_pair();
  still.erase(still.find("amplitude = \"60 N*m\""), std::string("amplitude = \"60 N*m\"").size());
  still.erase(still.find("frequency = \"1921.78 Hz\""), std::string("frequency = \"1921.78 Hz\"").size());
  refuses(still, "nothing in the model is periodic");
  refuses(slurp(std::string(GEARDYN_DATA_DIR) + "/paper2022.toml"), "torque schedule changes at t = 2");
}

// Linear pair, harmonic torque: the orbit's mesh force is the static force plus the FRF's
// complex amplitude, F(t) = F_m + Im(H(Ω)·T_a·e^{iΩt}).
TEST(Periodic, LinearOrbitIsTheFrfAmplitude) {
  const Model m = load_model_string(linear_pair(), "pair.toml");
  const Coordinates co = Coordinates::from_model(m);
  const PeriodicOrbit orb = find_periodic(m, co, PeriodicOptions{});
  EXPECT_LE(orb.newton_iterations, 2);
  const double Om = 2.0 * M_PI * 1921.78;
  const std::complex<double> H = frf_direct(m, co, 0, Om)[0];
  double d = 0.0;
  for (Eigen::Index i = 0; i < orb.orbit.t.size(); ++i) {
    const double F = 500.0 + (H * 60.0 * std::exp(std::complex<double>(0.0, Om * orb.orbit.t[i]))).imag();
    d = std::max(d, std::abs(orb.orbit.mesh_force(i, 0) - F));
  }
  EXPECT_LT(d / (std::abs(H) * 60.0), 1e-10);
  EXPECT_TRUE(orb.stable);
  EXPECT_EQ(orb.regime[0], ImpactRegime::None);
  RecordProperty("orbit_vs_frf_relative", sci(d / (std::abs(H) * 60.0)));
}

// The forced backlash pair in each impact regime: Newton from a short transient (3 periods)
// lands on the state a long exact run (400 periods) settles to, at the same phase.
TEST(Periodic, BacklashOrbitIsTheEndOfALongRunInEveryRegime) {
  struct Case {
    const char* amplitude;
    const char* frequency;
    ImpactRegime regime;
  };
  for (const Case& c : {Case{"20 N*m", "3500 Hz", ImpactRegime::None}, Case{"20 N*m", "1500 Hz", ImpactRegime::SingleSided},
                        Case{"90 N*m", "1500 Hz", ImpactRegime::DoubleSided}}) {
    const Model m = load_model_file(kPair, {{"torque.0.amplitude", c.amplitude}, {"torque.0.frequency", c.frequency}});
    const Coordinates co = Coordinates::from_model(m);
    PeriodicOptions o;
    o.transient_periods = 3;
    const PeriodicOrbit orb = find_periodic(m, co, o);
    EXPECT_TRUE(orb.stable) << c.frequency;
    EXPECT_EQ(orb.regime[0], c.regime) << c.frequency;
    SimulationSettings s = m.simulation;
    s.t_end = 400 * orb.period_s;
    s.dt = orb.period_s;
    SolveRequest req = SolveRequest::make(m, co, s);
    req.outputs.extrema = false;
    const Eigen::VectorXd end = make_solver(SolverKind::Exact)->solve(m, co, req).final_state;
    double d = 0.0, ref = 0.0;
    for (const Eigen::Index j : orb.coordinates) {
      d = std::max(d, std::abs(orb.x0[j] - end[j]));
      ref = std::max(ref, std::abs(end[j]));
    }
    EXPECT_LT(d / ref, 1e-8) << c.frequency;
    RecordProperty(std::string("orbit_vs_long_run_") + regime_name(c.regime), sci(d / ref));
    RecordProperty(std::string("max_abs_multiplier_") + regime_name(c.regime), sci(orb.max_abs_multiplier));
  }
}

// The exact monodromy (products of exponentials and saltation matrices) on a double-sided orbit
// whose mesh damper acts only in contact, so that the field jumps at every impact and separation:
// against central differences of independent runs, and Liouville's formula. There
// det S = (nᵀf⁺)/(nᵀf⁻) = 1 (the guard's rate δ̇ is continuous), so
// log det M = ∫ tr A dt = −ĉ · (time in contact), ĉ = tr Ĉ over the elastic modes in contact (the mesh damper
// is the pair's only damper; apart it is off).
TEST(Periodic, ExactMonodromyMatchesDifferencesAndLiouville) {
  const Model m = load_model_file(kPair, {{"torque.0.amplitude", "90 N*m"}, {"torque.0.frequency", "1500 Hz"},
                                          {"mesh.main.damping_in_clearance", "false"}});
  const Coordinates co = Coordinates::from_model(m);
  PeriodicOptions o;
  o.transient_periods = 200;
  const PeriodicOrbit orb = find_periodic(m, co, o);
  ASSERT_EQ(orb.monodromy_method, "exact_propagator");
  ASSERT_EQ(orb.regime[0], ImpactRegime::DoubleSided);
  SimulationSettings s = m.simulation;
  s.t_end = s.dt = orb.period_s;
  const Eigen::Index N = static_cast<Eigen::Index>(orb.coordinates.size());
  Eigen::MatrixXd fd(N, N);
  for (Eigen::Index j = 0; j < N; ++j) {
    const Eigen::Index c = orb.coordinates[static_cast<std::size_t>(j)];
    const double h = 1e-6 * std::abs(orb.x0[c]);  // the orbit's own size in this coordinate
    Eigen::VectorXd xp = orb.x0, xm = orb.x0;
    xp[c] += h;
    xm[c] -= h;
    SolveRequest rp = SolveRequest::make(m, co, s, xp), rm = SolveRequest::make(m, co, s, xm);
    rp.outputs.extrema = rm.outputs.extrema = false;
    const Eigen::VectorXd ep = make_solver(SolverKind::Exact)->solve(m, co, rp).final_state,
                          em = make_solver(SolverKind::Exact)->solve(m, co, rm).final_state;
    for (Eigen::Index i = 0; i < N; ++i) fd(i, j) = (ep[orb.coordinates[static_cast<std::size_t>(i)]] - em[orb.coordinates[static_cast<std::size_t>(i)]]) / (2 * h);
  }
  const double dfd = (orb.monodromy - fd).cwiseAbs().maxCoeff() / orb.monodromy.cwiseAbs().maxCoeff();
  EXPECT_LT(dfd, 1e-6);
  // Liouville: the time in contact from the orbit's own events.
  const std::size_t mesh = co.mesh_rows[0];
  double contact = 0.0, t0 = 0.0;
  int mode = orb.orbit.initial_modes[mesh];
  for (const ModeEvent& e : orb.orbit.events) {
    if (e.element != mesh || e.graze) continue;
    if (GearMeshLaw::contact_state(mode) != GearMeshLaw::kApart) contact += e.t - t0;
    t0 = e.t;
    mode = e.to;
  }
  if (GearMeshLaw::contact_state(mode) != GearMeshLaw::kApart) contact += orb.period_s - t0;
  double chat = 0.0;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(co.n); ++j)
    if (!co.rigid[static_cast<std::size_t>(j)]) chat += co.Chat(j, j);  // the mesh damper is the only one
  const double liouville = std::abs(std::log(orb.monodromy.determinant()) + chat * contact);
  EXPECT_LT(liouville, 1e-10);
  RecordProperty("exact_vs_differences", sci(dfd));
  RecordProperty("liouville_log_det_error", sci(liouville));
  RecordProperty("time_in_contact_share", sci(contact / orb.period_s));
}

// A rectangular stiffness under frequency phase and no load: the rest state is the orbit, and the
// monodromy is the closed-form product of the two levels' flows (damped oscillators), in the
// elastic mode's coordinates q̈ = −ω²(k/k_m) q − ĉ q̇: double pair k_m(1 + ε(2 − c_r)) for the share c_r − 1 of
// the cycle, then single pair k_m(1 − ε(c_r − 1)).
TEST(Periodic, RectangularStiffnessMonodromyIsTheProductOfExponentials) {
  const double f = 1000.0, cr = 1.6, eps = 0.3;
  std::string text = linear_pair();
  const std::string key = "damping_ratio = 0.05";
  text.insert(text.find(key) + key.size(), "\nmesh_phase = \"frequency\"\nmesh_frequency = \"1000 Hz\"");
  text += "\n[mesh.stiffness_variation]\nkind = \"rectangular\"\ncontact_ratio = 1.6\namplitude = 0.3\n";
  const Model m = load_model_string(text, "rect.toml", {{"torque.0.value", "0"}, {"torque.0.amplitude", "0"}, {"torque.1.value", "0"}});
  const Coordinates co = Coordinates::from_model(m);
  const PeriodicOrbit orb = find_periodic(m, co, PeriodicOptions{});
  EXPECT_EQ(orb.monodromy_method, "exact_propagator");
  EXPECT_NEAR(orb.period_s, 1.0 / f, 1e-18);
  EXPECT_EQ(orb.newton_iterations, 0);  // P(0) = 0
  ASSERT_EQ(orb.coordinates.size(), 2u);
  const Eigen::Index e = orb.coordinates[0];
  // exp(A t) of q̈ = −w² q − c q̇ in closed form (an under-damped oscillator).
  auto flow = [&](double k_rel, double t) {
    const double w2 = co.omega2[e] * k_rel, a = co.Chat(e, e) / 2.0, wd = std::sqrt(w2 - a * a);
    const double ex = std::exp(-a * t), cs = std::cos(wd * t), sn = std::sin(wd * t);
    Eigen::Matrix2d E;
    E << cs + a / wd * sn, sn / wd, -w2 / wd * sn, cs - a / wd * sn;
    return Eigen::Matrix2d(ex * E);
  };
  const double T = 1.0 / f;
  const Eigen::Matrix2d M = flow(1.0 - eps * (cr - 1.0), (2.0 - cr) * T) * flow(1.0 + eps * (2.0 - cr), (cr - 1.0) * T);
  const double d = (orb.monodromy - M).cwiseAbs().maxCoeff() / M.cwiseAbs().maxCoeff();
  EXPECT_LT(d, 1e-10);
  RecordProperty("monodromy_vs_closed_form", sci(d));
}

// A smooth time-varying stiffness (Fourier, frequency phase; CVODE) without damping or load: the
// rest state is the orbit (Newton: none), and the monodromy of the undamped pair is symplectic,
// det M = 1 (Liouville, tr A = 0), with multipliers on the unit circle away from the parametric
// resonance at twice the natural frequency. By CVODES sensitivities and by differences.
TEST(Periodic, RestOrbitOfAFourierStiffnessBySensitivitiesAndDifferences) {
  std::string text = linear_pair();
  const std::string key = "damping_ratio = 0.05";
  text.replace(text.find(key), key.size(), "damping_ratio = 0\nmesh_phase = \"frequency\"\nmesh_frequency = \"3000 Hz\"");
  text += "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.1, 0]]\n";
  const Model m = load_model_string(text, "fourier.toml", {{"torque.0.value", "0"}, {"torque.0.amplitude", "0"}, {"torque.1.value", "0"},
                                                             {"simulation.rtol", "1e-12"}});
  const Coordinates co = Coordinates::from_model(m);
  for (const bool fd : {false, true}) {
    PeriodicOptions o;
    o.finite_differences = fd;
    const PeriodicOrbit orb = find_periodic(m, co, o);
    EXPECT_EQ(orb.monodromy_method, fd ? "finite_differences" : "cvodes_sensitivities");
    EXPECT_EQ(orb.solver, SolverKind::Cvode);
    EXPECT_EQ(orb.newton_iterations, 0);
    ASSERT_TRUE(orb.monodromy.allFinite());
    EXPECT_NEAR(orb.monodromy.determinant(), 1.0, 1e-6);
    EXPECT_NEAR(orb.max_abs_multiplier, 1.0, 1e-6);
    RecordProperty(std::string("det_minus_one_") + orb.monodromy_method, sci(orb.monodromy.determinant() - 1.0));
  }
}

// A forced, impacting orbit under a smooth time-varying stiffness: the backlash pair with a Fourier
// stiffness at the forcing frequency and its damper only in contact (the field jumps at every
// impact). CVODES's monodromy (sensitivities re-initialised through the saltation matrices) against
// central differences of independent runs; both Newton solves land on the same orbit.
TEST(Periodic, ImpactingFourierOrbitBySensitivitiesMatchesDifferences) {
  std::string text = slurp(kPair);
  const std::string key = "damping_ratio = 0.05";
  text.replace(text.find(key), key.size(), "damping_ratio = 0.05\nmesh_phase = \"frequency\"\nmesh_frequency = \"1500 Hz\"");
  text += "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.1, 0], [2, 0.03, 1.0]]\n";
  const Model m = load_model_string(text, "impacting.toml", {{"torque.0.amplitude", "90 N*m"}, {"torque.0.frequency", "1500 Hz"},
                                                               {"mesh.main.damping_in_clearance", "false"}, {"simulation.rtol", "1e-11"}});
  const Coordinates co = Coordinates::from_model(m);
  PeriodicOptions o;
  o.transient_periods = 100;
  const PeriodicOrbit sens = find_periodic(m, co, o);
  ASSERT_EQ(sens.monodromy_method, "cvodes_sensitivities");
  EXPECT_NE(sens.regime[0], ImpactRegime::None);
  o.finite_differences = true;
  const PeriodicOrbit fd = find_periodic(m, co, o);
  const double dm = (sens.monodromy - fd.monodromy).cwiseAbs().maxCoeff() / fd.monodromy.cwiseAbs().maxCoeff();
  double dx = 0.0, ref = 0.0;
  for (const Eigen::Index j : sens.coordinates) {
    dx = std::max(dx, std::abs(sens.x0[j] - fd.x0[j]));
    ref = std::max(ref, std::abs(fd.x0[j]));
  }
  EXPECT_LT(dm, 1e-5);
  EXPECT_LT(dx / ref, 1e-8);
  EXPECT_NEAR(sens.max_abs_multiplier, fd.max_abs_multiplier, 1e-5);
  RecordProperty("cvodes_vs_differences_monodromy", sci(dm));
  RecordProperty("orbit_difference", sci(dx / ref));
  RecordProperty("max_abs_multiplier", sci(sens.max_abs_multiplier));
  RecordProperty("regime", regime_name(sens.regime[0]));
  RecordProperty("newton_iterations", std::to_string(sens.newton_iterations) + " vs " + std::to_string(fd.newton_iterations));
}

// Mathieu: the undamped pair with k = k_m(1 + ε cos Ωt) obeys q̈ + ω_n²(1 + ε cos Ωt) q = 0, i.e.
// y'' + (a − 2q cos 2τ) y = 0 with τ = Ωt/2, a = 4ω_n²/Ω², q = −εa/2. The first instability tongue
// (Ω ≈ 2ω_n) lies between a = b_1(q) and a = a_1(q), the characteristic values of the solutions of
// period 2π, computed here from Hill's tridiagonal matrices (DLMF 28.6: diagonal (2m+1)², the
// first entry 1 ± q, off-diagonal q). On the Floquet side the boundary is tr M = −2 (a multiplier
// at −1). Both boundaries agree to 1e-6 relative in Ω.
double hill_first(double q, double sign) {  // a_1 (sign +1) or b_1 (sign −1)
  const int N = 30;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(N, N);
  for (int m = 0; m < N; ++m) {
    T(m, m) = (2.0 * m + 1) * (2.0 * m + 1);
    if (m + 1 < N) T(m, m + 1) = T(m + 1, m) = q;
  }
  T(0, 0) += sign * q;
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

// The root of f on [lo, hi] (a sign change) by bisection to `rel` relative.
template <class F>
double bisect(F&& f, double lo, double hi, double rel) {
  double flo = f(lo);
  while (hi - lo > rel * hi) {
    const double mid = 0.5 * (lo + hi), fm = f(mid);
    if ((fm < 0) == (flo < 0)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

TEST(Periodic, MathieuTongueBoundariesFromTheHillMatrix) {
  const double eps = 0.2;
  std::string text = linear_pair();
  const std::string key = "damping_ratio = 0.05";
  text.replace(text.find(key), key.size(), "damping_ratio = 0\nmesh_phase = \"frequency\"\nmesh_frequency = \"3000 Hz\"");
  text += "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.2, 0]]\n";
  auto trace = [&](double omega) {  // tr M at Ω (rad/s)
    char f[40];
    std::snprintf(f, sizeof f, "%.17g", omega / (2.0 * M_PI));
    const Model m = load_model_string(text, "mathieu.toml", {{"torque.0.value", "0"}, {"torque.0.amplitude", "0"}, {"torque.1.value", "0"},
                                                               {"simulation.rtol", "1e-12"}, {"mesh.main.mesh_frequency", f}});
    const Coordinates co = Coordinates::from_model(m);
    return find_periodic(m, co, PeriodicOptions{}).monodromy.trace();
  };
  const Model m0 = load_model_string(text, "mathieu.toml");
  const Coordinates c0 = Coordinates::from_model(m0);
  double wn = 0.0;
  for (Eigen::Index j = 0; j < c0.omega.size(); ++j) wn = std::max(wn, c0.omega[j]);
  // Hill: a(Ω) = characteristic value at q(Ω), for both boundaries.
  auto hill = [&](double sign) {
    return bisect([&](double om) {
      const double a = 4.0 * wn * wn / (om * om);
      return a - hill_first(-eps * a / 2.0, sign);
    }, 1.8 * wn, 2.3 * wn, 1e-13);
  };
  const double h_lo = std::min(hill(+1.0), hill(-1.0)), h_hi = std::max(hill(+1.0), hill(-1.0));
  const double f_lo = bisect([&](double om) { return trace(om) + 2.0; }, 1.8 * wn, 0.5 * (h_lo + h_hi), 1e-9);
  const double f_hi = bisect([&](double om) { return trace(om) + 2.0; }, 0.5 * (h_lo + h_hi), 2.3 * wn, 1e-9);
  EXPECT_NEAR(f_lo / h_lo, 1.0, 1e-6);
  EXPECT_NEAR(f_hi / h_hi, 1.0, 1e-6);
  RecordProperty("lower_boundary_relative", sci(f_lo / h_lo - 1.0));
  RecordProperty("upper_boundary_relative", sci(f_hi / h_hi - 1.0));
  RecordProperty("tongue_omega_over_wn", sci(h_lo / wn) + " .. " + sci(h_hi / wn));
}

}  // namespace
}  // namespace geardyn
