// Modal superposition: closed forms, agreement with the exact solver when damping is proportional,
// the measurable cost of the classical-damping assumption on the bundled model, and truncation.
#include "geardyn/modal_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/model_file.hpp"
#include "lti_oracles.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

constexpr double kClosedFormRel = 1e-11;   // relative to the signal's max |value|
constexpr double kProportionalRel = 1e-9;  // modal vs exact with C = αM + βK (issue 4 target)
constexpr double kClassicalFloor = 100 * kProportionalRel;  // bundled model: the error must exceed this

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

ModalOptions opts(double t_end, double dt) {
  ModalOptions o;
  o.t_end = t_end;
  o.dt = dt;
  return o;
}

struct SdofCase {
  const char* name;
  double c;  // J = 0.02 kg·m², k = 800 N·m/rad: critical c = 8 N·m·s/rad
};

class ModalSdof : public ::testing::TestWithParam<SdofCase> {};

TEST_P(ModalSdof, StepAndRampMatchClosedForms) {
  const oracle::Sdof s{0.02, 800.0, GetParam().c};
  Model m = oracle::sdof_model(s);
  const Coordinates co = Coordinates::from_model(m);
  m.torques = {{}};
  m.torques[0].value = 3.0;
  Response r = solve_modal(m, co, opts(0.2, 1e-3));
  Eigen::MatrixXd ref(r.t.size(), 1);
  for (Eigen::Index i = 0; i < r.t.size(); ++i) ref(i, 0) = oracle::step(s, 3.0, r.t[i]);
  EXPECT_LT(rel_diff(r.theta, ref), kClosedFormRel) << GetParam().name;

  m.torques[0] = {};
  m.torques[0].ramp = {{0.0, 0.0}, {1.0, 50.0}};
  r = solve_modal(m, co, opts(0.2, 1e-3));
  for (Eigen::Index i = 0; i < r.t.size(); ++i) ref(i, 0) = oracle::ramp(s, 50.0, r.t[i]);
  EXPECT_LT(rel_diff(r.theta, ref), kClosedFormRel) << GetParam().name;

  m.torques[0] = {};
  m.torques[0].amplitude = 2.0;
  m.torques[0].frequency_hz = 45.0;
  const double sg = s.sigma(), w = s.omega();
  const double t_settle = 40.0 / (sg - std::sqrt(std::max(0.0, sg * sg - w * w)));
  r = solve_modal(m, co, opts(t_settle + 0.1, 1e-3));
  double d = 0, mx = 0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < t_settle) continue;
    const double v = oracle::harmonic_steady(s, 2.0, 2 * 3.141592653589793 * 45.0, r.t[i]);
    d = std::max(d, std::abs(r.theta(i, 0) - v));
    mx = std::max(mx, std::abs(v));
  }
  EXPECT_LT(d / mx, kClosedFormRel) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(Damping, ModalSdof,
                         ::testing::Values(SdofCase{"under", 0.8}, SdofCase{"critical", 8.0}, SdofCase{"over", 24.0}),
                         [](const ::testing::TestParamInfo<SdofCase>& i) { return std::string(i.param.name); });

TEST(ModalSolver, UndampedResonanceGrowsLinearly) {
  // J θ̈ + k θ = a sin(ωt) with ω = sqrt(k/J), from rest: θ = a/(2k) (sin ωt − ωt cos ωt).
  const oracle::Sdof s{0.5, 200.0, 0.0};
  Model m = oracle::sdof_model(s);
  const double w = s.omega();
  m.torques = {{}};
  m.torques[0].amplitude = 1.5;
  m.torques[0].frequency_hz = w / (2 * 3.141592653589793);
  const Coordinates co = Coordinates::from_model(m);
  const Response r = solve_modal(m, co, opts(3.0, 1e-3));
  Eigen::MatrixXd ref(r.t.size(), 1);
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double t = r.t[i];
    ref(i, 0) = 1.5 / (2 * 200.0) * (std::sin(w * t) - w * t * std::cos(w * t));
  }
  EXPECT_LT(rel_diff(r.theta, ref), 1e-9);  // ω from an eigensolver: resonance to ~1e-15 relative
}

TEST(ModalSolver, RigidBodyMotionIsFt2Over2J) {
  // Σ J_i θ_i = F t²/2 for a free chain under a constant torque F (angular momentum).
  Model m;
  m.rotors = {{"a", 0.3}, {"b", 1.1}};
  m.shafts = {{"s", 0, 1, 2e4, 3.0}};
  m.torques = {{}};
  m.torques[0].value = 7.0;
  const Coordinates co = Coordinates::from_model(m);
  const Response r = solve_modal(m, co, opts(2.0, 1e-3));
  double d = 0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i)
    d = std::max(d, std::abs(0.3 * r.theta(i, 0) + 1.1 * r.theta(i, 1) - 3.5 * r.t[i] * r.t[i]));
  EXPECT_LT(d / 14.0, kClosedFormRel);
}

/// The bundled model with Rayleigh damping C = αM + βK: element dampers c = β·k, plus ground
/// dampers c = α·J on every rotor (a ground damper with no spring keeps the rigid-body mode).
Model rayleigh(double alpha, double beta) {
  Model m = load_model_file(kData + "/paper2022.toml");
  for (Shaft& s : m.shafts) s.damping = beta * s.stiffness;
  for (Mesh& s : m.meshes) s.damping = beta * s.stiffness;
  if (alpha > 0)
    for (std::size_t r = 0; r < m.rotors.size(); ++r) m.grounds.push_back({m.rotors[r].name, r, 0.0, alpha * m.rotors[r].inertia});
  return m;
}

