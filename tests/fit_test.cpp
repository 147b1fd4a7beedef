// geardyn fit: estimates against known truth. Measurements are made here from the exact solver at
// chosen ("true") values, with seeded Gaussian noise of stated σ where noise is wanted; the fit
// never sees the truth. Then the command line: FRF data from `geardyn frf`, the damping-model
// comparison, and every bad input as one line and exit 2.
#include "geardyn/fit.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/report_json.hpp"
#include "test_text.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;
const std::string kPaper = kData + "/paper2022.toml";
const std::string kCli = GEARDYN_CLI;

// The paper model's element damping ratios (data/paper2022.toml): the truth of every fit below.
constexpr double kShaftRatio = 0.006, kMeshRatio = 0.10;
constexpr double kShortRun = 0.2;             // s: a short scenario (the start-up transient), 2001 samples at 0.1 ms
constexpr double kExactRel = 1e-8;            // noise-free estimates, relative to the truth
constexpr int kSeeds = 40, kMinCovered = 33;  // 95 % intervals: binomial(40, 0.95) is below 33 with probability < 0.3 %

const char* const kColumns[] = {"mesh_force_main_N", "shaft_torque_I_Nm", "shaft_torque_II_Nm"};
const char* const kUnits[] = {"N", "N*m", "N*m"};

/// The exact response of the paper model with `truth` over t_end, as a measurement of the mesh
/// force and both shaft torques, plus N(0, sigma[c]²) noise per column (sigma empty: none).
Measurement measure(const std::vector<Override>& truth, double t_end, const std::vector<double>& sigma = {}, unsigned seed = 0) {
  std::vector<Override> o = truth;
  o.emplace_back("simulation.t_end", std::to_string(t_end));
  const Model m = load_model_file(kPaper, o);
  ExactOptions opt = ExactOptions::from_settings(m.simulation);
  opt.locate_peaks = false;
  const Response r = solve_exact(m, Coordinates::from_model(m), opt);
  Measurement d;
  d.source = "synthetic";
  d.grid = r.t;
  for (int c = 0; c < 3; ++c) {
    d.columns.push_back(kColumns[c]);
    d.units.push_back(kUnits[c]);
  }
  d.samples.resize(r.t.size(), 3);
  d.samples.col(0) = r.mesh_force.col(0);
  d.samples.col(1) = r.shaft_torque.col(0);
  d.samples.col(2) = r.shaft_torque.col(1);
  if (!sigma.empty()) {
    std::mt19937 gen(seed);
    for (int c = 0; c < 3; ++c) {
      std::normal_distribution<double> noise(0.0, sigma[static_cast<std::size_t>(c)]);
      for (Eigen::Index i = 0; i < d.samples.rows(); ++i) d.samples(i, c) += noise(gen);
    }
  }
  return d;
}

FitParameter param(const std::string& key, double guess) {
  FitParameter p;
  p.key = key;
  p.guess = guess;
  return p;
}

std::vector<FitParameter> three_ratios(double shaft_i, double shaft_ii, double mesh) {
  return {param("shaft.I.damping_ratio", shaft_i), param("shaft.II.damping_ratio", shaft_ii), param("mesh.main.damping_ratio", mesh)};
}

const double kTruth[] = {kShaftRatio, kShaftRatio, kMeshRatio};

