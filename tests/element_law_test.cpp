// Element laws (element_law.hpp) and their evaluation from the integration coordinates
// (element_loads.hpp): the linear law, the registry of named laws, element states from the modal
// state, and the generalised force of a non-linear law with its Jacobian (checked against central
// differences of the force itself).
#include "geardyn/element_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

// A hardening spring F = k δ (1 + (δ/δ0)²) + c δ̇ whose stiffness also varies in time: every part of
// the tangent is exercised.
class CubicLaw final : public ElementLaw {
 public:
  CubicLaw(double k, double c, double d0) : k_(k), c_(c), d0_(d0) {}
  std::string name() const override { return "test_cubic"; }
  LinearPart linear() const override { return {k_, c_}; }
  double load(const ElementState& s) const override {
    const double r = s.deflection / d0_;
    return k_ * (1.0 + 0.1 * std::sin(s.t)) * s.deflection * (1.0 + r * r) + c_ * s.rate;
  }
  Tangent tangent(const ElementState& s) const override {
    const double r = s.deflection / d0_;
    return {k_ * (1.0 + 0.1 * std::sin(s.t)) * (1.0 + 3.0 * r * r), c_,
            k_ * 0.1 * std::cos(s.t) * s.deflection * (1.0 + r * r)};
  }

 private:
  double k_, c_, d0_;
};

TEST(LinearLaw, IsKDeltaPlusCRate) {
  const LinearLaw law(3.0, 0.5);
  ElementState s;
  s.deflection = 2.0;
  s.rate = -4.0;
  EXPECT_EQ(law.load(s), 3.0 * 2.0 + 0.5 * -4.0);
  EXPECT_TRUE(law.is_linear());
  EXPECT_FALSE(law.has_events());
  const Tangent t = law.tangent(s);
  EXPECT_EQ(t.d_deflection, 3.0);
  EXPECT_EQ(t.d_rate, 0.5);
  EXPECT_EQ(t.d_time, 0.0);
}

TEST(LawRegistry, BuildsRegisteredLawsAndNamesTheKnownOnes) {
  register_element_law("test_cubic", [](const LawArgs& a) -> LawPtr {
    return std::make_shared<CubicLaw>(a.linear.stiffness, a.linear.damping, a.parameters.at("d0"));
  });
  const LawPtr law = make_element_law("test_cubic", {"mesh 'main'", {2.0, 0.1}, {{"d0", 1e-5}}});
  EXPECT_EQ(law->name(), "test_cubic");
  EXPECT_EQ(law->linear().stiffness, 2.0);
  const LawPtr lin = make_element_law("linear", {"shaft 'I'", {5.0, 0.2}, {}});
  EXPECT_TRUE(lin->is_linear());
  try {
    make_element_law("backlash_v0", {"mesh 'main'", {1.0, 0.0}, {}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("mesh 'main': unknown element law 'backlash_v0' (known: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("linear"), std::string::npos) << msg;
    EXPECT_NE(msg.find("test_cubic"), std::string::npos) << msg;
  }
  EXPECT_THROW(make_element_law("linear", {"shaft 'I'", {5.0, 0.2}, {{"x", 1.0}}}), InputError);
}

// Element states from the modal state: deflection and rate are G q and G q̇, the phase is the
// reference rotor's absolute angle θ = Ψ q, computed independently here from the angles.
TEST(ElementLoads, StatesFollowTheDeflectionRowsAndTheReferenceRotor) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  Eigen::VectorXd x(2 * n);
  for (Eigen::Index i = 0; i < 2 * n; ++i) x[i] = 0.01 * static_cast<double>(i + 1) * (i % 2 ? -1.0 : 1.0);
  const Eigen::VectorXd theta = co.Psi * x.head(n), omega = co.Psi * x.tail(n);
  const std::size_t e = co.mesh_rows[0];
  const Mesh& g = m.meshes[0];
  const ElementState s = element_state(co, e, 0.25, x.data());
  // δ = rb_p θ_p − rb_w θ_w (the rigid-body part cancels; round-off of Ψ aside).
  const double delta = g.base_radius_pinion * theta[static_cast<Eigen::Index>(g.pinion)] -
                       g.base_radius_wheel * theta[static_cast<Eigen::Index>(g.wheel)];
  const double rate = g.base_radius_pinion * omega[static_cast<Eigen::Index>(g.pinion)] -
                      g.base_radius_wheel * omega[static_cast<Eigen::Index>(g.wheel)];
  EXPECT_NEAR(s.deflection, delta, 1e-12 * std::abs(theta.maxCoeff()));
  EXPECT_NEAR(s.rate, rate, 1e-12 * std::abs(omega.maxCoeff()));
  EXPECT_NEAR(s.phase, theta[static_cast<Eigen::Index>(g.pinion)], 1e-15);
  EXPECT_EQ(s.t, 0.25);
  EXPECT_EQ(element_load(co, e, 0.25, x.data()), g.stiffness * s.deflection + g.damping * s.rate);
  std::vector<double> row(static_cast<std::size_t>(2 * n));
  linear_load_row(co, e, row.data());
  double via_row = 0.0;
  for (Eigen::Index j = 0; j < 2 * n; ++j) via_row += row[static_cast<std::size_t>(j)] * x[j];
  EXPECT_NEAR(via_row, element_load(co, e, 0.25, x.data()), 1e-12 * std::abs(via_row));
}

// LawForcing: the excess of the cubic law over its linear part as modal accelerations, and its
// Jacobian against central differences.
TEST(ElementLoads, LawForcingJacobianMatchesFiniteDifferences) {
  Model m = load_model_file(kData + "/paper2022.toml");
  m.meshes[0].law = std::make_shared<CubicLaw>(m.meshes[0].stiffness, m.meshes[0].damping, 1e-5);
  const Coordinates co = Coordinates::from_model(m);
  const LawForcing f(co);
  ASSERT_FALSE(f.empty());
  const std::size_t n = co.n, N = 2 * n;
  std::vector<double> x(N);
  for (std::size_t i = 0; i < N; ++i) x[i] = 1e-6 * static_cast<double>(i + 1);
  x[n] = 50.0;  // a rigid-body speed: must not matter to the mesh
  const double t = 0.3;
  std::vector<double> J(N * N, 0.0);
  f.add_jacobian(co, t, x.data(), J.data());
  for (std::size_t j = 0; j < N; ++j) {
    const double h = 1e-6 * std::max(std::abs(x[j]), 1e-6);
    std::vector<double> xp = x, xm = x, ap(n, 0.0), am(n, 0.0);
    xp[j] += h;
    xm[j] -= h;
    f.add(co, t, xp.data(), ap.data());
    f.add(co, t, xm.data(), am.data());
    for (std::size_t i = 0; i < n; ++i) {
      const double fd = (ap[i] - am[i]) / (2 * h);
      const double an = J[j * N + n + i];
      EXPECT_NEAR(an, fd, 1e-5 * std::max(std::abs(fd), 1.0)) << "row " << i << " column " << j;
    }
  }
  // The excess vanishes where the law is linear to first order (δ = 0, t = 0): no force at rest.
  std::vector<double> zero(N, 0.0), acc(n, 0.0);
  f.add(co, 0.0, zero.data(), acc.data());
  for (double a : acc) EXPECT_EQ(a, 0.0);
}

}  // namespace
}  // namespace geardyn
