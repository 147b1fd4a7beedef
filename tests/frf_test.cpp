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

namespace geardyn {
namespace {

using cd = std::complex<double>;
const std::string kData = GEARDYN_DATA_DIR;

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