TEST(ModelValue, NumbersUnitsWildcardsAndOverrides) {
  const std::string text = read_model_text(kPaper);
  std::string unit;
  EXPECT_EQ(*model_value(text, kPaper, "shaft.I.damping_ratio", "--param", {}, &unit), 0.006);
  EXPECT_EQ(unit, "1");
  // "804.57 kg*mm^2" in the file: 804.57e-6 kg·m².
  EXPECT_NEAR(*model_value(text, kPaper, "rotor.motor.inertia", "--param", {}, &unit), 804.57e-6, 1e-18);
  EXPECT_EQ(unit, "kg*m^2");
  EXPECT_EQ(*model_value(text, kPaper, "shaft.*.damping_ratio", "--param"), 0.006);
  EXPECT_NEAR(*model_value(text, kPaper, "torque.1.value", "--param"), -70.58756, 1e-12);
  EXPECT_EQ(*model_value(text, kPaper, "simulation.dt", "--param"), 1e-4);
  // Valid keys the file gives no value for.
  EXPECT_FALSE(model_value(text, kPaper, "mesh.main.damping", "--param").has_value());
  EXPECT_FALSE(model_value(text, kPaper, "torque.0.phase", "--param").has_value());
  // --set applies first.
  EXPECT_EQ(*model_value(text, kPaper, "mesh.main.damping_ratio", "--param", {{"mesh.main.damping_ratio", "0.05"}}), 0.05);
  EXPECT_EQ(*model_value(text, kPaper, "damping.ratios.1", "--param", {{"damping.model", "modal"}, {"damping.ratios", "[0.1, 0.2, 0.3]"}}), 0.2);
  // The shafts' diameters differ (14 mm, 26 mm): a wildcard has no single value.
  EXPECT_THROW(model_value(text, kPaper, "shaft.*.diameter", "--param"), InputError);
  EXPECT_THROW(model_value(text, kPaper, "shaft.III.damping_ratio", "--param"), InputError);
  EXPECT_THROW(model_value(text, kPaper, "model.name", "--param"), InputError);
}

// Noise-free data from the paper's damping ratios; every guess is off by a factor of 2.
TEST(Fit, NoiseFreeTimeHistoryRecoversTheThreeDampingRatios) {
  const Measurement d = measure({}, kShortRun);
  FitOptions o;
  for (const auto& guesses : {three_ratios(2 * kShaftRatio, kShaftRatio / 2, 2 * kMeshRatio),
                              three_ratios(kShaftRatio / 2, 2 * kShaftRatio, kMeshRatio / 2)}) {
    o.parameters = guesses;
    const FitResult r = fit(read_model_text(kPaper), kPaper, d, o);
    ASSERT_TRUE(r.converged) << r.termination;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.parameters[static_cast<std::size_t>(k)].value, kTruth[k], kExactRel * kTruth[k]) << r.parameters[static_cast<std::size_t>(k)].key;
      EXPECT_TRUE(r.parameters[static_cast<std::size_t>(k)].log_space);
    }
    for (const FitColumn& c : r.columns) EXPECT_LT(c.rms_residual, 1e-8 * c.rms_measured) << c.name;
    RecordProperty("model_solves", std::to_string(r.model_solves));
  }
}

// A negative value (the load torque, N·m) is fitted in its own unit, not in log space.
TEST(Fit, NoiseFreeLinearSpaceParameter) {
  const Measurement d = measure({}, kShortRun);
  FitOptions o;
  o.parameters = {param("torque.1.value", -60.0)};
  const FitResult r = fit(read_model_text(kPaper), kPaper, d, o);
  ASSERT_TRUE(r.converged) << r.termination;
  EXPECT_FALSE(r.parameters[0].log_space);
  EXPECT_EQ(r.parameters[0].unit, "N*m");
  EXPECT_NEAR(r.parameters[0].value, -70.58756, kExactRel * 70.58756);
}

