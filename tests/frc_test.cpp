// Frequency-response curves, sweeps and charts (frc.hpp) against independent answers: the FRF of a
// linear pair, the sweeps' jumps against the continuation's folds, the multiplier at a fold, and
// the Mathieu instability tongues from Hill's matrices.
#include <gtest/gtest.h>

#include "test_text.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "geardyn/error.hpp"
#include "geardyn/frc.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn {
namespace {

const std::string kPair = std::string(GEARDYN_DATA_DIR) + "/gear_pair_backlash.toml";

using test::sci;

using test::slurp;

std::string erase_line(std::string t, const std::string& key) {
  const std::size_t at = t.find(key);
  t.erase(at, t.find('\n', at + 1) - at);
  return t;
}

// The bundled Kahraman-Singh pair without its clearance: linear.
std::string linear_pair() { return erase_line(erase_line(slurp(kPair), "\nbacklash = \"100 um\""), "\ndamping_in_clearance = true"); }

std::vector<const FrcPoint*> of_kind(const FrcResult& r, const std::string& kind, const std::string& type = "") {
  std::vector<const FrcPoint*> out;
  for (const FrcPoint& p : r.points)
    if (p.kind == kind && (type.empty() || p.type == type)) out.push_back(&p);
  return out;
}

// Linear pair under T_m + T_a sin Ωt: every continuation point's mesh force spans
// F_m ± |H(Ω)| T_a (H: the direct FRF, mesh force per N·m on the pinion); no bifurcation.
TEST(Frc, LinearCurveIsTheFrfMagnitude) {
  const std::string text = linear_pair();
  const FrcResult r = run_frc(text, "pair.toml", {parse_frc_parameter("torque.0.frequency=1000 Hz:3500 Hz:20")}, FrcOptions{});
  const auto pts = of_kind(r, "continuation");
  ASSERT_GE(pts.size(), 10u);
  EXPECT_TRUE(of_kind(r, "bifurcation").empty());
  EXPECT_EQ(r.branches, 1);
  double worst = 0.0;
  for (const FrcPoint* p : pts) {
    const Model m = load_model_string(text, "pair.toml", {{"torque.0.frequency", std::to_string(p->params[0])}});
    const Coordinates co = Coordinates::from_model(m);
    const double amp = std::abs(frf_direct(m, co, 0, 2.0 * M_PI * p->params[0])[0]) * 60.0;
    ASSERT_EQ(p->outputs[0].name, "mesh_force_main_N");
    worst = std::max({worst, std::abs(p->outputs[0].max - (500.0 + amp)) / amp, std::abs(p->outputs[0].min - (500.0 - amp)) / amp});
    EXPECT_TRUE(p->stable);
  }
  EXPECT_LT(worst, 1e-10);
  EXPECT_DOUBLE_EQ(pts.back()->params[0], 3500.0);  // the branch ends on the range's bound
  RecordProperty("curve_vs_frf_relative", sci(worst));
  RecordProperty("points", std::to_string(pts.size()));
}

// The pair at 10 N·m: a softening impact resonance. Continuation finds the two folds of the
// single-sided branch (and the grazing points where impacts begin); the sweep up jumps at the
// upper fold and the sweep down at the lower one, each jump between two sweep points bracketing
// a fold. At each fold a multiplier is +1 (M − I singular: the Newton matrix of shooting).
class FrcPair : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    FrcOptions o;
    o.method = FrcMethod::All;
    o.threads = 2;
    o.base_overrides = {{"torque.0.amplitude", "10 N*m"}};
    result_ = new FrcResult(run_frc(slurp(kPair), kPair, {parse_frc_parameter("torque.0.frequency=1067.6 Hz:3203 Hz:50")}, o));
  }
  static void TearDownTestSuite() { delete result_; }
  static FrcResult* result_;
};
FrcResult* FrcPair::result_ = nullptr;

TEST_F(FrcPair, FoldsBracketTheJumpsOfBothSweeps) {
  const FrcResult& r = *result_;
  const auto folds = of_kind(r, "bifurcation", "fold");
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_EQ(of_kind(r, "bifurcation", "grazing").size(), 2u);
  int up = 0, down = 0;
  for (const FrcJump& j : r.jumps) {
    const double lo = std::min(j.from, j.to), hi = std::max(j.from, j.to);
    bool bracketed = false;
    for (const FrcPoint* f : folds) bracketed = bracketed || (f->params[0] > lo && f->params[0] < hi);
    EXPECT_TRUE(bracketed) << j.sweep << " jump between " << j.from << " and " << j.to;
    up += j.sweep == "sweep_up";
    down += j.sweep == "sweep_down";
  }
  EXPECT_EQ(up, 1);
  EXPECT_EQ(down, 1);
  // Hysteresis: between the folds the two sweeps sit on different branches.
  const double mid = 0.5 * (folds[0]->params[0] + folds[1]->params[0]);
  const FrcPoint *u = nullptr, *d = nullptr;
  for (const FrcPoint* p : of_kind(r, "sweep_up"))
    if (!u || std::abs(p->params[0] - mid) < std::abs(u->params[0] - mid)) u = p;
  for (const FrcPoint* p : of_kind(r, "sweep_down"))
    if (!d || std::abs(p->params[0] - mid) < std::abs(d->params[0] - mid)) d = p;
  EXPECT_GT(d->outputs[0].max, 1.5 * u->outputs[0].max);
  RecordProperty("folds_hz", sci(folds[0]->params[0]) + ", " + sci(folds[1]->params[0]));
}

