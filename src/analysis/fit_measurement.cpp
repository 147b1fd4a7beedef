// Measured responses for the fit (fit.hpp): reading the CSV (time history or FRF), writing a
// fitted one in the same columns, and parsing --param KEY[=GUESS][@LO:HI] and --sigma COL=VALUE.
#include <charconv>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

#include "geardyn/columns.hpp"
#include "geardyn/error.hpp"
#include "geardyn/fit.hpp"
#include "geardyn/io.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

constexpr std::uintmax_t kMaxMeasurementBytes = 1ull << 30;  // 1 GiB: ~10 M rows of a few columns
constexpr double kGridTolerance = 1e-6;                      // of the spacing (fit.hpp)

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

/// A value for a message (10 significant digits: 1e-4 reads 0.0001).
std::string shortest(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

/// The whole of `text` as a double, or false.
bool whole_number(const std::string& text, double& v) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const char* b = t.data();
  const char* e = b + t.size();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

/// The unit of a geardyn CSV column from its name (response.hpp write_csv; law columns by suffix).
std::string time_column_unit(const std::string& name) {
  auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
  auto ends = [&](const char* s) {
    const std::string x(s);
    return name.size() > x.size() && name.compare(name.size() - x.size(), x.size(), x) == 0;
  };
  for (const ColumnKind& k : {kThetaColumn, kOmegaColumn, kMeshDeflectionColumn, kMeshForceColumn, kShaftTorqueColumn, kGroundTorqueColumn})
    if (starts(k.prefix)) return k.unit;
  if (ends("_N_m")) return "N/m";
  if (ends("_m")) return "m";
  return "1";
}

std::string frf_unit(const std::string& tag) {
  if (tag == "N_per_Nm") return "N/(N*m)";
  if (tag == "Nm_per_Nm") return "N*m/(N*m)";
  return "";
}

std::string frf_tag(const std::string& unit) { return unit == "N/(N*m)" ? "N_per_Nm" : "Nm_per_Nm"; }

/// Where each FRF output's abs and phase columns are (-1: missing).
struct FrfColumns {
  std::string output, unit;
  int abs = -1, phase = -1;
};

std::vector<FrfColumns> frf_columns(const std::vector<std::string>& header, const std::string& where,
                                    std::vector<std::string>& notes) {
  std::vector<FrfColumns> outs;
  std::map<std::string, std::size_t> index;
  std::size_t modal = 0;
  auto entry = [&](const std::string& output) -> FrfColumns& {
    auto it = index.find(output);
    if (it == index.end()) {
      it = index.emplace(output, outs.size()).first;
      outs.push_back({output, "", -1, -1});
    }
    return outs[it->second];
  };
  for (std::size_t c = 1; c < header.size(); ++c) {
    const std::string& h = header[c];
    const auto abs_at = h.find("_direct_abs_");
    const std::string phase = "_direct_phase_deg";
    if (h.find("_modal_abs_") != std::string::npos || (h.size() > 16 && h.compare(h.size() - 16, 16, "_modal_phase_deg") == 0)) {
      ++modal;
    } else if (abs_at != std::string::npos && abs_at > 0) {
      const std::string tag = h.substr(abs_at + 12), unit = frf_unit(tag);
      if (unit.empty())
        throw InputError(where + ": column '" + h + "': unknown unit tag '" + tag + "' (N_per_Nm for a mesh force, Nm_per_Nm for a shaft torque)");
      FrfColumns& e = entry(h.substr(0, abs_at));
      e.abs = static_cast<int>(c);
      e.unit = unit;
    } else if (h.size() > phase.size() && h.compare(h.size() - phase.size(), phase.size(), phase) == 0) {
      entry(h.substr(0, h.size() - phase.size())).phase = static_cast<int>(c);
    } else {
      throw InputError(where + ": column '" + h + "' is not an FRF column (OUTPUT_direct_abs_N_per_Nm, OUTPUT_direct_abs_Nm_per_Nm, "
                       "OUTPUT_direct_phase_deg)");
    }
  }
  for (const FrfColumns& e : outs) {
    if (e.abs < 0) throw InputError(where + ": output '" + e.output + "' has a phase column but no " + e.output + "_direct_abs_… column");
    if (e.phase < 0) throw InputError(where + ": output '" + e.output + "' has no " + e.output + "_direct_phase_deg column");
  }
  if (modal > 0)
    notes.push_back(std::to_string(modal) + " _modal_ column" + (modal == 1 ? "" : "s") +
                    " ignored (classical modal damping is a model assumption, not a measurement)");
  return outs;
}

/// t_s from 0, strictly increasing, uniform within kGridTolerance of the spacing.
void check_time_grid(const Eigen::VectorXd& t, const std::vector<int>& lines, const std::string& source) {
  const Eigen::Index n = t.size();
  if (n < 2) throw InputError(source + ": too few samples (" + std::to_string(n) + "; a time history needs at least 2)");
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(t[i] > t[i - 1]))
      throw InputError(source + ":" + std::to_string(lines[static_cast<std::size_t>(i)]) + ": t_s = " + shortest(t[i]) +
                       " s does not increase (previous " + shortest(t[i - 1]) + " s)");
  const double dt = t[n - 1] / static_cast<double>(n - 1);
  if (std::abs(t[0]) > kGridTolerance * dt)
    throw InputError(source + ":" + std::to_string(lines[0]) + ": t_s = " + shortest(t[0]) + " s: the time history must start at 0");
  for (Eigen::Index i = 0; i < n; ++i) {
    const double off = std::abs(t[i] - static_cast<double>(i) * dt);
    if (off > kGridTolerance * dt) {
      char b[64];
      std::snprintf(b, sizeof b, "%.3g", off / dt);
      throw InputError(source + ":" + std::to_string(lines[static_cast<std::size_t>(i)]) + ": t_s = " + shortest(t[i]) +
                       " s is off the uniform grid (spacing " + shortest(dt) + " s) by " + b +
                       " of the spacing; the time history must be uniform within 1e-6");
    }
  }
}

}  // namespace

