// Periodic orbits by shooting (periodic.hpp), against independent answers: the FRF's complex
// amplitude for a linear model, a long transient's converged end for the forced backlash pair.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "geardyn/error.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

const std::string kPair = std::string(GEARDYN_DATA_DIR) + "/gear_pair_backlash.toml";

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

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

}  // namespace
}  // namespace geardyn
