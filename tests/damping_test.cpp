// Damping models (damping.hpp): each reproduces what it promises, checked against what the test
// computes itself — the ratios asked for, the modal solver's classical damping, the closed-form
// complex-stiffness receptance, a physical-coordinate complex solve, an undamped rigid-body spin.
#include "geardyn/damping.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;
const std::string kPaper = kData + "/paper2022.toml";
using cd = std::complex<double>;

Model paper(std::vector<Override> o) { return load_model_file(kPaper, o); }

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

std::string error_of(const std::string& file, const std::vector<Override>& o) {
  try {
    load_model_file(file, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Two rotors (0.01 and 0.03 kg·m²) on a 1000 N·m/rad shaft, spinning at 100 rad/s, twisted by
// opposite 1 N·m, 30 Hz torques (no net torque on the spin).
const char* kPair = R"(
[[torque]]
rotor = "a"
amplitude = 1.0
frequency = "30 Hz"
[[torque]]
rotor = "b"
amplitude = 1.0
frequency = "30 Hz"
phase = "180 deg"
[[rotor]]
name = "a"
inertia = 0.01
[[rotor]]
name = "b"
inertia = 0.03
[[shaft]]
name = "s"
from = "a"
to = "b"
stiffness = 1000
damping = 0.05
[simulation]
t_end = 1.0
dt = 1e-3
initial_speed = { a = 100.0, b = 100.0 }
)";

TEST(Damping, RayleighFittedToTwoModesReproducesTheirRatiosExactly) {
  const Model m = paper({{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 4]"}, {"damping.ratios", "[0.01, 0.05]"}});
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_NEAR(a.damping_ratio[1], 0.01, 1e-14);
  EXPECT_NEAR(a.damping_ratio[3], 0.05, 1e-14);
  EXPECT_LT(a.non_proportionality_index, 1e-9);  // C = αM_e + βK is proportional
  const DampingSpec s = damping_spec(m);
  EXPECT_NEAR(a.damping_ratio[2], s.alpha / (2 * a.omega_rad_s[2]) + s.beta * a.omega_rad_s[2] / 2, 1e-14);
}

TEST(Damping, RayleighFittedToTheElementDampersMatchesTheirModalRatios) {
  const ModalAnalysis ref = analyze_modes(paper({}));
  const ModalAnalysis a = analyze_modes(paper({{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 3]"}}));
  EXPECT_NEAR(a.damping_ratio[1] / ref.damping_ratio[1], 1.0, 1e-12);
  EXPECT_NEAR(a.damping_ratio[2] / ref.damping_ratio[2], 1.0, 1e-12);
  // The mesh mode is not fitted: it gets what the two lowest imply, not the element dampers' 0.100.
  EXPECT_GT(std::abs(a.damping_ratio[3] - ref.damping_ratio[3]), 0.01);
}

TEST(Damping, WithoutCoefficientsRayleighAndModalTakeTheTwoLowestElasticModesElementRatios) {
  const ModalAnalysis ref = analyze_modes(paper({}));
  const ModalAnalysis r = analyze_modes(paper({{"damping.model", "rayleigh"}}));
  EXPECT_NEAR(r.damping_ratio[1] / ref.damping_ratio[1], 1.0, 1e-12);
  EXPECT_NEAR(r.damping_ratio[2] / ref.damping_ratio[2], 1.0, 1e-12);
  const ModalAnalysis u = analyze_modes(paper({{"damping.model", "modal"}}));
  const double mean = 0.5 * (ref.damping_ratio[1] + ref.damping_ratio[2]);
  for (int j = 1; j < 4; ++j) EXPECT_NEAR(u.damping_ratio[j] / mean, 1.0, 1e-12) << j;
}

TEST(Damping, RayleighLeastSquaresRecoversCoefficientsFromConsistentRatios) {
  const double alpha = 3.0, beta = 2e-6;
  const ModalAnalysis modes = analyze_modes(paper({}));
  std::string ratios = "[";
  for (int j = 1; j < 4; ++j) {
    const double w = modes.omega_rad_s[j];
    ratios += (j > 1 ? ", " : "") + std::to_string(alpha / (2 * w) + beta * w / 2);
  }
  ratios += "]";
  // std::to_string keeps 6 decimals: the recovered values carry that rounding only.
  const DampingSpec s = damping_spec(paper({{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 3, 4]"}, {"damping.ratios", ratios}}));
  EXPECT_NEAR(s.alpha / alpha, 1.0, 2e-3);
  EXPECT_NEAR(s.beta / beta, 1.0, 2e-3);
  const auto exact = rayleigh_fit({modes.omega_rad_s[1], modes.omega_rad_s[2], modes.omega_rad_s[3]},
                                  {alpha / (2 * modes.omega_rad_s[1]) + beta * modes.omega_rad_s[1] / 2,
                                   alpha / (2 * modes.omega_rad_s[2]) + beta * modes.omega_rad_s[2] / 2,
                                   alpha / (2 * modes.omega_rad_s[3]) + beta * modes.omega_rad_s[3] / 2},
                                  "test");
  EXPECT_NEAR(exact.first / alpha, 1.0, 1e-10);
  EXPECT_NEAR(exact.second / beta, 1.0, 1e-10);
}

TEST(Damping, ModalModelReproducesGivenRatios) {
  const ModalAnalysis a = analyze_modes(paper({{"damping.model", "modal"}, {"damping.ratios", "[0.01, 0.02, 0.05]"}}));
  EXPECT_NEAR(a.damping_ratio[1], 0.01, 1e-14);
  EXPECT_NEAR(a.damping_ratio[2], 0.02, 1e-14);
  EXPECT_NEAR(a.damping_ratio[3], 0.05, 1e-14);
  EXPECT_LT(a.non_proportionality_index, 1e-12);
  const ModalAnalysis u = analyze_modes(paper({{"damping.model", "modal"}, {"damping.ratios", "0.03"}}));
  for (int j = 1; j < 4; ++j) EXPECT_NEAR(u.damping_ratio[j], 0.03, 1e-14) << j;
}

TEST(Damping, ClassicalAsAFullMatrixRunByTheExactSolverEqualsTheModalSolver) {
  const Model elements = paper({});
  const Model classical = paper({{"damping.model", "classical"}});
  ExactOptions eo = ExactOptions::from_settings(classical.simulation);
  eo.locate_peaks = false;
  const Response e = solve_exact(classical, Coordinates::from_model(classical), eo);
  const Response mo = solve_modal(elements, Coordinates::from_model(elements));
  EXPECT_LT(rel_diff(e.mesh_deflection, mo.mesh_deflection), 1e-9);
  EXPECT_LT(rel_diff(e.mesh_force, mo.mesh_force), 1e-9);
  EXPECT_LT(rel_diff(e.shaft_torque, mo.shaft_torque), 1e-9);
  EXPECT_LT(rel_diff(e.omega, mo.omega), 1e-9);
  // ...and the element dampers themselves do not: the test can tell the two apart.
  const Response ref = solve_exact(elements, Coordinates::from_model(elements), eo);
  EXPECT_GT(rel_diff(ref.mesh_deflection, mo.mesh_deflection), 1e-6);
}

// Mass-proportional damping on every mode (a provider written here) slows a free spin; the
// projected α of damping.model = "rayleigh" damps the shaft's vibration only.
class AllModesAlpha final : public DampingModel {
 public:
  std::string name() const override { return "alpha_on_every_mode"; }
  Eigen::MatrixXd damping_matrix(const Matrices& given) const override { return 5.0 * given.M; }
};

TEST(Damping, RayleighAlphaLeavesTheRigidBodySpinUndamped) {
  Model m = load_model_string(kPair, "pair.toml", {{"damping.model", "rayleigh"}, {"damping.alpha", "5"}, {"damping.beta", "0"}});
  ExactOptions eo = ExactOptions::from_settings(m.simulation);
  eo.locate_peaks = false;
  Response r = solve_exact(m, Coordinates::from_model(m), eo);
  const Eigen::Index last = r.t.size() - 1;
  const double momentum = 0.01 * r.omega(last, 0) + 0.03 * r.omega(last, 1);
  EXPECT_NEAR(momentum / (0.04 * 100.0), 1.0, 1e-13);
  m.damping_model = std::make_shared<AllModesAlpha>();
  r = solve_exact(m, Coordinates::from_model(m), eo);
  const double damped = 0.01 * r.omega(last, 0) + 0.03 * r.omega(last, 1);
  EXPECT_NEAR(damped / (0.04 * 100.0), std::exp(-5.0), 1e-9);  // e^{-αt} at t = 1 s
}

// One elastic mode: φ = θa − θb obeys φ'' + k(1 + iη)/Jr φ = T/Ja (1/Jr = 1/Ja + 1/Jb), so the shaft
// torque per unit torque at a is k(1 + iη)/Ja / (k(1 + iη)/Jr − ω²).
TEST(Damping, HystereticFrfEqualsTheClosedFormComplexStiffnessReceptance) {
  const double ja = 0.01, jb = 0.03, k = 1000.0, eta = 0.04, jr = 1.0 / (1.0 / ja + 1.0 / jb);
  const Model m = load_model_string(kPair, "pair.toml", {{"damping.model", "hysteretic"}, {"damping.eta", "0.04"}});
  const Coordinates co = Coordinates::from_model(m);
  const double fn = std::sqrt(k / jr) / (2 * kPi);
  for (double f : {0.3 * fn, 0.97 * fn, fn, 1.02 * fn, 4.0 * fn}) {
    const double w = 2 * kPi * f;
    const cd ks(k, eta * k);
    const cd expected = ks / ja / (ks / jr - w * w);
    const cd direct = frf_direct(m, co, 0, w)[0], modal = frf_modal(m, co, 0, w)[0];
    EXPECT_LT(std::abs(direct - expected) / std::abs(expected), 1e-12) << f;
    EXPECT_LT(std::abs(modal - expected) / std::abs(expected), 1e-12) << f;
  }
}

// Per-element loss factors on the paper model: the modal-coordinate FRF against (K + iH − ω²M)θ = e_r
// solved here in rotor angles, loads k(1 + iη)·gθ.
TEST(Damping, HystereticFrfPerElementEqualsAPhysicalCoordinateSolve) {
  const Model m = paper({{"damping.model", "hysteretic"}, {"damping.eta.mesh.main", "0.08"}, {"damping.eta.shaft.I", "0.01"}});
  const Coordinates co = Coordinates::from_model(m);
  const Matrices mats = assemble(m);
  const std::vector<Element> el = elements(m);
  Eigen::MatrixXcd H = Eigen::MatrixXcd::Zero(4, 4);
  const double eta[3] = {0.01, 0.0, 0.08};  // shafts I, II, then the mesh
  for (std::size_t e = 0; e < 3; ++e) H += cd(0.0, eta[e] * el[e].stiffness) * (el[e].g * el[e].g.transpose()).cast<cd>();
  for (double f : {150.0, 1000.0, 8300.0}) {
    const double w = 2 * kPi * f;
    const Eigen::MatrixXcd D = mats.K.cast<cd>() + H - (w * w * mats.M).cast<cd>();
    const Eigen::VectorXcd theta = D.fullPivLu().solve(Eigen::VectorXcd::Unit(4, 0));
    const Eigen::VectorXcd got = frf_direct(m, co, 0, w);  // mesh main, shaft I, shaft II
    const std::size_t order[3] = {2, 0, 1};
    for (std::size_t o = 0; o < 3; ++o) {
      const Element& x = el[order[o]];
      const cd expected = cd(x.stiffness, eta[order[o]] * x.stiffness) * x.g.cast<cd>().dot(theta);
      EXPECT_LT(std::abs(got[static_cast<Eigen::Index>(o)] - expected) / std::abs(expected), 1e-8) << f << " " << o;
    }
  }
}

TEST(Damping, HystereticInTheTimeDomainIsTheEquivalentViscousDamperAtTheStatedFrequency) {
  const double f = 50.0, eta = 0.04, k = 1000.0;
  Model h = load_model_string(kPair, "pair.toml", {{"damping.model", "hysteretic"}, {"damping.eta", "0.04"}});
  EXPECT_THROW(
      {
        try {
          solve_exact(h, Coordinates::from_model(h));
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("damping.equivalent_at is missing"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  h = load_model_string(kPair, "pair.toml", {{"damping.model", "hysteretic"}, {"damping.eta", "0.04"}, {"damping.equivalent_at", "50 Hz"}});
  const Model v = load_model_string(kPair, "pair.toml", {{"shaft.s.damping", std::to_string(eta * k / (2 * kPi * f))}});
  ExactOptions eo = ExactOptions::from_settings(v.simulation);
  eo.locate_peaks = false;
  const Response a = solve_exact(h, Coordinates::from_model(h), eo), b = solve_exact(v, Coordinates::from_model(v), eo);
  EXPECT_LT(rel_diff(a.shaft_torque, b.shaft_torque), 1e-6);  // std::to_string's 6 decimals
  EXPECT_EQ(with_equivalent_frequency(h, 80.0).damping_model->element_damping(k, 0.0, "shaft", "s"), eta * k / (2 * kPi * 80.0));
}

// A harmonic torque on a hysteretic network: the periodic orbit takes the equivalent dampers at the
// excitation frequency, which makes its amplitude the hysteretic FRF's (amplitude 1 N·m).
TEST(Damping, HystereticPeriodicOrbitAtTheExcitationFrequencyMatchesTheFrf) {
  for (double f : {20.0, 47.0, 90.0}) {
    const std::string freq = std::to_string(f) + " Hz";
    Model m = load_model_string(kPair, "pair.toml",
                                {{"damping.model", "hysteretic"}, {"damping.eta", "0.04"}, {"torque.1.amplitude", "0"},
                                 {"torque.0.frequency", freq}, {"simulation.initial_speed.a", "0"}, {"simulation.initial_speed.b", "0"}});
    const Coordinates co = Coordinates::from_model(m);
    const double expected = std::abs(frf_direct(m, co, 0, 2 * kPi * f)[0]);
    const PeriodicOrbit orb = find_periodic(m, co, PeriodicOptions{});
    const std::vector<OutputExtent> ext = output_extents(m, co, orb.orbit);
    ASSERT_EQ(ext[0].name, "shaft_torque_s_Nm");
    EXPECT_NEAR(0.5 * (ext[0].max - ext[0].min) / expected, 1.0, 1e-9) << f;  // the orbit's extrema are located
  }
}

TEST(Damping, ElementLoadsReportTheDamperTheModelAttributes) {
  const Model r = paper({{"damping.model", "rayleigh"}, {"damping.alpha", "2"}, {"damping.beta", "1e-6"}});
  for (const Element& e : elements(r)) EXPECT_DOUBLE_EQ(e.damping, 1e-6 * e.stiffness) << e.label();
  for (const Element& e : elements(paper({{"damping.model", "modal"}, {"damping.ratios", "0.02"}}))) EXPECT_EQ(e.damping, 0.0);
  const std::vector<Element> own = elements(paper({})), cl = elements(paper({{"damping.model", "classical"}}));
  for (std::size_t i = 0; i < own.size(); ++i) EXPECT_EQ(cl[i].damping, own[i].damping);
}

TEST(Damping, OverridesAddressTheTableAndAModelChangeDropsKeysItDoesNotTake) {
  const Model m = paper({{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 3]"}, {"damping.beta", "1e-6"}});
  EXPECT_EQ(damping_spec(m).fit_modes.size(), 0u);  // beta replaced the fit
  EXPECT_EQ(damping_spec(m).beta, 1e-6);
  const Model n = paper({{"damping.model", "rayleigh"}, {"damping.alpha", "1"}, {"damping.model", "modal"}, {"damping.ratios", "0.1"}});
  EXPECT_EQ(damping_spec(n).kind, DampingKind::Modal);
  // Modal ratios mean one per elastic mode; another model starts without them.
  const Model r = paper({{"damping.model", "modal"}, {"damping.ratios", "[0.1, 0.2, 0.3]"}, {"damping.model", "rayleigh"}});
  EXPECT_EQ(damping_spec(r).fit_modes, (std::vector<int>{2, 3}));  // the default fit
  EXPECT_TRUE(damping_spec(r).ratios.empty());
  // A new fit_modes drops the ratios of the old one.
  const Model f = paper({{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 4]"}, {"damping.ratios", "[0.01, 0.05]"},
                         {"damping.fit_modes", "[2, 3]"}});
  EXPECT_TRUE(damping_spec(f).ratios.empty());
}

TEST(Damping, BadInputIsOneLineNamingTheKey) {
  struct Case {
    std::vector<Override> o;
    const char* expect;
  };
  const Case cases[] = {
      {{{"damping.model", "viscous"}}, "unknown damping model (known: elements, rayleigh, modal, classical, hysteretic)"},
      {{{"damping.model", "modal"}, {"damping.ratios", "-0.1"}}, "damping.ratios = -0.1: must be >= 0"},
      {{{"damping.model", "modal"}, {"damping.ratios", "[0.1, -0.1, 0.1]"}}, "entry 1 is negative"},
      {{{"damping.model", "modal"}, {"damping.ratios", "[0.1, 0.2]"}}, "2 ratios for 3 elastic modes"},
      {{{"damping.model", "rayleigh"}, {"damping.fit_modes", "[1, 3]"}}, "mode 1 is a rigid-body mode"},
      {{{"damping.model", "rayleigh"}, {"damping.fit_modes", "[3, 3]"}}, "mode 3 is listed twice"},
      {{{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 9]"}}, "mode 9 is not one of the model's modes 1..4"},
      {{{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2]"}}, "at least two mode numbers"},
      {{{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 3]"}, {"damping.ratios", "[0.1]"}}, "1 ratios for 2 fit_modes"},
      {{{"damping.model", "rayleigh"}, {"damping.alpha", "-1"}}, "damping.alpha = -1: must be >= 0"},
      {{{"damping.model", "rayleigh"}, {"damping.alpha", "3 rad/s"}}, "damping.alpha"},
      {{{"damping.model", "rayleigh"}, {"damping.fit_modes", "[2, 3]"}, {"damping.ratios", "[0.2, 0.001]"}}, "negative damping ratio"},
      {{{"damping.model", "classical"}, {"damping.eta", "0.1"}}, "does not apply to damping.model = \"classical\""},
      {{{"damping.model", "hysteretic"}, {"damping.eta.mesh.nope", "0.1"}}, "unknown key 'damping.eta.mesh.nope'"},
      {{{"damping.model", "hysteretic"}, {"damping.eta", "0.1"}, {"damping.equivalent_at", "0 Hz"}}, "must be > 0"},
      {{{"damping.colour", "red"}}, "unknown key 'damping.colour'"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(kPaper, c.o);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.o.back().key << " -> " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    // Every key here came from --set, and the message says so (a missing key names the file).
    if (e.find("missing") == std::string::npos) {
      EXPECT_EQ(e.rfind("--set ", 0), 0u) << e;
    }
  }
}

TEST(Damping, NonlinearMeshesRefuseAModelLevelDampingModel) {
  const std::string e = error_of(kData + "/paper2022_backlash.toml", {{"damping.model", "classical"}});
  EXPECT_NE(e.find("nonlinear elements keep their element dampers"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh 'main'"), std::string::npos) << e;
}

}  // namespace
}  // namespace geardyn
