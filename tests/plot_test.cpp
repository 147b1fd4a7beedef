// Figures: every plot kind renders a well-formed SVG and a valid PNG from bundled data; a missing
// gnuplot is reported as ToolMissing while the data files are still written.
#include "geardyn/plot.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "geardyn/coordinates.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn {
namespace {

const std::string kModel = std::string(GEARDYN_DATA_DIR) + "/paper2022.toml";

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Minimal XML well-formedness: every start tag closed in order, no stray end tag, one root.
// (Comments, processing instructions, DOCTYPE and CDATA are skipped.)
bool well_formed_svg(const std::string& x, std::string& why) {
  std::vector<std::string> stack;
  bool root_seen = false;
  for (std::size_t i = 0; i < x.size();) {
    if (x[i] != '<') { ++i; continue; }
    auto skip_to = [&](const char* end) {
      const auto e = x.find(end, i);
      if (e == std::string::npos) return false;
      i = e + std::strlen(end);
      return true;
    };
    if (x.compare(i, 4, "<!--") == 0) { if (!skip_to("-->")) { why = "unterminated comment"; return false; } continue; }
    if (x.compare(i, 9, "<![CDATA[") == 0) { if (!skip_to("]]>")) { why = "unterminated CDATA"; return false; } continue; }
    if (x.compare(i, 2, "<?") == 0 || x.compare(i, 2, "<!") == 0) { if (!skip_to(">")) { why = "unterminated declaration"; return false; } continue; }
    const auto e = x.find('>', i);
    if (e == std::string::npos) { why = "unterminated tag"; return false; }
    std::string tag = x.substr(i + 1, e - i - 1);
    i = e + 1;
    if (tag.empty()) { why = "empty tag"; return false; }
    if (tag[0] == '/') {
      const std::string name = tag.substr(1, tag.find_first_of(" \t\n") - 1);
      if (stack.empty() || stack.back() != name) { why = "mismatched </" + name + ">"; return false; }
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (stack.empty()) {
      if (root_seen) { why = "second root element <" + name + ">"; return false; }
      root_seen = true;
      if (name != "svg") { why = "root is <" + name + ">"; return false; }
    }
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) { why = "unclosed <" + stack.back() + ">"; return false; }
  if (!root_seen) { why = "no root element"; return false; }
  return true;
}

void expect_figure(const std::string& prefix) {
  const std::string svg = slurp(prefix + ".svg"), png = slurp(prefix + ".png");
  ASSERT_GT(svg.size(), 1000u) << prefix;
  std::string why;
  EXPECT_TRUE(well_formed_svg(svg, why)) << prefix << ".svg: " << why;
  EXPECT_NE(svg.find("<path"), std::string::npos) << prefix << ": nothing drawn";
  ASSERT_GT(png.size(), 1000u) << prefix;
  EXPECT_EQ(png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)), 0) << prefix << ".png: bad signature";
  // IHDR: width and height (big-endian) at bytes 16..23.
  auto be32 = [&](std::size_t o) {
    return (static_cast<unsigned>(static_cast<unsigned char>(png[o])) << 24) | (static_cast<unsigned char>(png[o + 1]) << 16) |
           (static_cast<unsigned char>(png[o + 2]) << 8) | static_cast<unsigned char>(png[o + 3]);
  };
  EXPECT_EQ(png.compare(12, 4, "IHDR"), 0);
  EXPECT_GT(be32(16), 300u);
  EXPECT_GT(be32(20), 300u);
}

class Plot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (find_gnuplot().empty()) GTEST_SKIP() << "gnuplot is not installed (Debian package gnuplot-nox)";
    dir_ = testing::TempDir();
  }
  std::string dir_;
};

Model short_model() {
  return load_model_file(kModel, {parse_override("simulation.t_end=4.5"), parse_override("simulation.dt=5e-4")});
}

TEST_F(Plot, Modes) {
  const Model m = load_model_file(kModel);
  plot_modes(m, analyze_modes(m), dir_ + "/modes");
  expect_figure(dir_ + "/modes");
  EXPECT_NE(slurp(dir_ + "/modes.svg").find("8315.71 Hz"), std::string::npos);
}

