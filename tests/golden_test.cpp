// Every solver against the golden regression data in data/golden/ (see its README and golden.hpp).
//
// The golden files are REGRESSION GUARDS, NOT ORACLES. The long-double exact solver wrote them, so
// agreeing with them proves only that nothing has changed since they were written. Their
// correctness rests on the oracle tests: the exact solver's closed forms and its dt- and
// precision-invariance (exact_solver_test.cpp), modal = exact under proportional damping
// (modal_solver_test.cpp), exact vs CVODE (exact_vs_cvode_test.cpp). When a test here fails, find
// what changed the response; regenerate the files only if the change is intended, and say why.
//
// Each solver runs on the golden grid (the model's [simulation] t_end, one sample every 2 ms) and
// must match within its own accuracy: exact (double) to the double-vs-long-double bound, CVODE at
// its default tolerances to the accuracy targets of the CVODE issue, modal superposition to the
// known size of its classical-damping error on that model (measured, with a margin of about 2×).
#include "geardyn/golden.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "geardyn/arkode_solver.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

// Tolerances: relative error = max |x − golden| over samples and columns / max |golden|, per quantity.
constexpr double kRegenerateRel = 1e-12;  // golden_reference() now vs the stored file (same code, same precision)
constexpr double kExactDoubleRel = 1e-10; // exact in double vs long double (issue 4 target)
// CVODE at default tolerances (rtol 1e-10, atol 1e-12 rad): the CVODE issue's targets.
constexpr double kCvodeLoadRel = 1e-6;    // mesh deflection, mesh force, shaft torques
constexpr double kCvodeSpeedRel = 1e-7;   // rotor speeds and angles

struct Bound {
  double deflection, force, torque, speed, angle;
};

struct Case {
  const char* model;   // data/<model>.toml and data/golden/<model>.csv
  const char* solver;  // exact | cvode | arkode | modal
  Bound bound;
};

std::string case_name(const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.model) + "_" + i.param.solver; }
void PrintTo(const Case& c, std::ostream* os) { *os << c.model << " / " << c.solver; }

Response load_golden(const std::string& model) {
  const std::string path = kData + "/golden/" + model + ".csv";
  std::ifstream in(path);
  if (!in) throw Error(path + ": missing (regenerate with: cmake --build BUILD --target golden)");
  return read_csv(in, path);
}

double golden_dt(const Response& g) { return g.t[1] - g.t[0]; }

class GoldenSolver : public ::testing::TestWithParam<Case> {};

TEST_P(GoldenSolver, MatchesWithinItsTolerance) {
  const Case& c = GetParam();
  const Response g = load_golden(c.model);
  Model m = load_model_file(kData + "/" + c.model + ".toml");
  ASSERT_EQ(g.t[g.t.size() - 1], m.simulation.t_end) << "the golden file is of another scenario; regenerate it";
  m.simulation.dt = golden_dt(g);
  const Coordinates co = Coordinates::from_model(m);
  // Every solver through the registry, on the model's own settings (the exact one without the
  // peak scan, which the golden grid does not need).
  SolveRequest req = SolveRequest::make(m, co, m.simulation);
  if (std::string(c.solver) == "exact") req.outputs.extrema = false;
  const Response r = make_solver(c.solver)->solve(m, co, req);
  const ResponseErrors e = compare_responses(r, g);
  EXPECT_LE(e.mesh_deflection.relative(), c.bound.deflection) << "t = " << e.mesh_deflection.t_at_max;
  EXPECT_LE(e.mesh_force.relative(), c.bound.force) << "t = " << e.mesh_force.t_at_max;
  EXPECT_LE(e.shaft_torque.relative(), c.bound.torque) << "t = " << e.shaft_torque.t_at_max;
  EXPECT_LE(e.omega.relative(), c.bound.speed) << "t = " << e.omega.t_at_max;
  EXPECT_LE(e.theta.relative(), c.bound.angle) << "t = " << e.theta.t_at_max;
  std::printf("[ measured ] %s %s vs golden: deflection %.2e force %.2e torque %.2e speed %.2e angle %.2e (%.3f s)\n",
              c.model, c.solver, e.mesh_deflection.relative(), e.mesh_force.relative(), e.shaft_torque.relative(),
              e.omega.relative(), e.theta.relative(), r.solve_seconds);
}

constexpr Bound kExact{kExactDoubleRel, kExactDoubleRel, kExactDoubleRel, kExactDoubleRel, kExactDoubleRel};
// ARKODE at the same [simulation] tolerances must meet the same bound as CVODE.
constexpr Bound kCvode{kCvodeLoadRel, kCvodeLoadRel, kCvodeLoadRel, kCvodeSpeedRel, kCvodeSpeedRel};

