// The solver interface and registry (solver.hpp) and the element-law seam (element_law.hpp):
//  - every solver is found by name in one registry, with its capabilities;
//  - a linear-only solver refuses a model carrying a law it cannot represent, naming itself and
//    the element; an integrator refuses a law with contact modes (no event location yet);
//  - a law defined here, in the test, runs through CVODE and ARKODE: it is checked against an
//    independent oracle (the exact solver on the model whose linear part *is* that law);
//  - the request is built from the one settings value; solvers keep their workspaces.
#include <gtest/gtest.h>

#include "test_text.hpp"

#include <cmath>
#include <cstdio>

#include "geardyn/arkode_solver.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/solver.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

// CVODE/ARKODE against exact at their default tolerances reach ~4e-8 / 1e-10 on the paper model
// (docs/theory/solvers.md); a law through the generalised-force path must do as well, within margin.
constexpr double kLawVsOracleRel = 1e-6;

// A law the library does not know: the mesh carries twice its linear stiffness. Declared
// non-linear, so every solver must go through load() and tangent(), never through k·δ + c·δ̇ of
// the linear part. Oracle: the same model with the mesh stiffness doubled, solved exactly.
class DoubledStiffnessLaw final : public ElementLaw {
 public:
  DoubledStiffnessLaw(double k, double c) : k_(k), c_(c) {}
  std::string name() const override { return "test_doubled_stiffness"; }
  LinearPart linear() const override { return {k_, c_}; }
  double load(const ElementState& s) const override { return 2.0 * k_ * s.deflection + c_ * s.rate; }
  Tangent tangent(const ElementState&) const override { return {2.0 * k_, c_, 0.0}; }

 private:
  double k_, c_;
};

// A law with two contact modes (what backlash will be): integrators without events must refuse it.
class TwoModeLaw final : public ElementLaw {
 public:
  std::string name() const override { return "test_two_modes"; }
  LinearPart linear() const override { return {1e8, 0.0}; }
  double load(const ElementState& s) const override { return s.mode == 0 ? 1e8 * s.deflection : 0.0; }
  Tangent tangent(const ElementState& s) const override { return {s.mode == 0 ? 1e8 : 0.0, 0.0, 0.0}; }
  int mode_count() const override { return 2; }
  int guard_count(int) const override { return 1; }
  double guard(int, int, const ElementState& s) const override { return s.deflection; }
  Crossing guard_direction(int mode, int) const override { return mode == 0 ? Crossing::Falling : Crossing::Rising; }
  int next_mode(int mode, int) const override { return 1 - mode; }
};

Model paper(double t_end) {
  Model m = load_model_file(kData + "/paper2022.toml");
  m.simulation.t_end = t_end;
  return m;
}

TEST(SolverRegistry, NamesEverySolverOnceInOrder) {
  std::vector<std::string> names;
  for (const SolverInfo& s : solver_registry()) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"cvode", "exact", "modal", "arkode"}));
  EXPECT_EQ(solver_names(), "cvode, exact, modal, arkode");
  for (const SolverInfo& s : solver_registry()) {
    EXPECT_EQ(find_solver(s.name).kind, s.kind);
    EXPECT_EQ(make_solver(s.kind)->name(), s.name);
    EXPECT_EQ(&solver_info(s.kind), &s);
  }
  EXPECT_TRUE(solver_info(SolverKind::Cvode).capabilities.nonlinear_laws);
  EXPECT_FALSE(solver_info(SolverKind::Exact).capabilities.nonlinear_laws);
  EXPECT_FALSE(solver_info(SolverKind::Modal).capabilities.nonlinear_laws);
  EXPECT_TRUE(solver_info(SolverKind::Cvode).capabilities.events);
  EXPECT_TRUE(solver_info(SolverKind::Arkode).capabilities.events);
  EXPECT_TRUE(solver_info(SolverKind::Exact).capabilities.events);  // piecewise-affine laws only
  EXPECT_TRUE(solver_info(SolverKind::Exact).capabilities.piecewise_affine);
  EXPECT_FALSE(solver_info(SolverKind::Modal).capabilities.piecewise_affine);
  EXPECT_FALSE(solver_info(SolverKind::Modal).capabilities.events);
}

