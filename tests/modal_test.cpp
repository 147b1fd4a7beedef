// Modal analysis against hand-derived closed forms.
#include "geardyn/modal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "geardyn/error.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/units.hpp"
#include "rigid_gear_train.hpp"

namespace geardyn {
namespace {

constexpr double kFreqRel = 1e-10;   // relative, eigenvalues of small well-scaled matrices
constexpr double kOrthoTol = 1e-10;  // ΦᵀMΦ = I and ΦᵀKΦ = diag(ω²), relative to λ_max

double hz(double w) { return w / (2 * kPi); }

TEST(Modal, TwoRotorClosedForm) {
  //  J1 ──k── J2 : ω² = k (1/J1 + 1/J2); J1 = 211.4, J2 = 8.3 kg·m², k = 9.775e6 N·m/rad → 176.0767 Hz.
  Model m;
  m.rotors = {{"a", 211.4}, {"b", 8.3}};
  m.shafts = {{"s", 0, 1, 9.775e6, 0.0}};
  const ModalAnalysis a = analyze_modes(m);
  ASSERT_EQ(a.rigid_count, 1u);
  EXPECT_EQ(a.frequency_hz[0], 0.0);
  EXPECT_NEAR(a.frequency_hz[1], 176.0767, 5e-5);
  EXPECT_NEAR(a.frequency_hz[1], hz(std::sqrt(9.775e6 * (1 / 211.4 + 1 / 8.3))), kFreqRel * 176.0);
  // Rigid shape: equal angles; elastic: J1 θ1 = −J2 θ2.
  EXPECT_NEAR(a.shapes(0, 0), a.shapes(1, 0), 1e-12);
  EXPECT_NEAR(211.4 * a.shapes(0, 1), -8.3 * a.shapes(1, 1), 1e-9);
}

TEST(Modal, FiveRotorFreeChain) {
  // n equal rotors J joined by n−1 equal shafts k (free–free): ω_j = 2 sqrt(k/J) sin(jπ / 2n).
  Model m;
  const double J = 0.3, k = 1.2e4;
  for (int i = 0; i < 5; ++i) m.rotors.push_back({"r" + std::to_string(i), J});
  for (std::size_t i = 0; i < 4; ++i) m.shafts.push_back({"s" + std::to_string(i), i, i + 1, k, 0.0});
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_EQ(a.rigid_count, 1u);
  for (int j = 0; j < 5; ++j)
    EXPECT_NEAR(a.omega_rad_s[j], 2 * std::sqrt(k / J) * std::sin(j * kPi / 10), kFreqRel * 400) << j;
}

TEST(Modal, GearedPairEqualsEquivalentReferredToOneShaft) {
  // motor J1 ─K1─ pinion Jp (rb_p) ⟷ wheel Jw (rb_w) ─K2─ load JL, with a very stiff mesh, equals the
  // chain referred to the motor side with ratio n = rb_w/rb_p:  J1 ─K1─ (Jp + Jw/n²) ─K2/n²─ JL/n².
  const double J1 = 0.01, Jp = 0.001, Jw = 0.02, JL = 0.5, K1 = 1e3, K2 = 5e3, rp = 0.02, rw = 0.05;
  Model g;
  g.rotors = {{"m", J1}, {"p", Jp}, {"w", Jw}, {"l", JL}};
  g.shafts = {{"I", 0, 1, K1, 0.0}, {"II", 2, 3, K2, 0.0}};
  g.meshes = {{"g", 1, 2, rp, rw, 1e15, 0.0}};
  const double n = rw / rp;
  Model e;
  e.rotors = {{"m", J1}, {"pw", Jp + Jw / (n * n)}, {"l", JL / (n * n)}};
  e.shafts = {{"I", 0, 1, K1, 0.0}, {"II", 1, 2, K2 / (n * n), 0.0}};
  const ModalAnalysis ag = analyze_modes(g), ae = analyze_modes(e);
  // The stiff mesh adds one very high mode; the three lowest agree to the mesh compliance (~1e-9).
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(ag.omega_rad_s[j], ae.omega_rad_s[j], 1e-6 * ae.omega_rad_s[2]) << j;
}

TEST(Modal, BranchedNetworkWithTwoMeshes) {
  // A pinion (Jp, rb_p) driving two identical wheels (Jw, rb_w) through meshes k.
  //   antisymmetric (pinion still): ω² = k rb_w² / Jw
  //   symmetric: δ̈ = −k (2 rb_p²/Jp + rb_w²/Jw) δ  → ω² = k (2 rb_p²/Jp + rb_w²/Jw); plus one rigid mode.
  const double Jp = 2e-4, Jw = 5e-3, rp = 0.02, rw = 0.06, k = 2e8;
  Model m;
  m.rotors = {{"p", Jp}, {"w1", Jw}, {"w2", Jw}};
  m.meshes = {{"a", 0, 1, rp, rw, k, 0.0}, {"b", 0, 2, rp, rw, k, 0.0}};
  const ModalAnalysis a = analyze_modes(m);
  ASSERT_EQ(a.rigid_count, 1u);
  EXPECT_NEAR(a.omega_rad_s[1], std::sqrt(k * rw * rw / Jw), kFreqRel * a.omega_rad_s[2]);
  EXPECT_NEAR(a.omega_rad_s[2], std::sqrt(k * (2 * rp * rp / Jp + rw * rw / Jw)), kFreqRel * a.omega_rad_s[2]);
  // Rigid mode: wheels turn rb_p/rb_w of the pinion.
  EXPECT_NEAR(a.shapes(1, 0) / a.shapes(0, 0), rp / rw, 1e-12);
}

TEST(Modal, GroundSpringRemovesTheRigidMode) {
  // One rotor on a ground spring: ω = sqrt(k/J). Two rotors, the second grounded:
  // det(K − ω²M) = 0 with K = [[k, −k], [−k, k + kg]]: J1J2 ω⁴ − (k(J1+J2) + kg J1) ω² + k kg = 0.
  Model one;
  one.rotors = {{"r", 0.5}};
  one.grounds = {{"g", 0, 200.0, 0.0}};
  const ModalAnalysis a1 = analyze_modes(one);
  EXPECT_EQ(a1.rigid_count, 0u);
  EXPECT_NEAR(a1.omega_rad_s[0], 20.0, 20.0 * kFreqRel);

  const double J1 = 1.0, J2 = 3.0, k = 50.0, kg = 20.0;
  Model two;
  two.rotors = {{"a", J1}, {"b", J2}};
  two.shafts = {{"s", 0, 1, k, 0.0}};
  two.grounds = {{"g", 1, kg, 0.0}};
  const ModalAnalysis a2 = analyze_modes(two);
  EXPECT_EQ(a2.rigid_count, 0u);
  const double b = k * (J1 + J2) + kg * J1, disc = std::sqrt(b * b - 4 * J1 * J2 * k * kg);
  EXPECT_NEAR(a2.omega_rad_s[0], std::sqrt((b - disc) / (2 * J1 * J2)), 1e-10);
  EXPECT_NEAR(a2.omega_rad_s[1], std::sqrt((b + disc) / (2 * J1 * J2)), 1e-10);
}

TEST(Modal, ClosedLoopKeepsOrLocksTheRigidMode) {
  // Two rotors joined by a shaft k_s *and* a mesh k_m: with equal base radii the loop is consistent
  // (rigid mode kept, ω² = (k_s + k_m rb²)(1/J1 + 1/J2)); with unequal radii it locks (no rigid mode).
  const double J1 = 0.1, J2 = 0.2, ks = 100.0, km = 1e6, rb = 0.01;
  Model m;
  m.rotors = {{"a", J1}, {"b", J2}};
  m.shafts = {{"s", 0, 1, ks, 0.0}};
  m.meshes = {{"g", 0, 1, rb, rb, km, 0.0}};
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_EQ(a.rigid_count, 1u);
  EXPECT_NEAR(a.omega_rad_s[1], std::sqrt((ks + km * rb * rb) * (1 / J1 + 1 / J2)), 1e-9);
  m.meshes[0].base_radius_wheel = 2 * rb;
  EXPECT_EQ(analyze_modes(m).rigid_count, 0u);
}

TEST(Modal, SingleFreeRotorIsOneRigidMode) {
  Model m;
  m.rotors = {{"r", 2.0}};
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_EQ(a.rigid_count, 1u);
  EXPECT_EQ(a.omega_rad_s[0], 0.0);
  EXPECT_NEAR(a.shapes_mass_normalized(0, 0), 1 / std::sqrt(2.0), 1e-15);
}

Model paper_like() {
  Model m;
  m.rotors = {{"motor", 804.57e-6}, {"pinion", 92.213e-6}, {"wheel", 8180.15e-6}, {"load", 0.04}};
  m.shafts = {{"I", 0, 1, 763.725, 0.003}, {"II", 2, 3, 6921.8, 0.08}};
  m.meshes = {{"main", 1, 2, 0.0253765, 0.0479334, 3.748e8, 1436.9}};
  return m;
}

TEST(Modal, MassAndStiffnessOrthogonality) {
  const Model m = paper_like();
  const Matrices x = assemble(m);
  const ModalAnalysis a = analyze_modes(m, x);
  const Eigen::MatrixXd& P = a.shapes_mass_normalized;
  const double lmax = a.omega_rad_s.maxCoeff() * a.omega_rad_s.maxCoeff();
  EXPECT_LE((P.transpose() * x.M * P - Eigen::MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff(), kOrthoTol);
  const Eigen::MatrixXd W = a.omega_rad_s.cwiseProduct(a.omega_rad_s).asDiagonal();
  EXPECT_LE((P.transpose() * x.K * P - W).cwiseAbs().maxCoeff(), kOrthoTol * lmax);
  for (Eigen::Index j = 0; j < 4; ++j) {
    EXPECT_NEAR(a.shapes.col(j).norm(), 1.0, 1e-14);
    Eigen::Index i;
    a.shapes.col(j).cwiseAbs().maxCoeff(&i);
    EXPECT_GT(a.shapes(i, j), 0.0);  // sign convention
  }
}

TEST(Modal, ProportionalDampingIsUncoupled) {
  // C = βK: Ĉ = β diag(ω²), so ζ_j = β ω_j / 2 and every off-diagonal coupling vanishes.
  Model m = paper_like();
  const double beta = 2e-6;
  for (auto& s : m.shafts) s.damping = beta * s.stiffness;
  for (auto& g : m.meshes) g.damping = beta * g.stiffness;
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_TRUE(std::isnan(a.damping_ratio[0]));
  for (Eigen::Index j = 1; j < 4; ++j) EXPECT_NEAR(a.damping_ratio[j], beta * a.omega_rad_s[j] / 2, 1e-9 * a.damping_ratio[j]);
  EXPECT_LT(a.non_proportionality_index, 1e-9);
}

TEST(Modal, StrainEnergySharesSumToOne) {
  const ModalAnalysis a = analyze_modes(paper_like());
  ASSERT_EQ(a.strain_energy_share.rows(), 3);
  EXPECT_TRUE(std::isnan(a.strain_energy_share(0, 0)));  // rigid mode: undefined
  for (Eigen::Index j = 1; j < 4; ++j) EXPECT_NEAR(a.strain_energy_share.col(j).sum(), 1.0, 1e-12);
  EXPECT_GT(a.strain_energy_share(2, 3), 0.99);  // the 8.3 kHz mode lives in the mesh
}

TEST(Modal, UndampedModelHasUndefinedCoupling) {
  Model m = paper_like();
  for (auto& s : m.shafts) s.damping = 0;
  for (auto& g : m.meshes) g.damping = 0;
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_TRUE(std::isnan(a.non_proportionality_index));
  EXPECT_EQ(a.damping_ratio[1], 0.0);
}

TEST(Modal, RejectsNonPositiveDefiniteMass) {
  Model m = paper_like();
  Matrices x = assemble(m);
  x.M(2, 2) = -1.0;
  EXPECT_THROW(analyze_modes(m, x), InputError);
  x = assemble(m);
  x.K(0, 0) = -1e6;  // indefinite stiffness
  EXPECT_THROW(analyze_modes(m, x), InputError);
}

}  // namespace
}  // namespace geardyn

namespace geardyn {
namespace {

const std::string kTestData = GEARDYN_TEST_DATA_DIR;
const std::string kData = GEARDYN_DATA_DIR;

TEST(ModalFromFiles, FiveRotorChain) {
  const ModalAnalysis a = analyze_modes(load_model_file(kTestData + "/five_rotor_chain.toml"));
  const double J = 300e-7, k = 1.2;
  ASSERT_EQ(a.rigid_count, 1u);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(a.omega_rad_s[j], 2 * std::sqrt(k / J) * std::sin(j * kPi / 10), 1e-9) << j;
}

TEST(ModalFromFiles, BranchedNetworkWithTwoMeshes) {
  const Model m = load_model_file(kTestData + "/branched_two_meshes.toml");
  const ModalAnalysis a = analyze_modes(m);
  const double c = std::cos(20 * kPi / 180), rp = 20 * 0.002 * c / 2, rw = 60 * 0.002 * c / 2;
  const double Jp = 200e-6, Jw = 5000e-6, k = 2e8;
  ASSERT_EQ(a.rigid_count, 1u);
  EXPECT_NEAR(a.omega_rad_s[1], std::sqrt(k * rw * rw / Jw), 1e-9 * a.omega_rad_s[1]);
  EXPECT_NEAR(a.omega_rad_s[2], std::sqrt(k * (2 * rp * rp / Jp + rw * rw / Jw)), 1e-9 * a.omega_rad_s[2]);
}

TEST(ModalFromFiles, RotorWithGroundSpring) {
  const ModalAnalysis a = analyze_modes(load_model_file(kTestData + "/ground_spring.toml"));
  const double J1 = 1.0, J2 = 3.0, k = 50.0, kg = 20.0;
  const double b = k * (J1 + J2) + kg * J1, disc = std::sqrt(b * b - 4 * J1 * J2 * k * kg);
  EXPECT_EQ(a.rigid_count, 0u);
  EXPECT_NEAR(a.omega_rad_s[0], std::sqrt((b - disc) / (2 * J1 * J2)), 1e-10);
  EXPECT_NEAR(a.omega_rad_s[1], std::sqrt((b + disc) / (2 * J1 * J2)), 1e-10);
}


// ---- Rigid-body modes from the deflection matrix, not from an eigenvalue threshold ----------------

TEST(ModalRigidModes, StiffMeshesStandingInForRigidGearsKeepTheirSoftModes) {
  // Gunter & Chen's steam-turbine train (shared/docs/peer-cases.md) with its rigid gears as meshes
  // ~1e5 × above its highest mode: eigenvalues over 13 decades. One rigid mode (connected, ungrounded),
  // the rigid-gear train's five elastic modes (2.96 … 48 Hz with these pinions), four mesh modes.
  // Before the deflection-matrix test, 3 modes were "rigid" and the 2.96 and 3.67 Hz modes were lost.
  const Model m = load_model_file(kTestData + "/marine_steam_turbine_compliant.toml");
  const ModalAnalysis a = analyze_modes(m);
  ASSERT_EQ(a.rigid_count, 1u);
  ASSERT_EQ(a.omega_rad_s.size(), 10);
  const Eigen::VectorXd w = oracle::rigid_gear_omegas(oracle::rigid_gear_train(m));  // 6: the rigid mode and five
  ASSERT_EQ(w.size(), 6);
  // The meshes' compliance moves them by ~(ω/ω_mesh)² ≈ 1e-10; the singular values hold ~1e-9.
  for (Eigen::Index j = 1; j < 6; ++j) EXPECT_NEAR(a.omega_rad_s[j] / w[j], 1.0, 1e-8) << "mode " << j + 1;
  EXPECT_NEAR(a.frequency_hz[1], 2.96, 0.1);  // near OpenTorsion's 2.9618525 Hz (its pinions massless)
  for (Eigen::Index j = 6; j < 10; ++j) EXPECT_GT(a.frequency_hz[j], 1e6) << "mesh mode " << j + 1;
  // Mass-normalised, M-orthogonal, and K-orthogonal: ΦᵀKΦ = diag(ω²) to the round-off of K.
  const Matrices mats = assemble(m);
  const Eigen::MatrixXd& Phi = a.shapes_mass_normalized;
  EXPECT_LT((Phi.transpose() * mats.M * Phi - Eigen::MatrixXd::Identity(10, 10)).cwiseAbs().maxCoeff(), kOrthoTol);
  const Eigen::MatrixXd L = Phi.transpose() * mats.K * Phi;
  const double lmax = a.omega_rad_s.maxCoeff() * a.omega_rad_s.maxCoeff();
  EXPECT_LT((L - Eigen::MatrixXd(a.omega_rad_s.cwiseProduct(a.omega_rad_s).asDiagonal())).cwiseAbs().maxCoeff(), 1e-13 * lmax);
  // The rigid mode: every pinion turns rb_w/rb_p of its wheel, every shaft's ends alike.
  for (const Mesh& g : m.meshes)
    EXPECT_NEAR(Phi(static_cast<Eigen::Index>(g.pinion), 0) * g.base_radius_pinion / (Phi(static_cast<Eigen::Index>(g.wheel), 0) * g.base_radius_wheel), 1.0, 1e-12);
}

TEST(ModalRigidModes, ASoftGroundSpringIsAnElasticModeNotARigidOne) {
  // The bundled paper model with a 5e-5 N·m/rad ground spring on the load: no rigid mode. Its lowest
  // mode is the rigid shape u (motor = pinion = 1, wheel = load = rb_p/rb_w) on that spring: the
  // Rayleigh quotient ω² = kg u_load² / uᵀMu, exact to ~(ω/ω_2)² ≈ 1e-9 (peer-cases.md: 0.0049648828 Hz).
  // Before the deflection-matrix test it was reported as rigid (its eigenvalue 4e-13 of the mesh mode's).
  const Model base = load_model_file(kData + "/paper2022.toml");
  std::ifstream in(kData + "/paper2022.toml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const double kg = 5e-5;
  const Model m = load_model_string(text + "\n[[ground]]\nrotor = \"load\"\nstiffness = \"5e-5 N*m/rad\"\n", "paper2022_soft_ground.toml");
  const ModalAnalysis a = analyze_modes(m);
  ASSERT_EQ(a.rigid_count, 0u);
  const Mesh& g = base.meshes[0];
  Eigen::VectorXd u(4);
  u << 1.0, 1.0, g.base_radius_pinion / g.base_radius_wheel, g.base_radius_pinion / g.base_radius_wheel;
  double uMu = 0.0;
  for (Eigen::Index i = 0; i < 4; ++i) uMu += base.rotors[static_cast<std::size_t>(i)].inertia * u[i] * u[i];
  const double rayleigh_hz = std::sqrt(kg * u[3] * u[3] / uMu) / (2 * kPi);
  EXPECT_NEAR(a.frequency_hz[0] / rayleigh_hz, 1.0, 1e-7);  // the bar: 1e-4
  EXPECT_NEAR(a.frequency_hz[0], 0.0049648828, 1e-10);
  // The other three barely move: the spring is 1e-8 of shaft I's stiffness.
  const ModalAnalysis free = analyze_modes(base);
  for (Eigen::Index j = 1; j < 4; ++j) EXPECT_NEAR(a.omega_rad_s[j] / free.omega_rad_s[j], 1.0, 1e-6) << j;
}

TEST(ModalRigidModes, DampingModelsSeeTheSameRigidModes) {
  // A model-level damping model builds C on the elastic modes (damping.hpp): with the stiff-mesh train
  // it must see five soft elastic modes too, so a modal ratio ζ on every elastic mode comes back as ζ.
  const Model m = load_model_file(kTestData + "/marine_steam_turbine_compliant.toml",
                                  {{"damping.model", "modal"}, {"damping.ratios", "0.02"}});
  const ModalAnalysis a = analyze_modes(m);
  ASSERT_EQ(a.rigid_count, 1u);
  for (Eigen::Index j = 1; j < 6; ++j) EXPECT_NEAR(a.damping_ratio[j], 0.02, 1e-6) << "mode " << j + 1;
}

}  // namespace
}  // namespace geardyn
