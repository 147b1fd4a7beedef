// The exact LTI solver against closed forms, and its self-consistency (dt, precision, breakpoints).
//
// The golden data and the other solvers rest on this solver; its correctness rests on the closed
// forms below (lti_oracles.hpp derives them) and on invariances that any discretisation error
// would break: halving the output step, switching to long double, moving a breakpoint off the grid.
#include "geardyn/exact_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>

#include "geardyn/error.hpp"
#include "geardyn/model_file.hpp"
#include "lti_oracles.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

// Tolerances (relative to the largest magnitude of the signal over the run unless said otherwise).
constexpr double kClosedFormRel = 1e-11;   // SDOF / rigid-body closed forms
constexpr double kDtInvarianceRel = 1e-12; // dt vs dt/2 at common times (issue 4 target)
constexpr double kPrecisionRel = 1e-10;    // double vs long double (issue 4 target)
constexpr double kPeakRel = 1e-8;          // located peak vs refined dense-grid peak
constexpr double kStoreRel = 1e-13;        // block output map vs store_sample()
// Grids with dt = 1e-4 and 1e-5 s do not share their sample times exactly in double (k·fl(1e-4) and
// 10k·fl(1e-5) differ by up to an ulp, 4.4e-16 s at 2 s); ω_max·ulp ≈ 2.3e-11 bounds the effect. A
// breakpoint handled one sample late would be off by O(1).
constexpr double kOffGridBreakpointRel = 1e-10;

double max_abs(const Eigen::MatrixXd& a) { return a.cwiseAbs().maxCoeff(); }

/// max |a(i) − b(stride·i)| / max |a|.
double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index stride = 1) {
  double d = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) d = std::max(d, std::abs(a(i, j) - b(stride * i, j)));
  const double s = max_abs(a);
  return s > 0 ? d / s : d;
}

ExactOptions opts(double t_end, double dt, ExactPrecision p = ExactPrecision::Double) {
  ExactOptions o;
  o.t_end = t_end;
  o.dt = dt;
  o.precision = p;
  return o;
}

struct SdofCase {
  const char* name;
  double c;  // N·m·s/rad for J = 0.02 kg·m², k = 800 N·m/rad (ω = 200 rad/s, critical c = 8)
};

class ExactSdof : public ::testing::TestWithParam<std::tuple<SdofCase, ExactPrecision>> {};

TEST_P(ExactSdof, StepRampAndHarmonicMatchClosedForms) {
  const auto [cs, prec] = GetParam();
  const oracle::Sdof s{0.02, 800.0, cs.c};
  Model m = oracle::sdof_model(s);
  const Coordinates co = Coordinates::from_model(m);

  // Step F = 3 N·m at t = 0.
  m.torques = {{}};
  m.torques[0].rotor = 0;
  m.torques[0].value = 3.0;
  {
    const Response r = solve_exact(m, co, opts(0.2, 1e-3, prec));
    Eigen::MatrixXd ref(r.t.size(), 1);
    for (Eigen::Index i = 0; i < r.t.size(); ++i) ref(i, 0) = oracle::step(s, 3.0, r.t[i]);
    EXPECT_LT(rel_diff(ref, r.theta), kClosedFormRel) << cs.name << " step";
  }
  // Ramp R = 50 N·m/s from t = 0 (ramp points (0, 0), (1, 50): slope 50 up to 1 s).
  m.torques[0] = {};
  m.torques[0].ramp = {{0.0, 0.0}, {1.0, 50.0}};
  {
    const Response r = solve_exact(m, co, opts(0.2, 1e-3, prec));
    Eigen::MatrixXd ref(r.t.size(), 1);
    for (Eigen::Index i = 0; i < r.t.size(); ++i) ref(i, 0) = oracle::ramp(s, 50.0, r.t[i]);
    EXPECT_LT(rel_diff(ref, r.theta), kClosedFormRel) << cs.name << " ramp";
  }
  // Harmonic a = 2 N·m at 45 Hz: after the free response has died out (e^{−σt} < 1e-14), the
  // steady state of the closed form.
  m.torques[0] = {};
  m.torques[0].amplitude = 2.0;
  m.torques[0].frequency_hz = 45.0;
  {
    // Slowest decay rate of the free response: σ (under, critical) or σ − sqrt(σ² − ω²) (over).
    const double sg = s.sigma(), w = s.omega();
    const double sigma_slow = sg - std::sqrt(std::max(0.0, sg * sg - w * w));
    const double t_settle = 40.0 / sigma_slow;
    const Response r = solve_exact(m, co, opts(t_settle + 0.1, 1e-3, prec));
    double d = 0.0, mx = 0.0;
    for (Eigen::Index i = 0; i < r.t.size(); ++i) {
      if (r.t[i] < t_settle) continue;
      const double ref = oracle::harmonic_steady(s, 2.0, 2 * 3.141592653589793 * 45.0, r.t[i]);
      d = std::max(d, std::abs(r.theta(i, 0) - ref));
      mx = std::max(mx, std::abs(ref));
    }
    EXPECT_LT(d / mx, kClosedFormRel * 10) << cs.name << " harmonic";  // long run: 10× allowance
  }
}

