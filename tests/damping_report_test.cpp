// The damping-assumption report (damping_report.hpp): its peak search against the closed-form peak
// of a one-mode network, its assumptions against what damping_test proves of each model, and its
// time-scenario numbers against a direct exact solve.
#include "geardyn/damping_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>

#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/report_json.hpp"
#include "geardyn/units.hpp"
#include "test_text.hpp"

namespace geardyn {
namespace {

using test::slurp;
const std::string kData = GEARDYN_DATA_DIR;
const std::string kPaper = kData + "/paper2022.toml";

// Two rotors on one shaft, modal damping ratio 0.02 in the file: the "file" assumption.
const char* kPair = R"(
[[rotor]]
name = "a"
inertia = 0.01
[[rotor]]
name = "b"
inertia = 0.03
[[shaft]]
name = "s"
from = "a"
to = "b"
stiffness = 1000
damping = 0.05
[[torque]]
rotor = "a"
value = 1.0
[simulation]
t_end = 0.5
dt = 1e-4
[damping]
model = "modal"
ratios = 0.02
)";

// Modal damping has no element damper: the shaft reports kφ, and φ = (1/Ja)/(ωn² − ω² + 2iζωnω) per
// unit torque at a. |kφ| peaks at ω = ωn·sqrt(1 − 2ζ²) with k/Ja / (2ζ ωn² sqrt(1 − ζ²)).
TEST(DampingReport, PeakSearchFindsTheClosedFormPeakOfOneMode) {
  const DampingReport r = damping_report(kPair, "pair.toml", {}, DampingReportOptions{});
  ASSERT_EQ(r.assumptions.size(), 4u);  // elements, classical, modal, file: one elastic mode has no Rayleigh fit
  const DampingAssumption& file = r.assumptions[3];
  EXPECT_EQ(file.name, "file");
  const double ja = 0.01, jb = 0.03, k = 1000.0, z = 0.02, wn = std::sqrt(k * (1 / ja + 1 / jb));
  const FrfPeak& p = file.peaks[0][0];
  EXPECT_NEAR(p.frequency_hz / (wn * std::sqrt(1 - 2 * z * z) / (2 * kPi)), 1.0, 1e-9);
  EXPECT_NEAR(p.amplitude / (k / ja / (2 * z * wn * wn * std::sqrt(1 - z * z))), 1.0, 1e-12);
  ASSERT_EQ(file.ratios.size(), 1u);
  EXPECT_NEAR(file.ratios[0], 0.02, 1e-14);
}

TEST(DampingReport, PaperModelAssumptionsAreTheModelsTheyClaim) {
  DampingReportOptions o;
  o.points = 50;
  const DampingReport r = damping_report(slurp(kPaper), kPaper, {}, o);
  ASSERT_EQ(r.assumptions.size(), 4u);  // no [damping] in the file: no "file" row
  const DampingAssumption &el = r.assumptions[0], &cl = r.assumptions[1], &ra = r.assumptions[2], &mo = r.assumptions[3];
  EXPECT_EQ(r.modes, (std::vector<int>{2, 3, 4}));
  const ModalAnalysis a = analyze_modes(load_model_file(kPaper));
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(el.ratios[j], a.damping_ratio[static_cast<Eigen::Index>(j + 1)]);
    EXPECT_NEAR(cl.ratios[j] / el.ratios[j], 1.0, 1e-12);
    EXPECT_NEAR(mo.ratios[j], 0.5 * (el.ratios[0] + el.ratios[1]), 1e-14);
  }
  EXPECT_NEAR(ra.ratios[0] / el.ratios[0], 1.0, 1e-12);
  EXPECT_NEAR(ra.ratios[1] / el.ratios[1], 1.0, 1e-12);
  EXPECT_NEAR(el.non_proportionality, a.non_proportionality_index, 1e-15);
  EXPECT_LT(cl.non_proportionality, 1e-9);
  // The reference's own response error is 0; every run's peak is at least its grid maximum.
  const Model m = load_model_file(kPaper);
  ExactOptions eo = ExactOptions::from_settings(m.simulation);
  eo.locate_peaks = false;
  const Response ex = solve_exact(m, Coordinates::from_model(m), eo);
  ASSERT_TRUE(el.time_domain);
  EXPECT_EQ(el.response_error[0], 0.0);
  EXPECT_GE(el.peak_load[0], ex.mesh_force.cwiseAbs().maxCoeff());
  EXPECT_LE(el.peak_load[0], ex.mesh_force.cwiseAbs().maxCoeff() * 1.001);
  // One ratio for all under-damps the mesh mode (0.0039 for 0.100): its FRF peak there grows.
  EXPECT_GT(mo.peaks[0][2].amplitude, 10 * el.peaks[0][2].amplitude);
}

TEST(DampingReport, RefusesNonlinearMeshesAndAHystereticFileSkipsTheScenarioWithAReason) {
  EXPECT_THROW(damping_report(slurp(kData + "/paper2022_backlash.toml"), "paper2022_backlash.toml", {}, DampingReportOptions{}), InputError);
  const DampingReport r = damping_report(slurp(kPaper), kPaper, {{"damping.model", "hysteretic"}, {"damping.eta", "0.02"}}, DampingReportOptions{});
  ASSERT_EQ(r.assumptions.size(), 5u);
  EXPECT_FALSE(r.assumptions[4].time_domain);
  EXPECT_NE(r.assumptions[4].note.find("damping.equivalent_at is missing"), std::string::npos);
  EXPECT_TRUE(std::isfinite(r.assumptions[4].peaks[0][0].amplitude));
}

TEST(DampingReport, RefusesANegativeOrNonFiniteFrfRange) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const auto& [lo, hi] : {std::pair{-1.0, 0.0}, std::pair{0.0, nan}, std::pair{0.0, inf}, std::pair{nan, 100.0}}) {
    DampingReportOptions o;
    o.f_min_hz = lo;
    o.f_max_hz = hi;
    EXPECT_THROW(check_damping_report_options(o), InputError) << lo << " " << hi;
    EXPECT_THROW(damping_report(slurp(kPaper), kPaper, {}, o), InputError) << lo << " " << hi;
  }
  EXPECT_NO_THROW(check_damping_report_options(DampingReportOptions{}));
}

// --json: one entry per assumption; the reference's errors are 0; null where nothing applies.
TEST(DampingReport, JsonOfTheReport) {
  DampingReportOptions o;
  o.time_domain = false;
  o.points = 20;
  const DampingReport r = damping_report(slurp(kPaper), kPaper, {}, o);
  const nlohmann::json j = damping_report_json(r, "");
  ASSERT_EQ(j["assumptions"].size(), r.assumptions.size());
  EXPECT_EQ(j["elastic_modes"].size(), r.modes.size());
  const auto& ref = j["assumptions"][0];
  EXPECT_EQ(ref["name"], "elements");
  EXPECT_EQ(ref["frf_peaks"].size(), r.outputs.size() * r.modes.size());
  EXPECT_EQ(ref["frf_peaks"][0]["amplitude_error"], 0.0);
  EXPECT_TRUE(ref["time_scenario"].is_null());
  EXPECT_TRUE(ref["note"].is_null());
  EXPECT_TRUE(j["output"].is_null());
  EXPECT_EQ(damping_report_json(r, "p")["output"], "p");
}

}  // namespace
}  // namespace geardyn
