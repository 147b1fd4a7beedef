#include "geardyn/plot.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "geardyn/columns.hpp"
#include "geardyn/io.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

std::string num(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Paths go into gnuplot strings in single quotes.
std::string q(const std::string& path) {
  if (path.find('\'') != std::string::npos) throw InputError(path + ": file names with a single quote cannot be plotted");
  return "'" + path + "'";
}

// Names (models, columns) go into strings drawn with `noenhanced`: only quotes need escaping.
std::string label(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

std::vector<std::string> read_header(const std::string& csv, std::string* first_line = nullptr) {
  std::ifstream in(csv);
  if (!in) throw InputError(csv + ": cannot open");
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
  }
  if (line.empty()) throw InputError(csv + ": empty file (no CSV header)");
  if (first_line) *first_line = line;
  return split_csv_line(line);
}

std::size_t column_of(const std::vector<std::string>& header, const std::string& name, const std::string& csv) {
  auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw InputError(csv + ": no column '" + name + "'");
  return static_cast<std::size_t>(it - header.begin()) + 1;  // gnuplot columns are 1-based
}

const char* kStyles = R"(set datafile separator comma
set datafile missing 'NaN'
set style line 1 lc rgb '#000000' dt 1 lw 1.6 pt 7 ps 0.8
set style line 2 lc rgb '#D55E00' dt 2 lw 1.6 pt 5 ps 0.8
set style line 3 lc rgb '#0072B2' dt 4 lw 1.6 pt 9 ps 0.9
set style line 4 lc rgb '#009E73' dt 5 lw 1.6 pt 11 ps 0.9
set style line 5 lc rgb '#CC79A7' dt 3 lw 1.6 pt 13 ps 0.9
set style line 6 lc rgb '#E69F00' dt (8,4,2,4) lw 1.6 pt 3 ps 0.9
set style line 7 lc rgb '#56B4E9' dt (2,2) lw 1.6 pt 1 ps 0.9
set style line 8 lc rgb '#555555' dt (12,3) lw 1.6 pt 2 ps 0.9
set style line 9 lc rgb '#000000' dt (6,3,1,3) lw 1.6 pt 4 ps 0.9
set style line 10 lc rgb '#D55E00' dt (1,3) lw 1.6 pt 6 ps 0.9
set style line 11 lc rgb '#0072B2' dt (10,2,2,2) lw 1.6 pt 8 ps 0.9
set style line 12 lc rgb '#009E73' dt (4,4) lw 1.6 pt 10 ps 0.9
set style line 13 lc rgb '#CC79A7' dt (14,4) lw 1.6 pt 12 ps 0.9
set style line 14 lc rgb '#E69F00' dt (2,6) lw 1.6 pt 14 ps 0.9
set style line 15 lc rgb '#56B4E9' dt (8,2,1,2,1,2) lw 1.6 pt 15 ps 0.9
set style line 16 lc rgb '#555555' dt (3,3) lw 1.6 pt 16 ps 0.9
set style line 20 lc rgb '#999999' dt 3 lw 1
set grid lc rgb '#dddddd'
set key noenhanced
)";

// Renders `body` (gnuplot commands) to PREFIX.svg and PREFIX.png, each written under a temporary
// name and renamed when gnuplot has succeeded. Every temporary file is registered (io.hpp), and so
// is gnuplot while it runs: an interrupted plot leaves no temporary file.
void render(const std::string& prefix, const std::string& body, int width, int height) {
  const std::string gnuplot = find_gnuplot();
  if (gnuplot.empty())
    throw ToolMissing("gnuplot is not on PATH: install the Debian package gnuplot-nox (apt-get install gnuplot-nox); the data files were written");
  const std::string tag = ".tmp" + std::to_string(::getpid());
  TemporaryFile body_file(prefix + tag + ".body.gp", prefix), script(prefix + tag + ".gp", prefix), err(prefix + tag + ".err", prefix);
  TemporaryFile svg_tmp(prefix + tag + ".svg", prefix), png_tmp(prefix + tag + ".png", prefix);
  {
    std::ofstream b(body_file.path());
    b << kStyles << body;
    std::ofstream s(script.path());
    s << "set terminal svg size " << width << "," << height << " dynamic enhanced font 'Helvetica,13' background rgb 'white'\n"
      << "set output " << q(svg_tmp.path()) << "\nload " << q(body_file.path()) << "\nunset output\n"
      << "reset\nset terminal pngcairo size " << width << "," << height << " enhanced font 'Helvetica,11' background rgb 'white'\n"
      << "set output " << q(png_tmp.path()) << "\nload " << q(body_file.path()) << "\nunset output\n";
    if (!b || !s) throw Error(prefix + ": cannot write the gnuplot script");
  }
  if (run_program({gnuplot, script.path()}, err.path()) != 0) {
    std::ifstream e(err.path());
    std::string msg, line;
    while (std::getline(e, line))
      if (!line.empty()) msg = line;  // gnuplot's last line says what went wrong
    // Its script is a temporary file that is gone: drop the '"FILE" line N: ' it starts with.
    if (!msg.empty() && msg[0] == '"') {
      const auto at = msg.find("\" line ");
      const auto colon = at == std::string::npos ? at : msg.find(": ", at);
      if (colon != std::string::npos) msg = msg.substr(colon + 2);
    }
    throw GnuplotError("gnuplot failed on the figure " + prefix + ".svg/.png: " + (msg.empty() ? "no message" : msg));
  }
  if (std::rename(svg_tmp.path().c_str(), (prefix + ".svg").c_str()) != 0) throw Error(prefix + ": cannot rename the figures into place");
  svg_tmp.keep();
  if (std::rename(png_tmp.path().c_str(), (prefix + ".png").c_str()) != 0) throw Error(prefix + ": cannot rename the figures into place");
  png_tmp.keep();
}

// One cell per distinct value of a grid axis, bounded by the midpoints to its neighbours (works
// for linear and logarithmic grids alike; edge cells extend by half the neighbouring spacing).
std::map<double, std::pair<double, double>> cell_bounds(const std::vector<double>& values) {
  std::set<double> u;
  for (double x : values)
    if (!std::isnan(x)) u.insert(x);
  std::vector<double> v(u.begin(), u.end());
  std::map<double, std::pair<double, double>> cell;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double lo = i > 0 ? 0.5 * (v[i - 1] + v[i]) : (v.size() > 1 ? v[0] - 0.5 * (v[1] - v[0]) : v[0] - 0.5 * std::max(std::abs(v[0]), 1e-300));
    const double hi = i + 1 < v.size() ? 0.5 * (v[i] + v[i + 1]) : (v.size() > 1 ? v[i] + 0.5 * (v[i] - v[i - 1]) : v[0] + 0.5 * std::max(std::abs(v[0]), 1e-300));
    cell[v[i]] = {lo, hi};
  }
  return cell;
}

std::string breakpoint_arrows(const std::vector<double>& bps) {
  std::string s = "unset arrow\n";
  for (double b : bps) s += "set arrow from " + num(b) + ", graph 0 to " + num(b) + ", graph 1 nohead ls 20 front\n";
  return s;
}

// An output's name without its unit suffix, and the unit: mesh_force_main_N -> {mesh_force_main, N}.
std::pair<std::string, std::string> split_unit(const std::string& output) {
  static const std::pair<std::string, std::string> kSuffixes[] = {
      {"_N_m", "N m"}, {"_Nm", "N m"}, {"_rad_s", "rad/s"}, {"_m_s", "m/s"}, {"_N", "N"}, {"_rad", "rad"}, {"_m", "m"}};
  for (const auto& [suffix, unit] : kSuffixes)
    if (output.size() > suffix.size() && output.compare(output.size() - suffix.size(), suffix.size(), suffix) == 0)
      return {output.substr(0, output.size() - suffix.size()), unit};
  return {output, ""};
}