FitParameter parse_fit_parameter(const std::string& text) {
  const std::string where = "--param " + text + ": ";
  FitParameter p;
  std::string head = text;
  const auto at = text.find('@');
  if (at != std::string::npos) {
    head = text.substr(0, at);
    const std::string range = text.substr(at + 1);
    const auto colon = range.find(':');
    if (colon == std::string::npos || range.find(':', colon + 1) != std::string::npos)
      throw InputError(where + "bounds are @LO:HI (either may be empty: @0: or @:1)");
    p.lower_text = trim(range.substr(0, colon));
    p.upper_text = trim(range.substr(colon + 1));
    if (p.lower_text.empty() && p.upper_text.empty()) throw InputError(where + "'@:' gives no bound (expected @LO:HI)");
  }
  const auto eq = head.find('=');
  p.key = trim(head.substr(0, eq));
  if (eq != std::string::npos) {
    p.guess_text = trim(head.substr(eq + 1));
    if (p.guess_text.empty()) throw InputError(where + "empty GUESS after '=' (expected KEY[=GUESS][@LO:HI])");
  }
  if (p.key.empty()) throw InputError(where + "expected KEY[=GUESS][@LO:HI] (e.g. mesh.main.damping_ratio=0.05@0.01:0.3)");
  if (p.key.find_first_of(" \t") != std::string::npos) throw InputError(where + "KEY '" + p.key + "' contains a space");
  for (const std::string* s : {&p.guess_text, &p.lower_text, &p.upper_text}) {
    if (s->empty()) continue;
    // A number, optionally followed by a unit: the number part must parse (the unit is checked by fit()).
    const std::string t = trim(*s);
    const char* b = t.c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b || !std::isfinite(v)) throw InputError(where + "'" + t + "' is not a number");
  }
  return p;
}

std::pair<std::string, double> parse_fit_sigma(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError("--sigma " + text + ": expected COL=VALUE (e.g. mesh_force_main_N=20, in the column's unit)");
  std::string col = text.substr(0, eq);
  while (!col.empty() && col.back() == ' ') col.pop_back();
  const std::string v = text.substr(eq + 1);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  while (end && *end == ' ') ++end;
  if (end == v.c_str() || (end && *end != '\0'))
    throw InputError("--sigma " + text + ": '" + v + "' is not a number (sigma is in the column's own unit)");
  return {col, x};
}

