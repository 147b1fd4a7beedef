// Exact LTI solution vs CVODE on the default scenario (data/paper2022.toml: 8 s, 0.1 ms output grid,
// traction off at 2 s and on again at 4 s). Two independent methods — a matrix exponential of the
// piecewise-autonomous system and an adaptive BDF integrator — agree, and CVODE's error against the
// exact solution falls as its tolerances tighten (odeint-style convergence check).
//
// The exact solver is the reference: its own accuracy (double vs long double ≤ 1e-10, invariance to
// the output step ≤ 1e-12) is tested in exact_solver_test.cpp, so errors well above 1e-10 are CVODE's.
#include <gtest/gtest.h>

#include <cstdio>

#include "geardyn/cvode_solver.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

// Targets of the CVODE issue (relative error = max |error| over the grid / max |exact|).
constexpr double kDefaultLoadRel = 1e-6;   // mesh force and shaft torques at the default tolerances
constexpr double kDefaultSpeedRel = 1e-7;  // rotor speeds at the default tolerances
constexpr double kTightForceRel = 1e-8;    // mesh force at rtol = 1e-11 (measured 6.3e-9)
constexpr double kTightTorqueRel = 2e-8;   // shaft torques at rtol = 1e-11 (measured 7.0e-9)
constexpr double kTightSpeedRel = 1e-9;    // rotor speeds at rtol = 1e-11 (measured 9.9e-11; target 1e-7)
// Over rtol 1e-8 → 1e-11 the errors must fall at least this much (measured: force 207×, torque 53×,
// speed 59×).
constexpr double kMinOverallFall = 20.0;
// atol is tightened together with rtol: atol = rtol × 1 mrad. On this model the mesh mode's modal
// coordinate never exceeds 2.4e-7 rad (the shaft modes 0.19 and 0.04 rad), so at the default
// atol = 1e-12 rad the absolute tolerance, not rtol, sets the mesh-force error: with atol fixed the
// mesh-force error stays at 1.2e-7 for every rtol ≤ 1e-10 (measured) and rtol alone cannot reach 1e-8.
constexpr double kAtolPerRtol = 1e-3;  // rad

class DefaultScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    m_ = new Model(load_model_file(kData + "/paper2022.toml"));
    co_ = new Coordinates(Coordinates::from_model(*m_));
    ExactOptions o = ExactOptions::from_settings(m_->simulation);
    o.locate_peaks = false;
    exact_ = new Response(solve_exact(*m_, *co_, o));
  }
  static void TearDownTestSuite() {
    delete exact_;
    delete co_;
    delete m_;
  }
  static ResponseErrors run(const CvodeOptions& o, const char* label) {
    const Response r = solve_cvode(*m_, *co_, o);
    const ResponseErrors e = compare_responses(r, *exact_);
    std::printf("[ measured ] %s rtol %.0e atol %.0e rad: %ld steps, %.2f s; vs exact: mesh force %.2e, shaft torque %.2e, "
                "speed %.2e, deflection %.2e\n",
                label, o.rtol, o.atol, r.stats.steps, r.solve_seconds, e.mesh_force.relative(), e.shaft_torque.relative(),
                e.omega.relative(), e.mesh_deflection.relative());
    EXPECT_EQ(r.stats.stop_times, (std::vector<double>{2.0, 4.0}));  // both load breakpoints hit
    return e;
  }
  static Model* m_;
  static Coordinates* co_;
  static Response* exact_;
};
Model* DefaultScenario::m_ = nullptr;
Coordinates* DefaultScenario::co_ = nullptr;
Response* DefaultScenario::exact_ = nullptr;

TEST_F(DefaultScenario, CvodeAtDefaultTolerancesMeetsTheCvodeIssueTargets) {
  const ResponseErrors e = run(CvodeOptions::from_settings(m_->simulation), "default");
  EXPECT_LE(e.mesh_force.relative(), kDefaultLoadRel);
  EXPECT_LE(e.shaft_torque.relative(), kDefaultLoadRel);
  EXPECT_LE(e.omega.relative(), kDefaultSpeedRel);
}

TEST_F(DefaultScenario, CvodeErrorFallsAsRtolTightensFrom1e8To1e11) {
  const double rtols[] = {1e-8, 1e-9, 1e-10, 1e-11};
  std::vector<ResponseErrors> err;
  for (double rtol : rtols) {
    CvodeOptions o = CvodeOptions::from_settings(m_->simulation);
    o.rtol = rtol;
    o.atol = rtol * kAtolPerRtol;
    err.push_back(run(o, "sweep"));
  }
  for (std::size_t k = 1; k < err.size(); ++k) {
    EXPECT_LT(err[k].mesh_force.relative(), err[k - 1].mesh_force.relative()) << rtols[k];
    EXPECT_LT(err[k].shaft_torque.relative(), err[k - 1].shaft_torque.relative()) << rtols[k];
    EXPECT_LT(err[k].omega.relative(), err[k - 1].omega.relative()) << rtols[k];
  }
  const ResponseErrors &loose = err.front(), &tight = err.back();
  EXPECT_GE(loose.mesh_force.relative() / tight.mesh_force.relative(), kMinOverallFall);
  EXPECT_GE(loose.shaft_torque.relative() / tight.shaft_torque.relative(), kMinOverallFall);
  EXPECT_GE(loose.omega.relative() / tight.omega.relative(), kMinOverallFall);
  // rtol = 1e-11: the CVODE issue's mesh-force target, and speeds far inside theirs.
  EXPECT_LE(tight.mesh_force.relative(), kTightForceRel);
  EXPECT_LE(tight.shaft_torque.relative(), kTightTorqueRel);
  EXPECT_LE(tight.omega.relative(), kTightSpeedRel);
}

}  // namespace
}  // namespace geardyn