// --json: the bifurcations apart from the points, each sweep's jumps under its name.
TEST_F(FrcPair, JsonListsPointsBifurcationsAndJumps) {
  const FrcResult& r = *result_;
  const nlohmann::json j = frc_json(r, kPair, "");
  EXPECT_EQ(j["bifurcations"].size(), of_kind(r, "bifurcation").size());
  EXPECT_EQ(j["points"].size() + j["bifurcations"].size(), r.points.size());
  EXPECT_EQ(j["sweeps"]["sweep_up"]["jumps"].size(), 1u);
  EXPECT_EQ(j["sweeps"]["sweep_down"]["jumps"].size(), 1u);
  const FrcPoint* first = nullptr;
  for (const FrcPoint& p : r.points)
    if (!first && p.kind != "bifurcation") first = &p;
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(j["points"][0], frc_point_json(r, *first));
  EXPECT_EQ(j["points"][0]["params"]["torque.0.frequency"], first->params[0]);
  EXPECT_TRUE(j["output"].is_null());
  EXPECT_EQ(j["model"], kPair);
}

TEST_F(FrcPair, AtEachFoldAMultiplierIsOne) {
  for (const FrcPoint* f : of_kind(*result_, "bifurcation", "fold")) {
    double nearest = 1e300;
    for (Eigen::Index i = 0; i < f->multipliers.size(); ++i) nearest = std::min(nearest, std::abs(f->multipliers[i] - 1.0));
    EXPECT_LT(nearest, 1e-8) << f->params[0];
    EXPECT_LT(f->refinement, 1e-8 * f->params[0]) << f->params[0];
    RecordProperty("fold_" + std::to_string(static_cast<int>(f->params[0])) + "_mu_minus_1", sci(nearest));
  }
}

// Each grazing point is refined to 1e-8 in λ and separates a branch without impacts from one with
// single-sided impacts: the last point of the branch that ends there and the first of the branch
// that starts past it have those regimes.
TEST_F(FrcPair, GrazingSeparatesTheImpactRegimes) {
  const std::vector<FrcPoint>& pts = result_->points;
  int seen = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].type != "grazing") continue;
    ++seen;
    EXPECT_LT(pts[i].refinement, 1e-8 * pts[i].params[0]) << pts[i].params[0];
    std::size_t b = i, a = i;
    while (b > 0 && pts[b].kind != "continuation") --b;
    while (a + 1 < pts.size() && pts[a].kind != "continuation") ++a;
    EXPECT_EQ(pts[b].branch, pts[i].branch);
    EXPECT_EQ(pts[a].branch, pts[i].branch + 1);
    const std::vector<ImpactRegime> both{pts[b].regime[0], pts[a].regime[0]};
    EXPECT_TRUE(both == std::vector<ImpactRegime>({ImpactRegime::None, ImpactRegime::SingleSided}) ||
                both == std::vector<ImpactRegime>({ImpactRegime::SingleSided, ImpactRegime::None}))
        << pts[i].params[0];
  }
  EXPECT_EQ(seen, 2);
}

TEST_F(FrcPair, SweepPointsSettleAndAreStable) {
  for (const char* k : {"sweep_up", "sweep_down"}) {
    const auto pts = of_kind(*result_, k);
    ASSERT_EQ(pts.size(), 50u);
    for (const FrcPoint* p : pts) {
      EXPECT_TRUE(p->settled) << k << " " << p->params[0];
      EXPECT_EQ(p->period_multiple, 1);
      EXPECT_TRUE(p->stable);
    }
  }
}

// Mathieu characteristic values (DLMF 28.6) from Hill's tridiagonal matrices, q ≥ 0: a_n for the
// even solutions, b_n for the odd ones, n = 1, 2, 3.
double hill(int n, bool even, double q) {
  const int N = 40;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(N, N);
  if (n % 2) {  // period 2π: cos/sin((2m+1)τ), diagonal (2m+1)², first entry 1 ± q
    for (int m = 0; m < N; ++m) {
      T(m, m) = (2.0 * m + 1) * (2.0 * m + 1);
      if (m + 1 < N) T(m, m + 1) = T(m + 1, m) = q;
    }
    T(0, 0) += even ? q : -q;
  } else if (even) {  // cos(2mτ), m ≥ 0: diagonal (2m)², the first off-diagonal pair √2 q
    for (int m = 0; m < N; ++m) {
      T(m, m) = 4.0 * m * m;
      if (m + 1 < N) T(m, m + 1) = T(m + 1, m) = m == 0 ? std::sqrt(2.0) * q : q;
    }
  } else {  // sin(2mτ), m ≥ 1
    for (int m = 0; m < N; ++m) {
      T(m, m) = 4.0 * (m + 1) * (m + 1);
      if (m + 1 < N) T(m, m + 1) = T(m + 1, m) = q;
    }
  }
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T, Eigen::EigenvaluesOnly).eigenvalues();
  // Order within each family: odd n: index (n−1)/2; even n: a_n at n/2 (a_0 first), b_n at n/2 − 1.
  return ev[n % 2 ? (n - 1) / 2 : (even ? n / 2 : n / 2 - 1)];
}