// Modal: the classical-damping error (dropping the off-diagonal modal damping) of each model,
// measured against golden on this grid, about 2× margin. Measured (2 ms grid):
//   paper2022              deflection/force 4.2e-3, torque 1.7e-3, speed 5.2e-5, angle 2.0e-8
//   paper2022_as_computed  deflection/force 2.1e-4, torque 1.4e-3, speed 2.8e-6, angle 6.8e-10
//   paper2022_road_load    deflection/force 1.9e-2, torque 5.2e-2, speed 8.2e-3, angle 5.5e-5
//     (the road damper damps the rigid-body mode and couples it into the elastic ones; classical
//      damping keeps only its diagonal)
INSTANTIATE_TEST_SUITE_P(
    BundledModels, GoldenSolver,
    ::testing::Values(Case{"paper2022", "exact", kExact}, Case{"paper2022", "cvode", kCvode},
                      Case{"paper2022", "arkode", kCvode}, Case{"paper2022", "modal", {1e-2, 1e-2, 4e-3, 1e-4, 5e-8}},
                      Case{"paper2022_as_computed", "exact", kExact}, Case{"paper2022_as_computed", "cvode", kCvode},
                      Case{"paper2022_as_computed", "arkode", kCvode},
                      Case{"paper2022_as_computed", "modal", {5e-4, 5e-4, 3e-3, 6e-6, 2e-9}},
                      Case{"paper2022_road_load", "exact", kExact}, Case{"paper2022_road_load", "cvode", kCvode},
                      Case{"paper2022_road_load", "arkode", kCvode},
                      Case{"paper2022_road_load", "modal", {4e-2, 4e-2, 0.1, 2e-2, 1.2e-4}}),
    case_name);

class GoldenFile : public ::testing::TestWithParam<const char*> {};

TEST_P(GoldenFile, IsWhatTheDocumentedCommandRegenerates) {
  // The stored file equals golden_reference() of the current model file: same grid, same names,
  // same values (to round-off). Fails after any change to a model, the loader or the exact solver.
  const std::string model = GetParam();
  const Response g = load_golden(model);
  const Model m = load_model_file(kData + "/" + model + ".toml");
  const Response now = golden_reference(m);
  ASSERT_EQ(g.t.size(), now.t.size());
  EXPECT_EQ(g.rotors, now.rotors);
  EXPECT_EQ(g.meshes, now.meshes);
  EXPECT_EQ(g.shafts, now.shafts);
  EXPECT_NEAR(golden_dt(g), kGoldenEverySec, 1e-15);
  const ResponseErrors e = compare_responses(now, g);
  EXPECT_LE(e.mesh_deflection.relative(), kRegenerateRel);
  EXPECT_LE(e.mesh_force.relative(), kRegenerateRel);
  EXPECT_LE(e.shaft_torque.relative(), kRegenerateRel);
  EXPECT_LE(e.omega.relative(), kRegenerateRel);
  EXPECT_LE(e.theta.relative(), kRegenerateRel);
}

