// Sweeps: grid parsing, determinism across threads, shards and merge, failing points.
#include "geardyn/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn {
namespace {

const std::string kModel = std::string(GEARDYN_DATA_DIR) + "/paper2022.toml";

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SweepGrid, LinearLogAndListForms) {
  SweepParameter p = parse_sweep_parameter("mesh.main.damping_ratio=0.03:0.17:3");
  EXPECT_EQ(p.key, "mesh.main.damping_ratio");
  ASSERT_EQ(p.values.size(), 3u);
  EXPECT_EQ(p.values[0], "0.03");
  EXPECT_EQ(p.values[1], "0.1");
  EXPECT_EQ(p.values[2], "0.17");
  p = parse_sweep_parameter("mesh.main.stiffness=1e8:1e10:3log");
  ASSERT_EQ(p.values.size(), 3u);
  EXPECT_NEAR(std::stod(p.values[1]), 1e9, 1e-6);
  EXPECT_EQ(std::stod(p.values[2]), 1e10);
  p = parse_sweep_parameter("shaft.I.diameter=12 mm:1.6 cm:5");
  EXPECT_EQ(p.unit, "mm");
  ASSERT_EQ(p.values.size(), 5u);
  EXPECT_EQ(p.values[1], "13 mm");
  EXPECT_EQ(p.values[4], "16 mm");  // STOP converted to START's unit
  p = parse_sweep_parameter("simulation.initial_state=rest, quasi-static");
  ASSERT_EQ(p.values.size(), 2u);
  EXPECT_EQ(p.values[1], "quasi-static");
  p = parse_sweep_parameter("x=5:5:1");
  ASSERT_EQ(p.values.size(), 1u);
}

TEST(SweepGrid, ParseErrors) {
  for (const char* bad : {"novalue", "=1:2:3", "k=1:2", "k=1:2:3:4", "k=a:2:3", "k=1:b:3", "k=1:2:0", "k=1:2:x",
                          "k=-1:2:3log", "k=1 mm:2 s:3", "k=1,,2", "k=1:2:2.5"})
    EXPECT_THROW(parse_sweep_parameter(bad), InputError) << bad;
}

TEST(SweepGrid, CartesianProductLastFastest) {
  const SweepGrid g = SweepGrid::cartesian({parse_sweep_parameter("a=1,2"), parse_sweep_parameter("b=x,y,z")});
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g.points[0], (std::vector<std::string>{"1", "x"}));
  EXPECT_EQ(g.points[1], (std::vector<std::string>{"1", "y"}));
  EXPECT_EQ(g.points[3], (std::vector<std::string>{"2", "x"}));
  EXPECT_THROW(SweepGrid::cartesian({parse_sweep_parameter("a=1,2"), parse_sweep_parameter("a=3")}), InputError);
}

TEST(SweepGrid, PointsFile) {
  const std::string p = testing::TempDir() + "/points.csv";
  std::ofstream(p) << "shaft.I.diameter (mm),mesh.main.damping_ratio\n# comment\n12,0.1\n14 mm,0.05\n";
  const SweepGrid g = SweepGrid::from_csv_file(p);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g.keys[0], "shaft.I.diameter");
  EXPECT_EQ(g.units[0], "mm");
  EXPECT_EQ(g.points[0][0], "12 mm");
  EXPECT_EQ(g.points[1][0], "14 mm");
  std::ofstream(p) << "a,b\n1\n";
  EXPECT_THROW(SweepGrid::from_csv_file(p), InputError);
  EXPECT_THROW(SweepGrid::from_csv_file("/nonexistent.csv"), InputError);
}

SweepOptions short_run() {
  SweepOptions o;
  // 0.3 s around nothing but the start transient keeps the test fast; the physics is the same.
  o.base_overrides = {parse_override("simulation.t_end=0.3"), parse_override("simulation.dt=1e-3")};
  return o;
}

SweepGrid damping_grid() {
  return SweepGrid::cartesian(
      {parse_sweep_parameter("shaft.*.damping_ratio=0.005:0.007:3"), parse_sweep_parameter("mesh.main.damping_ratio=0.03:0.17:2")});
}

std::string csv_of(const SweepGrid& g, const SweepResult& r, const SweepOptions& o) {
  std::ostringstream s;
  write_sweep_csv(s, g, r, o);
  return s.str();
}

TEST(Sweep, OneAndTwoThreadsAreByteIdentical) {
  const std::string text = slurp(kModel);
  const SweepGrid g = damping_grid();
  SweepOptions o = short_run();
  o.threads = 1;
  const SweepResult r1 = run_sweep(text, kModel, g, o);
  o.threads = 2;
  const SweepResult r2 = run_sweep(text, kModel, g, o);
  EXPECT_EQ(r2.threads, 2u);
  EXPECT_EQ(r1.failures, 0u);
  EXPECT_EQ(csv_of(g, r1, o), csv_of(g, r2, o));
}