// Words of a name: underscores and dots as spaces (mesh_force_main -> "mesh force main").
std::string words(const std::string& name) {
  std::string w = name;
  std::replace(w.begin(), w.end(), '_', ' ');
  std::replace(w.begin(), w.end(), '.', ' ');
  return w;
}

// A swept parameter's column header "KEY (unit)" (or "KEY") as an axis label: the key's quantity
// and the unit, dimensionless as (1). The element kind says whose quantity it is, the element's
// name is left out: torque.0.frequency (Hz) -> "excitation frequency (Hz)",
// mesh.main.mesh_frequency -> "mesh frequency", shaft.*.damping_ratio () -> "shaft damping ratio (1)",
// mesh.main.stiffness_variation.amplitude -> "mesh stiffness variation amplitude".
std::string parameter_label(const std::string& field) {
  const auto open = field.rfind(" (");
  const bool has_unit = open != std::string::npos && field.back() == ')';
  const std::string key = has_unit ? field.substr(0, open) : field;
  std::string unit = has_unit ? field.substr(open + 2, field.size() - open - 3) : "";
  if (unit.empty()) unit = "1";
  std::vector<std::string> parts;
  std::stringstream ks(key);
  for (std::string p; std::getline(ks, p, '.');) parts.push_back(p);
  std::string quantity;
  if (parts.size() >= 3 && (parts[0] == "torque" || parts[0] == "mesh" || parts[0] == "shaft" || parts[0] == "rotor")) {
    std::string rest;
    for (std::size_t i = 2; i < parts.size(); ++i) rest += (rest.empty() ? "" : " ") + words(parts[i]);
    const std::string kind = parts[0] == "torque" ? "excitation" : parts[0];
    quantity = rest.rfind(kind + " ", 0) == 0 ? rest : kind + " " + rest;
  } else if (parts.size() == 2 && parts[0] == "simulation") {
    quantity = words(parts[1]);
  } else {
    quantity = words(key);
  }
  return quantity + " (" + unit + ")";
}

// A sweep metric as a colour-bar label and the factor its values are drawn with: relative errors
// and time fractions (fractions in the CSV) in %, else the unit of the name's suffix, dimensionless
// as (1): modal_error_mesh_force -> {"modal error mesh force (%)", 100},
// peak_mesh_force_main_N -> {"peak mesh force main (N)", 1}.
std::pair<std::string, double> metric_label(const std::string& metric) {
  const bool fraction = metric.find("error_") != std::string::npos || metric.rfind("time_fraction", 0) == 0;
  if (fraction) return {words(metric) + " (%)", 100.0};
  const auto [name, unit] = split_unit(metric);
  return {words(name) + " (" + (unit.empty() ? "1" : unit) + ")", 1.0};
}

}  // namespace

std::string plot_data_path(const std::string& prefix) { return prefix + ".data.csv"; }

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream s(path);
  std::string dir;
  while (std::getline(s, dir, ':')) {
    if (dir.empty()) continue;
    const std::string p = dir + "/gnuplot";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

void plot_modes(const Model& m, const ModalAnalysis& a, const std::string& prefix) {
  const Eigen::Index n = a.omega_rad_s.size();
  std::ostringstream csv;
  csv << "rotor_index,rotor";
  for (Eigen::Index j = 0; j < n; ++j) csv << ",mode" << j + 1 << "_shape";
  csv << "\n";
  for (std::size_t i = 0; i < a.dofs.size(); ++i) {
    csv << i + 1 << "," << a.dofs[i];
    for (Eigen::Index j = 0; j < n; ++j) csv << "," << num(a.shapes(static_cast<Eigen::Index>(i), j));
    csv << "\n";
  }
  const std::string data = plot_data_path(prefix);
  write_file_atomically(data, [&](std::ostream& os) { os << csv.str(); });

  const int cols = n <= 1 ? 1 : (n <= 4 ? 2 : 3);
  const int rows = static_cast<int>((n + cols - 1) / cols);
  std::ostringstream g;
  g << "set multiplot layout " << rows << "," << cols << " title \"" << label(m.name) << ": mode shapes (unit-normalised)\" noenhanced\n"
    << "set xrange [0.5:" << a.dofs.size() + 0.5 << "]\nset yrange [-1.1:1.1]\nset ylabel 'amplitude (1)'\n"
    << "set xlabel 'rotor'\nunset key\n";
  for (Eigen::Index j = 0; j < n; ++j) {
    std::string title;
    if (a.rigid[static_cast<std::size_t>(j)]) title = "mode " + std::to_string(j + 1) + ": rigid body, 0 Hz";
    else
      title = "mode " + std::to_string(j + 1) + ": " + fmt("%.6g", a.frequency_hz[j]) + " Hz, {/Symbol z} = " + fmt("%.4g", a.damping_ratio[j]);
    g << "set title \"" << title << "\"\n"
      << "plot 0 ls 20 notitle, " << q(data) << " using 1:" << j + 3 << ":xtic(2) with linespoints ls " << (j % 8) + 1 << " lw 2.5 ps 1.4 notitle\n";
  }
  g << "unset multiplot\n";
  render(prefix, g.str(), 900 * cols / 2 + 300, 330 * rows + 60);
}

// The contact-state columns (mesh_contact_NAME) of a response CSV as gnuplot series on the right
// axis, "" when there are none.
std::string contact_series(const std::vector<std::string>& h, const std::string& data, const std::string& every) {
  std::string s;
  for (std::size_t c = 0; c < h.size(); ++c)
    if (h[c].rfind("mesh_contact_", 0) == 0)
      s += (s.empty() ? "" : ", ") + data + " " + every + "using 1:" + std::to_string(c + 1) + " axes x1y2 with steps ls 20 lw 1.5 title 'contact " +
           h[c].substr(13) + " (right)'";
  return s;
}

// The t_s column of a response CSV, in file order.
std::vector<double> response_times(const std::string& csv, const std::vector<std::string>& h) {
  const std::size_t ct = column_of(h, "t_s", csv) - 1;
  std::ifstream in(csv);
  std::string line;
  std::vector<double> t;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    const std::vector<std::string> f = split_csv_line(line);
    if (f.size() > ct) t.push_back(std::strtod(f[ct].c_str(), nullptr));
  }
  if (t.empty()) throw InputError(csv + ": no rows");
  return t;
}