TEST(SolverRegistry, UnknownNameListsTheKnownOnes) {
  try {
    find_solver("rk4");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "unknown solver 'rk4' (known: cvode, exact, modal, arkode)");
  }
}

TEST(SolverRegistry, ModelFileSolverIsAnEnumParsedOnce) {
  const Model m = load_model_file(kData + "/paper2022.toml", {{"simulation.solver", "arkode"}, {"simulation.method", "adams"}});
  EXPECT_EQ(m.simulation.solver, SolverKind::Arkode);
  EXPECT_EQ(m.simulation.method, CvodeMethod::Adams);
}

TEST(SolverCapabilities, LinearOnlySolversRefuseANonLinearLawNamingSolverAndElement) {
  Model m = paper(0.01);
  m.meshes[0].law = std::make_shared<DoubledStiffnessLaw>(m.meshes[0].stiffness, m.meshes[0].damping);
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  for (SolverKind k : {SolverKind::Exact, SolverKind::Modal}) {
    const std::string name = solver_info(k).name;
    try {
      make_solver(k)->solve(m, co, req);
      FAIL() << name << " answered a non-linear model";
    } catch (const InputError& e) {
      // exact takes piecewise-affine laws (mode_affine); this test law is not one.
      EXPECT_EQ(std::string(e.what()),
                k == SolverKind::Exact
                    ? "exact cannot solve mesh 'main': its element law 'test_doubled_stiffness' " + piecewise_affine_reason(*m.meshes[0].law) +
                          ", and the exact solver propagates affine modes only"
                    : name + " cannot solve mesh 'main': its element law 'test_doubled_stiffness' is not linear, and the " + name +
                          " solver represents linear laws only");
    }
  }
  // The direct entry points and the FRF refuse too.
  EXPECT_THROW(solve_exact(m, co), InputError);
  EXPECT_THROW(exact_states(m, co, co.initial_state(m), ExactOptions::from_settings(m.simulation)), InputError);
  EXPECT_THROW(frequency_response(m, co, FrfOptions{}), InputError);
  // The linear load map is refused as well: there is none.
  std::vector<double> row(2 * co.n);
  EXPECT_THROW(linear_load_row(co, co.mesh_rows[0], row.data()), InputError);
}

TEST(SolverCapabilities, ClosedFormSolversRefuseALawWithContactModes) {
  Model m = paper(0.01);
  m.meshes[0].law = std::make_shared<TwoModeLaw>();
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  for (SolverKind k : {SolverKind::Exact, SolverKind::Modal}) {
    try {
      make_solver(k)->solve(m, co, req);
      FAIL() << "no refusal";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(solver_info(k).name) + " cannot solve mesh 'main'"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(k == SolverKind::Exact ? "is not piecewise affine" : "switches between discrete states"),
                std::string::npos)
          << e.what();
    }
  }
}

// can_solve / solver_refusal is the one decision of which solver can solve a model: compare's
// reference and sweep's default solvers follow it, and each solver's refusal is its message.
TEST(SolverCapabilities, OneDecisionOfWhichSolverCanSolveAModel) {
  Model linear = paper(0.01), smooth = paper(0.01), modes = paper(0.01);
  smooth.meshes[0].law = std::make_shared<DoubledStiffnessLaw>(smooth.meshes[0].stiffness, smooth.meshes[0].damping);
  modes.meshes[0].law = std::make_shared<TwoModeLaw>();
  const std::vector<SolverKind> all{SolverKind::Cvode, SolverKind::Exact, SolverKind::Modal, SolverKind::Arkode};
  for (SolverKind k : all) EXPECT_TRUE(can_solve(k, Coordinates::from_model(linear))) << solver_info(k).name;
  EXPECT_EQ(default_sweep_solvers(linear), (std::vector<SolverKind>{SolverKind::Exact, SolverKind::Modal}));
  for (const Model* m : {&smooth, &modes}) {
    const Coordinates co = Coordinates::from_model(*m);
    EXPECT_TRUE(can_solve(SolverKind::Cvode, co));
    EXPECT_TRUE(can_solve(SolverKind::Arkode, co));
    EXPECT_FALSE(can_solve(SolverKind::Exact, co));
    EXPECT_FALSE(can_solve(SolverKind::Modal, co));
    EXPECT_EQ(default_sweep_solvers(*m), std::vector<SolverKind>{SolverKind::Cvode});
    const SolveRequest req = SolveRequest::make(*m, co, m->simulation);
    for (SolverKind k : {SolverKind::Exact, SolverKind::Modal}) {
      try {
        check_solver_supports(k, co, req);
        FAIL() << "no refusal";
      } catch (const InputError& e) {
        EXPECT_EQ(e.what(), solver_refusal(k, co));
      }
    }
  }
}