// σ given for every column: the covariance is not rescaled, so the intervals are calibrated only
// if the covariance is right. 40 seeds: each parameter's 95 % interval must hold the truth at least
// 33 times. σ ≈ 6e-5 of each column's RMS keeps the mesh ratio (seen only through its share of the
// shaft modes' damping on the 0.1 ms grid) within the linear range of the log-space fit (SE ≈ 30 %).
TEST(Fit, IntervalsCoverTheTruth) {
  const std::vector<double> sigma{0.2, 0.005, 0.01};  // N, N·m, N·m
  const std::string text = read_model_text(kPaper);
  FitOptions o;
  for (int c = 0; c < 3; ++c) o.sigma.emplace_back(kColumns[c], sigma[static_cast<std::size_t>(c)]);
  o.parameters = three_ratios(2 * kShaftRatio, kShaftRatio / 2, 2 * kMeshRatio);
  int covered[3] = {0, 0, 0};
  double chi2 = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const FitResult r = fit(text, kPaper, measure({}, kShortRun, sigma, static_cast<unsigned>(seed)), o);
    ASSERT_TRUE(r.converged) << seed << ": " << r.termination;
    EXPECT_FALSE(r.covariance_scaled);
    for (int k = 0; k < 3; ++k) {
      const FitEstimate& e = r.parameters[static_cast<std::size_t>(k)];
      ASSERT_TRUE(e.identified) << e.key;
      if (e.lower95 <= kTruth[k] && kTruth[k] <= e.upper95) ++covered[k];
    }
    chi2 += r.reduced_chi2;
  }
  for (int k = 0; k < 3; ++k) EXPECT_GE(covered[k], kMinCovered) << o.parameters[static_cast<std::size_t>(k)].key;
  // The noise is what was added: the reduced χ² averages 1 (N = 6003 per fit: SD 0.018 per fit).
  EXPECT_NEAR(chi2 / kSeeds, 1.0, 0.02);
  RecordProperty("covered", std::to_string(covered[0]) + "," + std::to_string(covered[1]) + "," + std::to_string(covered[2]));
}

// The default weights (each column's RMS) rescale the covariance by the reduced χ².
TEST(Fit, DefaultWeightsScaleTheCovariance) {
  const Measurement d = measure({}, kShortRun, {2.0, 0.05, 0.1}, 7);
  FitOptions o;
  o.parameters = {param("shaft.II.damping_ratio", kShaftRatio)};
  const FitResult r = fit(read_model_text(kPaper), kPaper, d, o);
  ASSERT_TRUE(r.converged);
  EXPECT_TRUE(r.covariance_scaled);
  EXPECT_NEAR(r.columns[0].sigma, std::sqrt(d.samples.col(0).squaredNorm() / static_cast<double>(d.rows())), 1e-9);
  // The residual RMS per column is the noise's σ (N = 2001: within 5 %).
  EXPECT_NEAR(r.columns[0].rms_residual, 2.0, 0.1);
  EXPECT_NEAR(r.columns[1].rms_residual, 0.05, 0.0025);
  EXPECT_NEAR(r.parameters[0].value, kShaftRatio, 4 * r.parameters[0].standard_error);
}

// The phase of a harmonic torque of amplitude 0 does not enter the equations at all.
TEST(Fit, ParameterTheDataCannotSeeIsRefused) {
  FitOptions o;
  o.overrides = {{"torque.0.amplitude", "0"}, {"torque.0.frequency", "50"}};
  o.parameters = {param("shaft.I.damping_ratio", kShaftRatio), param("torque.0.phase", 0.3)};
  try {
    fit(read_model_text(kPaper), kPaper, measure({}, kShortRun), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--param torque.0.phase: does not influence the response (singular Jacobian)");
  }
}

// Two constant torques on one rotor: the response sees only their sum (rank-deficient Jacobian).
TEST(Fit, OnlyACombinationSeenIsRefused) {
  const std::string text = read_model_text(kPaper) + "\n[[torque]]\nrotor = \"load\"\nvalue = \"-70.58756 N*m\"\n";
  const Measurement d = measure({}, kShortRun);
  FitOptions o;
  o.parameters = {param("torque.1.value", -35.0), param("torque.2.value", -35.0)};
  try {
    fit(text, "two_loads.toml", d, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--param torque.1.value, --param torque.2.value: only a combination of them influences the response"), std::string::npos) << m;
    EXPECT_NE(m.find("(singular Jacobian)"), std::string::npos) << m;
  }
}

TEST(Fit, MeasurementCsvRoundTrip) {
  const Measurement d = measure({}, 0.01);
  std::ostringstream os;
  write_measurement_csv(os, d);
  const Measurement e = parse_measurement(os.str(), "x.csv");
  EXPECT_EQ(e.columns, d.columns);
  EXPECT_EQ(e.units, d.units);
  EXPECT_EQ(e.grid, d.grid);
  EXPECT_EQ(e.samples, d.samples);
  EXPECT_EQ(os.str().substr(0, os.str().find('\n')), "t_s,mesh_force_main_N,shaft_torque_I_Nm,shaft_torque_II_Nm");
}

TEST(Fit, SigmaIsColumnEqualsPlainNumber) {
  EXPECT_EQ(parse_fit_sigma("mesh_force_main_N=20"), std::make_pair(std::string("mesh_force_main_N"), 20.0));
  EXPECT_EQ(parse_fit_sigma("shaft_torque_I_Nm  = 0.05 "), std::make_pair(std::string("shaft_torque_I_Nm"), 0.05));
  for (const char* bad : {"mesh_force_main_N", "=2", "mesh_force_main_N=", "mesh_force_main_N=abc", "mesh_force_main_N=2 N"}) {
    try {
      parse_fit_sigma(bad);
      ADD_FAILURE() << bad << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string("--sigma ") + bad + ": ", 0), 0u) << e.what();
    }
  }
}