void plot_response(const Model& m, const std::string& csv, const std::string& prefix, double zoom_s) {
  const std::vector<std::string> h = read_header(csv);
  // The data's time span: a run shorter than the model's t_end (simulate --t-end) ends before some
  // of its load breakpoints, which are then neither marked nor zoomed into.
  const std::vector<double> t = response_times(csv, h);
  const double t_first = t.front(), t_last = t.back();
  std::vector<double> bps;
  for (double b : LoadSet(m).breakpoints(m.simulation.t_end))
    if (b >= t_first && b <= t_last) bps.push_back(b);
  const std::string d = q(csv);
  std::ostringstream g;
  g << "set multiplot layout 4,1 title \"" << label(m.name) << ": response (" << label(csv.substr(csv.find_last_of('/') + 1))
    << "); dotted lines: load breakpoints\" noenhanced\n"
    << "set xlabel 't (s)'\nset key outside right top vertical\nset lmargin 12\nset rmargin 22\n" << breakpoint_arrows(bps);
  auto series = [&](const ColumnKind& kind, const std::string& title_prefix) {
    const std::string prefix_name = kind.prefix, suffix = kind.suffix;
    std::string s;
    int ls = 1;
    for (std::size_t c = 0; c < h.size(); ++c) {
      const std::string& name = h[c];
      if (name.rfind(prefix_name, 0) == 0 && name.size() > prefix_name.size() + suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        const std::string who = name.substr(prefix_name.size(), name.size() - prefix_name.size() - suffix.size());
        s += (s.empty() ? "plot " : ", ") + d + " every 5 using 1:" + std::to_string(c + 1) + " with lines ls " +
             std::to_string(ls++) + " title '" + title_prefix + who + "'";
      }
    }
    return s.empty() ? std::string("plot NaN notitle") : s;
  };
  g << "set ylabel 'speed (rad/s)'\n" << series(kOmegaColumn, "") << "\n";
  // Shaft twists from absolute angles (a plot needs ~1e-6 rad, far above their round-off).
  std::string tw;
  int ls = 1;
  for (const Shaft& s : m.shafts) {
    const std::size_t a = column_of(h, column_name(kThetaColumn, m.rotors[s.from].name), csv);
    const std::size_t b = column_of(h, column_name(kThetaColumn, m.rotors[s.to].name), csv);
    tw += (tw.empty() ? "plot " : ", ") + d + " every 5 using 1:((column(" + std::to_string(a) + ")-column(" + std::to_string(b) +
          "))*1e3) axes x1y1 with lines ls " + std::to_string(ls++) + " title 'twist " + s.name + " (mrad)'";
  }
  for (const Mesh& me : m.meshes) {
    const std::size_t c = column_of(h, column_name(kMeshDeflectionColumn, me.name), csv);
    tw += (tw.empty() ? "plot " : ", ") + d + " every 5 using 1:(column(" + std::to_string(c) + ")*1e6) axes x1y2 with lines ls " +
          std::to_string(ls++) + " title 'mesh " + me.name + " (µm, right)'";
  }
  // A panel with a right axis has its key above the plot area, clear of that axis' tics and label.
  const char* key_right = "set key outside right top vertical\n";
  const char* key_above = "set key outside top center horizontal\n";
  g << "set ylabel 'shaft twist (mrad)'\nset y2label 'mesh deflection ({/Symbol m}m)'\nset y2tics\nset ytics nomirror\n" << key_above
    << (tw.empty() ? "plot NaN notitle" : tw) << "\nunset y2label\nunset y2tics\nset ytics mirror\n" << key_right;
  // Backlash meshes: their contact state (+1 drive flank, 0 apart, −1 back flank) on the right axis.
  const std::string contact = contact_series(h, d, "every 5 ");
  g << "set ylabel 'mesh force (N)'\n";
  if (!contact.empty())
    g << "set y2label 'contact (1 drive, 0 apart, -1 back)'\nset y2range [-1.5:1.5]\nset y2tics 1\nset ytics nomirror\n" << key_above
      << series(kMeshForceColumn, "") << ", " << contact << "\nunset y2label\nunset y2tics\nset y2range [*:*]\nset ytics mirror\n" << key_right;
  else g << series(kMeshForceColumn, "") << "\n";
  g << "set ylabel 'shaft torque (N m)'\n" << series(kShaftTorqueColumn, "") << "\n";
  g << "unset multiplot\n";
  render(prefix, g.str(), 1200, 1300);

  // Zoom windows: the start and every breakpoint, full resolution.
  std::vector<double> centres{t_first};
  centres.insert(centres.end(), bps.begin(), bps.end());
  std::ostringstream z;
  z << "set multiplot layout 2," << centres.size() << " title \"" << label(m.name)
    << ": zoom around the start and each load breakpoint (±" << fmt("%.3g", zoom_s * 1e3)
    << " ms)\\n\" noenhanced\n"  // a second, empty title line: room for the top row's keys
    << "set xlabel 't (s)'\nset key outside top center horizontal\nset format x '%.3f'\nset xtics rotate by -30\n";
  auto full = [&](const ColumnKind& kind) {
    const std::string prefix_name = kind.prefix, suffix = kind.suffix;
    std::string s;
    int k = 1;
    for (std::size_t c = 0; c < h.size(); ++c) {
      const std::string& name = h[c];
      if (name.rfind(prefix_name, 0) == 0 && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        s += (s.empty() ? "plot " : ", ") + d + " using 1:" + std::to_string(c + 1) + " with lines ls " + std::to_string(k++) +
             " title '" + name.substr(prefix_name.size(), name.size() - prefix_name.size() - suffix.size()) + "'";
    }
    return s.empty() ? std::string("plot NaN notitle") : s;
  };
  for (const std::string& what : {std::string("mesh"), std::string("shaft")}) {
    for (double c : centres) {
      // ±zoom_s within the data, widened to the samples either side of c when it holds fewer than two.
      double lo = std::max(t_first, c - zoom_s), hi = std::min(t_last, c + zoom_s);
      const auto inside = std::count_if(t.begin(), t.end(), [&](double x) { return x >= lo && x <= hi; });
      if (inside < 2 && t.size() >= 2) {
        const std::size_t i = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), c) - t.begin());
        lo = std::min(lo, t[i > 0 ? i - 1 : 0]);
        hi = std::max(hi, t[std::min(i + 1, t.size() - 1)]);
      }
      z << "set xrange [" << num(lo) << ":" << num(hi) << "]\n" << breakpoint_arrows({c})
        << "set title 't = " << fmt("%.4g", c) << " s'\n";
      if (what == "mesh" && !contact.empty())
        z << "set ylabel 'mesh force (N)'\nset y2range [-1.5:1.5]\nset y2tics 1\nset ytics nomirror\n" << full(kMeshForceColumn) << ", "
          << contact_series(h, d, "") << "\nunset y2tics\nset y2range [*:*]\nset ytics mirror\n";
      else if (what == "mesh") z << "set ylabel 'mesh force (N)'\n" << full(kMeshForceColumn) << "\n";
      else z << "set ylabel 'shaft torque (N m)'\n" << full(kShaftTorqueColumn) << "\n";
    }
  }
  z << "unset multiplot\n";
  render(prefix + "_zoom", z.str(), static_cast<int>(380 * centres.size() + 120), 800);
}

void plot_compare(const Response& exact, const std::vector<Response>& solvers, const std::string& prefix) {
  std::ostringstream csv;
  csv << "t_s";
  for (const Response& r : solvers) csv << "," << r.solver << "_mesh_force_abs_diff_N," << r.solver << "_omega_abs_diff_rad_s";
  csv << "\n";
  for (Eigen::Index i = 0; i < exact.t.size(); ++i) {
    csv << num(exact.t[i]);
    for (const Response& r : solvers) {
      if (r.t.size() != exact.t.size()) throw Error("plot_compare: " + r.solver + " is on another grid");
      const double f = exact.mesh_force.cols() ? (r.mesh_force.row(i) - exact.mesh_force.row(i)).cwiseAbs().maxCoeff() : 0.0;
      const double w = (r.omega.row(i) - exact.omega.row(i)).cwiseAbs().maxCoeff();
      // Exact agreement (0) cannot be drawn on a log axis: leave it out.
      csv << "," << (f > 0 ? num(f) : "NaN") << "," << (w > 0 ? num(w) : "NaN");
    }
    csv << "\n";
  }
  const std::string data = plot_data_path(prefix);
  write_file_atomically(data, [&](std::ostream& os) { os << csv.str(); });
  std::ostringstream g;
  g << "set multiplot layout 2,1 title 'difference from the exact solution (max over meshes / rotors)'\n"
    << "set logscale y\nset format y '10^{%L}'\nset xlabel 't (s)'\nset key outside right top\nset rmargin 20\n"
    << breakpoint_arrows(exact.breakpoints);
  for (int panel = 0; panel < 2; ++panel) {
    g << (panel == 0 ? "set ylabel '|F - F_{exact}| (N)'\n" : "set ylabel '|{/Symbol w} - {/Symbol w}_{exact}| (rad/s)'\n");
    std::string p;
    for (std::size_t k = 0; k < solvers.size(); ++k)
      p += (p.empty() ? "plot " : ", ") + q(data) + " every 4 using 1:" + std::to_string(2 + 2 * k + panel) + " with lines ls " +
           std::to_string(k + 1) + " title '" + solvers[k].solver + "'";
    g << (p.empty() ? "plot NaN notitle" : p) << "\n";
  }
  g << "unset multiplot\n";
  render(prefix, g.str(), 1200, 900);
}