TEST(ModalSolver, EqualsExactWhenDampingIsProportional) {
  for (const auto& [alpha, beta] : {std::pair{0.0, 2e-6}, std::pair{0.5, 2e-6}}) {
    const Model m = rayleigh(alpha, beta);
    const Coordinates co = Coordinates::from_model(m);
    ExactOptions eo = ExactOptions::from_settings(m.simulation);
    eo.locate_peaks = false;
    const Response e = solve_exact(m, co, eo), mo = solve_modal(m, co);
    EXPECT_LT(rel_diff(mo.mesh_force, e.mesh_force), kProportionalRel) << alpha;
    EXPECT_LT(rel_diff(mo.shaft_torque, e.shaft_torque), kProportionalRel) << alpha;
    EXPECT_LT(rel_diff(mo.omega, e.omega), kProportionalRel) << alpha;
  }
}

// C from a model-level damping model (model.hpp: DampingModel) instead of the element dampers:
// Rayleigh C = αM + βK built by the provider. assemble() uses it (C equals αM + βK to round-off),
// classical modal damping is then exact, and the motion equals the one whose element dampers were
// set to the same C (rayleigh() above). (Element loads still report their own law's k·δ + c·δ̇:
// which damper a model-level C belongs to is the damping-model issue's to define.)
class RayleighDamping final : public DampingModel {
 public:
  RayleighDamping(double a, double b) : a_(a), b_(b) {}
  std::string name() const override { return "test_rayleigh"; }
  Eigen::MatrixXd damping_matrix(const Matrices& given) const override {
    return a_ * given.M + b_ * given.K;
  }

 private:
  double a_, b_;
};

TEST(ModalSolver, DampingFromAModelLevelProviderReplacesTheElementDampers) {
  for (const auto& [alpha, beta] : {std::pair{0.0, 2e-6}, std::pair{0.5, 2e-6}}) {
    Model m = load_model_file(kData + "/paper2022.toml");
    m.damping_model = std::make_shared<RayleighDamping>(alpha, beta);
    const Matrices mats = assemble(m);
    EXPECT_LE((mats.C - (alpha * mats.M + beta * mats.K)).norm(), 1e-15 * mats.C.norm());
    const ModalAnalysis a = analyze_modes(m, mats);
    EXPECT_LT(a.non_proportionality_index, 1e-9);
    const Coordinates co = Coordinates::from(m, mats, a);
    ExactOptions eo = ExactOptions::from_settings(m.simulation);
    eo.locate_peaks = false;
    const Response e = solve_exact(m, co, eo), mo = solve_modal(m, co);
    EXPECT_LT(rel_diff(mo.mesh_force, e.mesh_force), kProportionalRel) << alpha;
    EXPECT_LT(rel_diff(mo.omega, e.omega), kProportionalRel) << alpha;
    const Model same = rayleigh(alpha, beta);
    const Response e2 = solve_exact(same, Coordinates::from_model(same), eo);
    EXPECT_LT(rel_diff(e.mesh_deflection, e2.mesh_deflection), kProportionalRel) << alpha;
    EXPECT_LT(rel_diff(e.omega, e2.omega), kProportionalRel) << alpha;
  }
}

TEST(ModalSolver, ClassicalDampingErrorOnTheBundledModelIsVisible) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions eo = ExactOptions::from_settings(m.simulation);
  eo.locate_peaks = false;
  const Response e = solve_exact(m, co, eo), mo = solve_modal(m, co);
  const double err = rel_diff(mo.mesh_force, e.mesh_force);
  EXPECT_GT(err, kClassicalFloor);
  EXPECT_LT(err, 0.05);  // but it is an approximation, not nonsense (measured 4.2e-3)
}

TEST(ModalSolver, RatiosEqualToClassicalGiveTheSameResponse) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  const ModalAnalysis a = analyze_modes(m);
  ModalOptions o = ModalOptions::from_settings(m.simulation);
  o.t_end = 0.5;
  const Response classical = solve_modal(m, co, o);
  o.damping = ModalDamping::Ratios;
  for (Eigen::Index j = 0; j < a.damping_ratio.size(); ++j)
    o.damping_ratios.push_back(a.rigid[static_cast<std::size_t>(j)] ? 0.0 : a.damping_ratio[j]);
  const Response ratios = solve_modal(m, co, o);
  EXPECT_LT(rel_diff(ratios.mesh_force, classical.mesh_force), 1e-12);
  o.damping_ratios[1] = -0.1;
  EXPECT_THROW(solve_modal(m, co, o), InputError);
  o.damping_ratios.pop_back();
  EXPECT_THROW(solve_modal(m, co, o), InputError);
}

TEST(ModalSolver, TruncationWithStaticCorrectionConverges) {
  // Errors against the full modal solution fall as modes are added and vanish with all of them;
  // the static correction is never worse than plain truncation.
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  ModalOptions o = ModalOptions::from_settings(m.simulation);
  o.t_end = 1.0;
  const Response full = solve_modal(m, co, o);
  double last = 1e300;
  for (std::size_t N = 1; N <= co.n; ++N) {
    o.modes = N;
    o.static_correction = true;
    const Response rc = solve_modal(m, co, o);
    o.static_correction = false;
    const Response rp = solve_modal(m, co, o);
    const double ec = rel_diff(rc.mesh_force, full.mesh_force) + rel_diff(rc.shaft_torque, full.shaft_torque);
    const double ep = rel_diff(rp.mesh_force, full.mesh_force) + rel_diff(rp.shaft_torque, full.shaft_torque);
    EXPECT_LT(ec, last) << N;
    EXPECT_LE(ec, ep * (1 + 1e-12)) << N;
    last = ec;
  }
  EXPECT_EQ(last, 0.0);
  o.modes = 5;
  EXPECT_THROW(solve_modal(m, co, o), InputError);
}

}  // namespace
}  // namespace geardyn