TEST(Sweep, MetricsMatchADirectRun) {
  // Spot check one point against the solvers run by hand (same model, same overrides).
  const std::string text = slurp(kModel);
  const SweepGrid g = damping_grid();
  SweepOptions o = short_run();
  const SweepResult r = run_sweep(text, kModel, g, o);
  const std::size_t p = 3;
  std::vector<Override> ov = o.base_overrides;
  for (std::size_t k = 0; k < g.keys.size(); ++k) ov.push_back({g.keys[k], g.points[p][k]});
  const Model m = load_model_file(kModel, ov);
  const Coordinates co = Coordinates::from_model(m);
  const Response ex = solve_exact(m, co, ExactOptions::from_settings(m.simulation));
  const Response mo = solve_modal(m, co, ModalOptions::from_settings(m.simulation));
  auto col = [&](const std::string& name) {
    const auto it = std::find(r.metric_names.begin(), r.metric_names.end(), name);
    EXPECT_NE(it, r.metric_names.end()) << name;
    return r.rows[p].metrics[static_cast<std::size_t>(it - r.metric_names.begin())];
  };
  EXPECT_EQ(col("modal_error_mesh_force"), compare_responses(mo, ex).mesh_force.relative());
  EXPECT_GE(col("peak_mesh_force_main_N"), ex.mesh_force.cwiseAbs().maxCoeff());  // peaks include between-sample extrema
  EXPECT_LE(col("peak_mesh_force_main_N"), 1.01 * ex.mesh_force.cwiseAbs().maxCoeff());
  EXPECT_NEAR(col("damping_ratio_mode4"), 0.17, 0.01);
}

// --damping-model: every point under each model, models in blocks; classical and Rayleigh damping are
// what the modal solver assumes, so its error against the exact solver drops to round-off there,
// while the element dampers (non-proportionality 0.49) keep it at the 1e-3 level.
TEST(Sweep, DampingModelsRunEachPointUnderEachAssumption) {
  const SweepGrid base = SweepGrid::cartesian({parse_sweep_parameter("mesh.main.damping_ratio=0.05,0.1")});
  const SweepGrid g = with_damping_models(base, "elements, classical,rayleigh");
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g.keys[0], "damping.model");
  EXPECT_EQ(g.points[2][0], "classical");
  EXPECT_EQ(g.points[3][1], g.points[1][1]);
  const SweepResult r = run_sweep(slurp(kModel), kModel, g, short_run());
  ASSERT_EQ(r.failures, 0u);
  const auto it = std::find(r.metric_names.begin(), r.metric_names.end(), "modal_error_mesh_force");
  ASSERT_NE(it, r.metric_names.end());
  const auto c = static_cast<std::size_t>(it - r.metric_names.begin());
  for (std::size_t p = 0; p < 2; ++p) EXPECT_GT(r.rows[p].metrics[c], 1e-4) << p;
  for (std::size_t p = 2; p < 6; ++p) EXPECT_LT(r.rows[p].metrics[c], 1e-9) << p;
  EXPECT_THROW(with_damping_models(base, "elements,viscous"), InputError);
  EXPECT_THROW(with_damping_models(base, "modal,modal"), InputError);
  EXPECT_THROW(with_damping_models(g, "modal"), InputError);
}

TEST(Sweep, ShardsMergeToTheFullSweep) {
  const std::string text = slurp(kModel);
  const SweepGrid g = damping_grid();
  SweepOptions o = short_run();
  const std::string full = csv_of(g, run_sweep(text, kModel, g, o), o);
  std::vector<std::string> files;
  for (std::size_t i = 0; i < 4; ++i) {  // 4 shards for 6 points: uneven sizes
    SweepOptions s = o;
    s.shard_index = i;
    s.shard_count = 4;
    const std::string f = testing::TempDir() + "/shard" + std::to_string(i) + ".csv";
    std::ofstream(f) << csv_of(g, run_sweep(text, kModel, g, s), s);
    files.push_back(f);
  }
  std::ostringstream merged;
  merge_shards({files[2], files[0], files[3], files[1]}, merged);
  EXPECT_EQ(merged.str(), full);

  std::ostringstream sink;
  EXPECT_THROW(merge_shards({files[0], files[1], files[2]}, sink), InputError);            // missing shard
  EXPECT_THROW(merge_shards({files[0], files[1], files[2], files[2]}, sink), InputError);  // duplicate shard
  SweepOptions other = o;
  other.base_overrides.push_back(parse_override("mesh.main.stiffness=1e9"));
  other.shard_index = 3;
  other.shard_count = 4;
  const std::string f = testing::TempDir() + "/other.csv";
  std::ofstream(f) << csv_of(g, run_sweep(text, kModel, g, other), other);
  EXPECT_THROW(merge_shards({files[0], files[1], files[2], f}, sink), InputError);  // another sweep
  // A shard cut short (last row lost) is refused.
  std::string cut = slurp(files[0]);
  cut = cut.substr(0, cut.rfind('\n', cut.size() - 2) + 1);
  std::ofstream(files[0]) << cut;
  EXPECT_THROW(merge_shards(files, sink), InputError);
  EXPECT_THROW(merge_shards({testing::TempDir() + "/nonexistent"}, sink), InputError);
}