void plot_sweep(const std::string& csv, const std::string& metric, const std::string& prefix, const std::string& x_key,
                const std::string& y_key) {
  std::ifstream in(csv);
  if (!in) throw InputError(csv + ": cannot open the sweep CSV");
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> h;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (h.empty()) h = split_csv_line(line);
    else rows.push_back(split_csv_line(line));
  }
  if (h.empty() || rows.empty()) throw InputError(csv + ": no sweep rows");
  const auto status = std::find(h.begin(), h.end(), "status");
  if (h[0] != "point" || status == h.end()) throw InputError(csv + ": not a geardyn sweep CSV (needs point, parameters, status)");
  std::vector<std::string> params(h.begin() + 1, status);
  if (params.size() < 2) throw InputError(csv + ": a heat map needs two swept parameters, the file has " + std::to_string(params.size()));
  auto param_index = [&](const std::string& key, std::size_t fallback) {
    if (key.empty()) return fallback;
    for (std::size_t i = 0; i < params.size(); ++i)
      if (params[i] == key || params[i].rfind(key + " (", 0) == 0) return i;
    throw InputError(csv + ": no swept parameter '" + key + "'");
  };
  const std::size_t xi = param_index(x_key, 0) + 1, yi = param_index(y_key, 1) + 1;
  const std::size_t mi = column_of(h, metric, csv) - 1;
  // One filled cell per grid point (cell_bounds).
  std::vector<std::array<double, 3>> pts;
  for (const auto& r : rows) {
    if (r.size() != h.size()) continue;
    const auto val = [&](std::size_t c) { return r[c].empty() ? std::nan("") : std::strtod(r[c].c_str(), nullptr); };
    if (!std::isnan(val(xi)) && !std::isnan(val(yi))) pts.push_back({val(xi), val(yi), val(mi)});  // a cell needs its place
  }
  std::vector<double> xs, ys;
  for (const auto& p : pts) {
    xs.push_back(p[0]);
    ys.push_back(p[1]);
  }
  if (pts.empty()) throw InputError(csv + ": no sweep row has both parameters");
  const auto cx = cell_bounds(xs), cy = cell_bounds(ys);
  std::ostringstream data;
  data << "x,y,x_lo,x_hi,y_lo,y_hi," << metric << "\n";
  for (const auto& p : pts)
    data << num(p[0]) << "," << num(p[1]) << "," << num(cx.at(p[0]).first) << "," << num(cx.at(p[0]).second) << ","
         << num(cy.at(p[1]).first) << "," << num(cy.at(p[1]).second) << "," << (std::isnan(p[2]) ? "NaN" : num(p[2])) << "\n";
  const std::string dfile = plot_data_path(prefix);
  write_file_atomically(dfile, [&](std::ostream& os) { os << data.str(); });
  // The colour bar in the metric's unit (fractions in %, the data file keeps the CSV's values).
  // The palette runs from black (low) to white (high): cell numbers are white on the darker half of
  // the range, black on the lighter half.
  const auto [cb_label, scale] = metric_label(metric);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : pts)
    if (std::isfinite(p[2])) {
      lo = std::min(lo, p[2] * scale);
      hi = std::max(hi, p[2] * scale);
    }
  const std::string v = scale == 1.0 ? "column(7)" : "column(7)*" + num(scale);
  std::ostringstream g;
  g << "set palette cubehelix start 0.5 cycles -1.5 saturation 1\n"
    << "set title \"" << label(metric) << " over " << label(h[xi]) << " and " << label(h[yi]) << " (failed points blank)\" noenhanced\n"
    << "set xlabel \"" << label(parameter_label(h[xi])) << "\" noenhanced\nset ylabel \"" << label(parameter_label(h[yi])) << "\" noenhanced\n"
    << "set cblabel \"" << label(cb_label) << "\" noenhanced\nset key off\nset tics out\nunset grid\n"
    << "set xrange [" << num(cx.begin()->second.first) << ":" << num(cx.rbegin()->second.second) << "]\n"
    << "set yrange [" << num(cy.begin()->second.first) << ":" << num(cy.rbegin()->second.second) << "]\n"
    << "plot " << q(dfile) << " skip 1 using 1:2:3:4:5:6:" << (scale == 1.0 ? "7" : "(" + v + ")") << " with boxxyerror fs solid 1.0 noborder lc palette notitle";
  if (pts.size() <= 120)
    g << ", " << q(dfile) << " skip 1 using 1:2:(sprintf('%.4g', " << v << ")):(" << v << " > " << num(0.5 * (lo + hi))
      << " ? 0x000000 : 0xffffff) with labels font ',9' tc rgb variable notitle";
  g << "\n";
  render(prefix, g.str(), 1000, 750);
}

void plot_work_precision(const std::string& csv, const std::string& prefix, const std::string& error_column) {
  const std::vector<std::string> h = read_header(csv);
  // Series are the `family` column when there is one (benchmarks/work_precision.csv: one family per
  // method, one row per tolerance), else `method`.
  const bool has_family = std::find(h.begin(), h.end(), "family") != h.end();
  const std::size_t mc = column_of(h, has_family ? "family" : "method", csv), tc = column_of(h, "median_s", csv),
                    ec = column_of(h, error_column, csv);
  std::ifstream in(csv);
  std::string line;
  std::vector<std::string> methods;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) { header = false; continue; }
    const auto cells = split_csv_line(line);
    if (cells.size() >= mc && std::find(methods.begin(), methods.end(), cells[mc - 1]) == methods.end()) methods.push_back(cells[mc - 1]);
  }
  if (methods.empty()) throw InputError(csv + ": no rows");
  std::ostringstream g;
  g << "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\nset xlabel 'median wall time (s)'\n"
    << "set ylabel \"" << label(error_column) << " (relative to the exact solution)\" noenhanced\n"
    << "set title 'work-precision: error against time, lower left is better (the exact solver has error 0: not drawn)'\n"
    << "set key outside right top\n";
  std::string p;
  for (std::size_t k = 0; k < methods.size(); ++k)
    p += (p.empty() ? "plot " : ", ") + q(csv) + " skip 1 using (strcol(" + std::to_string(mc) + ") eq '" + methods[k] + "' ? column(" +
         std::to_string(tc) + ") : NaN):" + std::to_string(ec) + " with linespoints ls " + std::to_string(k % 16 + 1) + " title '" +
         methods[k] + "'";
  g << p << "\n";
  render(prefix, g.str(), 1100, 700);
}