// The test law through both integrators vs the exact solution of the doubled-stiffness model.
TEST(ElementLawSeam, ATestLawRunsThroughCvodeAndArkodeAgainstTheExactOracle) {
  Model with_law = paper(2.5);  // through the 2 s breakpoint
  const Mesh& g = with_law.meshes[0];
  with_law.meshes[0].law = std::make_shared<DoubledStiffnessLaw>(g.stiffness, g.damping);
  Model oracle_model = paper(2.5);
  oracle_model.meshes[0].stiffness *= 2.0;

  const Coordinates co_oracle = Coordinates::from_model(oracle_model);
  const Response oracle = solve_exact(oracle_model, co_oracle);
  const Coordinates co = Coordinates::from_model(with_law);
  // The coordinates are those of the linear part: the mesh mode is lower than the oracle's.
  EXPECT_LT(co.omega.maxCoeff(), co_oracle.omega.maxCoeff() / 1.3);
  for (SolverKind k : {SolverKind::Cvode, SolverKind::Arkode}) {
    const Response r = make_solver(k)->solve(with_law, co, SolveRequest::make(with_law, co, with_law.simulation));
    const ResponseErrors e = compare_responses(r, oracle);
    std::printf("[ measured ] %s with the test law vs exact(2k): mesh force %.2e, shaft torque %.2e, speed %.2e, %ld steps\n",
                solver_info(k).name, e.mesh_force.relative(), e.shaft_torque.relative(), e.omega.relative(), r.stats.steps);
    EXPECT_LT(e.mesh_force.relative(), kLawVsOracleRel) << solver_info(k).name;
    EXPECT_LT(e.shaft_torque.relative(), kLawVsOracleRel) << solver_info(k).name;
    EXPECT_LT(e.omega.relative(), kLawVsOracleRel) << solver_info(k).name;
    // The step loads are the law's too: the largest recorded mesh force matches the oracle's peak.
    double peak = 0.0, peak_oracle = oracle.mesh_force.cwiseAbs().maxCoeff();
    for (std::size_t i = 0; i < r.extra_t.size(); ++i)
      peak = std::max(peak, std::abs(r.extra_load(i, with_law.shafts.size())));
    EXPECT_NEAR(peak, peak_oracle, 1e-3 * peak_oracle);
  }
}

TEST(SolveRequest, IsBuiltFromTheSettingsAndValidatesThem) {
  Model m = paper(8.0);
  const Coordinates co = Coordinates::from_model(m);
  SimulationSettings s = m.simulation;
  s.t_end = 3.0;
  const SolveRequest r = SolveRequest::make(m, co, s);
  EXPECT_EQ(r.grid.size(), 30001);
  EXPECT_EQ(r.t_end, 3.0);
  EXPECT_EQ(r.breakpoints, (std::vector<double>{2.0}));  // the 4 s breakpoint is after the end
  EXPECT_FALSE(r.explicit_initial_state);
  s.dt = -1.0;
  EXPECT_THROW(SolveRequest::make(m, co, s), InputError);
  s = m.simulation;
  s.max_samples = 10;
  EXPECT_THROW(SolveRequest::make(m, co, s), InputError);
  EXPECT_THROW(SolveRequest::make(m, co, m.simulation, Eigen::VectorXd::Zero(3)), InputError);
}

