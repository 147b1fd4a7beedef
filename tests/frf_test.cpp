// Frequency response: the complex solve against an independent physical-coordinate solve and
// against the Fourier transform of the exact impulse response; modal = direct when damping is
// proportional, and not otherwise.
#include "geardyn/frf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/units.hpp"
#include "rigid_gear_train.hpp"

namespace geardyn {
namespace {

using cd = std::complex<double>;
const std::string kData = GEARDYN_DATA_DIR;
const std::string kTestData = GEARDYN_TEST_DATA_DIR;

constexpr double kSolveRel = 1e-9;    // vs the physical-coordinate solve (well conditioned there)
constexpr double kFourierRel = 1e-6;  // vs Simpson quadrature of the impulse response (h⁴ error)
constexpr double kProportionalRel = 1e-10;

/// A grounded, non-proportionally damped geared chain (no rigid-body mode, fast decay):
///   a ─shaft s─ p ⟷mesh g⟷ w, w grounded by a spring/damper.
Model chain() {
  Model m;
  m.name = "chain";
  m.rotors = {{"a", 0.02}, {"p", 0.005}, {"w", 0.04}};
  m.shafts = {{"s", 0, 1, 3e3, 2.0}};
  m.meshes = {{"g", 1, 2, 0.02, 0.05, 2e7, 900.0}};
  m.grounds = {{"w", 2, 1e4, 20.0}};
  return m;
}

/// Element loads (meshes then shafts) per unit torque at `rotor` from (K − ω²M + iωC) H = e_r.
Eigen::VectorXcd physical(const Model& m, std::size_t rotor, double w) {
  const Matrices mt = assemble(m);
  const Eigen::MatrixXcd D = (mt.K - w * w * mt.M).cast<cd>() + cd(0, w) * mt.C.cast<cd>();
  Eigen::VectorXcd e = Eigen::VectorXcd::Zero(static_cast<Eigen::Index>(m.dofs()));
  e[static_cast<Eigen::Index>(rotor)] = 1.0;
  const Eigen::VectorXcd H = D.fullPivLu().solve(e);
  std::vector<Element> els = elements(m);
  Eigen::VectorXcd out(static_cast<Eigen::Index>(m.meshes.size() + m.shafts.size()));
  Eigen::Index k = 0;
  for (const Element& el : els)
    if (el.kind == Element::Kind::Mesh) out[k++] = cd(el.stiffness, w * el.damping) * el.g.cast<cd>().dot(H);
  for (const Element& el : els)
    if (el.kind == Element::Kind::Shaft) out[k++] = cd(el.stiffness, w * el.damping) * el.g.cast<cd>().dot(H);
  return out;
}

TEST(Frf, DirectSolveEqualsPhysicalCoordinates) {
  const Model m = chain();
  const Coordinates co = Coordinates::from_model(m);
  for (double f : {10.0, 100.0, 400.0, 3000.0}) {
    const Eigen::VectorXcd a = frf_direct(m, co, 0, 2 * kPi * f), b = physical(m, 0, 2 * kPi * f);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), kSolveRel * b.cwiseAbs().maxCoeff()) << f;
  }
}