void plot_damping(const DampingReport& r, const std::string& prefix) {
  const std::string frf = prefix + "_frf.csv", peaks = prefix + "_peaks.csv";
  const std::size_t na = r.assumptions.size(), no = r.outputs.size();
  std::ostringstream g;
  g << "set multiplot layout " << no << ",1 title \"" << label(r.model_name) << ": FRF per unit torque at rotor '" << label(r.input_rotor)
    << "' under each damping assumption\" noenhanced\n"
    << "set logscale xy\nset format y '10^{%L}'\nset xlabel 'frequency (Hz)'\nset key outside right top\nset lmargin 12\nset rmargin 22\n"
    << "set autoscale xfix\n";  // the x axis ends where the data do, not at the next decade
  for (std::size_t o = 0; o < no; ++o) {
    g << "set ylabel \"|" << label(r.outputs[o]) << "| (" << r.frf_units[o] << ")\" noenhanced\nplot ";
    for (std::size_t k = 0; k < na; ++k)
      g << (k ? ", " : "") << q(frf) << " skip 1 using 1:" << 2 + o * na + k << " with lines ls " << k + 1 << " title '"
        << r.assumptions[k].name << "'";
    g << "\n";
  }
  g << "unset multiplot\n";
  render(prefix + "_frf", g.str(), 1200, 320 * static_cast<int>(no) + 80);
  if (na < 2 || !r.assumptions[0].time_domain) return;
  std::ostringstream b;
  b << "set title \"" << label(r.model_name) << ": peak |load| over the time scenario, error against the element dampers (%)\" noenhanced\n"
    << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border lc rgb '#333333'\nset boxwidth 0.9\n"
    << "set ylabel 'peak-load error (%)'\nset xtics noenhanced\nset key outside right top\nset yzeroaxis\nplot ";
  for (std::size_t k = 1; k < na; ++k)
    b << (k > 1 ? ", " : "") << q(peaks) << " skip 1 using " << 3 + k << (k == 1 ? ":xtic(1)" : "") << " ls " << k + 1 << " dt solid title '"
      << r.assumptions[k].name << "'";
  b << "\n";
  render(prefix + "_peaks", b.str(), 1100, 600);
}

void plot_contact(const std::string& linear_csv, const std::string& backlash_csv, const std::string& mesh, const std::string& prefix,
                  double t0, double t1) {
  const std::vector<std::string> hl = read_header(linear_csv), hb = read_header(backlash_csv);
  const std::size_t fl = column_of(hl, column_name(kMeshForceColumn, mesh), linear_csv);
  const std::size_t fb = column_of(hb, column_name(kMeshForceColumn, mesh), backlash_csv);
  const std::size_t cb = column_of(hb, "mesh_contact_" + mesh, backlash_csv);
  std::ostringstream g;
  g << "set multiplot layout 2,1 title \"mesh '" << label(mesh) << "': linear mesh vs backlash, " << fmt("%.4g", t0) << " to "
    << fmt("%.4g", t1) << " s\" noenhanced\n"
    << "set xrange [" << num(t0) << ":" << num(t1) << "]\nset xlabel 't (s)'\nset key outside right top vertical\nset lmargin 12\nset rmargin 24\n"
    << "set ylabel 'mesh force (N)'\nplot 0 ls 20 notitle, " << q(linear_csv) << " using 1:" << fl << " with lines ls 1 title 'linear', "
    << q(backlash_csv) << " using 1:" << fb << " with lines ls 2 dt solid title 'backlash'\n"
    << "set ylabel 'contact'\nset yrange [-1.3:1.3]\nset ytics ('back -1' -1, 'apart 0' 0, 'drive +1' 1)\n"
    << "plot " << q(backlash_csv) << " using 1:" << cb << " with steps ls 2 dt solid lw 2 title 'backlash contact'\n"
    << "unset multiplot\n";
  render(prefix, g.str(), 1200, 800);
}

void plot_runup(const std::string& response_csv, const std::string& pinion, int teeth_pinion, const std::string& mesh,
                double mode_hz, const std::string& prefix, double window_s) {
  const std::vector<std::string> h = read_header(response_csv);
  const std::size_t cw = column_of(h, column_name(kOmegaColumn, pinion), response_csv) - 1;
  const std::size_t cf = column_of(h, column_name(kMeshForceColumn, mesh), response_csv) - 1;
  const std::size_t ct = column_of(h, "t_s", response_csv) - 1;
  std::ifstream in(response_csv);
  std::string line;
  std::getline(in, line);
  // Per window: the largest |F| and the mean mesh frequency z_p ω_p / 2π.
  std::ostringstream csv;
  csv << "t_start_s,mesh_frequency_hz,peak_mesh_force_N\n";
  double t0 = -1.0, peak = 0.0, sum_f = 0.0;
  long count = 0;
  auto flush = [&]() {
    if (count > 0) csv << num(t0) << "," << num(sum_f / count) << "," << num(peak) << "\n";
    peak = sum_f = 0.0;
    count = 0;
  };
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_csv_line(line);
    if (f.size() < h.size()) continue;
    const double t = std::stod(f[ct]), w = std::stod(f[cw]), force = std::stod(f[cf]);
    if (t0 < 0.0 || t >= t0 + window_s) {
      flush();
      t0 = t;
    }
    peak = std::max(peak, std::abs(force));
    sum_f += teeth_pinion * w / (2.0 * kPi);
    ++count;
  }
  flush();
  const std::string data = plot_data_path(prefix);
  write_file_atomically(data, [&](std::ostream& os) { os << csv.str(); });
  std::ostringstream g;
  g << "set title \"mesh '" << label(mesh) << "': peak mesh force per " << fmt("%.3g", window_s * 1e3)
    << " ms window against the mesh frequency; dotted: the mesh mode f_n and 2 f_n\" noenhanced\n"
    << "set xlabel 'mesh frequency z_p {/Symbol w}_p / 2{/Symbol p} (Hz)'\nset ylabel 'peak |mesh force| (N)'\nset key top left\n"
    << "set arrow from " << num(mode_hz) << ", graph 0 to " << num(mode_hz) << ", graph 1 nohead ls 20 front\n"
    << "set arrow from " << num(2 * mode_hz) << ", graph 0 to " << num(2 * mode_hz) << ", graph 1 nohead ls 20 front\n"
    << "set label 'f_n' at " << num(mode_hz) << ", graph 0.95 offset 0.5,0\nset label '2 f_n' at " << num(2 * mode_hz)
    << ", graph 0.95 offset 0.5,0\n"
    << "plot " << q(data) << " using 2:3 with points ls 1 pt 7 ps 0.5 title 'peak per window'\n";
  render(prefix, g.str(), 1100, 650);
}

void plot_stiffness(const std::string& response_csv, const std::string& mesh, const std::string& prefix, double t0, double t1) {
  const std::vector<std::string> h = read_header(response_csv);
  const std::size_t ck = column_of(h, "mesh_stiffness_" + mesh + "_N_m", response_csv);
  const std::size_t cf = column_of(h, column_name(kMeshForceColumn, mesh), response_csv);
  const std::string d = q(response_csv);
  std::ostringstream g;
  g << "set multiplot layout 2,1 title \"mesh '" << label(mesh) << "': stiffness and force, " << fmt("%.6g", t0) << " to "
    << fmt("%.6g", t1) << " s\" noenhanced\n"
    << "set xrange [" << num(t0) << ":" << num(t1) << "]\nset xlabel 't (s)'\nset format x '%.5f'\nunset key\nset lmargin 12\n"
    << "set ylabel 'mesh stiffness (N/m)'\nplot " << d << " using 1:" << ck << " with steps ls 1 lw 2\n"
    << "set ylabel 'mesh force (N)'\nplot " << d << " using 1:" << cf << " with linespoints ls 2 pt 7 ps 0.4\n"
    << "unset multiplot\n";
  render(prefix, g.str(), 1100, 700);
}

