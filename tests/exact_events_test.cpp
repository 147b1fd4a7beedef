// The exact event-driven solver (src/detail/exact_events.hpp) on the bundled backlash run-up,
// against independent answers: the same solver in long double (80-bit), the same run on an output
// grid of half the step (the events must not depend on where samples fall), and CVODE at rtol
// 1e-12 (an integrator with its own root finding). The closed-form event times of an undamped pair
// are in backlash_test.cpp, the rectangular-stiffness monodromy in mesh_law_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

const std::string kBacklash = std::string(GEARDYN_DATA_DIR) + "/paper2022_backlash.toml";

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3e", v);
  return b;
}

struct ExactRun {
  Model m;
  Coordinates co;
  Response r;
};

ExactRun exact_run(const std::vector<Override>& ov, ExactPrecision prec = ExactPrecision::Double) {
  ExactRun x{load_model_file(kBacklash, ov), {}, {}};
  x.co = Coordinates::from_model(x.m);
  ExactTuning tuning;
  tuning.precision = prec;
  x.r = ExactSolver(tuning).solve(x.m, x.co, SolveRequest::make(x.m, x.co, x.m.simulation));
  return x;
}

std::vector<double> event_times(const Response& r) {
  std::vector<double> t;
  for (const ModeEvent& e : r.events)
    if (!e.graze) t.push_back(e.t);
  return t;
}

// Largest |Δt| over the first n events of both (n = the shorter list).
double event_time_difference(const std::vector<double>& a, const std::vector<double>& b, std::size_t n) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min({n, a.size(), b.size()}); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// max |F_a − F_b| / max |F_b| over samples with t ≤ t_max, the rows of a at stride `stride` of b.
double force_difference(const Response& a, const Response& b, double t_max, Eigen::Index stride = 1) {
  double d = 0.0, peak = 0.0;
  for (Eigen::Index i = 0; i < b.t.size() && b.t[i] <= t_max; ++i) {
    d = std::max(d, std::abs(a.mesh_force(i * stride, 0) - b.mesh_force(i, 0)));
    peak = std::max(peak, std::abs(b.mesh_force(i, 0)));
  }
  return d / peak;
}

// Before the rattle (the teeth separate at 2.0017 s; the first impacts follow within 0.4 ms) the
// double run's event times agree with the 80-bit run to 1e-12 s, and its response to 1e-10.
TEST(ExactEvents, DoubleAgreesWithLongDoubleBeforeTheRattle) {
  const ExactRun d = exact_run({}), ld = exact_run({}, ExactPrecision::LongDouble);
  const std::vector<double> td = event_times(d.r), tl = event_times(ld.r);
  ASSERT_GT(td.size(), 100u);
  EXPECT_EQ(td.size(), tl.size());
  const double first = event_time_difference(td, tl, 10);
  EXPECT_LT(first, 1e-12);
  const double pre = force_difference(d.r, ld.r, 2.0);
  EXPECT_LT(pre, 1e-10);
  RecordProperty("event_time_difference_first_10_s", sci(first));
  RecordProperty("event_time_difference_all_s", sci(event_time_difference(td, tl, td.size())));
  RecordProperty("mesh_force_relative_0_2s", sci(pre));
  RecordProperty("mesh_force_relative_0_8s", sci(force_difference(d.r, ld.r, 8.0)));
}

// Events are located on the flow, not on the output grid: halving dt leaves them in place (to
// round-off of the differently split propagation) and the samples before the rattle unchanged.
// After it, a sample just behind an impact moves with the impact time: k·v·Δt (≈ 4e-5 N for
// 2e-13 s at 0.5 m/s), so the run's whole-window difference is reported, not bounded.
TEST(ExactEvents, HalfTheOutputStepLeavesTheEventsInPlace) {
  const ExactRun a = exact_run({{"simulation.t_end", "2.1"}}), b = exact_run({{"simulation.t_end", "2.1"}, {"simulation.dt", "0.05 ms"}});
  const std::vector<double> ta = event_times(a.r), tb = event_times(b.r);
  ASSERT_GT(ta.size(), 20u);
  EXPECT_EQ(ta.size(), tb.size());
  const double dt = event_time_difference(ta, tb, ta.size());
  EXPECT_LT(dt, 1e-12);
  const double pre = force_difference(b.r, a.r, 2.0, 2);
  EXPECT_LT(pre, 1e-10);
  RecordProperty("event_time_difference_s", sci(dt));
  RecordProperty("mesh_force_relative_0_2s", sci(pre));
  RecordProperty("mesh_force_relative_0_2_1s", sci(force_difference(b.r, a.r, 2.1, 2)));
}

// Against CVODE at rtol 1e-12: within 1e-8 before the first separation, the same number of
// events over the whole 8 s.
TEST(ExactEvents, AgreesWithCvodeAtTightTolerance) {
  const ExactRun ex = exact_run({});
  const Model m = load_model_file(kBacklash, {{"simulation.rtol", "1e-12"}});
  const Coordinates co = Coordinates::from_model(m);
  const Response cv = make_solver(SolverKind::Cvode)->solve(m, co, SolveRequest::make(m, co, m.simulation));
  const double pre = force_difference(ex.r, cv, 2.0);
  EXPECT_LT(pre, 1e-8);
  EXPECT_EQ(event_times(ex.r).size(), event_times(cv).size());
  const double dt = event_time_difference(event_times(ex.r), event_times(cv), event_times(cv).size());
  RecordProperty("mesh_force_relative_0_2s", sci(pre));
  RecordProperty("largest_event_time_difference_s", sci(dt));
  RecordProperty("events", std::to_string(event_times(ex.r).size()));
}

// A frequency-phase transmission error enters exact as harmonic exosystem inputs (−k e − c ė in
// contact; x = δ − e(t) in the guards). Against ARKODE at rtol 1e-12 (which evaluates the law
// itself) on the bundled backlash model with a 500 Hz two-harmonic error, through its contact loss.
TEST(ExactEvents, FrequencyPhaseTransmissionErrorAgreesWithArkode) {
  std::ifstream in(kBacklash);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string key = "damping_in_clearance = false";
  text.insert(text.find(key) + key.size(), "\nmesh_phase = \"frequency\"\nmesh_frequency = \"500 Hz\"");
  text += "\n[mesh.transmission_error]\nharmonics = [[1, \"20 um\", 0.3], [2, \"6 um\", 0]]\n";
  const Model m = load_model_string(text, "te.toml", {{"simulation.t_end", "0.3"}, {"simulation.rtol", "1e-12"}});
  const Coordinates co = Coordinates::from_model(m);
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const Response ex = make_solver(SolverKind::Exact)->solve(m, co, req);
  const Response ak = make_solver(SolverKind::Arkode)->solve(m, co, req);
  ASSERT_GE(event_times(ak).size(), 2u);  // the error makes the teeth part (and meet again)
  EXPECT_EQ(event_times(ex).size(), event_times(ak).size());
  // The teeth leave the flank at once (the error pulls them apart from rest) and land again: the
  // whole run is compared.
  const double pre = force_difference(ex, ak, 0.3);
  EXPECT_LT(pre, 1e-8);
  const double dt = event_time_difference(event_times(ex), event_times(ak), 2);
  EXPECT_LT(dt, 1e-8);
  RecordProperty("mesh_force_relative", sci(pre));
  RecordProperty("first_2_event_time_difference_s", sci(dt));
  RecordProperty("events", std::to_string(event_times(ex).size()));
}

}  // namespace
}  // namespace geardyn