// An end time before a breakpoint gives no empty segment after it: the model says 8 s (loads
// switch at 2 and 4 s), the run's own settings 3 s. (Before the request carried the breakpoints,
// responses took them from the model's t_end and the summary had an empty [4, 3) segment.)
TEST(SolveRequest, ARunEndingBeforeABreakpointHasNoEmptySegment) {
  const Model m = paper(8.0);
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions eo = ExactOptions::from_settings(m.simulation);
  ModalOptions mo = ModalOptions::from_settings(m.simulation);
  CvodeOptions cv = CvodeOptions::from_settings(m.simulation);
  eo.t_end = mo.t_end = cv.t_end = 3.0;
  for (const Response& r : {solve_exact(m, co, eo), solve_modal(m, co, mo), solve_cvode(m, co, cv)}) {
    EXPECT_EQ(r.breakpoints, (std::vector<double>{2.0})) << r.solver;
    const Summary sum = summarize(m, co, r);
    ASSERT_EQ(sum.meshes[0].segments.size(), 2u) << r.solver;
    for (const auto& seg : sum.meshes[0].segments) EXPECT_TRUE(std::isfinite(seg.max)) << r.solver;
  }
}

// A solver object keeps its workspace: the second solve re-initialises it and gives the same bits.
TEST(SolverWorkspace, ReusedIntegratorsAreBitIdenticalToFreshOnes) {
  const Model m = paper(0.3);
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  for (SolverKind k : {SolverKind::Cvode, SolverKind::Arkode}) {
    auto solver = make_solver(k);
    const Response a = solver->solve(m, co, req);
    const Response b = solver->solve(m, co, req);
    const Response fresh = make_solver(k)->solve(m, co, req);
    EXPECT_EQ(a.stats.steps, b.stats.steps) << solver_info(k).name;
    EXPECT_TRUE(a.mesh_force == b.mesh_force) << solver_info(k).name;
    EXPECT_TRUE(b.theta == fresh.theta) << solver_info(k).name;
    EXPECT_EQ(b.extra_loads, fresh.extra_loads) << solver_info(k).name;
  }
  ArkodeSolver ark;
  ark.solve(m, co, req);
  ark.solve(m, co, req);
  EXPECT_EQ(ark.workspace().solves(), 2);
}

// Ground torques are output columns; a ground damper sees the rigid-body speed: on the road-load
// model the road torque is c·ω_load at every sample (c = 1.4216 N·m·s/rad, the file's value).
TEST(GroundTorque, IsTheGroundLawOnTheFullRotorSpeed) {
  Model m = load_model_file(kData + "/paper2022_road_load.toml");
  m.simulation.t_end = 1.0;
  const Coordinates co = Coordinates::from_model(m);
  ASSERT_EQ(m.grounds.size(), 1u);
  const double c = m.grounds[0].damping;
  const std::size_t rotor = m.grounds[0].rotor;
  for (SolverKind k : {SolverKind::Exact, SolverKind::Cvode, SolverKind::Modal}) {
    const Response r = make_solver(k)->solve(m, co, SolveRequest::make(m, co, m.simulation));
    ASSERT_EQ(r.grounds, (std::vector<std::string>{m.grounds[0].name}));
    ASSERT_EQ(r.ground_torque.cols(), 1);
    const double speed_max = r.omega.col(static_cast<Eigen::Index>(rotor)).cwiseAbs().maxCoeff();
    EXPECT_GT(speed_max, 10.0);
    const double diff =
        (r.ground_torque.col(0) - c * r.omega.col(static_cast<Eigen::Index>(rotor))).cwiseAbs().maxCoeff();
    EXPECT_LT(diff, 1e-9 * c * speed_max) << solver_info(k).name;
  }
}