TEST(Frf, EqualsFourierTransformOfTheExactImpulseResponse) {
  // A unit torque impulse at rotor r sets q̇(0+) = B e_r (q̈ = B u integrated over the impulse).
  // The element loads' impulse response y(t) then has the transfer function H(ω) = ∫₀^∞ y e^{−iωt} dt.
  // y decays like e^{−σt} with σ ≥ ~50 1/s here, so T = 1.2 s leaves < 1e-20; Simpson on a 2 µs grid
  // has error ~ (ω h)⁴/180 < 1e-9 for f < 2 kHz.
  const Model m = chain();
  const Coordinates co = Coordinates::from_model(m);
  const std::size_t rotor = 0;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * co.n));
  x0.tail(static_cast<Eigen::Index>(co.n)) = co.B.col(static_cast<Eigen::Index>(rotor));
  ExactOptions o;
  o.t_end = 1.2;
  o.dt = 2e-6;
  o.locate_peaks = false;
  const Response r = solve_exact(m, co, x0, o);
  const Eigen::Index N = r.t.size();
  ASSERT_EQ(N % 2, 1);
  for (double f : {37.0, 250.0, 1200.0}) {
    const double w = 2 * kPi * f;
    cd mesh = 0, shaft = 0;
    for (Eigen::Index i = 0; i < N; ++i) {
      const double wt = (i == 0 || i == N - 1) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const cd e = std::exp(cd(0, -w * r.t[i])) * (wt * o.dt / 3.0);
      mesh += r.mesh_force(i, 0) * e;
      shaft += r.shaft_torque(i, 0) * e;
    }
    const Eigen::VectorXcd h = frf_direct(m, co, rotor, w);
    EXPECT_LT(std::abs(mesh - h[0]), kFourierRel * std::abs(h[0])) << f;
    EXPECT_LT(std::abs(shaft - h[1]), kFourierRel * std::abs(h[1])) << f;
  }
}

TEST(Frf, ModalEqualsDirectOnlyForProportionalDamping) {
  Model m = load_model_file(kData + "/paper2022.toml");
  {
    const Coordinates co = Coordinates::from_model(m);
    FrfOptions o;
    o.points = 200;
    const FrfResult r = frequency_response(m, co, o);
    ASSERT_EQ(r.outputs.size(), 3u);
    EXPECT_EQ(r.outputs[0], "mesh_force_main");
    const double diff = (r.direct - r.modal).cwiseAbs().maxCoeff() / r.direct.cwiseAbs().maxCoeff();
    EXPECT_GT(diff, 1e-6);  // the classical-damping assumption shows at the resonances
  }
  for (Shaft& s : m.shafts) s.damping = 2e-6 * s.stiffness;
  for (Mesh& s : m.meshes) s.damping = 2e-6 * s.stiffness;
  const Coordinates co = Coordinates::from_model(m);
  FrfOptions o;
  o.points = 200;
  const FrfResult r = frequency_response(m, co, o);
  for (Eigen::Index j = 0; j < r.direct.cols(); ++j)
    EXPECT_LT((r.direct.col(j) - r.modal.col(j)).cwiseAbs().maxCoeff(), kProportionalRel * r.direct.col(j).cwiseAbs().maxCoeff()) << j;
}

TEST(Frf, LowFrequencyDeflectionStaysAccurateWithARigidMode) {
  // Free chain: at low frequency the mesh force per unit motor torque tends to the quasi-static
  // value of steady acceleration (rigid model), which the modal-coordinate solve keeps to ~1e-12.
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(4);
  u[0] = 1.0;
  const Eigen::VectorXd qs = co.quasi_static_loads(u);
  const double f_qs = qs[static_cast<Eigen::Index>(co.mesh_rows[0])];
  const Eigen::VectorXcd h = frf_direct(m, co, 0, 2 * kPi * 1e-3);
  EXPECT_NEAR(h[0].real(), f_qs, 1e-9 * std::abs(f_qs));
}