// The lowest AIC among the fitted models (the first of equal ones), and the comparison's JSON.
TEST(Fit, LowestAicAndTheComparisonJson) {
  std::vector<DampingModelFit> fits(4);
  const char* names[] = {"elements", "rayleigh", "modal (uniform)", "modal (per mode)"};
  const double aic[] = {-1e9, 5.0, 3.0, 3.0};
  for (std::size_t i = 0; i < fits.size(); ++i) {
    fits[i].name = names[i];
    fits[i].fitted = i > 0;
    fits[i].result.aic = aic[i];
    fits[i].overrides = {{"damping.model", "modal", ""}, {"damping.ratios", "[0.1, 0.2]", ""}};
  }
  fits[0].message = "nothing to fit";
  EXPECT_EQ(lowest_aic_fit(fits), 2);
  EXPECT_EQ(lowest_aic_fit({fits[0]}), -1);
  Model m;
  m.name = "m";
  m.source = "m.toml";
  const nlohmann::json j = fit_comparison_json(m, Measurement{}, fits);
  EXPECT_EQ(j["lowest_aic"], "modal (uniform)");
  EXPECT_EQ(j["model"]["source"], "m.toml");
  ASSERT_EQ(j["models"].size(), 4u);
  EXPECT_EQ(j["models"][0], nlohmann::json({{"damping_model", "elements"}, {"set", "damping.model=modal damping.ratios=[0.1, 0.2]"},
                                            {"fitted", false}, {"message", "nothing to fit"}}));
  for (const char* key : {"parameters", "columns", "aic", "covariance", "intervals", "data"}) EXPECT_TRUE(j["models"][1].contains(key)) << key;
  EXPECT_FALSE(j["models"][1].contains("model"));
  EXPECT_FALSE(j["models"][1].contains("output"));
  EXPECT_TRUE(fit_json(m, Measurement{}, fits[1].result, "")["output"].is_null());
  EXPECT_EQ(fit_json(m, Measurement{}, fits[1].result, "fitted.csv")["output"], "fitted.csv");
}