INSTANTIATE_TEST_SUITE_P(BundledModels, GoldenFile,
                         ::testing::Values("paper2022", "paper2022_as_computed", "paper2022_road_load"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

TEST(GoldenData, RoadLoadSettlesAtTheSpeedsItsModelFileWasSizedFor) {
  // A sanity check of the road-load golden file that does not come from the solver. Steady state
  // of the chain with a viscous road damper c on the load rotor (data/paper2022_road_load.toml):
  // driven, c·ω_L = Tm·rb2/rb1 − TL; coasting (Tm = 0 from 2 s to 4 s), c·ω_L = −TL. The rigid-body
  // time constant is 36 ms and the shaft modes decay by e^−5 within 2 s, so the last samples
  // before 2 s and 4 s are at steady state to ~1e-6.
  const Response g = load_golden("paper2022_road_load");
  const Model m = load_model_file(kData + "/paper2022_road_load.toml");
  const double c = m.grounds.at(0).damping;                       // N·m·s/rad
  const double tm = 75.0, tl = 70.58756, rb2_over_rb1 = 34.0 / 18.0;  // N·m; gears of equal module and pressure angle
  const Eigen::Index load = 3, before_2s = 999, before_4s = 1999;   // t = 1.998 s, 3.998 s
  ASSERT_DOUBLE_EQ(g.t[before_2s], 1.998);
  ASSERT_DOUBLE_EQ(g.t[before_4s], 3.998);
  constexpr double kSteadyRel = 1e-5;
  const double driven = (tm * rb2_over_rb1 - tl) / c, coasting = -tl / c;
  EXPECT_NEAR(g.omega(before_2s, load), driven, kSteadyRel * std::abs(driven));
  EXPECT_NEAR(g.omega(before_4s, load), coasting, kSteadyRel * std::abs(coasting));
}

TEST(GoldenCsv, ReadCsvReturnsWhatWriteCsvWroteBitForBit) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.t_end = 2.05;  // across the 2 s switch-off
  o.dt = 3.7e-4;   // a grid with a short last step
  o.locate_peaks = false;
  const Response r = solve_exact(m, co, o);
  std::stringstream s;
  write_csv(s, r);
  const Response back = read_csv(s, "memory");
  EXPECT_EQ(back.rotors, r.rotors);
  EXPECT_EQ(back.meshes, r.meshes);
  EXPECT_EQ(back.shafts, r.shafts);
  EXPECT_TRUE(back.t == r.t);  // exact equality: the digits are lossless
  EXPECT_TRUE(back.theta == r.theta);
  EXPECT_TRUE(back.omega == r.omega);
  EXPECT_TRUE(back.mesh_deflection == r.mesh_deflection);
  EXPECT_TRUE(back.mesh_force == r.mesh_force);
  EXPECT_TRUE(back.shaft_torque == r.shaft_torque);
}

TEST(GoldenCsv, DecimateKeepsEveryKthRow) {
  const Model m = load_model_file(kData + "/paper2022.toml");
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.t_end = 0.1;
  o.locate_peaks = false;
  const Response r = solve_exact(m, co, o);  // 1001 rows
  const Response d = decimate(r, 7);
  ASSERT_EQ(d.t.size(), 143);  // rows 0, 7, …, 994
  EXPECT_EQ(d.t[142], r.t[994]);
  EXPECT_EQ(d.mesh_force(10, 0), r.mesh_force(70, 0));
  EXPECT_EQ(d.omega(142, 3), r.omega(994, 3));
  EXPECT_THROW(decimate(r, 0), InputError);
}

TEST(GoldenCsv, MalformedInputIsRejectedWithLineAndColumn) {
  struct Bad {
    std::string text;
    const char* expect;
  };
  const std::string head = "t_s,theta_a_rad,omega_a_rad_s,mesh_deflection_m_m,mesh_force_m_N,shaft_torque_s_Nm\n";
  const Bad bad[] = {
      {"", "empty file"},
      {"time,theta_a_rad\n", ":1: the first column must be 't_s'"},
      {"t_s,theta_a_rad,speed_a\n", ":1: column 3 'speed_a' is not a response column"},
      {"t_s,omega_a_rad_s,theta_a_rad\n", ":1: column 3 'theta_a_rad' is not a response column"},  // order
      {"t_s,theta_a_rad,omega_b_rad_s\n", "must name the same rotors"},
      {head + "0,0,0,0,0,0\n1,2,3,4,5\n", ":3: 5 fields, the header has 6"},
      {head + "0,0,0,0,1e,0\n", ":2: column 'mesh_force_m_N' = '1e' is not a number"},
  };
  for (const Bad& b : bad) {
    std::istringstream in(b.text);
    try {
      read_csv(in, "x.csv");
      ADD_FAILURE() << "accepted: " << b.text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(b.expect), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("x.csv", 0), 0u) << e.what();
    }
  }
  std::istringstream good(head + "0,1,2,3,4,5\n");
  const Response r = read_csv(good, "x.csv");
  EXPECT_EQ(r.rotors, std::vector<std::string>{"a"});
  EXPECT_EQ(r.mesh_force(0, 0), 4.0);
  EXPECT_EQ(r.shaft_torque(0, 0), 5.0);
}

TEST(GoldenCsv, ReadmeStatesTheRegenerateCommandAndSpacing) {
  std::ifstream in(kData + "/golden/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(readme.empty());
  EXPECT_NE(readme.find("cmake --build build --target golden"), std::string::npos);
  EXPECT_NE(readme.find("not oracles"), std::string::npos);
  EXPECT_EQ(kGoldenEverySec, 2e-3);  // the README says "one sample every 2 ms"
  EXPECT_NE(readme.find("one sample every 2 ms"), std::string::npos);
}

TEST(GoldenCsv, SpacingMustBeAMultipleOfTheModelsStep) {
  Model m = load_model_file(kData + "/paper2022.toml");
  EXPECT_THROW(golden_reference(m, 1.5e-4), InputError);
  EXPECT_THROW(golden_reference(m, 0.0), InputError);
  EXPECT_THROW(golden_reference(m, 5e-5), InputError);
}

}  // namespace
}  // namespace geardyn