TEST(Sweep, AFailingPointIsRecordedAndTheRestComplete) {
  const std::string text = slurp(kModel);
  const SweepGrid g = SweepGrid::cartesian({parse_sweep_parameter("rotor.load.inertia=0.04,-1,0.05")});
  const SweepResult r = run_sweep(text, kModel, g, short_run());
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.failures, 1u);
  EXPECT_TRUE(r.rows[0].ok);
  EXPECT_FALSE(r.rows[1].ok);
  EXPECT_NE(r.rows[1].message.find("rotor.load.inertia"), std::string::npos) << r.rows[1].message;
  EXPECT_TRUE(r.rows[2].ok);
}

// Progress comes from the calling thread, which is also a worker; it ends at (n, n). A callback
// that throws (e.g. an interrupted terminal) stops the sweep: the exception reaches the caller
// after the other workers have been joined, never std::terminate.
TEST(Sweep, ProgressIsReportedAndAThrowingCallbackStopsTheSweepCleanly) {
  const std::string text = slurp(kModel);
  const SweepGrid g = SweepGrid::cartesian({parse_sweep_parameter("mesh.main.damping_ratio=0.03:0.17:8")});
  SweepOptions o = short_run();
  o.threads = 2;
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  o.progress = [&](std::size_t done, std::size_t total) { calls.emplace_back(done, total); };
  run_sweep(text, kModel, g, o);
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.back(), std::make_pair(g.size(), g.size()));
  for (std::size_t i = 1; i < calls.size(); ++i) EXPECT_LE(calls[i - 1].first, calls[i].first);

  std::size_t done_at_throw = 0;
  o.progress = [&](std::size_t done, std::size_t) {
    done_at_throw = done;
    throw std::runtime_error("interrupted");
  };
  EXPECT_THROW(
      {
        try {
          run_sweep(text, kModel, g, o);
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "interrupted");
          throw;
        }
      },
      std::runtime_error);
  EXPECT_LT(done_at_throw, g.size()) << "the first point is reported at once, while the other worker runs";
}

TEST(Sweep, InvalidBaseModelOrShardIsAnInputError) {
  const std::string text = slurp(kModel);
  const SweepGrid g = damping_grid();
  SweepOptions o = short_run();
  o.base_overrides.push_back(parse_override("shaft.nope.stiffness=1"));
  EXPECT_THROW(run_sweep(text, kModel, g, o), InputError);
  SweepOptions s = short_run();
  s.shard_index = 2;
  s.shard_count = 2;
  EXPECT_THROW(run_sweep(text, kModel, g, s), InputError);
}

TEST(Sweep, ShardSpecIsIOfN) {
  SweepOptions o;
  parse_sweep_shard("3/8", o);
  EXPECT_EQ(o.shard_index, 3u);
  EXPECT_EQ(o.shard_count, 8u);
  for (const char* bad : {"x", "3", "/2", "1/", "-1/2", "1/-2", "1/2x", "2/2", "1/0"}) {
    SweepOptions b;
    EXPECT_THROW(parse_sweep_shard(bad, b), InputError) << bad;
  }
}

// The --json summary: counts, the shard, and per metric the point of its largest value.
TEST(Sweep, JsonSummaryCountsAndArgmax) {
  const SweepGrid g = damping_grid();
  SweepOptions o = short_run();
  parse_sweep_shard("1/2", o);
  const SweepResult r = run_sweep(slurp(kModel), kModel, g, o);
  const nlohmann::json j = sweep_json(r, g, o, kModel, "");
  EXPECT_EQ(j["points_total"], g.size());
  EXPECT_EQ(j["points_run"], r.rows.size());
  EXPECT_EQ(j["points_ok"], r.rows.size());
  EXPECT_EQ(j["shard"], "1/2");
  EXPECT_TRUE(j["output"].is_null());
  EXPECT_TRUE(j["journal"].is_null());
  EXPECT_EQ(j["failures"], nlohmann::json::array());
  ASSERT_FALSE(j["argmax"].empty());
  for (std::size_t c = 0; c < r.metric_names.size(); ++c) {
    if (!j["argmax"].contains(r.metric_names[c])) continue;
    const auto& a = j["argmax"][r.metric_names[c]];
    for (const SweepRow& row : r.rows) EXPECT_LE(row.metrics[c], a["value"].get<double>()) << r.metric_names[c];
    const std::size_t p = a["point"].get<std::size_t>();
    EXPECT_EQ(p % 2, 1u);
    EXPECT_EQ(a["params"]["mesh.main.damping_ratio"], g.points[p][1]);
  }
  EXPECT_EQ(sweep_json(r, g, o, kModel, "s.csv")["output"], "s.csv");
}

}  // namespace
}  // namespace geardyn
