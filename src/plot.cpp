#include "geardyn/plot.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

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
    throw Error(prefix + ": gnuplot failed: " + msg);
  }
  if (std::rename(svg_tmp.path().c_str(), (prefix + ".svg").c_str()) != 0) throw Error(prefix + ": cannot rename the figures into place");
  svg_tmp.keep();
  if (std::rename(png_tmp.path().c_str(), (prefix + ".png").c_str()) != 0) throw Error(prefix + ": cannot rename the figures into place");
  png_tmp.keep();
}

std::string breakpoint_arrows(const std::vector<double>& bps) {
  std::string s = "unset arrow\n";
  for (double b : bps) s += "set arrow from " + num(b) + ", graph 0 to " + num(b) + ", graph 1 nohead ls 20 front\n";
  return s;
}

}  // namespace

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
  const std::string data = prefix + ".csv";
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

void plot_response(const Model& m, const std::string& csv, const std::string& prefix, double zoom_s) {
  const std::vector<std::string> h = read_header(csv);
  const std::vector<double> bps = LoadSet(m).breakpoints(m.simulation.t_end);
  const std::string d = q(csv);
  std::ostringstream g;
  g << "set multiplot layout 4,1 title \"" << label(m.name) << ": response (" << label(csv.substr(csv.find_last_of('/') + 1))
    << "); dotted lines: load breakpoints\" noenhanced\n"
    << "set xlabel 't (s)'\nset key outside right top vertical\nset lmargin 12\nset rmargin 22\n" << breakpoint_arrows(bps);
  auto series = [&](const std::string& prefix_name, const std::string& suffix, const std::string& title_prefix) {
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
  g << "set ylabel 'speed (rad/s)'\n" << series("omega_", "_rad_s", "") << "\n";
  // Shaft twists from absolute angles (a plot needs ~1e-6 rad, far above their round-off).
  std::string tw;
  int ls = 1;
  for (const Shaft& s : m.shafts) {
    const std::size_t a = column_of(h, "theta_" + m.rotors[s.from].name + "_rad", csv);
    const std::size_t b = column_of(h, "theta_" + m.rotors[s.to].name + "_rad", csv);
    tw += (tw.empty() ? "plot " : ", ") + d + " every 5 using 1:((column(" + std::to_string(a) + ")-column(" + std::to_string(b) +
          "))*1e3) axes x1y1 with lines ls " + std::to_string(ls++) + " title 'twist " + s.name + " (mrad)'";
  }
  for (const Mesh& me : m.meshes) {
    const std::size_t c = column_of(h, "mesh_deflection_" + me.name + "_m", csv);
    tw += (tw.empty() ? "plot " : ", ") + d + " every 5 using 1:(column(" + std::to_string(c) + ")*1e6) axes x1y2 with lines ls " +
          std::to_string(ls++) + " title 'mesh " + me.name + " (µm, right)'";
  }
  g << "set ylabel 'shaft twist (mrad)'\nset y2label 'mesh deflection ({/Symbol m}m)'\nset y2tics\nset ytics nomirror\n"
    << (tw.empty() ? "plot NaN notitle" : tw) << "\nunset y2label\nunset y2tics\nset ytics mirror\n";
  // Backlash meshes: their contact state (+1 drive flank, 0 apart, −1 back flank) on the right axis.
  const std::string contact = contact_series(h, d, "every 5 ");
  g << "set ylabel 'mesh force (N)'\n";
  if (!contact.empty())
    g << "set y2label 'contact (1 drive, 0 apart, -1 back)'\nset y2range [-1.5:1.5]\nset y2tics 1\nset ytics nomirror\n"
      << series("mesh_force_", "_N", "") << ", " << contact << "\nunset y2label\nunset y2tics\nset y2range [*:*]\nset ytics mirror\n";
  else g << series("mesh_force_", "_N", "") << "\n";
  g << "set ylabel 'shaft torque (N m)'\n" << series("shaft_torque_", "_Nm", "") << "\n";
  g << "unset multiplot\n";
  render(prefix, g.str(), 1200, 1300);

  // Zoom windows: the start and every breakpoint, full resolution.
  std::vector<double> centres{0.0};
  centres.insert(centres.end(), bps.begin(), bps.end());
  std::ostringstream z;
  z << "set multiplot layout 2," << centres.size() << " title \"" << label(m.name)
    << ": zoom around the start and each load breakpoint (±" << fmt("%.3g", zoom_s * 1e3) << " ms)\" noenhanced\n"
    << "set xlabel 't (s)'\nset key bottom right\nset format x '%.3f'\nset xtics rotate by -30\n";
  auto full = [&](const std::string& prefix_name, const std::string& suffix) {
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
      const double lo = std::max(0.0, c - zoom_s), hi = c == 0.0 ? zoom_s : c + zoom_s;
      z << "set xrange [" << num(lo) << ":" << num(hi) << "]\n" << breakpoint_arrows({c})
        << "set title 't = " << fmt("%.4g", c) << " s'\n";
      if (what == "mesh" && !contact.empty())
        z << "set ylabel 'mesh force (N)'\nset y2range [-1.5:1.5]\nset y2tics 1\nset ytics nomirror\n" << full("mesh_force_", "_N") << ", "
          << contact_series(h, d, "") << "\nunset y2tics\nset y2range [*:*]\nset ytics mirror\n";
      else if (what == "mesh") z << "set ylabel 'mesh force (N)'\n" << full("mesh_force_", "_N") << "\n";
      else z << "set ylabel 'shaft torque (N m)'\n" << full("shaft_torque_", "_Nm") << "\n";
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
  const std::string data = prefix + ".csv";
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
  // One filled cell per grid point, bounded by the midpoints to its neighbours (works for
  // linear and logarithmic grids alike; edge cells extend by half the neighbouring spacing).
  std::vector<std::array<double, 3>> pts;
  for (const auto& r : rows) {
    if (r.size() != h.size()) continue;
    const auto val = [&](std::size_t c) { return r[c].empty() ? std::nan("") : std::strtod(r[c].c_str(), nullptr); };
    pts.push_back({val(xi), val(yi), val(mi)});
  }
  auto edges = [&](int k) {
    std::set<double> u;
    for (const auto& p : pts) u.insert(p[static_cast<std::size_t>(k)]);
    std::vector<double> v(u.begin(), u.end());
    std::map<double, std::pair<double, double>> cell;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double lo = i > 0 ? 0.5 * (v[i - 1] + v[i]) : (v.size() > 1 ? v[0] - 0.5 * (v[1] - v[0]) : v[0] - 0.5 * std::max(std::abs(v[0]), 1e-300));
      const double hi = i + 1 < v.size() ? 0.5 * (v[i] + v[i + 1]) : (v.size() > 1 ? v[i] + 0.5 * (v[i] - v[i - 1]) : v[0] + 0.5 * std::max(std::abs(v[0]), 1e-300));
      cell[v[i]] = {lo, hi};
    }
    return cell;
  };
  const auto cx = edges(0), cy = edges(1);
  std::ostringstream data;
  data << "x,y,x_lo,x_hi,y_lo,y_hi," << metric << "\n";
  for (const auto& p : pts)
    data << num(p[0]) << "," << num(p[1]) << "," << num(cx.at(p[0]).first) << "," << num(cx.at(p[0]).second) << ","
         << num(cy.at(p[1]).first) << "," << num(cy.at(p[1]).second) << "," << (std::isnan(p[2]) ? "NaN" : num(p[2])) << "\n";
  const std::string dfile = prefix + ".csv";
  write_file_atomically(dfile, [&](std::ostream& os) { os << data.str(); });
  std::ostringstream g;
  g << "set palette cubehelix start 0.5 cycles -1.5 saturation 1\n"
    << "set title \"" << label(metric) << " over " << label(h[xi]) << " and " << label(h[yi]) << " (failed points blank)\" noenhanced\n"
    << "set xlabel \"" << label(h[xi]) << "\" noenhanced\nset ylabel \"" << label(h[yi]) << "\" noenhanced\n"
    << "set cblabel \"" << label(metric) << "\" noenhanced\nset key off\nset tics out\nunset grid\n"
    << "set xrange [" << num(cx.begin()->second.first) << ":" << num(cx.rbegin()->second.second) << "]\n"
    << "set yrange [" << num(cy.begin()->second.first) << ":" << num(cy.rbegin()->second.second) << "]\n"
    << "plot " << q(dfile) << " skip 1 using 1:2:3:4:5:6:7 with boxxyerror fs solid 1.0 noborder lc palette notitle";
  if (pts.size() <= 120)
    g << ", " << q(dfile) << " skip 1 using 1:2:(sprintf('%.4g', column(7))) with labels font ',9' tc rgb '#808080' notitle";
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

void plot_contact(const std::string& linear_csv, const std::string& backlash_csv, const std::string& mesh, const std::string& prefix,
                  double t0, double t1) {
  const std::vector<std::string> hl = read_header(linear_csv), hb = read_header(backlash_csv);
  const std::size_t fl = column_of(hl, "mesh_force_" + mesh + "_N", linear_csv);
  const std::size_t fb = column_of(hb, "mesh_force_" + mesh + "_N", backlash_csv);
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
  const std::size_t cw = column_of(h, "omega_" + pinion + "_rad_s", response_csv) - 1;
  const std::size_t cf = column_of(h, "mesh_force_" + mesh + "_N", response_csv) - 1;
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
  const std::string data = prefix + ".csv";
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
  const std::size_t cf = column_of(h, "mesh_force_" + mesh + "_N", response_csv);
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

}  // namespace geardyn