namespace {

// A `geardyn frc` CSV: the header, its parameter columns (between kind and branch) and the rows
// with their line numbers, each checked for its field count and kind.
struct FrcTable {
  struct Row {
    int line = 0;
    std::vector<std::string> f;
  };
  std::string csv;
  std::vector<std::string> header;
  std::size_t n_params = 0;  // parameter columns 1..n_params (0-based), "KEY (unit)"
  std::vector<Row> rows;

  std::size_t col(const std::string& name) const { return column_of(header, name, csv) - 1; }
  std::string where(const Row& r, std::size_t c) const { return csv + ":" + std::to_string(r.line) + ": column '" + header[c] + "'"; }
  // A numeric field; empty means not applicable (NaN).
  double number(const Row& r, std::size_t c) const {
    const std::string& v = r.f[c];
    if (v.empty()) return std::nan("");
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end != v.c_str() + v.size()) throw InputError(where(r, c) + ": '" + v + "' is not a number");
    return x;
  }
  // stable, settled: 1 or 0.
  bool flag(const Row& r, std::size_t c) const {
    if (r.f[c] != "0" && r.f[c] != "1") throw InputError(where(r, c) + ": '" + r.f[c] + "' is not 1 or 0");
    return r.f[c] == "1";
  }
};

FrcTable read_frc_csv(const std::string& csv) {
  std::ifstream in(csv);
  if (!in) throw InputError(csv + ": cannot open the frc CSV");
  FrcTable t;
  t.csv = csv;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (t.header.empty()) {
      t.header = split_csv_line(line);
      if (t.header[0] != "kind") throw InputError(csv + ": not a geardyn frc CSV (its first column is '" + t.header[0] + "', not 'kind')");
      continue;
    }
    FrcTable::Row r{n, split_csv_line(line)};
    const std::string at = csv + ":" + std::to_string(n) + ": ";
    if (r.f.size() != t.header.size())
      throw InputError(at + std::to_string(r.f.size()) + " fields, the header has " + std::to_string(t.header.size()));
    static const std::set<std::string> kinds{"continuation", "sweep_up", "sweep_down", "chart", "bifurcation"};
    if (!kinds.count(r.f[0])) throw InputError(at + "unknown kind '" + r.f[0] + "' (continuation, sweep_up, sweep_down, chart or bifurcation)");
    t.rows.push_back(std::move(r));
  }
  if (t.header.empty()) throw InputError(csv + ": empty file (no CSV header)");
  t.n_params = t.col("branch") - 1;
  if (t.n_params == 0) throw InputError(csv + ": no parameter column between 'kind' and 'branch'");
  for (const char* c : {"type", "stable", "max_abs_multiplier", "period_multiple", "settled"}) t.col(c);
  if (t.rows.empty()) throw InputError(csv + ": no rows");
  return t;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// A number for a gnuplot data block: non-finite values are missing ('NaN', kStyles).
std::string datum(double v) { return std::isfinite(v) ? num(v) : "NaN"; }

// Whitespace-separated inline data blocks ($d0, $d1, ...) for a gnuplot script.
class DataBlocks {
 public:
  std::string add(const std::vector<std::vector<double>>& rows) {
    const std::string name = "$d" + std::to_string(n_++);
    text_ << name << " << EOD\n";
    for (const auto& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) text_ << (i ? " " : "") << datum(r[i]);
      text_ << "\n";
    }
    text_ << "EOD\n";
    return name;
  }
  std::string text() const { return text_.str(); }

 private:
  int n_ = 0;
  std::ostringstream text_;
};

std::string join_plot(const std::vector<std::string>& series) {
  std::string p;
  for (const std::string& s : series) p += (p.empty() ? "plot " : ", ") + s;
  return p + "\n";
}

}  // namespace

FrcMeasure parse_frc_measure(const std::string& name) {
  if (name == "max") return FrcMeasure::Max;
  if (name == "min") return FrcMeasure::Min;
  if (name == "rms") return FrcMeasure::Rms;
  if (name == "p2p") return FrcMeasure::HalfPeakToPeak;
  throw InputError("unknown measure '" + name + "' (max, min, rms or p2p)");
}

