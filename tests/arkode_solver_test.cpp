// ARKODE (ARKStep ESDIRK) driver: the same oracles and checks as the CVODE path.
//
// 1. A single rotor on a ground spring and damper under a step torque (the textbook response of
//    lti_oracles.hpp), from rest:   u = F·H(t) → ┌J┐──k, c──┤frame   θ(t) = oracle::step(...).
// 2. The paper model's default scenario against the exact solver, with breakpoints at 2 s and 4 s,
//    and convergence as the tolerance tightens.
// 3. Statistics, step recording, and every bad-input path.
#include <gtest/gtest.h>

#include <cmath>

#include "geardyn/arkode_solver.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/model_file.hpp"
#include "lti_oracles.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

constexpr double kSdofAngleAbs = 1e-9;    // rad, SDOF step response at rtol 1e-10 (angle ~1e-2 rad)
constexpr double kPaperForceRel = 1e-5;   // mesh force, paper model, 3 s, rtol 1e-8 (measured ~1e-7)
constexpr double kPaperSpeedRel = 1e-7;   // rotor speeds, same run
constexpr double kMinFall = 30.0;         // error fall from rtol 1e-6 to 1e-9 (measured ~1000×)

// J = 0.01 kg·m², k = 100 N·m/rad, c = 0.1 N·m·s/rad (ζ = 0.05), F = 1 N·m.
const char* kSdofToml = R"(
[[rotor]]
name = "r"
inertia = 0.01
[[ground]]
rotor = "r"
stiffness = 100.0
damping = 0.1
[[torque]]
rotor = "r"
value = 1.0
[simulation]
t_end = 1.0
dt = 1e-3
)";

TEST(Arkode, SdofStepResponseMatchesTheClosedForm) {
  const Model m = load_model_string(kSdofToml, "sdof");
  const Coordinates co = Coordinates::from_model(m);
  ArkodeOptions o = ArkodeOptions::from_settings(m.simulation);
  const Response r = solve_arkode(m, co, o);
  const oracle::Sdof s{0.01, 100.0, 0.1};
  ASSERT_EQ(r.t.size(), 1001);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) worst = std::max(worst, std::abs(r.theta(i, 0) - oracle::step(s, 1.0, r.t[i])));
  EXPECT_LT(worst, kSdofAngleAbs);
  EXPECT_EQ(r.solver, "arkode");
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GT(r.stats.rhs_evals, r.stats.steps);
  EXPECT_EQ(r.stats.restarts, 0);
}

class ArkodePaper : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    m_ = new Model(load_model_file(kData + "/paper2022.toml", {{"simulation.t_end", "3"}}));
    co_ = new Coordinates(Coordinates::from_model(*m_));
    ExactOptions eo = ExactOptions::from_settings(m_->simulation);
    eo.locate_peaks = false;
    exact_ = new Response(solve_exact(*m_, *co_, eo));
  }
  static void TearDownTestSuite() {
    delete exact_;
    delete co_;
    delete m_;
  }
  static ResponseErrors run(double rtol, bool record) {
    ArkodeOptions o = ArkodeOptions::from_settings(m_->simulation);
    o.rtol = rtol;
    o.atol = rtol / 100.0;
    o.record_steps = record;
    last_ = solve_arkode(*m_, *co_, o);
    return compare_responses(last_, *exact_);
  }
  static Model* m_;
  static Coordinates* co_;
  static Response* exact_;
  static Response last_;
};
Model* ArkodePaper::m_ = nullptr;
Coordinates* ArkodePaper::co_ = nullptr;
Response* ArkodePaper::exact_ = nullptr;
Response ArkodePaper::last_;