// ---- the command line -----------------------------------------------------------------------

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::string temp_dir() {
  static const std::string dir = [] {
    char t[] = "/tmp/geardyn_fit_XXXXXX";
    const char* d = mkdtemp(t);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

CliRun cli(const std::string& args) {
  const std::string out = temp_dir() + "/stdout", err = temp_dir() + "/stderr";
  const int raw = std::system(("'" + kCli + "' " + args + " >" + out + " 2>" + err + " </dev/null").c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, test::slurp(out), test::slurp(err)};
}

std::string write(const std::string& name, const std::string& text) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

/// A measurement CSV written here (not by the library): t_s and the three columns, 17 digits.
std::string measured_csv(const std::string& name, const Measurement& d) {
  std::string s = "t_s";
  for (const auto& c : d.columns) s += "," + c;
  s += "\n";
  char b[64];
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    std::snprintf(b, sizeof b, "%.17g", d.grid[i]);
    s += b;
    for (Eigen::Index c = 0; c < d.samples.cols(); ++c) {
      std::snprintf(b, sizeof b, ",%.17g", d.samples(i, c));
      s += b;
    }
    s += "\n";
  }
  return write(name, s);
}

const std::string& short_csv() {
  static const std::string p = measured_csv("short.csv", measure({}, kShortRun));
  return p;
}

TEST(FitCli, TableJsonAndFittedResponse) {
  const std::string out = temp_dir() + "/fitted.csv";
  std::remove(out.c_str());
  CliRun r = cli("fit --measured '" + short_csv() + "' --param shaft.II.damping_ratio=0.003 --out '" + out + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* s : {"shaft.II.damping_ratio", "estimate", "std_error", "lower_95", "mesh_force_main_N", "rms_residual",
                        "reduced chi2", "AIC", "model solves"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  // The fitted response in the data's columns, on its grid: equal to the data (noise-free).
  const Measurement fitted = read_measurement(out), data = read_measurement(short_csv());
  EXPECT_EQ(fitted.columns, data.columns);
  ASSERT_EQ(fitted.rows(), data.rows());
  EXPECT_LT((fitted.samples - data.samples).cwiseAbs().maxCoeff(), 1e-7 * data.samples.cwiseAbs().maxCoeff());
  r = cli("fit --measured '" + short_csv() + "' --param 'shaft.*.damping_ratio=0.01@0.001:0.1' --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["parameters"][0]["estimate"].get<double>(), kShaftRatio, kExactRel * kShaftRatio);
  EXPECT_EQ(j["parameters"][0]["space"], "log");
  EXPECT_EQ(j["parameters"][0]["unit"], "1");
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_TRUE(j["covariance_scaled"].get<bool>());
  EXPECT_EQ(j["columns"].size(), 3u);
}

// FRF data in geardyn frf's own columns: the mesh damping ratio from the direct columns, the
// modal ones (a model assumption) dropped with a note.
TEST(FitCli, FrfDataGivesTheMeshDampingRatio) {
  const std::string frf = temp_dir() + "/frf.csv";
  ASSERT_EQ(cli("frf --points 200 --out '" + frf + "'").status, 0);
  const CliRun r = cli("fit --measured '" + frf + "' --param mesh.main.damping_ratio=0.05 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("_modal_ columns ignored"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["data"]["kind"], "frequency_response");
  EXPECT_EQ(j["columns"].size(), 3u);  // mesh_force_main, shaft_torque_I, shaft_torque_II
  // The CSV's shortest round-trip digits carry |H| and the phase in degrees to ~1e-16.
  EXPECT_NEAR(j["parameters"][0]["estimate"].get<double>(), kMeshRatio, kExactRel * kMeshRatio);
  // The torque at another rotor: --rotor as in geardyn frf.
  const std::string wheel = temp_dir() + "/frf_wheel.csv";
  ASSERT_EQ(cli("frf --rotor wheel --points 100 --out '" + wheel + "'").status, 0);
  const CliRun w = cli("fit --measured '" + wheel + "' --rotor wheel --param 'shaft.*.damping_ratio=0.003' --json");
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_NEAR(nlohmann::json::parse(w.out)["parameters"][0]["estimate"].get<double>(), kShaftRatio, kExactRel * kShaftRatio);
  const CliRun bad = cli("fit --measured '" + wheel + "' --rotor nobody --param mesh.main.damping_ratio");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--rotor nobody: no rotor named 'nobody'"), std::string::npos) << bad.err;
}

// Noise-free data from the element dampers (non-proportionality index 0.49): a model-level
// damping cannot reproduce it, the element model can.
TEST(FitCli, CompareModelsFavoursTheElementDampers) {
  ASSERT_GT(analyze_modes(load_model_file(kPaper)).non_proportionality_index, 0.3);
  const CliRun r = cli("fit --measured '" + short_csv() + "' --compare-models --json");
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  std::map<std::string, double> rms;
  for (const auto& m : j["models"]) {
    ASSERT_TRUE(m["fitted"].get<bool>()) << m["message"];
    rms[m["damping_model"].get<std::string>()] = m["rms_weighted"].get<double>();
  }
  ASSERT_EQ(rms.size(), 4u);
  EXPECT_LE(10 * rms["elements"], rms["rayleigh"]);
  EXPECT_LE(10 * rms["elements"], rms["modal (uniform)"]);
  EXPECT_EQ(j["lowest_aic"], "elements");
  RecordProperty("rms_weighted", test::sci(rms["elements"]) + " elements, " + test::sci(rms["rayleigh"]) + " rayleigh, " +
                                     test::sci(rms["modal (uniform)"]) + " uniform, " + test::sci(rms["modal (per mode)"]) + " per mode");
  // The table says the same.
  const CliRun t = cli("fit --measured '" + short_csv() + "' --compare-models");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("<- lowest AIC"), std::string::npos);
  EXPECT_NE(t.out.find("damping.alpha"), std::string::npos);
  EXPECT_NE(t.out.find("damping.ratios.2"), std::string::npos);
}

TEST(FitCli, NotConvergedExitsOneWithTheReason) {
  const std::string out = temp_dir() + "/never.csv";
  std::remove(out.c_str());
  const CliRun r = cli("fit --measured '" + short_csv() + "' --param shaft.I.damping_ratio=0.012 --max-iterations 1 --out '" + out + "'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Maximum number of iterations reached"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(std::ifstream(out).good());
}

struct BadFit {
  const char* name;
  const char* csv;   // measured CSV text ("" = the short noise-free one)
  const char* args;  // after --measured FILE
  const char* expect;
};

class FitCliBadInput : public ::testing::TestWithParam<BadFit> {};

TEST_P(FitCliBadInput, OneLineExitTwoNoOutputFile) {
  const BadFit& b = GetParam();
  const std::string data = std::string(b.csv).empty() ? short_csv() : write(std::string(b.name) + ".csv", b.csv);
  const std::string out = temp_dir() + "/bad_" + b.name + ".csv";
  std::remove(out.c_str());
  const CliRun r = cli("fit --measured '" + data + "' " + b.args + " --out '" + out + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::ifstream(out).good());
}

#define P1 "--param shaft.I.damping_ratio"
INSTANTIATE_TEST_SUITE_P(
    Table, FitCliBadInput,
    ::testing::Values(
        BadFit{"unknown_column", "t_s,mesh_force_main_N,torque_of_nothing_Nm\n0,0,0\n1e-4,1,2\n2e-4,3,4\n", P1,
               ":1: unknown column 'torque_of_nothing_Nm'"},
        BadFit{"first_column", "time,mesh_force_main_N\n0,0\n", P1, ":1: the first column is 'time'"},
        BadFit{"not_increasing", "t_s,mesh_force_main_N\n0,0\n1e-4,1\n1e-4,2\n3e-4,3\n", P1, ":4: t_s = 0.0001 s does not increase"},
        BadFit{"not_uniform", "t_s,mesh_force_main_N\n0,0\n1e-4,1\n2.5e-4,2\n3e-4,3\n", P1, ":4: t_s = 0.00025 s is off the uniform grid"},
        BadFit{"not_from_zero", "t_s,mesh_force_main_N\n1e-4,0\n2e-4,1\n3e-4,2\n", P1, ":2: t_s = 0.0001 s: the time history must start at 0"},
        BadFit{"nan", "t_s,mesh_force_main_N\n0,0\n1e-4,nan\n2e-4,3\n", P1, ":3: mesh_force_main_N = nan: must be finite"},
        BadFit{"not_a_number", "t_s,mesh_force_main_N\n0,0\n1e-4,abc\n2e-4,3\n", P1, ":3: mesh_force_main_N = 'abc' is not a number"},
        BadFit{"short_row", "t_s,mesh_force_main_N\n0,0\n1e-4\n", P1, ":3: 1 values for 2 columns"},
        BadFit{"too_few", "t_s,mesh_force_main_N\n0,0\n1e-4,1\n", P1 " --param shaft.II.damping_ratio --param mesh.main.damping_ratio",
               "too few samples (2) for 3 fitted parameters (at least 4)"},
        BadFit{"param_syntax", "", "--param 'shaft.I.damping_ratio=0.1@0.2'", "--param shaft.I.damping_ratio=0.1@0.2: bounds are @LO:HI"},
        BadFit{"param_number", "", "--param shaft.I.damping_ratio=abc", "'abc' is not a number"},
        BadFit{"unknown_key", "", "--param shaft.I.colour", "--param shaft.I.colour: unknown key 'shaft.I.colour'"},
        BadFit{"unknown_element", "", "--param shaft.IV.damping_ratio", "--param shaft.IV.damping_ratio: no shaft named 'IV'"},
        BadFit{"no_value", "", "--param mesh.main.damping", "--param mesh.main.damping: the model gives no value here: give a guess"},
        BadFit{"bounds_reversed", "", "--param 'shaft.I.damping_ratio@0.1:0.01'", "the lower bound 0.1 must be below the upper bound 0.01"},
        BadFit{"bounds_equal", "", "--param 'shaft.I.damping_ratio@0.01:0.01'", "must be below the upper bound"},
        BadFit{"guess_outside", "", "--param 'shaft.I.damping_ratio=0.5@0.001:0.1'", "the guess 0.5 is outside the bounds [0.001, 0.1]"},
        BadFit{"model_value_outside", "", "--param 'shaft.I.damping_ratio@0.01:0.1'", "the model's value 0.006 is outside the bounds"},
        BadFit{"given_twice", "", P1 " " P1, "--param shaft.I.damping_ratio: given twice"},
        BadFit{"sigma_column", "", P1 " --sigma omega_motor_rad_s=1", "--sigma omega_motor_rad_s=1: no column 'omega_motor_rad_s'"},
        BadFit{"sigma_zero", "", P1 " --sigma mesh_force_main_N=0", "--sigma mesh_force_main_N=0: sigma must be a finite number > 0"},
        BadFit{"sigma_negative", "", P1 " --sigma mesh_force_main_N=-2", "sigma must be a finite number > 0"},
        BadFit{"sigma_syntax", "", P1 " --sigma mesh_force_main_N", "--sigma mesh_force_main_N: expected COL=VALUE"},
        BadFit{"no_param", "", "", "nothing to fit"},
        BadFit{"singular", "", P1 " --param torque.0.phase=0.3 --set torque.0.amplitude=0 --set torque.0.frequency=50",
               "--param torque.0.phase: does not influence the response (singular Jacobian)"},
        BadFit{"frf_unknown_output", "frequency_hz,mesh_force_side_direct_abs_N_per_Nm,mesh_force_side_direct_phase_deg\n10,1,0\n20,1,0\n", P1,
               ":1: unknown output 'mesh_force_side'"},
        BadFit{"frf_no_phase", "frequency_hz,mesh_force_main_direct_abs_N_per_Nm\n10,1\n20,1\n", P1, "has no mesh_force_main_direct_phase_deg column"},
        BadFit{"compare_with_param", "", "--compare-models " P1, "--compare-models chooses the parameters itself"},
        BadFit{"zero_column", "t_s,mesh_force_main_N\n0,0\n1e-4,0\n2e-4,0\n", P1, "column 'mesh_force_main_N' is zero throughout"}),
    [](const ::testing::TestParamInfo<BadFit>& i) { return std::string(i.param.name); });

TEST(FitCli, MissingMeasurementFile) {
  const CliRun r = cli("fit --measured /nonexistent/data.csv " P1);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/data.csv: cannot open the measurement file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace geardyn