INSTANTIATE_TEST_SUITE_P(Damping, ExactSdof,
                         ::testing::Combine(::testing::Values(SdofCase{"under", 0.8}, SdofCase{"critical", 8.0},
                                                              SdofCase{"over", 24.0}),
                                            ::testing::Values(ExactPrecision::Double, ExactPrecision::LongDouble)),
                         [](const ::testing::TestParamInfo<std::tuple<SdofCase, ExactPrecision>>& i) {
                           return std::string(std::get<0>(i.param).name) +
                                  (std::get<1>(i.param) == ExactPrecision::Double ? "_double" : "_long_double");
                         });

TEST(ExactSolver, RigidBodyMotionIsFt2Over2J) {
  // Two rotors joined by a damped shaft, torque F on rotor 0 only: the total angular momentum obeys
  // d/dt Σ J_i ω_i = F, so Σ J_i θ_i = F t²/2 and Σ J_i ω_i = F t, whatever the shaft does.
  Model m;
  m.rotors = {{"a", 0.3}, {"b", 1.1}};
  m.shafts = {{"s", 0, 1, 2e4, 3.0}};
  m.torques = {{}};
  m.torques[0].value = 7.0;
  const Coordinates co = Coordinates::from_model(m);
  const Response r = solve_exact(m, co, opts(2.0, 1e-3));
  double dth = 0, dom = 0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double t = r.t[i];
    dth = std::max(dth, std::abs(0.3 * r.theta(i, 0) + 1.1 * r.theta(i, 1) - 7.0 * t * t / 2));
    dom = std::max(dom, std::abs(0.3 * r.omega(i, 0) + 1.1 * r.omega(i, 1) - 7.0 * t));
  }
  EXPECT_LT(dth / (7.0 * 2.0), kClosedFormRel);
  EXPECT_LT(dom / (7.0 * 2.0), kClosedFormRel);
}

class PaperModel : public ::testing::Test {
 protected:
  void SetUp() override {
    m = load_model_file(kData + "/paper2022.toml");
    co = Coordinates::from_model(m);
  }
  Model m;
  Coordinates co;
};

TEST_F(PaperModel, InvariantWhenTheOutputStepIsHalved) {
  ExactOptions a = ExactOptions::from_settings(m.simulation), b = a;
  a.locate_peaks = b.locate_peaks = false;
  b.dt = a.dt / 2;
  const Response ra = solve_exact(m, co, a), rb = solve_exact(m, co, b);
  ASSERT_EQ(rb.t.size(), 2 * ra.t.size() - 1);
  EXPECT_LT(rel_diff(ra.mesh_force, rb.mesh_force, 2), kDtInvarianceRel);
  EXPECT_LT(rel_diff(ra.mesh_deflection, rb.mesh_deflection, 2), kDtInvarianceRel);
  EXPECT_LT(rel_diff(ra.shaft_torque, rb.shaft_torque, 2), kDtInvarianceRel);
  EXPECT_LT(rel_diff(ra.omega, rb.omega, 2), kDtInvarianceRel);
  EXPECT_LT(rel_diff(ra.theta, rb.theta, 2), kDtInvarianceRel);
}

TEST_F(PaperModel, DoubleAgreesWithLongDouble) {
  ExactOptions a = ExactOptions::from_settings(m.simulation);
  a.locate_peaks = false;
  ExactOptions b = a;
  b.precision = ExactPrecision::LongDouble;
  const Response ra = solve_exact(m, co, a), rb = solve_exact(m, co, b);
  EXPECT_LT(rel_diff(ra.mesh_force, rb.mesh_force), kPrecisionRel);
  EXPECT_LT(rel_diff(ra.mesh_deflection, rb.mesh_deflection), kPrecisionRel);
  EXPECT_LT(rel_diff(ra.shaft_torque, rb.shaft_torque), kPrecisionRel);
  EXPECT_LT(rel_diff(ra.omega, rb.omega), kPrecisionRel);
  EXPECT_LT(rel_diff(ra.theta, rb.theta), kPrecisionRel);
}

TEST_F(PaperModel, BreakpointsAreHitAndOneExponentialPerStepLength) {
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.locate_peaks = false;
  const Response r = solve_exact(m, co, o);
  ASSERT_EQ(r.stats.stop_times.size(), 2u);
  EXPECT_EQ(r.stats.stop_times[0], 2.0);
  EXPECT_EQ(r.stats.stop_times[1], 4.0);
  EXPECT_EQ(r.stats.matrix_exponentials, 1);  // 2 s and 4 s lie on the 0.1 ms grid
  // Motor speed at 2 s from the rigid-body mode: net torque Tm − TL·rb1/rb2 on the chain.
  EXPECT_NEAR(r.omega(20000, 0), 5.2263e3, 1.0);
}