// Every solver leaves the modal state and modes of its last sample (Response::final_state), where
// a later solve can start from. Oracles: the last row of its own outputs (θ = Ψq, ω = Ψq̇), and the
// exact solution's state (exact_states) within the solver's accuracy on the elastic coordinates.
TEST(FinalState, IsTheLastSamplesModalStateForEverySolver) {
  const Model m = load_model_file(kData + "/paper2022.toml", {{"simulation.t_end", "0.05"}});
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const Eigen::VectorXd xe = exact_states(m, co, req.x0, ExactOptions::from_settings(m.simulation)).col(req.grid.size() - 1);
  const Eigen::Index n = static_cast<Eigen::Index>(co.n), last = req.grid.size() - 1;
  for (const SolverInfo& info : solver_registry()) {
    const Response r = make_solver(info.kind)->solve(m, co, req);
    ASSERT_EQ(r.final_state.size(), 2 * n) << info.name;
    EXPECT_EQ(r.final_modes, std::vector<int>(co.elems.size(), 0)) << info.name;
    const Eigen::VectorXd th = co.Psi * r.final_state.head(n), om = co.Psi * r.final_state.tail(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      EXPECT_NEAR(th[j], r.theta(last, j), 1e-12 * std::abs(r.theta(last, j))) << info.name;
      EXPECT_NEAR(om[j], r.omega(last, j), 1e-12 * std::abs(r.omega(last, j))) << info.name;
    }
    // Elastic coordinates against exact: classical damping (modal) differs from the full damping
    // at the 1e-2 level on this model, the integrators at their tolerance.
    const double tol = info.kind == SolverKind::Modal ? 5e-2 : info.kind == SolverKind::Exact ? 1e-13 : 1e-5;
    double d = 0.0, ref = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (co.rigid[static_cast<std::size_t>(j)]) continue;
      d = std::max({d, std::abs(r.final_state[j] - xe[j])});
      ref = std::max(ref, std::abs(xe[j]));
    }
    EXPECT_LT(d / ref, tol) << info.name;
  }
}

// With contact modes: the last event's mode, and the state the 80-bit run ends in.
TEST(FinalState, CarriesTheContactModeOfABacklashRun) {
  const Model m = load_model_file(kData + "/paper2022_backlash.toml", {{"simulation.t_end", "2.0105"}});
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  ExactTuning ld;
  ld.precision = ExactPrecision::LongDouble;
  const Response r = make_solver(SolverKind::Exact)->solve(m, co, req), rl = ExactSolver(ld).solve(m, co, req);
  const Response cv = make_solver(SolverKind::Cvode)->solve(m, co, req);
  ASSERT_FALSE(r.events.empty());
  const std::size_t mesh = co.mesh_rows[0];
  EXPECT_EQ(r.final_modes[mesh], r.events.back().to);
  EXPECT_EQ(cv.final_modes[mesh], r.events.back().to);
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  for (Eigen::Index j = 0; j < 2 * n; ++j)
    if (!co.rigid[static_cast<std::size_t>(j % n)]) {
      EXPECT_NEAR(r.final_state[j], rl.final_state[j], 1e-9 * rl.final_state.segment(j < n ? 0 : n, n).cwiseAbs().maxCoeff()) << j;
    }
}

using test::sci;

// ∂x(t)/∂x(0) of CVODES (forward sensitivities, Ṡ = J S) against the exact propagator's. The
// difference is measured per column relative to the column's largest entry, after balancing
// (rates divided by the highest modal frequency), so that angle and rate entries weigh alike.
double sensitivity_difference(const Coordinates& co, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  const double w = co.omega.maxCoeff();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(2 * n);
  d.tail(n).setConstant(1.0 / w);
  double worst = 0.0;
  for (Eigen::Index j = 0; j < 2 * n; ++j) {
    const double cj = j < n ? 1.0 : w;  // the column's perturbation, balanced
    const Eigen::VectorXd ca = d.cwiseProduct(a.col(j)) * cj, cb = d.cwiseProduct(b.col(j)) * cj;
    worst = std::max(worst, (ca - cb).cwiseAbs().maxCoeff() / cb.cwiseAbs().maxCoeff());
  }
  return worst;
}

