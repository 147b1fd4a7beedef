// Solver robustness: extremely stiff, undamped, badly scaled and near-singular networks and very
// long runs either solve correctly (exact and CVODE agree) or fail with a one-line diagnostic;
// none hangs (CVODE runs carry a wall-clock budget, [simulation] wall_budget).
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"

namespace geardyn {
namespace {

const std::string kPaper = std::string(GEARDYN_DATA_DIR) + "/paper2022.toml";

// Agreement required between exact and CVODE, relative to the largest exact value of each quantity.
constexpr double kAgreement = 1e-6;
// Budget for every CVODE solve in this file, s: far above what they need, so that a regression
// shows as a SolverError instead of a hung test.
constexpr double kBudgetSeconds = 300.0;

Model paper(std::vector<std::string> sets) {
  // 0.2 s covers the start-up transient of the step torques; tight tolerances (the defaults target
  // 1e-5-class accuracy, see cvode_solver.hpp).
  sets.insert(sets.end(), {"simulation.t_end=0.2", "simulation.dt=1e-4", "simulation.rtol=1e-12", "simulation.atol=1e-16",
                           "simulation.wall_budget=" + std::to_string(kBudgetSeconds)});
  std::vector<Override> o;
  for (const auto& s : sets) o.push_back(parse_override(s));
  return load_model_file(kPaper, o);
}

void expect_agreement(const Model& m, const char* what, double agreement = kAgreement) {
  const Coordinates co = Coordinates::from_model(m);
  const Response exact = solve_exact(m, co);
  const Response cvode = solve_cvode(m, co);
  const ResponseErrors e = compare_responses(cvode, exact);
  EXPECT_LE(e.mesh_force.relative(), agreement) << what;
  EXPECT_LE(e.mesh_deflection.relative(), agreement) << what;
  EXPECT_LE(e.shaft_torque.relative(), agreement) << what;
  EXPECT_LE(e.omega.relative(), agreement) << what;
  EXPECT_LE(e.theta.relative(), agreement) << what;
}

// Mesh stiffness 1e12 N/m (≈ 5000× the paper's): the mesh mode moves to ~1e6 rad/s, the
// stiffness ratio of the network to ~1e7.
TEST(Robustness, PaperModelWithMeshStiffness1e12Solves) {
  const Model m = paper({"mesh.main.stiffness=1e12"});
  ASSERT_EQ(m.meshes[0].stiffness, 1e12);
  expect_agreement(m, "mesh stiffness 1e12 N/m");
}

// No damping at all: every elastic mode rings forever; CVODE must not drift from the exact answer.
TEST(Robustness, ZeroDampingPaperModelSolves) {
  const Model m = paper({"shaft.*.damping_ratio=0", "mesh.main.damping_ratio=0"});
  for (const auto& s : m.shafts) ASSERT_EQ(s.damping, 0.0);
  ASSERT_EQ(m.meshes[0].damping, 0.0);
  expect_agreement(m, "zero damping");
}

// Both at once: a 1e6 rad/s mode that never decays. At these tolerances CVODE's mesh force is
// within 1.9e-6 of exact (measured); the bound is 1e-5.
TEST(Robustness, StiffAndUndampedSolves) {
  expect_agreement(paper({"mesh.main.stiffness=1e12", "shaft.*.damping_ratio=0", "mesh.main.damping_ratio=0"}),
                   "stiff and undamped", 1e-5);
}

// Either a correct solution or a single-line geardyn::Error, within the budget.
void solves_or_diagnoses(const Model& m, const char* what) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    expect_agreement(m, what);
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_FALSE(msg.empty()) << what;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << what << ": " << msg;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2 * kBudgetSeconds) << what;
}

// Inertias over ten orders of magnitude (motor 1e-6 kg·m², load 1e4 kg·m²).
TEST(Robustness, InertiasSpreadOverTenOrdersOfMagnitude) {
  solves_or_diagnoses(paper({"rotor.motor.inertia=1e-6", "rotor.load.inertia=1e4"}), "inertia spread 1e10");
}

// Nearly singular stiffness: one shaft 1e-9 N·m/rad (an elastic mode far below the others, close
// to the rigid-mode threshold).
TEST(Robustness, NearlySingularStiffness) {
  solves_or_diagnoses(paper({"shaft.II.stiffness=1e-9"}), "shaft II 1e-9 N*m/rad");
}

// A very long CVODE run stops at its wall-clock budget with a SolverError naming it, instead of
// running on. The budget comes from the model file ([simulation] wall_budget).
TEST(Robustness, WallBudgetFromTheModelFileStopsAVeryLongRun) {
  const Model m = load_model_file(kPaper, {parse_override("simulation.t_end=5000"), parse_override("simulation.dt=0.01"),
                                           parse_override("simulation.wall_budget=0.5")});
  EXPECT_EQ(m.simulation.wall_budget, 0.5);
  const Coordinates co = Coordinates::from_model(m);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    solve_cvode(m, co);
    FAIL() << "a 5000 s run finished within 0.5 s of wall time";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("budget"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

// The exact solver needs no budget: its cost is one exponential per step length, so a very long
// run on a coarse grid is fast and stays finite (the rigid-body angle reaches ~1e11 rad). Peak
// location is off: it scans each step on a sub-grid of the fastest mode (~66000 points per 1 s step).
TEST(Robustness, VeryLongExactRunStaysFinite) {
  const Model m = load_model_file(kPaper, {parse_override("simulation.t_end=20000"), parse_override("simulation.dt=1")});
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.locate_peaks = false;
  const Response r = solve_exact(m, co, o);
  ASSERT_EQ(r.t.size(), 20001);
  EXPECT_TRUE(r.theta.allFinite());
  EXPECT_TRUE(r.mesh_force.allFinite());
}

}  // namespace
}  // namespace geardyn