TEST_F(ArkodePaper, AgreesWithTheExactSolutionAcrossBothBreakpoints) {
  const ResponseErrors e = run(1e-8, true);
  EXPECT_LT(e.mesh_force.relative(), kPaperForceRel);
  EXPECT_LT(e.omega.relative(), kPaperSpeedRel);
  EXPECT_EQ(last_.stats.restarts, 1);  // 3 s: one breakpoint (2 s) inside
  ASSERT_EQ(last_.stats.stop_times.size(), 1u);
  EXPECT_DOUBLE_EQ(last_.stats.stop_times[0], 2.0);
  // Every step recorded (plus located extrema), each with shafts + meshes loads.
  EXPECT_GE(static_cast<long>(last_.extra_t.size()), last_.stats.steps);
  ASSERT_FALSE(last_.extra_t.empty());
  EXPECT_EQ(last_.load_columns(), 3u);
  EXPECT_EQ(last_.extra_loads.size(), 3 * last_.extra_t.size());
}

TEST_F(ArkodePaper, GridOnlyModeGivesTheSameOutputsWithoutExtraSamples) {
  const ResponseErrors rec = run(1e-8, true);
  const Response recorded = last_;
  const ResponseErrors grid = run(1e-8, false);
  EXPECT_LE(last_.extra_t.size(), 1u);  // only the initial state, as in the CVODE driver
  EXPECT_LT(grid.mesh_force.relative(), kPaperForceRel);
  EXPECT_LT(compare_responses(last_, recorded).mesh_force.relative(), 10 * std::max(rec.mesh_force.relative(), grid.mesh_force.relative()));
}

TEST_F(ArkodePaper, ErrorFallsAsTheToleranceTightens) {
  const double loose = run(1e-6, false).mesh_force.relative();
  const double tight = run(1e-9, false).mesh_force.relative();
  EXPECT_GT(loose / tight, kMinFall) << "loose " << loose << " tight " << tight;
}

TEST(Arkode, RejectsBadOptions) {
  const Model m = load_model_string(kSdofToml, "sdof");
  const Coordinates co = Coordinates::from_model(m);
  auto with = [&](auto f) {
    ArkodeOptions o = ArkodeOptions::from_settings(m.simulation);
    f(o);
    return o;
  };
  EXPECT_THROW(solve_arkode(m, co, with([](ArkodeOptions& o) { o.rtol = 0; })), InputError);
  EXPECT_THROW(solve_arkode(m, co, with([](ArkodeOptions& o) { o.atol = -1; })), InputError);
  EXPECT_THROW(solve_arkode(m, co, with([](ArkodeOptions& o) { o.dt = 2; })), InputError);
  EXPECT_THROW(solve_arkode(m, co, with([](ArkodeOptions& o) { o.max_steps = 0; })), InputError);
  EXPECT_THROW(solve_arkode(m, co, with([](ArkodeOptions& o) { o.wall_budget = -1; })), InputError);
  EXPECT_THROW(parse_arkode_table("dopri"), InputError);
  EXPECT_EQ(parse_arkode_table("esdirk436"), ArkodeTable::Esdirk436L2sa);
}

// [simulation] wall_budget bounds an ARKODE run as it bounds CVODE's.
TEST(Arkode, WallBudgetFromTheModelFileStopsTheRun) {
  const Model m = load_model_file(kData + "/paper2022.toml", {parse_override("simulation.wall_budget=1e-3")});
  const ArkodeOptions o = ArkodeOptions::from_settings(m.simulation);
  EXPECT_EQ(o.wall_budget, 1e-3);
  try {
    solve_arkode(m, Coordinates::from_model(m), o);
    FAIL() << "the 8 s run finished within 1 ms";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("ARKStepEvolve stopped at t = "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wall-clock budget"), std::string::npos) << e.what();
  }
}

TEST(Arkode, TooMuchWorkIsASolverErrorNamingTheFlag) {
  const Model m = load_model_string(kSdofToml, "sdof");
  const Coordinates co = Coordinates::from_model(m);
  for (bool record : {true, false}) {
    ArkodeOptions o = ArkodeOptions::from_settings(m.simulation);
    o.max_steps = 1;
    o.dt = 0.5;
    o.record_steps = record;
    try {
      solve_arkode(m, co, o);
      FAIL() << "expected a SolverError";
    } catch (const SolverError& e) {
      EXPECT_NE(std::string(e.what()).find("ARK_TOO_MUCH_WORK"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace geardyn