TEST(Frf, StiffMeshesStandingInForRigidGearsGiveTheRigidGearTrainsResponse) {
  // Gunter & Chen's steam-turbine train with its gears as meshes ~1e5 × above its highest mode
  // (tests/data/marine_steam_turbine_compliant.toml): the propeller-shaft torque per unit propeller
  // torque equals the rigid-gear train's, (K_r − ω²M_r + iωC_r) H_r = Tᵀe, θ = T H_r, built by hand
  // (rigid_gear_train.hpp), to the meshes' compliance (~(ω/ω_mesh)² ≈ 1e-12). With the ~3 Hz modes
  // taken for rigid, 2.71 Hz gave 9.0e-4 where the train gives 5.28.
  const Model m = load_model_file(kTestData + "/marine_steam_turbine_compliant.toml");
  const Coordinates co = Coordinates::from_model(m);
  const oracle::RigidGearTrain t = oracle::rigid_gear_train(m);
  const std::size_t propeller = m.rotor_index("propeller");
  const Shaft& s = m.shafts[0];
  ASSERT_EQ(s.name, "propeller_shaft");
  const Eigen::Index col = static_cast<Eigen::Index>(m.meshes.size());  // meshes, then shafts
  for (double f : {0.5, 2.71, 3.2, 21.0, 45.0}) {
    const double w = 2 * kPi * f;
    const Eigen::MatrixXcd D = (t.K - w * w * t.M).cast<cd>() + cd(0, w) * t.C.cast<cd>();
    const Eigen::VectorXcd H = D.fullPivLu().solve(t.T.row(static_cast<Eigen::Index>(propeller)).transpose().cast<cd>());
    const Eigen::VectorXcd theta = t.T.cast<cd>() * H;
    const cd expected = s.stiffness * (theta[static_cast<Eigen::Index>(s.from)] - theta[static_cast<Eigen::Index>(s.to)]);
    const cd got = frf_direct(m, co, propeller, w)[col];
    EXPECT_LT(std::abs(got - expected), 1e-7 * std::abs(expected)) << f << " Hz: " << std::abs(got) << " vs " << std::abs(expected);
  }
}

TEST(Frf, StiffMeshTrainsQuasiStaticLoadsAreTheRigidTrainsInertiaTorques) {
  // A torque u at the HP turbine accelerates the rigid train uniformly: α along its rigid shape ψ
  // (ψ = T·1 over the free coordinates scaled to turn alike, from rigid_gear_train's T) is
  // ψ_hp·u / ψᵀMψ, and the propeller shaft carries what accelerates the propeller: J_p·ψ_p·α,
  // with the shaft's deflection θ_propeller − θ_bull negative (the bull gear drags the propeller).
  const Model m = load_model_file(kTestData + "/marine_steam_turbine_compliant.toml");
  const Coordinates co = Coordinates::from_model(m);
  const oracle::RigidGearTrain t = oracle::rigid_gear_train(m);
  // Rigid shape: the null vector of K_r (shafts rigid too) — every free coordinate of one branch
  // turns with its shaft's other end; solve K_r ψ_r = 0 with ψ_r(propeller) = 1.
  Eigen::FullPivLU<Eigen::MatrixXd> lu(t.K);
  ASSERT_EQ(lu.kernel().cols(), 1);
  const Eigen::VectorXd psi = t.T * lu.kernel().col(0) / (t.T * lu.kernel().col(0))[static_cast<Eigen::Index>(m.rotor_index("propeller"))];
  Eigen::VectorXd M = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.dofs()));
  for (std::size_t i = 0; i < m.dofs(); ++i) M[static_cast<Eigen::Index>(i)] = m.rotors[i].inertia;
  const Eigen::Index hp = static_cast<Eigen::Index>(m.rotor_index("hp_turbine"));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(M.size());
  u[hp] = 1e4;  // N·m
  const double alpha = psi[hp] * u[hp] / psi.dot(M.cwiseProduct(psi));
  const double expected = -M[static_cast<Eigen::Index>(m.rotor_index("propeller"))] * alpha;  // ψ_propeller = 1
  const double got = co.quasi_static_loads(u)[static_cast<Eigen::Index>(co.shaft_rows[0])];
  EXPECT_NEAR(got / expected, 1.0, 1e-7) << got << " vs " << expected << " N*m";
}

TEST(Frf, RejectsBadOptions) {
  const Model m = chain();
  const Coordinates co = Coordinates::from_model(m);
  FrfOptions o;
  o.f_min_hz = 0;
  EXPECT_THROW(frequency_response(m, co, o), InputError);
  o = {};
  o.f_max_hz = 0.5;
  EXPECT_THROW(frequency_response(m, co, o), InputError);
  o = {};
  o.points = 1;
  EXPECT_THROW(frequency_response(m, co, o), InputError);
  o = {};
  o.rotor = 9;
  EXPECT_THROW(frequency_response(m, co, o), InputError);
}

}  // namespace
}  // namespace geardyn