TEST_F(PaperModel, BreakpointBetweenOutputTimesIsExact) {
  // Move the switch-off from 2 s to 2.00003 s (between samples of the 0.1 ms grid): the response on a
  // grid that contains 2.00003 s (dt = 10 µs) must agree at the common times.
  m.torques[0].schedule[1].first = 2.00003;
  ExactOptions a = ExactOptions::from_settings(m.simulation), b = a;
  a.t_end = b.t_end = 2.01;
  a.locate_peaks = b.locate_peaks = false;
  b.dt = 1e-5;
  const Response ra = solve_exact(m, co, a), rb = solve_exact(m, co, b);
  // Two more step lengths than the on-grid run: the partial steps to and from 2.00003 s.
  EXPECT_EQ(ra.stats.matrix_exponentials - rb.stats.matrix_exponentials, 2);
  EXPECT_LT(rel_diff(ra.mesh_force, rb.mesh_force, 10), kOffGridBreakpointRel);
  EXPECT_LT(rel_diff(ra.shaft_torque, rb.shaft_torque, 10), kOffGridBreakpointRel);
  ASSERT_EQ(ra.extra_t.size(), 1u);  // the state at the breakpoint
  EXPECT_DOUBLE_EQ(ra.extra_t[0], 2.00003);
  EXPECT_NEAR(ra.extra_load(0, 2), rb.mesh_force(200003, 0), kOffGridBreakpointRel * max_abs(rb.mesh_force));
}

TEST_F(PaperModel, PeaksBetweenSamplesAreLocated) {
  // The 8.3 kHz mesh mode is under-sampled by the 0.1 ms grid. The located extrema on [0, 20 ms]
  // must reach the true maximum: a 0.1 µs grid refined by the parabola through the three samples
  // around its largest one (error ~ (ω h)⁴ ≈ 1e-9 for ω h = 5e-3).
  ExactOptions coarse = ExactOptions::from_settings(m.simulation), dense = coarse;
  coarse.t_end = dense.t_end = 0.02;
  dense.dt = 1e-7;
  dense.locate_peaks = false;
  const Response rc = solve_exact(m, co, coarse), rd = solve_exact(m, co, dense);
  ASSERT_FALSE(rc.extra_t.empty());
  const Eigen::Index nsh = static_cast<Eigen::Index>(m.shafts.size());
  for (Eigen::Index col = 0; col < nsh + 1; ++col) {
    auto coarse_value = [&](Eigen::Index i) { return col < nsh ? rc.shaft_torque(i, col) : rc.mesh_force(i, 0); };
    auto dense_value = [&](Eigen::Index i) { return col < nsh ? rd.shaft_torque(i, col) : rd.mesh_force(i, 0); };
    double grid_max = -1e300, located_max = -1e300;
    for (Eigen::Index i = 0; i < rc.t.size(); ++i) grid_max = std::max(grid_max, coarse_value(i));
    located_max = grid_max;
    for (std::size_t i = 0; i < rc.extra_t.size(); ++i) located_max = std::max(located_max, rc.extra_load(i, col));
    Eigen::Index imax = 1;
    for (Eigen::Index i = 1; i + 1 < rd.t.size(); ++i)
      if (dense_value(i) > dense_value(imax)) imax = i;
    const double a = dense_value(imax - 1), b = dense_value(imax), c = dense_value(imax + 1);
    const double true_max = b + (a - c) * (a - c) / (8.0 * (2.0 * b - a - c));  // parabola vertex
    EXPECT_NEAR(located_max, true_max, kPeakRel * std::abs(true_max)) << col;
    EXPECT_GT(located_max, grid_max) << col;  // the peak lies between output samples
  }
}

TEST_F(PaperModel, OutputsEqualStoreSample) {
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.t_end = 0.05;
  o.locate_peaks = false;
  const Eigen::MatrixXd X = exact_states(m, co, co.initial_state(m), o);
  const Response r = solve_exact(m, co, o);
  Response s = make_response(m, co, "check", r.t.size());
  for (Eigen::Index i = 0; i < r.t.size(); ++i) store_sample(co, X.col(i), i, s, r.t[i]);
  EXPECT_LT(rel_diff(s.mesh_force, r.mesh_force), kStoreRel);
  EXPECT_LT(rel_diff(s.shaft_torque, r.shaft_torque), kStoreRel);
  EXPECT_LT(rel_diff(s.theta, r.theta), kStoreRel);
  EXPECT_LT(rel_diff(s.omega, r.omega), kStoreRel);
}

TEST(ExactSolver, RejectsBadOptions) {
  const oracle::Sdof s{1.0, 1.0, 0.1};
  const Model m = oracle::sdof_model(s);
  const Coordinates co = Coordinates::from_model(m);
  EXPECT_THROW(solve_exact(m, co, opts(-1.0, 1e-3)), InputError);
  EXPECT_THROW(solve_exact(m, co, opts(1.0, 0.0)), InputError);
  EXPECT_THROW(solve_exact(m, co, Eigen::VectorXd::Zero(3), opts(1.0, 1e-3)), InputError);
}

}  // namespace
}  // namespace geardyn