// The undamped pair with k = k_m(1 + ε cos Ωt): q̈ + ω_n²(1 + ε cos Ωt) q = 0, i.e. Mathieu's
// y'' + (a − 2q cos 2τ) y = 0 with a = 4ω_n²/Ω², |q| = εa/2. Each chart cell (Ω, ε) is unstable
// (max |μ| > 1) exactly where a lies inside a tongue (b_n(q), a_n(q)), n = 1, 2, 3; cells within 3 %
// of a boundary in a are not judged (|μ| − 1 grows like a square root there).
TEST(Frc, MathieuChartAgainstHillTongues) {
  std::string text = linear_pair();
  const std::string key = "damping_ratio = 0.05";
  text.replace(text.find(key), key.size(), "damping_ratio = 0\nmesh_phase = \"frequency\"\nmesh_frequency = \"3000 Hz\"");
  text += "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.2, 0]]\n";
  FrcOptions o;
  o.threads = 2;
  o.base_overrides = {{"torque.0.value", "0"}, {"torque.0.amplitude", "0"}, {"torque.1.value", "0"}, {"simulation.rtol", "1e-11"}};
  const FrcResult r = run_frc(text, "mathieu.toml",
                              {parse_frc_parameter("mesh.main.mesh_frequency=1200 Hz:5000 Hz:39"),
                               parse_frc_parameter("mesh.main.stiffness_variation.harmonics.0.1=0.05:0.6:12")},
                              o);
  const auto cells = of_kind(r, "chart");
  ASSERT_EQ(cells.size(), 39u * 12u);
  const Model m0 = load_model_string(text, "mathieu.toml");
  const double wn = Coordinates::from_model(m0).omega.maxCoeff();
  int judged = 0, unstable = 0, wrong = 0;
  for (const FrcPoint* c : cells) {
    const double Om = 2.0 * M_PI * c->params[0], eps = c->params[1];
    const double a = 4.0 * wn * wn / (Om * Om), q = eps * a / 2.0;
    bool inside = false, near = false;
    for (int n = 1; n <= 3; ++n) {
      const double lo = hill(n, false, q), hi = hill(n, true, q);
      inside = inside || (a > lo && a < hi);
      near = near || std::abs(a - lo) < 0.03 * a || std::abs(a - hi) < 0.03 * a;
    }
    if (near) continue;
    ++judged;
    const bool chart_unstable = c->max_abs_multiplier > 1.0 + 1e-6;
    unstable += chart_unstable;
    wrong += chart_unstable != inside;
    EXPECT_EQ(chart_unstable, inside) << c->params[0] << " Hz, eps " << eps << ": max |mu| " << c->max_abs_multiplier;
  }
  EXPECT_GT(judged, 300);
  EXPECT_GT(unstable, 40);
  EXPECT_EQ(wrong, 0);
  RecordProperty("cells_judged", std::to_string(judged));
  RecordProperty("cells_unstable", std::to_string(unstable));
}

TEST(Frc, RefusesWhatCannotBeACurve) {
  const std::string text = slurp(kPair);
  for (const char* spec : {"torque.0.frequency=1000:2000:1", "torque.0.frequency=1000:2000:10log", "torque.0.frequency=1,2,3",
                           "torque.0.frequency=1000:1000:5"})
    EXPECT_THROW(parse_frc_parameter(spec), InputError) << spec;
  EXPECT_THROW(parse_frc_method("bisect"), InputError);
  EXPECT_FALSE(parse_frc_monodromy("solver"));
  EXPECT_TRUE(parse_frc_monodromy("differences"));
  EXPECT_THROW(parse_frc_monodromy("adjoint"), InputError);
  const FrcParameter f = parse_frc_parameter("torque.0.frequency=1000:2000:10");
  EXPECT_THROW(run_frc(text, kPair, {f, f}, FrcOptions{}), InputError);
  EXPECT_THROW(run_frc(text, kPair, {f, f, f}, FrcOptions{}), InputError);
  // A torque frequency beside a frequency-phase mesh law: the excitation would not stay commensurate.
  std::string tied = text;
  const std::string key = "damping_ratio = 0.05";
  tied.replace(tied.find(key), key.size(), key + "\nmesh_phase = \"frequency\"\nmesh_frequency = \"1500 Hz\"");
  tied += "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.1, 0]]\n";
  try {
    run_frc(tied, "tied.toml", {f}, FrcOptions{});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("would not stay commensurate"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geardyn