void plot_frc(const std::string& csv, const std::string& prefix, const std::string& output, FrcMeasure measure) {
  const FrcTable t = read_frc_csv(csv);
  if (std::all_of(t.rows.begin(), t.rows.end(), [](const FrcTable::Row& r) { return r.f[0] == "chart"; }))
    throw InputError(csv + ": only stability-chart rows (kind=chart): plot them with 'geardyn plot stability'");
  // Outputs: every OUTPUT_max column; a name given with its measure's suffix is taken too.
  std::vector<std::string> outputs;
  for (const std::string& c : t.header)
    if (ends_with(c, "_max")) outputs.push_back(c.substr(0, c.size() - 4));
  if (outputs.empty()) throw InputError(csv + ": no output columns (OUTPUT_max, OUTPUT_min, OUTPUT_rms)");
  std::string out = output.empty() ? outputs.front() : output;
  if (std::find(outputs.begin(), outputs.end(), out) == outputs.end()) {
    for (const char* m : {"_max", "_min", "_rms"})
      if (ends_with(out, m) && std::find(outputs.begin(), outputs.end(), out.substr(0, out.size() - 4)) != outputs.end()) {
        out = out.substr(0, out.size() - 4);
        break;
      }
    if (std::find(outputs.begin(), outputs.end(), out) == outputs.end()) {
      std::string list;
      for (const std::string& o : outputs) list += (list.empty() ? "" : ", ") + o;
      throw InputError(csv + ": no output '" + output + "' (outputs: " + list + ")");
    }
  }
  const std::size_t ca = t.col(out + (measure == FrcMeasure::Min ? "_min" : measure == FrcMeasure::Rms ? "_rms" : "_max"));
  const std::size_t cb = measure == FrcMeasure::HalfPeakToPeak ? t.col(out + "_min") : ca;
  const std::size_t cbranch = t.col("branch"), ctype = t.col("type"), cstable = t.col("stable"), csettled = t.col("settled");
  auto value = [&](const FrcTable::Row& r) {
    return measure == FrcMeasure::HalfPeakToPeak ? 0.5 * (t.number(r, ca) - t.number(r, cb)) : t.number(r, ca);
  };

  // The impact regime of the first mesh (regime_MESH), when the file has one: it colours the
  // continuation lines and the sweep markers; without it each branch has its own colour.
  std::size_t cregime = 0;
  std::string regime_mesh;
  for (std::size_t c = 0; c < t.header.size(); ++c)
    if (t.header[c].rfind("regime_", 0) == 0 && t.header[c].size() > 7) {
      cregime = c;
      regime_mesh = t.header[c].substr(7);
      break;
    }
  const bool by_regime = cregime != 0;
  struct Regime {
    const char* name;
    const char* title;
    const char* colour;
  };
  static const Regime kRegimes[] = {{"none", "no impact", "#000000"},
                                    {"single_sided", "single-sided impacts", "#E69F00"},
                                    {"double_sided", "double-sided impacts", "#0072B2"},
                                    {"", "impact regime not given", "#999999"}};
  auto regime_of = [&](const FrcTable::Row& r) -> double {
    if (!by_regime) return 0;
    for (std::size_t k = 0; k < std::size(kRegimes); ++k)
      if (r.f[cregime] == kRegimes[k].name) return static_cast<double>(k);
    throw InputError(t.where(r, cregime) + ": unknown impact regime '" + r.f[cregime] + "' (none, single_sided or double_sided)");
  };

  // Continuation: each branch in the file's row order, split into runs of equal (regime, stability).
  std::vector<std::string> branch_ids;
  std::map<std::string, std::vector<std::vector<double>>> branch_pts;  // x, y, stable, regime
  std::vector<std::vector<double>> up, down, unsettled;                // x, y, regime
  struct Bifurcation {
    const char* type;
    const char* title;
    const char* tag;
    int pt, outline;
    const char* colour;
  };
  static const Bifurcation kBifurcations[] = {{"fold", "fold (F)", "F", 5, 4, "#CC79A7"},
                                              {"flip", "flip, period doubling (PD)", "PD", 13, 12, "#E69F00"},
                                              {"neimark_sacker", "Neimark-Sacker (NS)", "NS", 7, 6, "#56B4E9"},
                                              {"grazing", "grazing (G)", "G", 15, 14, "#009E73"}};
  std::map<std::string, std::vector<std::vector<double>>> bifurcations;
  for (const FrcTable::Row& r : t.rows) {
    const std::string& kind = r.f[0];
    const double x = t.number(r, 1);
    if (kind == "continuation") {
      const std::string& b = r.f[cbranch];
      const double id = t.number(r, cbranch);
      if (!(std::isfinite(id) && id == std::floor(id))) throw InputError(t.where(r, cbranch) + ": a continuation row needs an integer branch id");
      if (!branch_pts.count(b)) branch_ids.push_back(b);
      branch_pts[b].push_back({x, value(r), t.flag(r, cstable) ? 1.0 : 0.0, regime_of(r)});
    } else if (kind == "sweep_up" || kind == "sweep_down") {
      (!t.flag(r, csettled) ? unsettled : kind == "sweep_up" ? up : down).push_back({x, value(r), regime_of(r)});
    } else if (kind == "bifurcation") {
      const std::string& type = r.f[ctype];
      if (std::none_of(std::begin(kBifurcations), std::end(kBifurcations), [&](const Bifurcation& b) { return type == b.type; }))
        throw InputError(t.where(r, ctype) + ": unknown bifurcation type '" + type + "' (fold, flip, neimark_sacker or grazing)");
      bifurcations[type].push_back({x, value(r)});
    }
  }

  DataBlocks data;
  std::vector<std::string> series;
  if (by_regime) {
    // One data block per (regime, stability): its runs, each up to the next run's first point (so a
    // branch stays continuous where regime or stability changes), separated by blank lines so no
    // run is joined to another, least of all across branches. One legend entry per block.
    std::vector<std::vector<std::vector<double>>> runs(2 * std::size(kRegimes));  // [2 regime + unstable]
    std::vector<std::vector<std::vector<double>>> lone(runs.size());             // one-point branches
    for (const std::string& b : branch_ids) {
      const auto& pts = branch_pts[b];
      if (pts.size() == 1) lone[2 * static_cast<std::size_t>(pts[0][3]) + (pts[0][2] != 0.0 ? 0 : 1)].push_back({pts[0][0], pts[0][1]});
      for (std::size_t s = 0; s < pts.size();) {
        std::size_t e = s;
        while (e < pts.size() && pts[e][2] == pts[s][2] && pts[e][3] == pts[s][3]) ++e;
        auto& block = runs[2 * static_cast<std::size_t>(pts[s][3]) + (pts[s][2] != 0.0 ? 0 : 1)];
        if (!block.empty()) block.push_back({});  // a blank line: a new polyline
        for (std::size_t i = s; i < std::min(e + 1, pts.size()); ++i) block.push_back({pts[i][0], pts[i][1]});
        s = e;
      }
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (runs[k].empty()) continue;
      const Regime& g = kRegimes[k / 2];
      const bool stable = k % 2 == 0;
      const std::string style = std::string(" lc rgb '") + g.colour + "'";
      series.push_back(data.add(runs[k]) + " using 1:2 with lines" + style + " dt " + (stable ? "1" : "2") + " lw 2 title '" + g.title +
                       (stable ? ", stable'" : ", unstable'"));
      if (!lone[k].empty()) series.push_back(data.add(lone[k]) + " using 1:2 with points pt 7 ps 0.6" + style + " notitle");
    }
  } else {
    for (std::size_t k = 0; k < branch_ids.size(); ++k) {
      const auto& pts = branch_pts[branch_ids[k]];
      const std::string ls = std::to_string(k % 8 + 1);
      bool titled[2] = {false, false};
      for (std::size_t s = 0; s < pts.size();) {
        std::size_t e = s;
        while (e < pts.size() && pts[e][2] == pts[s][2]) ++e;
        // The run and the next run's first point: the branch stays connected where stability changes.
        std::vector<std::vector<double>> run;
        for (std::size_t i = s; i < std::min(e + 1, pts.size()); ++i) run.push_back({pts[i][0], pts[i][1]});
        const bool stable = pts[s][2] != 0.0;
        const std::string title =
            titled[stable] ? std::string("notitle") : "title 'branch " + branch_ids[k] + (stable ? ", stable'" : ", unstable'");
        titled[stable] = true;
        series.push_back(data.add(run) + " using 1:2 with " + (run.size() > 1 ? "lines" : "points pt 7 ps 0.6") + " ls " + ls + " dt " +
                         (stable ? "1" : "2") + " lw 2 " + title);
        s = e;
      }
    }
  }
  // Sweeps: up / down triangles; with a regime column each outlined in its point's regime colour
  // (the legend's triangles grey), else black / vermilion.
  auto sweep = [&](const std::vector<std::vector<double>>& pts, const std::string& how, const char* colour, const char* title) {
    if (pts.empty()) return;
    if (!by_regime) {
      series.push_back(data.add(pts) + " using 1:2 with points " + how + " lc rgb '" + colour + "' title '" + title + "'");
      return;
    }
    series.push_back("keyentry with points " + how + " lc rgb '#666666' title '" + title + "'");
    for (std::size_t k = 0; k < std::size(kRegimes); ++k) {
      std::vector<std::vector<double>> of;
      for (const auto& p : pts)
        if (p[2] == static_cast<double>(k)) of.push_back({p[0], p[1]});
      if (!of.empty()) series.push_back(data.add(of) + " using 1:2 with points " + how + " lc rgb '" + kRegimes[k].colour + "' notitle");
    }
  };
  sweep(up, "pt 8 ps 1.2 lw 1.2", "#000000", "sweep up");
  sweep(down, "pt 10 ps 1.2 lw 1.2", "#D55E00", "sweep down");
  if (!unsettled.empty())
    series.push_back(data.add(unsettled) + " using 1:2 with points pt 2 ps 1.3 lw 1.5 lc rgb '#666666' title 'sweep, not settled'");
  for (const Bifurcation& b : kBifurcations) {
    const auto it = bifurcations.find(b.type);
    if (it == bifurcations.end()) continue;
    const std::string d = data.add(it->second);
    series.push_back(d + " using 1:2 with points pt " + std::to_string(b.pt) + " ps 1.7 lc rgb '" + b.colour + "' title '" + b.title + "'");
    series.push_back(d + " using 1:2 with points pt " + std::to_string(b.outline) + " ps 1.7 lc rgb '#000000' notitle");
    series.push_back(d + " using 1:2:('" + b.tag + "') with labels offset char 1.3,0.9 font ',9' tc rgb '#333333' notitle");
  }

  const auto [name, unit] = split_unit(out);
  const std::string what = measure == FrcMeasure::Max   ? "max"
                           : measure == FrcMeasure::Min ? "min"
                           : measure == FrcMeasure::Rms ? "RMS"
                                                        : "half peak-to-peak (max - min)/2";
  std::ostringstream g;
  g << "set datafile separator whitespace\n" << data.text()
    << "set title \"" << label(csv.substr(csv.find_last_of('/') + 1)) << ": frequency response, " << label(name) << " " << what
    << (by_regime && (!branch_ids.empty() || !up.empty() || !down.empty()) ? "; colour: impact regime at mesh '" + label(regime_mesh) + "'" : "")
    << (branch_ids.empty() ? "" : "; solid: stable, dashed: unstable") << "\" noenhanced\n"
    << "set xlabel \"" << label(parameter_label(t.header[1])) << "\" noenhanced\n"
    << "set ylabel \"" << label(words(name)) << " " << what << (unit.empty() ? "" : " (" + unit + ")") << "\" noenhanced\n"
    << "set key outside right top vertical\n"
    << join_plot(series);
  render(prefix, g.str(), 1200, 700);
}