// A linear model with a torque schedule (restarts at its breakpoints): S = exp(A t).
TEST(Sensitivity, CvodesIsTheExponentialOnALinearModel) {
  const Model m = load_model_file(kData + "/paper2022.toml", {{"simulation.t_end", "0.05"}, {"simulation.rtol", "1e-10"}});
  const Coordinates co = Coordinates::from_model(m);
  SolveRequest req = SolveRequest::make(m, co, m.simulation);
  req.outputs.sensitivity = true;
  req.outputs.step_loads = req.outputs.extrema = false;
  const Response e = make_solver(SolverKind::Exact)->solve(m, co, req), c = make_solver(SolverKind::Cvode)->solve(m, co, req);
  ASSERT_EQ(c.final_sensitivity.rows(), 2 * static_cast<Eigen::Index>(co.n));
  const double d = sensitivity_difference(co, c.final_sensitivity, e.final_sensitivity);
  EXPECT_LT(d, 1e-6);
  EXPECT_GT(d, 0.0);  // two independent computations
  RecordProperty("cvodes_vs_exponential", sci(d));
  // Without the request nothing is computed, and ARKODE refuses it.
  req.outputs.sensitivity = false;
  EXPECT_EQ(make_solver(SolverKind::Cvode)->solve(m, co, req).final_sensitivity.size(), 0);
  req.outputs.sensitivity = true;
  EXPECT_THROW(make_solver(SolverKind::Arkode)->solve(m, co, req), InputError);
}

// CVODES's and the exact propagator's ∂x(t_end)/∂x(0) on an event model, with the event count of
// both; the difference as sensitivity_difference().
struct EventSensitivity {
  long events = 0, cvode_events = 0;
  double difference = 0.0;
  Eigen::MatrixXd cvode;
};
EventSensitivity event_sensitivity(const Model& m) {
  const Coordinates co = Coordinates::from_model(m);
  SolveRequest req = SolveRequest::make(m, co, m.simulation);
  req.outputs.sensitivity = true;
  req.outputs.step_loads = req.outputs.extrema = false;
  const Response e = make_solver(SolverKind::Exact)->solve(m, co, req), c = make_solver(SolverKind::Cvode)->solve(m, co, req);
  return {e.stats.events, c.stats.events, sensitivity_difference(co, c.final_sensitivity, e.final_sensitivity),
          c.final_sensitivity};
}

// The backlash pair with its damper only in contact: the field jumps at every impact and
// separation, so S crosses each by its saltation matrix (CVODES re-initialised there).
TEST(Sensitivity, CvodesCrossesImpactsByTheirSaltationMatrices) {
  const Model m = load_model_file(kData + "/gear_pair_backlash.toml",
                                  {{"torque.0.amplitude", "90 N*m"}, {"torque.0.frequency", "1500 Hz"},
                                   {"mesh.main.damping_in_clearance", "false"}, {"simulation.t_end", "4 ms"},
                                   {"simulation.dt", "1 ms"}, {"simulation.rtol", "1e-11"}});
  const EventSensitivity r = event_sensitivity(m);
  ASSERT_GE(r.events, 6);
  ASSERT_EQ(r.cvode_events, r.events);
  EXPECT_LT(r.difference, 1e-5);
  RecordProperty("events", std::to_string(r.events));
  RecordProperty("cvodes_vs_exact_propagator", sci(r.difference));
  // The same solver object twice (its workspace and sensitivity memory kept): the same matrix.
  const Coordinates co = Coordinates::from_model(m);
  SolveRequest req = SolveRequest::make(m, co, m.simulation);
  req.outputs.sensitivity = true;
  req.outputs.step_loads = req.outputs.extrema = false;
  std::unique_ptr<Solver> cv = make_solver(SolverKind::Cvode);
  cv->solve(m, co, req);
  EXPECT_EQ(cv->solve(m, co, req).final_sensitivity, r.cvode);
}

// A rectangular stiffness under angle phase: its switches are roots of φ = z θ_pinion − bound, a
// guard in the absolute angle (guard_gradient's phase part), and the mesh force jumps by Δk·δ there.
TEST(Sensitivity, CvodesCrossesAngleGuardedStiffnessSwitches) {
  const EventSensitivity r = event_sensitivity(load_model_file(
      kData + "/paper2022_mesh_stiffness.toml", {{"simulation.t_end", "0.06"}, {"simulation.dt", "1 ms"}, {"simulation.rtol", "1e-11"}}));
  ASSERT_GE(r.events, 20);
  ASSERT_EQ(r.cvode_events, r.events);
  EXPECT_LT(r.difference, 1e-5);
  RecordProperty("events", std::to_string(r.events));
  RecordProperty("cvodes_vs_exact_propagator", sci(r.difference));
}

}  // namespace
}  // namespace geardyn