Measurement parse_measurement(const std::string& text, const std::string& source) {
  Measurement m;
  m.source = source;
  std::istringstream in(text);
  std::string line;
  int lineno = 0, header_line = 0;
  std::vector<std::string> header;
  std::vector<std::vector<double>> cells;
  std::vector<int> lines;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;  // blank lines and comments
    const std::string where = source + ":" + std::to_string(lineno);
    std::vector<std::string> f = split_csv_line(line);
    if (header.empty()) {
      header_line = lineno;
      for (auto& h : f) h = trim(h);
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i].empty()) throw InputError(where + ": empty column name (column " + std::to_string(i + 1) + ")");
        for (std::size_t j = 0; j < i; ++j)
          if (f[j] == f[i]) throw InputError(where + ": column '" + f[i] + "' appears twice");
      }
      if (f[0] != "t_s" && f[0] != "frequency_hz")
        throw InputError(where + ": the first column is '" + f[0] + "'; expected t_s (a time history) or frequency_hz (an FRF)");
      if (f.size() < 2) throw InputError(where + ": no output columns after " + f[0]);
      header = f;
      continue;
    }
    if (f.size() != header.size())
      throw InputError(where + ": " + std::to_string(f.size()) + " values for " + std::to_string(header.size()) + " columns");
    std::vector<double> row(f.size());
    for (std::size_t c = 0; c < f.size(); ++c) {
      if (!whole_number(f[c], row[c])) throw InputError(where + ": " + header[c] + " = '" + trim(f[c]) + "' is not a number");
      if (!std::isfinite(row[c])) throw InputError(where + ": " + header[c] + " = " + trim(f[c]) + ": must be finite");
    }
    cells.push_back(std::move(row));
    lines.push_back(lineno);
  }
  if (header.empty()) throw InputError(source + ": the measurement file is empty");
  m.header_line = header_line;
  const std::string head_where = source + ":" + std::to_string(header_line);
  const Eigen::Index n = static_cast<Eigen::Index>(cells.size());
  if (n == 0) throw InputError(source + ": no samples after the header");
  m.grid.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) m.grid[i] = cells[static_cast<std::size_t>(i)][0];
  if (header[0] == "t_s") {
    m.kind = MeasurementKind::TimeHistory;
    check_time_grid(m.grid, lines, source);
    m.columns.assign(header.begin() + 1, header.end());
    for (const auto& c : m.columns) m.units.push_back(time_column_unit(c));
    m.samples.resize(n, static_cast<Eigen::Index>(m.columns.size()));
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index c = 0; c < m.samples.cols(); ++c) m.samples(i, c) = cells[static_cast<std::size_t>(i)][static_cast<std::size_t>(c + 1)];
    return m;
  }
  m.kind = MeasurementKind::FrequencyResponse;
  const std::vector<FrfColumns> outs = frf_columns(header, head_where, m.notes);
  if (outs.empty()) throw InputError(head_where + ": no _direct_ columns (only a model's _modal_ ones): nothing measured to fit");
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string where = source + ":" + std::to_string(lines[static_cast<std::size_t>(i)]);
    if (!(m.grid[i] > 0.0)) throw InputError(where + ": frequency_hz = " + shortest(m.grid[i]) + ": must be > 0");
    if (i > 0 && !(m.grid[i] > m.grid[i - 1]))
      throw InputError(where + ": frequency_hz = " + shortest(m.grid[i]) + " does not increase (previous " + shortest(m.grid[i - 1]) + ")");
  }
  m.response.resize(n, static_cast<Eigen::Index>(outs.size()));
  for (std::size_t k = 0; k < outs.size(); ++k) {
    m.columns.push_back(outs[k].output);
    m.units.push_back(outs[k].unit);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& row = cells[static_cast<std::size_t>(i)];
      const double a = row[static_cast<std::size_t>(outs[k].abs)], ph = row[static_cast<std::size_t>(outs[k].phase)];
      if (a < 0.0)
        throw InputError(source + ":" + std::to_string(lines[static_cast<std::size_t>(i)]) + ": " + header[static_cast<std::size_t>(outs[k].abs)] +
                         " = " + shortest(a) + ": an absolute value must be >= 0");
      m.response(i, static_cast<Eigen::Index>(k)) = std::polar(a, ph * kPi / 180.0);
    }
  }
  return m;
}

Measurement read_measurement(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a measurement file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the measurement file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxMeasurementBytes)
    throw InputError(path + ": the measurement file is " + std::to_string(size) + " bytes; refusing files over 1 GiB");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_measurement(s.str(), path);
}

void write_measurement_csv(std::ostream& os, const Measurement& m) {
  const bool time = m.kind == MeasurementKind::TimeHistory;
  std::string line = time ? "t_s" : "frequency_hz";
  for (std::size_t c = 0; c < m.columns.size(); ++c) {
    if (time) line += "," + m.columns[c];
    else line += "," + m.columns[c] + "_direct_abs_" + frf_tag(m.units[c]) + "," + m.columns[c] + "_direct_phase_deg";
  }
  os << line << '\n';
  char b[32];
  auto put = [&](double v) {
    line += ',';
    line.append(b, std::to_chars(b, b + sizeof b, v).ptr);
  };
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    line.assign(b, std::to_chars(b, b + sizeof b, m.grid[i]).ptr);
    for (Eigen::Index c = 0; c < static_cast<Eigen::Index>(m.columns.size()); ++c) {
      if (time) {
        put(m.samples(i, c));
      } else {
        put(std::abs(m.response(i, c)));
        put(std::arg(m.response(i, c)) * 180.0 / kPi);
      }
    }
    line += '\n';
    os << line;
  }
}

}  // namespace geardyn