void plot_stability(const std::string& csv, const std::string& prefix) {
  const FrcTable t = read_frc_csv(csv);
  std::vector<const FrcTable::Row*> chart;
  for (const FrcTable::Row& r : t.rows)
    if (r.f[0] == "chart") chart.push_back(&r);
  if (chart.empty()) throw InputError(csv + ": no stability-chart rows (kind=chart); frequency-response curves are drawn by 'geardyn plot frc'");
  if (t.n_params < 2) throw InputError(csv + ": a stability chart needs two parameter columns, the file has " + std::to_string(t.n_params));
  const std::size_t cmu = t.col("max_abs_multiplier"), cstable = t.col("stable");
  struct Point {
    double x, y, mu;
    bool unstable;
  };
  std::vector<Point> pts;
  std::vector<double> xs, ys;
  for (const FrcTable::Row* r : chart) {
    const double x = t.number(*r, 1), y = t.number(*r, 2);
    if (std::isnan(x) || std::isnan(y)) throw InputError(csv + ":" + std::to_string(r->line) + ": a chart row needs both parameter values");
    pts.push_back({x, y, t.number(*r, cmu), !r->f[cstable].empty() && !t.flag(*r, cstable)});
    xs.push_back(x);
    ys.push_back(y);
  }
  const auto cx = cell_bounds(xs), cy = cell_bounds(ys);
  // The |μ| = 1 contour needs the complete grid (every x with every y once, all finite) and a
  // value on each side of 1.
  std::set<std::pair<double, double>> at;
  bool finite = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Point& p : pts) {
    at.insert({p.x, p.y});
    finite = finite && std::isfinite(p.mu);
    if (std::isfinite(p.mu)) {
      lo = std::min(lo, p.mu);
      hi = std::max(hi, p.mu);
    }
  }
  const bool complete = finite && cx.size() >= 2 && cy.size() >= 2 && at.size() == pts.size() && pts.size() == cx.size() * cy.size();
  const bool contour = complete && lo < 1.0 && hi > 1.0;
  const bool mark = pts.size() <= 400 || !complete;

  DataBlocks data;
  std::vector<std::vector<double>> cells, unstable;
  for (const Point& p : pts) {
    cells.push_back({p.x, p.y, cx.at(p.x).first, cx.at(p.x).second, cy.at(p.y).first, cy.at(p.y).second, p.mu});
    if (p.unstable) unstable.push_back({p.x, p.y});
  }
  const std::string dcells = data.add(cells), dunstable = mark && !unstable.empty() ? data.add(unstable) : "";
  std::ostringstream g;
  g << "set datafile separator whitespace\n";
  if (contour) {
    // gnuplot's grid format: one block per x (y ascending), blocks separated by a blank line.
    std::vector<Point> sorted = pts;
    std::sort(sorted.begin(), sorted.end(), [](const Point& a, const Point& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    g << "$grid << EOD\n";
    for (std::size_t i = 0; i < sorted.size(); ++i)
      g << (i > 0 && sorted[i].x != sorted[i - 1].x ? "\n" : "") << num(sorted[i].x) << " " << num(sorted[i].y) << " " << num(sorted[i].mu) << "\n";
    g << "EOD\nset contour base\nset cntrparam linear\nset cntrparam levels discrete 1\nunset surface\nset table $contour\n"
      << "splot $grid using 1:2:3 with lines notitle\nunset table\nunset contour\nset surface\n";
  }
  // Diverging colours, white at |μ| = 1: blue stable, red unstable (the colour box always
  // reaches 1). A multiplier that grows by orders of magnitude gets a logarithmic colour scale,
  // else every stable cell would be one colour; the palette's positions are then log10 |μ|.
  if (!(lo <= hi)) lo = hi = 1.0;  // no finite value: every cell blank
  const double cb_lo = std::min(lo, 1.0), cb_hi = std::max(hi, 1.0);
  const bool log_cb = cb_lo > 0.0 && cb_hi > 100.0 * cb_lo;
  const auto pos = [&](double v) { return num(log_cb ? std::log10(v) : v); };
  std::string palette = "set palette defined (";
  if (cb_lo < 1.0) palette += pos(cb_lo) + " '#2166AC', ";
  palette += pos(1.0) + " '#F7F7F7'";
  if (cb_hi > 1.0) palette += ", " + pos(cb_hi) + " '#B2182B'";
  if (cb_lo == cb_hi) palette += ", " + pos(1.5) + " '#B2182B'";  // one value, 1: a range to draw it in
  g << data.text() << palette << ")\n" << (log_cb ? "set logscale cb\n" : "")
    << "set cbrange [" << num(cb_lo) << ":" << num(cb_lo == cb_hi ? 1.5 : cb_hi) << "]\n"
    << "set title \"" << label(csv.substr(csv.find_last_of('/') + 1)) << ": stability chart, largest Floquet multiplier modulus max |μ| (unstable where > 1"
    << (contour ? "; line: |μ| = 1" : "") << (finite ? "" : "; no value: blank") << ")\" noenhanced\n"
    << "set xlabel \"" << label(parameter_label(t.header[1])) << "\" noenhanced\nset ylabel \"" << label(parameter_label(t.header[2]))
    << "\" noenhanced\nset cblabel \"max |μ|\" noenhanced\nset key outside bottom center horizontal\nset bmargin 5\nset tics out\nunset grid\n"
    << "set xrange [" << num(cx.begin()->second.first) << ":" << num(cx.rbegin()->second.second) << "]\n"
    << "set yrange [" << num(cy.begin()->second.first) << ":" << num(cy.rbegin()->second.second) << "]\n";
  std::vector<std::string> series{dcells + " using 1:2:3:4:5:6:7 with boxxyerror fs solid 1.0 noborder lc palette notitle"};
  if (pts.size() <= 120)
    series.push_back(dcells + " using 1:2:(sprintf('%.3g', column(7))) with labels offset char 0,0.8 font ',9' tc rgb '#404040' notitle");
  if (contour) series.push_back("$contour using 1:2 with lines lc rgb '#000000' lw 2.5 title '|μ| = 1'");
  if (!dunstable.empty())
    series.push_back(dunstable + " using 1:2 with points pt 2 ps 1.2 lw 1.5 lc rgb '#000000' title 'unstable (stable = 0)'");
  g << join_plot(series);
  render(prefix, g.str(), 1000, 800);
}

}  // namespace geardyn
