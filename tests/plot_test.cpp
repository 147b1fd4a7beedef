// Figures: every plot kind renders a well-formed SVG and a valid PNG from bundled data (frc and
// stability from CSVs built here); a missing gnuplot is reported as ToolMissing while the data
// files are still written; malformed frc CSVs are refused with one line naming file and column.
#include "geardyn/plot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "geardyn/coordinates.hpp"
#include "geardyn/damping_report.hpp"
#include "geardyn/contact_state.hpp"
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

// The exact solver's response CSV of m (grid outputs only) at `csv`.
void write_exact_response(const Model& m, const std::string& csv) {
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.locate_peaks = false;
  std::ofstream f(csv);
  write_csv(f, solve_exact(m, Coordinates::from_model(m), o));
}

TEST_F(Plot, Modes) {
  const Model m = load_model_file(kModel);
  plot_modes(m, analyze_modes(m), dir_ + "/modes");
  expect_figure(dir_ + "/modes");
  EXPECT_NE(slurp(dir_ + "/modes.svg").find("8315.71 Hz"), std::string::npos);
}

TEST_F(Plot, ResponseAndZoom) {
  const Model m = short_model();
  const std::string csv = dir_ + "/response.csv";
  write_exact_response(m, csv);
  plot_response(m, csv, dir_ + "/response");
  expect_figure(dir_ + "/response");
  expect_figure(dir_ + "/response_zoom");
  const std::string svg = slurp(dir_ + "/response.svg");
  for (const char* label : {"speed (rad/s)", "mesh force (N)", "shaft torque (N m)", "t (s)"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
}

// A run that ends (0.5 s) before the model's load breakpoints (2 s, 4 s), and zoom windows narrower
// than the output step: the windows come from the data and every one holds samples (issue #30).
TEST_F(Plot, ResponseOfAShortRunAndNarrowZoom) {
  const Model full = short_model();
  const Model m = load_model_file(kModel, {parse_override("simulation.t_end=0.5"), parse_override("simulation.dt=5e-4")});
  const std::string csv = dir_ + "/short.csv";
  write_exact_response(m, csv);
  EXPECT_NO_THROW(plot_response(full, csv, dir_ + "/short"));
  expect_figure(dir_ + "/short_zoom");
  EXPECT_EQ(slurp(dir_ + "/short_zoom.svg").find("t = 2 s"), std::string::npos) << "a window past the data";
  EXPECT_NO_THROW(plot_response(full, csv, dir_ + "/narrow", 1e-5));  // ±10 µs, samples every 500 µs
  expect_figure(dir_ + "/narrow_zoom");
}

// gnuplot failing is a GnuplotError naming the figure and gnuplot's message (without the name of
// its temporary script), not a plain Error.
TEST(PlotTool, GnuplotFailureIsGnuplotError) {
  const std::string dir = testing::TempDir() + "/failing_gnuplot";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/gnuplot") << "#!/bin/sh\necho 'some context' >&2\necho \"\\\"$1\\\" line 7: all points y value undefined!\" >&2\nexit 1\n";
  std::filesystem::permissions(dir + "/gnuplot", std::filesystem::perms::owner_all);
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", dir.c_str(), 1);
  const Model m = load_model_file(kModel);
  try {
    plot_modes(m, analyze_modes(m), dir + "/m");
    ADD_FAILURE() << "no exception";
  } catch (const GnuplotError& e) {
    EXPECT_EQ(std::string(e.what()), "gnuplot failed on the figure " + dir + "/m.svg/.png: all points y value undefined!");
  }
  setenv("PATH", saved.c_str(), 1);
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
  EXPECT_NE(slurp(dir_ + "/compare.data.csv").find("modal_mesh_force_abs_diff_N"), std::string::npos);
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
  const std::string results = slurp(csv);
  plot_sweep(csv, "peak_mesh_force_main_N", dir_ + "/sweep");  // the CSV's own stem (issue #30)
  expect_figure(dir_ + "/sweep");
  EXPECT_EQ(slurp(csv), results) << "the plot wrote its data over the sweep results";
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
  std::remove(plot_data_path(prefix).c_str());
  try {
    plot_modes(m, analyze_modes(m), prefix);
    ADD_FAILURE() << "no exception";
  } catch (const ToolMissing& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(slurp(plot_data_path(prefix)).empty());
  EXPECT_FALSE(std::ifstream(prefix + ".svg").good());
}

TEST(PlotData, PathHasAnEndingNoOtherCommandWrites) { EXPECT_EQ(plot_data_path("out/sweep"), "out/sweep.data.csv"); }

// `geardyn frc` CSVs (one header row; empty field = not applicable), built here so each test says
// what its file holds. Branch 1 is an S-shaped curve f = 100 + 30 (s³ − s) Hz, F = 500 + 300 s N:
// stable, unstable between its two folds (s = ±1/√3), stable again; branch 2 a period-2 arc between
// two flips, unstable at its ends. Sweeps follow the outer roots of the S; two sweep points did
// not settle (period_multiple 0), one settled on period 2. The impact regime follows the force:
// none below 400 N, single-sided up to 800 N, double-sided above, so every (regime, stability)
// pair occurs, and double-sided stable on both branches.
const char* kFrcHeader =
    "kind,torque.0.frequency (Hz),branch,type,stable,max_abs_multiplier,period_multiple,settled,"
    "mesh_force_main_N_max,mesh_force_main_N_min,mesh_force_main_N_rms,shaft_torque_I_Nm_max,shaft_torque_I_Nm_min,"
    "shaft_torque_I_Nm_rms,regime_main\n";

std::string frc_row(const std::string& kind, double f, const std::string& branch, const std::string& type, int stable, double mu,
                    int period, int settled, double force) {
  std::ostringstream r;
  r << kind << "," << f << "," << branch << "," << type << "," << stable << "," << mu << "," << period << "," << settled << "," << force
    << "," << 0.2 * force << "," << 0.7 * force << "," << 0.05 * force << "," << 0.01 * force << "," << 0.03 * force << ","
    << (force > 800 ? "double_sided" : force >= 400 ? "single_sided" : "none") << "\n";
  return r.str();
}

// The largest (from > 0) or smallest (from < 0) root s of s³ − s = c, by Newton's method.
double s_curve_root(double c, double from) {
  double s = from;
  for (int i = 0; i < 60; ++i) s -= (s * s * s - s - c) / (3 * s * s - 1);
  return s;
}

std::string frc_curves_csv(bool continuation, bool sweeps, bool bifurcations) {
  std::string csv = kFrcHeader;
  const double fold = 1.0 / std::sqrt(3.0);
  auto f_of = [](double s) { return 100 + 30 * (s * s * s - s); };
  if (continuation) {
    for (int i = 0; i <= 48; ++i) {
      const double s = -1.2 + 2.4 * i / 48;
      const bool stable = std::abs(s) > fold;
      csv += frc_row("continuation", f_of(s), "1", "", stable, stable ? 0.9 : 1.4, 1, 1, 500 + 300 * s);
    }
    for (int i = 0; i <= 20; ++i) {
      const double f = 110 + i;
      const bool stable = i >= 4 && i <= 16;
      csv += frc_row("continuation", f, "2", "", stable, stable ? 0.95 : 1.2, 2, 1, 900 - 2 * (f - 120) * (f - 120));
    }
  }
  if (sweeps) {
    for (int i = 0; i <= 16; ++i) {
      const double f = 62 + 5 * i;
      const int settled = i == 7 ? 0 : 1;
      csv += frc_row("sweep_up", f, "", "", 1, 0.9, settled ? (i == 9 ? 2 : 1) : 0, settled, 500 + 300 * s_curve_root((f - 100) / 30, 2.0));
      csv += frc_row("sweep_down", f + 2.5, "", "", 1, 0.9, i == 4 ? 0 : 1, i == 4 ? 0 : 1,
                     500 + 300 * s_curve_root((f + 2.5 - 100) / 30, -2.0));
    }
  }
  if (bifurcations) {
    csv += frc_row("bifurcation", f_of(fold), "1", "fold", 0, 1, 1, 1, 500 + 300 * fold);
    csv += frc_row("bifurcation", f_of(-fold), "1", "fold", 0, 1, 1, 1, 500 - 300 * fold);
    csv += frc_row("bifurcation", 114, "2", "flip", 0, 1, 2, 1, 900 - 2 * 36);
    csv += frc_row("bifurcation", 126, "2", "flip", 0, 1, 2, 1, 900 - 2 * 36);
    csv += frc_row("bifurcation", f_of(1.0), "1", "neimark_sacker", 0, 1, 1, 1, 800);
    csv += frc_row("bifurcation", f_of(-0.9), "1", "grazing", 1, 0.9, 1, 1, 500 - 270);
  }
  return csv;
}

// A 5 × 4 stability chart: max |μ| = 0.85 + 3 a exp(−((f − 150)/40)²), unstable above 1.
std::string frc_chart_csv() {
  std::ostringstream csv;
  csv << "kind,mesh.main.mesh_frequency (Hz),mesh.main.stiffness_variation.amplitude (),branch,type,stable,max_abs_multiplier,"
         "period_multiple,settled,mesh_force_main_N_max,mesh_force_main_N_min,mesh_force_main_N_rms,regime_main\n";
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) {
      const double f = 100 + 25 * i, a = 0.1 * j, mu = 0.85 + 3 * a * std::exp(-std::pow((f - 150) / 40, 2));
      csv << "chart," << f << "," << a << ",,," << (mu < 1 ? 1 : 0) << "," << mu << ",1,1,1000,100,600,none\n";
    }
  return csv.str();
}

// The distinct stroke-dasharray values of an SVG.
std::set<std::string> dash_patterns(const std::string& svg) {
  std::set<std::string> out;
  for (std::size_t i = svg.find("stroke-dasharray="); i != std::string::npos; i = svg.find("stroke-dasharray=", i + 1)) {
    const std::size_t open = i + 17, close = svg.find(svg[open], open + 1);
    out.insert(svg.substr(open + 1, close - open - 1));
  }
  return out;
}

// The number of polylines (moveto's) in the path of the series titled `title`, its legend sample
// included.
int polylines(const std::string& svg, const std::string& title) {
  const std::size_t g = svg.find("<title>" + title + "</title>");
  if (g == std::string::npos) return 0;
  const std::size_t d = svg.find(" d='", svg.find("<path", g)), end = svg.find('\'', d + 4);
  return static_cast<int>(std::count(svg.begin() + static_cast<std::ptrdiff_t>(d), svg.begin() + static_cast<std::ptrdiff_t>(end), 'M'));
}

// The CSV without its last column (regime_main): a file of a model without meshes.
std::string without_regime(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// A stand-in gnuplot first on PATH that keeps a copy of every script body it is given, named after
// the figure (DIR/scripts/FIGURE.gp), then runs the real gnuplot: a test reads what was asked of it.
class RecordingGnuplot {
 public:
  explicit RecordingGnuplot(const std::string& dir) : dir_(dir), saved_(std::getenv("PATH") ? std::getenv("PATH") : "") {
    const std::string real = find_gnuplot();
    std::filesystem::create_directories(dir + "/bin");
    std::filesystem::create_directories(dir + "/scripts");
    std::ofstream(dir + "/bin/gnuplot") << "#!/bin/sh\n"
                                           "body=$(sed -n \"s/^load '\\(.*\\)'$/\\1/p\" \"$1\" | head -n 1)\n"
                                           "name=$(basename \"$body\" | sed 's/[.]tmp[0-9]*[.]body[.]gp$//')\n"
                                           "cp \"$body\" '" << dir << "/scripts/'\"$name\".gp\n"
                                           "exec '" << real << "' \"$@\"\n";
    std::filesystem::permissions(dir + "/bin/gnuplot", std::filesystem::perms::owner_all);
    setenv("PATH", (dir + "/bin:" + saved_).c_str(), 1);
  }
  ~RecordingGnuplot() { setenv("PATH", saved_.c_str(), 1); }
  std::string script(const std::string& figure) const { return slurp(dir_ + "/scripts/" + figure + ".gp"); }

 private:
  std::string dir_, saved_;
};

// Each `plot` command of a script with the key and right-axis settings in force at that point.
struct PlotCommand {
  std::string key;  // the last "set key ..." line
  bool y2 = false;  // y2tics set
};
std::vector<PlotCommand> plot_commands(const std::string& script) {
  std::vector<PlotCommand> out;
  PlotCommand now;
  std::istringstream in(script);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("set key", 0) == 0) now.key = line;
    if (line.rfind("set y2tics", 0) == 0) now.y2 = true;
    if (line.rfind("unset y2tics", 0) == 0) now.y2 = false;
    if (line.rfind("plot ", 0) == 0) out.push_back(now);
  }
  return out;
}

// Issue #30, figures: the sweep's colour bar says what and in which unit (a fraction in %), and its
// cell numbers contrast with their cell (black on the light half of the palette, white on the dark).
TEST_F(Plot, SweepColourBarHasLabelAndUnitAndReadableNumbers) {
  const RecordingGnuplot rec(dir_ + "/rec_sweep");
  const std::string csv = dir_ + "/sweep_cb.csv";
  std::ofstream(csv) << "point,shaft.*.damping_ratio,mesh.main.damping_ratio,status,peak_mesh_force_main_N,modal_error_mesh_force,message\n"
                        "0,0.005,0.03,ok,5600,0.0036,\n1,0.005,0.17,ok,5601,0.0033,\n2,0.007,0.03,ok,5580,0.0051,\n3,0.007,0.17,ok,5581,0.0048,\n";
  plot_sweep(csv, "modal_error_mesh_force", dir_ + "/sweep_cb");
  expect_figure(dir_ + "/sweep_cb");
  const std::string g = rec.script("sweep_cb");
  EXPECT_NE(g.find("set cblabel \"modal error mesh force (%)\""), std::string::npos) << g;
  EXPECT_NE(g.find("column(7)*100"), std::string::npos) << "the fraction drawn in %";
  EXPECT_NE(g.find("tc rgb variable"), std::string::npos) << "cell numbers coloured per cell";
  EXPECT_EQ(g.find("#808080"), std::string::npos) << "grey numbers, unreadable on light cells";
  EXPECT_NE(g.find("set xlabel \"shaft damping ratio (1)\""), std::string::npos) << g;
  plot_sweep(csv, "peak_mesh_force_main_N", dir_ + "/sweep_cb_n");
  EXPECT_NE(rec.script("sweep_cb_n").find("set cblabel \"peak mesh force main (N)\""), std::string::npos);
}

// Issue #30, figures: no key inside a plot area, and none over a right axis' tics and label (the
// response's twist panel, the mesh-force panel of a backlash model): keys outside, above where there
// is a right axis.
TEST_F(Plot, ResponseKeysAreOutsideAndClearOfTheRightAxis) {
  const RecordingGnuplot rec(dir_ + "/rec_response");
  for (const std::string name : {"paper2022", "paper2022_backlash"}) {
    const Model m = load_model_file(std::string(GEARDYN_DATA_DIR) + "/" + name + ".toml",
                                    {parse_override("simulation.t_end=4.5"), parse_override("simulation.dt=5e-4")});
    const std::string csv = dir_ + "/keys_" + name + ".csv";
    {
      // Any response CSV of the model's columns will do: write one from the exact solver on the
      // linear model (the contact column added for the backlash one).
      const Model lin = with_contact_state(m, ContactState::Drive);
      const Coordinates co = Coordinates::from_model(lin);
      ExactOptions o = ExactOptions::from_settings(lin.simulation);
      o.locate_peaks = false;
      std::ostringstream r;
      write_csv(r, solve_exact(lin, co, o));
      std::istringstream in(r.str());
      std::ofstream f(csv);
      bool header = true;
      const bool contact = name != "paper2022";
      for (std::string line; std::getline(in, line); header = false) f << line << (contact ? (header ? ",mesh_contact_main" : ",1") : "") << "\n";
    }
    plot_response(m, csv, dir_ + "/keys_" + name);
    for (const std::string& fig : std::vector<std::string>{"keys_" + name, "keys_" + name + "_zoom"}) {
      const auto plots = plot_commands(rec.script(fig));
      ASSERT_FALSE(plots.empty()) << fig;
      for (std::size_t i = 0; i < plots.size(); ++i) {
        EXPECT_NE(plots[i].key.find("outside"), std::string::npos) << fig << " panel " << i + 1 << ": " << plots[i].key;
        if (plots[i].y2) {
          EXPECT_NE(plots[i].key.find("top center"), std::string::npos) << fig << " panel " << i + 1 << ": " << plots[i].key;
        }
      }
    }
  }
}

// Issue #30, figures: the damping FRF's x axis ends with the data (25 kHz), not the next decade.
TEST_F(Plot, DampingFrfAxisEndsWithTheData) {
  const RecordingGnuplot rec(dir_ + "/rec_damping");
  const DampingReport r = damping_report(slurp(kModel), kModel, {}, DampingReportOptions{});
  const std::string prefix = dir_ + "/damping";
  {
    std::ofstream f(prefix + "_frf.csv");
    write_damping_frf_csv(f, r);
    std::ofstream p(prefix + "_peaks.csv");
    write_damping_peaks_csv(p, r);
  }
  plot_damping(r, prefix);
  expect_figure(prefix + "_frf");
  EXPECT_NE(rec.script("damping_frf").find("set autoscale xfix"), std::string::npos);
}

// Issue #30, figures: frc and stability axes are labelled by the swept key's quantity, not the key.
TEST_F(Plot, FrcAndStabilityAxesNameTheQuantity) {
  const RecordingGnuplot rec(dir_ + "/rec_frc");
  plot_frc(write_text(dir_ + "/axes_frc.csv", frc_curves_csv(true, true, true)), dir_ + "/axes_frc");
  const std::string f = rec.script("axes_frc");
  EXPECT_NE(f.find("set xlabel \"excitation frequency (Hz)\""), std::string::npos) << f;
  EXPECT_NE(f.find("set ylabel \"mesh force main max (N)\""), std::string::npos) << f;
  plot_stability(write_text(dir_ + "/axes_chart.csv", frc_chart_csv()), dir_ + "/axes_chart");
  const std::string c = rec.script("axes_chart");
  EXPECT_NE(c.find("set xlabel \"mesh frequency (Hz)\""), std::string::npos) << c;
  EXPECT_NE(c.find("set ylabel \"mesh stiffness variation amplitude (1)\""), std::string::npos) << c;
}

TEST_F(Plot, FrcCurvesSweepsAndBifurcations) {
  const std::string csv = write_text(dir_ + "/frc.csv", frc_curves_csv(true, true, true));
  plot_frc(csv, dir_ + "/frc");  // the CSV's own stem: only the figures are written
  expect_figure(dir_ + "/frc");
  EXPECT_EQ(slurp(csv), frc_curves_csv(true, true, true));
  const std::string svg = slurp(dir_ + "/frc.svg");
  for (const char* text : {"excitation frequency (Hz)", "mesh force main max (N)", "no impact, stable", "no impact, unstable",
                           "single-sided impacts, stable", "single-sided impacts, unstable", "double-sided impacts, stable",
                           "double-sided impacts, unstable", "sweep up", "sweep down", "sweep, not settled", "fold (F)",
                           "flip, period doubling (PD)", "Neimark-Sacker (NS)", "grazing (G)", "solid: stable, dashed: unstable",
                           "colour: impact regime at mesh 'main'"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  // One legend entry per (regime, stability), none per branch; a colour per regime.
  EXPECT_EQ(svg.find("branch 1"), std::string::npos);
  EXPECT_EQ(svg.find("impact regime not given"), std::string::npos);
  for (const char* colour : {"rgb(  0,   0,   0)", "rgb(230, 159,   0)", "rgb(  0, 114, 178)"})
    EXPECT_NE(svg.find(colour), std::string::npos) << colour;
  // Dashes: the grid's pattern and the unstable runs' (dt 2); the sweeps-only figure has the grid's.
  EXPECT_EQ(dash_patterns(svg).size(), 2u);
  // Double-sided stable: one run on each branch, drawn apart (plus the legend's sample); double-sided
  // unstable: the two ends of branch 2, apart.
  EXPECT_EQ(polylines(svg, "double-sided impacts, stable"), 3);
  EXPECT_EQ(polylines(svg, "double-sided impacts, unstable"), 3);
}

TEST_F(Plot, FrcWithoutRegimeColoursBranches) {
  const std::string csv = write_text(dir_ + "/frc_nomesh.csv", without_regime(frc_curves_csv(true, true, true)));
  plot_frc(csv, dir_ + "/frc_nomesh");
  expect_figure(dir_ + "/frc_nomesh");
  const std::string svg = slurp(dir_ + "/frc_nomesh.svg");
  for (const char* text : {"branch 1, stable", "branch 1, unstable", "branch 2, stable", "branch 2, unstable", "sweep up", "sweep down",
                           "solid: stable, dashed: unstable"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  EXPECT_EQ(svg.find("impact"), std::string::npos);
  EXPECT_EQ(dash_patterns(svg).size(), 2u);
  // An empty regime field: its own grey entry.
  std::string text = frc_curves_csv(true, false, false);
  const std::size_t row = text.find("continuation,"), eol = text.find('\n', row);
  text.erase(text.rfind(',', eol) + 1, eol - text.rfind(',', eol) - 1);
  plot_frc(write_text(dir_ + "/frc_gap.csv", text), dir_ + "/frc_gap");
  EXPECT_NE(slurp(dir_ + "/frc_gap.svg").find("impact regime not given, stable"), std::string::npos);
}

TEST_F(Plot, FrcOtherOutputAndMeasures) {
  const std::string csv = write_text(dir_ + "/frc_m.csv", frc_curves_csv(true, false, true));
  plot_frc(csv, dir_ + "/frc_p2p", "shaft_torque_I_Nm", FrcMeasure::HalfPeakToPeak);
  expect_figure(dir_ + "/frc_p2p");
  const std::string svg = slurp(dir_ + "/frc_p2p.svg");
  EXPECT_NE(svg.find("shaft torque I half peak-to-peak (max - min)/2 (N m)"), std::string::npos);
  EXPECT_EQ(svg.find("sweep up"), std::string::npos);
  plot_frc(csv, dir_ + "/frc_rms", "mesh_force_main_N_rms", parse_frc_measure("rms"));  // a column name is taken too
  EXPECT_NE(slurp(dir_ + "/frc_rms.svg").find("mesh force main RMS (N)"), std::string::npos);
}

TEST_F(Plot, FrcSweepsOnly) {
  const std::string csv = write_text(dir_ + "/frc_sweeps.csv", frc_curves_csv(false, true, false));
  plot_frc(csv, dir_ + "/frc_sweeps", "", FrcMeasure::Min);
  expect_figure(dir_ + "/frc_sweeps");
  const std::string svg = slurp(dir_ + "/frc_sweeps.svg");
  EXPECT_NE(svg.find("sweep down"), std::string::npos);
  EXPECT_NE(svg.find("mesh force main min (N)"), std::string::npos);
  EXPECT_EQ(svg.find("branch 1"), std::string::npos);
  EXPECT_EQ(svg.find("dashed: unstable"), std::string::npos);
  EXPECT_EQ(dash_patterns(svg).size(), 1u);  // the grid's only
}

TEST_F(Plot, StabilityChart) {
  const std::string csv = write_text(dir_ + "/chart.csv", frc_chart_csv());
  plot_stability(csv, dir_ + "/chart");
  expect_figure(dir_ + "/chart");
  const std::string svg = slurp(dir_ + "/chart.svg");
  for (const char* text : {"mesh frequency (Hz)", "mesh stiffness variation amplitude (1)", "max |μ|", "|μ| = 1",
                           "unstable (stable = 0)", "1.75"})  // 1.75: the cell (150 Hz, 0.3)
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  // Without the complete grid there is no contour, the unstable cells are still marked.
  std::string gappy = frc_chart_csv();
  gappy.erase(gappy.find("chart,100,0,"), gappy.find('\n', gappy.find("chart,100,0,")) - gappy.find("chart,100,0,") + 1);
  plot_stability(write_text(dir_ + "/chart_gappy.csv", gappy), dir_ + "/chart_gappy");
  expect_figure(dir_ + "/chart_gappy");
  const std::string svg2 = slurp(dir_ + "/chart_gappy.svg");
  EXPECT_EQ(svg2.find("|μ| = 1"), std::string::npos);
  EXPECT_NE(svg2.find("unstable (stable = 0)"), std::string::npos);
}

// Refusals come before gnuplot is looked for: one line naming the file and what is wrong.
void expect_input_error(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one containing: " << part;
  } catch (const ToolMissing& e) {
    ADD_FAILURE() << "ToolMissing instead of the input check: " << e.what();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(part), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(PlotFrcInput, Refusals) {
  const std::string dir = testing::TempDir(), out = dir + "/refused";
  const std::string chart = write_text(dir + "/r_chart.csv", frc_chart_csv());
  const std::string curves = write_text(dir + "/r_curves.csv", frc_curves_csv(true, true, true));
  expect_input_error([&] { plot_frc(chart, out); }, "r_chart.csv: only stability-chart rows (kind=chart): plot them with 'geardyn plot stability'");
  expect_input_error([&] { plot_stability(curves, out); }, "r_curves.csv: no stability-chart rows (kind=chart)");
  expect_input_error([&] { plot_frc(curves, out, "no_such_N"); }, "r_curves.csv: no output 'no_such_N' (outputs: mesh_force_main_N, shaft_torque_I_Nm)");
  // A missing column: the measure's, or one every frc CSV has.
  std::string text = frc_curves_csv(true, false, false);
  const std::string no_min = write_text(dir + "/r_nomin.csv", text.replace(text.find("mesh_force_main_N_min"), 21, "mesh_force_main_N_low"));
  expect_input_error([&] { plot_frc(no_min, out, "", FrcMeasure::HalfPeakToPeak); }, "r_nomin.csv: no column 'mesh_force_main_N_min'");
  text = frc_curves_csv(true, false, false);
  const std::string no_stable = write_text(dir + "/r_nostable.csv", text.replace(text.find(",stable,"), 8, ",stab,"));
  expect_input_error([&] { plot_frc(no_stable, out); }, "r_nostable.csv: no column 'stable'");
  expect_input_error([&] { plot_frc(write_text(dir + "/r_kind.csv", std::string(kFrcHeader) + "sweep_sideways,1,,,1,0.5,1,1,1,1,1,1,1,1,none\n"), out); },
                     "r_kind.csv:2: unknown kind 'sweep_sideways'");
  expect_input_error([&] { plot_frc(write_text(dir + "/r_short.csv", std::string(kFrcHeader) + "sweep_up,1,,,1\n"), out); },
                     "r_short.csv:2: 5 fields, the header has 15");
  expect_input_error([&] { plot_frc(write_text(dir + "/r_type.csv", std::string(kFrcHeader) + "bifurcation,1,1,cusp,0,1,1,1,1,1,1,1,1,1,none\n"), out); },
                     "r_type.csv:2: column 'type': unknown bifurcation type 'cusp'");
  expect_input_error([&] { plot_frc(write_text(dir + "/r_regime.csv", std::string(kFrcHeader) + "continuation,1,0,,1,0.5,1,1,1,1,1,1,1,1,sideways\n"), out); },
                     "r_regime.csv:2: column 'regime_main': unknown impact regime 'sideways' (none, single_sided or double_sided)");
  expect_input_error([&] { plot_frc(write_text(dir + "/r_num.csv", std::string(kFrcHeader) + "sweep_up,fast,,,1,0.5,1,1,1,1,1,1,1,1,none\n"), out); },
                     "r_num.csv:2: column 'torque.0.frequency (Hz)': 'fast' is not a number");
  expect_input_error([&] { plot_frc(write_text(dir + "/r_resp.csv", "t_s,omega_I_rad_s\n0,1\n"), out); }, "r_resp.csv: not a geardyn frc CSV");
  expect_input_error([&] { plot_frc(dir + "/r_absent.csv", out); }, "r_absent.csv: cannot open");
  expect_input_error([&] { parse_frc_measure("peak"); }, "unknown measure 'peak' (max, min, rms or p2p)");
  EXPECT_FALSE(std::ifstream(out + ".svg").good());
}

TEST(PlotTool, FrcWithoutGnuplotIsToolMissing) {
  const std::string csv = write_text(testing::TempDir() + "/frc_nognuplot.csv", frc_curves_csv(true, true, true));
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent-dir", 1);
  EXPECT_THROW(plot_frc(csv, testing::TempDir() + "/frc_nognuplot"), ToolMissing);
  EXPECT_THROW(plot_stability(write_text(testing::TempDir() + "/chart_nognuplot.csv", frc_chart_csv()), testing::TempDir() + "/chart_nognuplot"),
               ToolMissing);
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(std::ifstream(testing::TempDir() + "/frc_nognuplot.svg").good());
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