TEST_F(Plot, ResponseAndZoom) {
  const Model m = short_model();
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.locate_peaks = false;
  const std::string csv = dir_ + "/response.csv";
  {
    std::ofstream f(csv);
    write_csv(f, solve_exact(m, co, o));
  }
  plot_response(m, csv, dir_ + "/response");
  expect_figure(dir_ + "/response");
  expect_figure(dir_ + "/response_zoom");
  const std::string svg = slurp(dir_ + "/response.svg");
  for (const char* label : {"speed (rad/s)", "mesh force (N)", "shaft torque (N m)", "t (s)"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
}

TEST_F(Plot, Compare) {
  const Model m = short_model();
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.locate_peaks = false;
  const Response ex = solve_exact(m, co, o);
  const Response mo = solve_modal(m, co, ModalOptions::from_settings(m.simulation));
  plot_compare(ex, {mo}, dir_ + "/compare");
  expect_figure(dir_ + "/compare");
  EXPECT_NE(slurp(dir_ + "/compare.csv").find("modal_mesh_force_abs_diff_N"), std::string::npos);
}

TEST_F(Plot, SweepHeatMap) {
  std::ifstream in(kModel);
  std::stringstream text;
  text << in.rdbuf();
  SweepOptions o;
  o.base_overrides = {parse_override("simulation.t_end=0.2"), parse_override("simulation.dt=1e-3")};
  const SweepGrid g = SweepGrid::cartesian(
      {parse_sweep_parameter("shaft.*.damping_ratio=0.005:0.007:3"), parse_sweep_parameter("mesh.main.damping_ratio=0.03:0.17:3log")});
  const std::string csv = dir_ + "/sweep.csv";
  {
    std::ofstream f(csv);
    write_sweep_csv(f, g, run_sweep(text.str(), kModel, g, o), o);
  }
  plot_sweep(csv, "peak_mesh_force_main_N", dir_ + "/sweep");
  expect_figure(dir_ + "/sweep");
  EXPECT_THROW(plot_sweep(csv, "no_such_metric", dir_ + "/sweep2"), InputError);
}

TEST_F(Plot, WorkPrecision) {
  const std::string csv = dir_ + "/wp.csv";
  std::ofstream(csv) << "method,tolerance,median_s,mesh_force_error\ncvode_bdf,1e-6,0.1,1e-4\ncvode_bdf,1e-8,0.3,1e-6\n"
                        "exact,,0.002,1e-13\nodeint_rosenbrock4,1e-6,0.5,1e-5\nodeint_rosenbrock4,1e-8,1.5,1e-7\n";
  plot_work_precision(csv, dir_ + "/wp");
  expect_figure(dir_ + "/wp");
  // The benchmark harness's CSV: one row per tolerance, series by `family`.
  const std::string bench = dir_ + "/wp_bench.csv";
  std::ofstream(bench) << "method,family,median_s,err_mesh_force\ncvode_bdf/rtol=1e-6,cvode_bdf,0.5,1e-3\n"
                          "cvode_bdf/rtol=1e-8,cvode_bdf,0.6,1e-5\ndopri5/rtol=1e-8,dopri5,0.04,1e-6\n";
  plot_work_precision(bench, dir_ + "/wp_bench", "err_mesh_force");
  expect_figure(dir_ + "/wp_bench");
  const std::string svg = slurp(dir_ + "/wp_bench.svg");
  EXPECT_NE(svg.find("cvode_bdf"), std::string::npos);
  EXPECT_EQ(svg.find("rtol=1e-6"), std::string::npos);  // grouped by family, not one series per row
}

TEST(PlotTool, MissingGnuplotIsToolMissingAndDataIsWritten) {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent-dir", 1);
  const Model m = load_model_file(kModel);
  const std::string prefix = testing::TempDir() + "/nognuplot";
  std::remove((prefix + ".csv").c_str());
  try {
    plot_modes(m, analyze_modes(m), prefix);
    ADD_FAILURE() << "no exception";
  } catch (const ToolMissing& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(slurp(prefix + ".csv").empty());
  EXPECT_FALSE(std::ifstream(prefix + ".svg").good());
}

TEST(PlotSvgChecker, RejectsMalformed) {
  std::string why;
  EXPECT_TRUE(well_formed_svg("<?xml version='1.0'?><svg><g><path d='M0'/></g></svg>", why)) << why;
  EXPECT_FALSE(well_formed_svg("<svg><g></svg>", why));
  EXPECT_FALSE(well_formed_svg("<svg><g></g>", why));
  EXPECT_FALSE(well_formed_svg("<html></html>", why));
}

}  // namespace
}  // namespace geardyn
