// The exact event-driven solver (src/solvers/exact/exact_events.hpp) on the bundled backlash run-up,
// against independent answers: the same solver in long double (80-bit), the same run on an output
// grid of half the step (the events must not depend on where samples fall), and CVODE at rtol
// 1e-12 (an integrator with its own root finding). The closed-form event times of an undamped pair
// are in backlash_test.cpp, the rectangular-stiffness monodromy in mesh_law_test.cpp.
#include <gtest/gtest.h>

#include "test_text.hpp"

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

using test::sci;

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
// Largest |Δ| of any segment's max or min of a shaft torque or mesh force, over that signal's
// largest |load|; the largest over all signals.
double peak_difference(const Summary& a, const Summary& b) {
  double worst = 0.0;
  auto signals = [&](const std::vector<SignalSummary>& x, const std::vector<SignalSummary>& y) {
    for (std::size_t s = 0; s < x.size(); ++s) {
      double d = 0.0, peak = 0.0;
      for (std::size_t g = 0; g < x[s].segments.size(); ++g) {
        const SignalSegmentStats &p = x[s].segments[g], &q = y[s].segments[g];
        d = std::max({d, std::abs(p.max - q.max), std::abs(p.min - q.min)});
        peak = std::max({peak, std::abs(q.max), std::abs(q.min)});
      }
      worst = std::max(worst, d / peak);
    }
  };
  signals(a.shafts, b.shafts);
  signals(a.meshes, b.meshes);
  return worst;
}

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
  // Peaks between samples (both locate extrema of the loads inside steps and at events): every
  // segment's max and min of every shaft torque and mesh force, through the rattle.
  const double peaks = peak_difference(summarize(ex.m, ex.co, ex.r), summarize(m, co, cv));
  EXPECT_LT(peaks, 1e-8);
  RecordProperty("segment_peak_relative", sci(peaks));
}

// Locating peaks only adds extra samples: the grid, the events and the event samples are the same.
TEST(ExactEvents, LocatingPeaksLeavesTheRunUnchanged) {
  const Model m = load_model_file(kBacklash, {{"simulation.t_end", "2.1"}});
  const Coordinates co = Coordinates::from_model(m);
  SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const Response on = make_solver(SolverKind::Exact)->solve(m, co, req);
  req.outputs.extrema = false;
  const Response off = make_solver(SolverKind::Exact)->solve(m, co, req);
  EXPECT_EQ(on.mesh_force, off.mesh_force);
  EXPECT_EQ(on.shaft_torque, off.shaft_torque);
  EXPECT_EQ(event_times(on), event_times(off));
  EXPECT_EQ(off.extra_t.size(), 2 * event_times(off).size());  // the loads before and after each event
  EXPECT_GT(on.extra_t.size(), off.extra_t.size());
  RecordProperty("extra_samples_with_peaks", std::to_string(on.extra_t.size()));
  RecordProperty("samples", std::to_string(on.t.size()));
}

// The located extrema reach the true peaks of the start-up transient, which the 0.1 ms grid
// under-samples: a 0.1 us grid refined by the parabola through the three samples around its
// largest (error ~ (omega h)^4 ~ 1e-9), as for the linear path (exact_solver_test.cpp).
TEST(ExactEvents, PeaksBetweenSamplesReachTheDenseGridPeak) {
  const ExactRun c = exact_run({{"simulation.t_end", "20 ms"}});
  const ExactRun d = exact_run({{"simulation.t_end", "20 ms"}, {"simulation.dt", "0.1 us"}});
  ASSERT_FALSE(c.r.extra_t.empty());
  const Eigen::Index nsh = c.r.shaft_torque.cols();
  for (Eigen::Index col = 0; col < nsh + 1; ++col) {
    auto value = [&](const Response& r, Eigen::Index i) { return col < nsh ? r.shaft_torque(i, col) : r.mesh_force(i, 0); };
    double grid_max = -1e300;
    for (Eigen::Index i = 0; i < c.r.t.size(); ++i) grid_max = std::max(grid_max, value(c.r, i));
    double located_max = grid_max;
    for (std::size_t i = 0; i < c.r.extra_t.size(); ++i) located_max = std::max(located_max, c.r.extra_load(i, col));
    Eigen::Index imax = 1;
    for (Eigen::Index i = 1; i + 1 < d.r.t.size(); ++i)
      if (value(d.r, i) > value(d.r, imax)) imax = i;
    const double a = value(d.r, imax - 1), b = value(d.r, imax), e = value(d.r, imax + 1);
    const double true_max = b + (a - e) * (a - e) / (8.0 * (2.0 * b - a - e));  // parabola vertex
    EXPECT_NEAR(located_max, true_max, 1e-8 * std::abs(true_max)) << col;
    EXPECT_GT(located_max, grid_max) << col;  // the peak lies between output samples
    RecordProperty("peak_relative_" + std::to_string(col), sci(std::abs(located_max - true_max) / std::abs(true_max)));
  }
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
