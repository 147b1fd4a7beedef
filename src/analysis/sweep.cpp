#include "geardyn/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "analysis/sweep_journal.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/damping.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

constexpr std::size_t kMaxPoints = 10000000;  // refuse absurd grids before allocating them

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string shortest(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// "12.5 mm" → (12.5, "mm"); "0.1" → (0.1, ""); false if it does not start with a finite number.
bool split_number(const std::string& text, double& v, std::string& unit) {
  const std::string t = trim(text);
  const char* b = t.c_str();
  char* e = nullptr;
  v = std::strtod(b, &e);
  if (e == b || !std::isfinite(v)) return false;
  unit = trim(std::string(e));
  return true;
}

std::string with_unit(double v, const std::string& unit) { return unit.empty() ? shortest(v) : shortest(v) + " " + unit; }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) { out.push_back(cur); cur.clear(); }
    else cur += c;
  }
  out.push_back(cur);
  return out;
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

struct PointOutcome {
  std::vector<double> metrics;
};

// The sweep's solvers in column order: the closed-form ones (exact, modal), then the integrators,
// each group in registry order.
std::vector<SolverKind> column_order(const SweepOptions& o) {
  std::vector<SolverKind> out;
  for (bool adaptive : {false, true})
    for (const SolverInfo& s : solver_registry())
      if (s.capabilities.adaptive == adaptive && o.runs(s.kind)) out.push_back(s.kind);
  return out;
}

bool adaptive(SolverKind k) { return solver_info(k).capabilities.adaptive; }

// Everything about the metric columns, derived once from the base model.
struct MetricLayout {
  std::vector<std::string> names;
  std::size_t elastic_modes = 0;
  std::vector<SolverKind> solvers;  ///< column order
};

// A mesh with a contact law (backlash): its sweep rows count separations and impacts; with
// stiffness states (a rectangular stiffness) also the stiffness switches. Null law: LinearLaw.
bool has_contact(const Mesh& g) { return g.law && g.law->has_contact(); }
bool has_switches(const Mesh& g) { return has_contact(g) && g.law->has_stiffness_states(); }

MetricLayout layout_for(const Model& m, const ModalAnalysis& a, const SweepOptions& o) {
  MetricLayout l;
  l.solvers = column_order(o);
  const bool exact = o.runs(SolverKind::Exact);
  for (const Mesh& g : m.meshes) {
    l.names.push_back("peak_mesh_force_" + g.name + "_N");
    l.names.push_back("dynamic_factor_" + g.name);
    l.names.push_back("rms_mesh_force_" + g.name + "_N");
  }
  for (const Shaft& s : m.shafts) l.names.push_back("peak_shaft_torque_" + s.name + "_Nm");
  for (const Mesh& g : m.meshes)
    if (has_contact(g)) {
      l.names.push_back("separations_" + g.name);
      l.names.push_back("impacts_" + g.name);
      l.names.push_back("time_fraction_apart_" + g.name);
      l.names.push_back("max_impact_speed_" + g.name + "_m_s");
      if (has_switches(g)) l.names.push_back("stiffness_switches_" + g.name);
    }
  if (exact && o.runs(SolverKind::Modal)) {
    l.names.push_back("modal_error_mesh_force");
    l.names.push_back("modal_error_omega");
  }
  l.names.push_back("non_proportionality_index");
  for (Eigen::Index j = 0; j < a.omega_rad_s.size(); ++j)
    if (!a.rigid[static_cast<std::size_t>(j)]) {
      l.names.push_back("damping_ratio_mode" + std::to_string(j + 1));
      ++l.elastic_modes;
    }
  for (SolverKind k : l.solvers) {
    if (!adaptive(k)) continue;
    const std::string name = solver_info(k).name;
    if (exact) {
      l.names.push_back(name + "_error_mesh_force");
      l.names.push_back(name + "_error_omega");
    }
    l.names.push_back(name + "_steps");
  }
  if (o.timings)
    for (SolverKind k : l.solvers) l.names.push_back(std::string(solver_info(k).name) + "_solve_s");
  return l;
}

// A worker's solvers, kept between points (CVODE and ARKODE reuse their memory).
struct WorkerSolvers {
  std::vector<std::unique_ptr<Solver>> solvers;  ///< in MetricLayout::solvers order
  explicit WorkerSolvers(const MetricLayout& l) {
    for (SolverKind k : l.solvers) solvers.push_back(make_solver(k));
  }
};

// Peak, dynamic factor and RMS of every mesh force, peak of every shaft torque.
void load_metrics(const Model& m, const Response& ref, const Summary& sum, std::vector<double>& out) {
  for (std::size_t g = 0; g < m.meshes.size(); ++g) {
    double peak = 0.0, df = kNaN;
    for (const auto& seg : sum.meshes[g].segments) {
      peak = std::max({peak, std::abs(seg.max), std::abs(seg.min)});
      if (!std::isnan(seg.dynamic_factor)) df = std::isnan(df) ? seg.dynamic_factor : std::max(df, seg.dynamic_factor);
    }
    double i2 = 0.0;
    const auto f = ref.mesh_force.col(static_cast<Eigen::Index>(g));
    for (Eigen::Index i = 0; i + 1 < ref.t.size(); ++i) i2 += 0.5 * (ref.t[i + 1] - ref.t[i]) * (f[i] * f[i] + f[i + 1] * f[i + 1]);
    const double span = ref.t[ref.t.size() - 1] - ref.t[0];
    out.push_back(peak);
    out.push_back(df);
    out.push_back(span > 0 ? std::sqrt(i2 / span) : std::abs(f[0]));
  }
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    double peak = 0.0;
    for (const auto& seg : sum.shafts[s].segments) peak = std::max({peak, std::abs(seg.max), std::abs(seg.min)});
    out.push_back(peak);
  }
  for (std::size_t g = 0; g < m.meshes.size(); ++g)
    if (has_contact(m.meshes[g])) {
      const ContactStats& c = sum.meshes[g].contact;
      out.push_back(static_cast<double>(c.separations));
      out.push_back(static_cast<double>(c.impacts));
      out.push_back(c.time_fraction_apart);
      out.push_back(c.max_impact_speed_m_s);
      if (has_switches(m.meshes[g])) out.push_back(static_cast<double>(c.stiffness_switches));
    }
}

std::vector<double> run_point(const std::string& text, const std::string& path, const SweepGrid& grid, std::size_t p,
                              const SweepOptions& o, const MetricLayout& layout, WorkerSolvers& ws) {
  std::vector<Override> ov = o.base_overrides;
  for (std::size_t k = 0; k < grid.keys.size(); ++k) ov.push_back({grid.keys[k], grid.points[p][k]});
  const Model m = load_model_string(text, path, ov);
  const Matrices mats = assemble(m);
  const ModalAnalysis a = analyze_modes(m, mats);
  const Coordinates co = Coordinates::from(m, mats, a);

  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  std::vector<Response> resp(layout.solvers.size());
  const Response* exact = nullptr;
  const Response* modal = nullptr;
  const Response* first_integrator = nullptr;
  for (std::size_t i = 0; i < layout.solvers.size(); ++i) {
    resp[i] = ws.solvers[i]->solve(m, co, req);
    const SolverKind k = layout.solvers[i];
    if (k == SolverKind::Exact) exact = &resp[i];
    if (k == SolverKind::Modal) modal = &resp[i];
    if (adaptive(k) && !first_integrator) first_integrator = &resp[i];
  }
  // The summary's reference: exact, else the first integrator, else modal.
  const Response& ref = exact ? *exact : (first_integrator ? *first_integrator : *modal);
  const Summary sum = summarize(m, co, ref);

  std::vector<double> out;
  out.reserve(layout.names.size());
  load_metrics(m, ref, sum, out);
  if (exact && modal) {
    const ResponseErrors e = compare_responses(*modal, *exact);
    out.push_back(e.mesh_force.relative());
    out.push_back(e.omega.relative());
  }
  out.push_back(a.non_proportionality_index);
  std::size_t elastic = 0;
  for (Eigen::Index j = 0; j < a.omega_rad_s.size(); ++j)
    if (!a.rigid[static_cast<std::size_t>(j)]) {
      out.push_back(a.damping_ratio[j]);
      ++elastic;
    }
  if (elastic != layout.elastic_modes)
    throw InputError("this point has " + std::to_string(elastic) + " elastic modes, the base model " +
                     std::to_string(layout.elastic_modes) + ": a sweep cannot change the model's topology");
  for (std::size_t i = 0; i < layout.solvers.size(); ++i) {
    if (!adaptive(layout.solvers[i])) continue;
    if (exact) {
      const ResponseErrors e = compare_responses(resp[i], *exact);
      out.push_back(e.mesh_force.relative());
      out.push_back(e.omega.relative());
    }
    out.push_back(static_cast<double>(resp[i].stats.steps));
  }
  if (o.timings)
    for (const Response& r : resp) out.push_back(r.solve_seconds);
  return out;
}

std::string identity_line(const SweepResult& r, const SweepOptions& o, const char* magic = "# geardyn-sweep ") {
  return magic + ("id=" + r.id) + " version=" GEARDYN_VERSION " points=" + std::to_string(r.total_points) +
         " shard=" + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
}

std::string header_row(const SweepGrid& grid, const std::vector<std::string>& metric_names) {
  std::string h = "point";
  for (std::size_t k = 0; k < grid.keys.size(); ++k)
    h += "," + csv_field(grid.units[k].empty() ? grid.keys[k] : grid.keys[k] + " (" + grid.units[k] + ")");
  h += ",status";
  for (const auto& n : metric_names) h += "," + n;
  return h + ",message";
}

// One CSV row (no newline): the same text in the CSV, the shards and the journal.
std::string format_row(const SweepGrid& grid, std::size_t metrics, const SweepRow& row) {
  std::string line = std::to_string(row.point);
  for (std::size_t k = 0; k < grid.keys.size(); ++k) {
    const std::string& v = grid.points[row.point][k];
    double x = 0;
    std::string u;
    // Numbers in the column's unit print as plain numbers; anything else verbatim.
    if (split_number(v, x, u) && u == grid.units[k]) line += "," + shortest(x);
    else line += "," + csv_field(v);
  }
  line += row.ok ? ",ok" : ",failed";
  for (std::size_t c = 0; c < metrics; ++c) {
    line += ",";
    if (row.ok && !std::isnan(row.metrics[c])) line += shortest(row.metrics[c]);
  }
  return line + "," + csv_field(row.message);
}

// The row a journal record holds, if it is a row of this sweep that format_row() writes back
// byte for byte (numbers are in shortest round-trip form, so they parse back exactly).
bool parse_row(const SweepGrid& grid, std::size_t metrics, const std::string& record, SweepRow& row) {
  const std::vector<std::string> f = split_csv_line(record);
  if (f.size() != grid.keys.size() + metrics + 3) return false;
  const auto res = std::from_chars(f[0].data(), f[0].data() + f[0].size(), row.point);
  if (res.ec != std::errc() || res.ptr != f[0].data() + f[0].size() || row.point >= grid.size()) return false;
  const std::size_t s = grid.keys.size() + 1;
  if (f[s] != "ok" && f[s] != "failed") return false;
  row.ok = f[s] == "ok";
  row.metrics.assign(row.ok ? metrics : 0, kNaN);
  for (std::size_t c = 0; row.ok && c < metrics; ++c) {
    const std::string& t = f[s + 1 + c];
    if (t.empty()) continue;
    char* end = nullptr;
    row.metrics[c] = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size()) return false;
  }
  row.message = f.back();
  return format_row(grid, metrics, row) == record;
}

}  // namespace

bool SweepOptions::runs(SolverKind k) const { return std::find(solvers.begin(), solvers.end(), k) != solvers.end(); }

std::vector<SolverKind> parse_sweep_solvers(const std::string& list) {
  std::vector<SolverKind> out;
  for (const std::string& raw : split(list, ',')) {
    const std::string name = trim(raw);
    SolverKind k{};
    try {
      k = find_solver(name).kind;
    } catch (const InputError&) {
      throw InputError("--solver " + list + ": unknown solver '" + name + "' (known: " + solver_names() + ")");
    }
    if (std::find(out.begin(), out.end(), k) != out.end())
      throw InputError("--solver " + list + ": '" + name + "' is given twice");
    out.push_back(k);
  }
  return out;
}

SweepRange parse_sweep_range(const std::string& spec) {
  const auto eq = spec.find('=');
  const std::string where = "--param " + spec + ": ";
  if (eq == std::string::npos || eq == 0) throw InputError(where + "expected KEY=START:STOP:N");
  SweepRange r;
  r.key = trim(spec.substr(0, eq));
  const auto parts = split(spec.substr(eq + 1), ':');
  if (parts.size() != 3) throw InputError(where + "a range is START:STOP:N or START:STOP:Nlog");
  std::string ua, ub;
  if (!split_number(parts[0], r.start, ua)) throw InputError(where + "START '" + trim(parts[0]) + "' is not a number");
  if (!split_number(parts[1], r.stop, ub)) throw InputError(where + "STOP '" + trim(parts[1]) + "' is not a number");
  if (ua != ub) {
    // Convert STOP into START's unit (same dimension required).
    try {
      const Unit fa = ua.empty() ? Unit{} : parse_unit(ua), fb = ub.empty() ? Unit{} : parse_unit(ub);
      if (fa.dim != fb.dim) throw InputError("");
      r.stop = r.stop * fb.scale / fa.scale;
    } catch (const InputError&) {
      throw InputError(where + "START and STOP have incompatible units '" + ua + "' and '" + ub + "'");
    }
  }
  std::string n = trim(parts[2]);
  if (n.size() > 3 && n.compare(n.size() - 3, 3, "log") == 0) {
    r.log = true;
    n = n.substr(0, n.size() - 3);
  }
  const auto res = std::from_chars(n.data(), n.data() + n.size(), r.count);
  if (res.ec != std::errc() || res.ptr != n.data() + n.size() || r.count < 1 || static_cast<std::size_t>(r.count) > kMaxPoints)
    throw InputError(where + "N '" + trim(parts[2]) + "' must be a whole number from 1 to " + std::to_string(kMaxPoints));
  if (r.log && !(r.start > 0 && r.stop > 0)) throw InputError(where + "a logarithmic range needs START and STOP > 0");
  r.unit = ua;
  return r;
}

std::string value_with_unit(double v, const std::string& unit) { return with_unit(v, unit); }

SweepParameter parse_sweep_parameter(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--param " + spec + ": expected KEY=START:STOP:N, KEY=START:STOP:Nlog or KEY=v1,v2,...");
  SweepParameter p;
  p.key = trim(spec.substr(0, eq));
  const std::string rhs = spec.substr(eq + 1);
  const std::string where = "--param " + spec + ": ";
  if (rhs.find(':') != std::string::npos) {
    const SweepRange r = parse_sweep_range(spec);
    p.unit = r.unit;
    for (long i = 0; i < r.count; ++i) {
      const double f = r.count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(r.count - 1);
      double v = r.log ? r.start * std::pow(r.stop / r.start, f) : r.start + (r.stop - r.start) * f;
      if (i == r.count - 1) v = r.stop;  // hit STOP exactly
      p.values.push_back(with_unit(v, r.unit));
    }
    return p;
  }
  for (const std::string& raw : split(rhs, ',')) {
    const std::string v = trim(raw);
    if (v.empty()) throw InputError(where + "empty value in the list");
    p.values.push_back(v);
  }
  double x = 0;
  std::string u;
  if (split_number(p.values[0], x, u)) p.unit = u;
  return p;
}

void parse_sweep_shard(const std::string& spec, SweepOptions& o) {
  const auto slash = spec.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no /");
    std::size_t a = 0, b = 0;
    o.shard_index = std::stoul(spec.substr(0, slash), &a);
    o.shard_count = std::stoul(spec.substr(slash + 1), &b);
    if (a != slash || b != spec.size() - slash - 1 || spec[0] == '-' || spec[slash + 1] == '-') throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw InputError("--shard " + spec + ": expected I/N, e.g. 0/4");
  }
  if (o.shard_count == 0 || o.shard_index >= o.shard_count)
    throw InputError("--shard " + spec + ": I must be between 0 and N-1");
}

SweepGrid with_damping_models(const SweepGrid& g, const std::string& list) {
  std::vector<std::string> names;
  std::string known;
  for (const auto& [name, kind] : damping_kinds()) known += (known.empty() ? "" : ", ") + name;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    bool found = false;
    for (const auto& [name, kind] : damping_kinds()) found = found || name == item;
    if (!found) throw InputError("--damping-model " + list + ": unknown damping model '" + item + "' (known: " + known + ")");
    if (std::find(names.begin(), names.end(), item) != names.end())
      throw InputError("--damping-model " + list + ": '" + item + "' is given twice");
    names.push_back(item);
  }
  if (names.empty()) throw InputError("--damping-model: empty list (known: " + known + ")");
  if (std::find(g.keys.begin(), g.keys.end(), "damping.model") != g.keys.end())
    throw InputError("--damping-model: the grid already sweeps damping.model");
  if (static_cast<double>(g.size()) * static_cast<double>(names.size()) > static_cast<double>(kMaxPoints))
    throw InputError("the grid has " + std::to_string(g.size() * names.size()) + " points, more than " + std::to_string(kMaxPoints));
  SweepGrid out;
  out.keys.push_back("damping.model");
  out.units.push_back("");
  out.keys.insert(out.keys.end(), g.keys.begin(), g.keys.end());
  out.units.insert(out.units.end(), g.units.begin(), g.units.end());
  for (const std::string& n : names)
    for (const auto& pt : g.points) {
      std::vector<std::string> row{n};
      row.insert(row.end(), pt.begin(), pt.end());
      out.points.push_back(std::move(row));
    }
  return out;
}

SweepGrid sweep_grid(const std::vector<std::string>& params, const std::optional<std::string>& points_csv,
                     const std::optional<std::string>& damping_models) {
  if (!params.empty() && points_csv) throw InputError("give either --param or --points, not both");
  SweepGrid grid;
  if (points_csv) {
    grid = SweepGrid::from_csv_file(*points_csv);
  } else {
    if (params.empty() && !damping_models)
      throw InputError("nothing to sweep: give --param KEY=START:STOP:N, --points FILE.csv or --damping-model LIST");
    std::vector<SweepParameter> parsed;
    for (const auto& s : params) parsed.push_back(parse_sweep_parameter(s));
    grid = SweepGrid::cartesian(parsed);
  }
  return damping_models ? with_damping_models(grid, *damping_models) : grid;
}

SweepGrid SweepGrid::cartesian(const std::vector<SweepParameter>& params) {
  SweepGrid g;
  double total = 1.0;
  for (const auto& p : params) {
    if (std::find(g.keys.begin(), g.keys.end(), p.key) != g.keys.end()) throw InputError("--param " + p.key + " is given twice");
    g.keys.push_back(p.key);
    g.units.push_back(p.unit);
    total *= static_cast<double>(p.values.size());
  }
  if (total > static_cast<double>(kMaxPoints)) throw InputError("the grid has " + shortest(total) + " points, more than " + std::to_string(kMaxPoints));
  if (params.empty()) {
    g.points.push_back({});
    return g;
  }
  std::vector<std::size_t> idx(params.size(), 0);
  for (std::size_t n = 0; n < static_cast<std::size_t>(total); ++n) {
    std::vector<std::string> pt;
    for (std::size_t k = 0; k < params.size(); ++k) pt.push_back(params[k].values[idx[k]]);
    g.points.push_back(std::move(pt));
    for (std::size_t k = params.size(); k-- > 0;) {
      if (++idx[k] < params[k].values.size()) break;
      idx[k] = 0;
    }
  }
  return g;
}

SweepGrid SweepGrid::from_csv_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the points file");
  SweepGrid g;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    auto cells = split_csv_line(line);
    if (g.keys.empty()) {
      for (auto& c : cells) {
        std::string k = trim(c), unit;
        const auto paren = k.find(" (");
        if (paren != std::string::npos && k.back() == ')') {
          unit = k.substr(paren + 2, k.size() - paren - 3);
          k = k.substr(0, paren);
        }
        if (k.empty()) throw InputError(path + ":" + std::to_string(lineno) + ": empty column name");
        g.keys.push_back(k);
        g.units.push_back(unit);
      }
      continue;
    }
    if (cells.size() != g.keys.size())
      throw InputError(path + ":" + std::to_string(lineno) + ": " + std::to_string(cells.size()) + " values for " +
                       std::to_string(g.keys.size()) + " columns");
    std::vector<std::string> pt;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      std::string v = trim(cells[k]);
      if (v.empty()) throw InputError(path + ":" + std::to_string(lineno) + ": empty value for " + g.keys[k]);
      double x = 0;
      std::string u;
      if (!g.units[k].empty() && split_number(v, x, u) && u.empty()) v += " " + g.units[k];
      pt.push_back(v);
    }
    g.points.push_back(std::move(pt));
    if (g.points.size() > kMaxPoints) throw InputError(path + ": more than " + std::to_string(kMaxPoints) + " points");
  }
  if (g.keys.empty()) throw InputError(path + ": the points file has no header row");
  if (g.points.empty()) throw InputError(path + ": the points file has no points");
  return g;
}

std::string sweep_id(const std::string& model_text, const SweepGrid& grid, const SweepOptions& o) {
  std::ostringstream s;
  s << "geardyn " GEARDYN_VERSION "\n" << model_text << "\n";
  for (const auto& ov : o.base_overrides) s << "set " << ov.key << "=" << ov.value << "\n";
  for (std::size_t k = 0; k < grid.keys.size(); ++k) s << "key " << grid.keys[k] << " (" << grid.units[k] << ")\n";
  for (const auto& p : grid.points) {
    for (const auto& v : p) s << v << "\x1f";
    s << "\n";
  }
  // The solver selection as it has always been hashed (shard files of earlier sweeps stay valid);
  // solvers added since are appended by name.
  s << "solvers " << o.runs(SolverKind::Exact) << o.runs(SolverKind::Modal) << o.runs(SolverKind::Cvode);
  for (const SolverInfo& info : solver_registry())
    if (info.kind != SolverKind::Exact && info.kind != SolverKind::Modal && info.kind != SolverKind::Cvode && o.runs(info.kind))
      s << " " << info.name;
  s << " timings " << o.timings << "\n";
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(s.str())));
  return hex;
}

bool tune_heap_for_sweeps() {
#if defined(__GLIBC__)
  // Every point allocates responses of ~10 MB. glibc serves blocks that large with mmap and
  // returns them at free, so each point page-faults its memory in again, and page faults of
  // several threads serialise in the kernel. Keep large blocks in the heap for reuse instead.
  return mallopt(M_MMAP_THRESHOLD, 512 << 20) == 1 && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
#else
  return false;
#endif
}

std::vector<SolverKind> default_sweep_solvers(const Model& m) {
  const Coordinates co = Coordinates::from_model(m);
  if (can_solve(SolverKind::Modal, co)) return {SolverKind::Exact, SolverKind::Modal};
  // Non-linear laws: exact where every one is piecewise affine (backlash, rectangular stiffness),
  // else CVODE; modal solves neither.
  return {can_solve(SolverKind::Exact, co) ? SolverKind::Exact : SolverKind::Cvode};
}

namespace {

// Resuming: the journal's finished points of this shard fill their rows and are marked in
// `finished`; the journal is open for the points still to run.
std::unique_ptr<detail::SweepJournal> open_journal(const SweepGrid& grid, const SweepOptions& o, SweepResult& r,
                                                   std::vector<char>& finished) {
  const std::size_t metrics = r.metric_names.size();
  auto journal = std::make_unique<detail::SweepJournal>(
      o.journal, identity_line(r, o, detail::kJournalMagic), header_row(grid, r.metric_names),
      [&](const std::string& record) {
        SweepRow row;
        if (!parse_row(grid, metrics, record, row) || row.point % o.shard_count != o.shard_index) return false;
        const std::size_t i = row.point / o.shard_count;
        if (finished[i]) return false;
        r.rows[i] = std::move(row);
        finished[i] = 1;
        return true;
      });
  r.resumed_points = journal->records().size();
  r.journal_dropped = journal->dropped();
  return journal;
}

// Runs the rows r.rows[todo[i]] on opt.threads workers, appending each to the journal if any.
void run_rows(const std::string& text, const std::string& path, const SweepGrid& grid, const SweepOptions& o,
              const MetricLayout& layout, const std::vector<std::size_t>& todo, detail::SweepJournal* journal,
              SweepResult& r) {
  unsigned threads = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(1, todo.size())));
  r.threads = threads;

  std::atomic<std::size_t> next{0}, done{r.resumed_points};
  const std::size_t n = todo.size(), total = r.rows.size();
  std::mutex error_mutex;
  std::exception_ptr journal_error;
  // Workers take the next unclaimed row; each point is independent, so the order of work does not
  // change any result.
  auto worker = [&](bool report) {
    WorkerSolvers solvers(layout);  // per thread: CVODE/ARKODE memory re-initialised per point
    auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);  // report the first point at once
    for (std::size_t i = next++; i < n; i = next++) {
      SweepRow& row = r.rows[todo[i]];
      try {
        row.metrics = run_point(text, path, grid, row.point, o, layout, solvers);
        row.ok = true;
      } catch (const std::exception& e) {
        row.message = e.what();
        std::replace(row.message.begin(), row.message.end(), '\n', ' ');  // one CSV line, one journal record
      }
      if (journal) {
        try {
          journal->append(format_row(grid, layout.names.size(), row));
        } catch (...) {  // a journal that cannot be written stops the sweep
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!journal_error) journal_error = std::current_exception();
          next = n;
        }
      }
      ++done;
      if (report && o.progress && std::chrono::steady_clock::now() - last > std::chrono::milliseconds(100)) {
        o.progress(done.load(), total);
        last = std::chrono::steady_clock::now();
      }
    }
  };
  // The calling thread is one of the workers (and the one that reports progress): no thread sits
  // polling, and the sweep ends when the last point does.
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker, false);
  std::exception_ptr progress_error;
  try {
    worker(true);
  } catch (...) {  // only the progress callback can throw here; let the other workers finish first
    progress_error = std::current_exception();
    next = n;
  }
  for (auto& t : pool) t.join();
  if (journal_error) std::rethrow_exception(journal_error);
  if (progress_error) std::rethrow_exception(progress_error);
  if (o.progress) o.progress(total, total);
}

}  // namespace

SweepResult run_sweep(const std::string& text, const std::string& path, const SweepGrid& grid, const SweepOptions& options) {
  if (options.shard_count == 0 || options.shard_index >= options.shard_count)
    throw InputError("--shard " + std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count) +
                     ": I must be in 0..N-1");
  const auto t0 = std::chrono::steady_clock::now();
  // The base model must be valid; its structure names the metric columns and, when no solver is
  // chosen, the solvers (default_sweep_solvers). A solver that cannot run it is refused here.
  const Model base = load_model_string(text, path, options.base_overrides);
  SweepOptions o = options;
  if (o.solvers.empty()) o.solvers = default_sweep_solvers(base);
  {
    const Coordinates co = Coordinates::from_model(base);
    const SolveRequest req = SolveRequest::make(base, co, base.simulation);
    for (SolverKind k : o.solvers) check_solver_supports(k, co, req);
  }
  SweepResult r;
  r.id = sweep_id(text, grid, o);
  r.total_points = grid.size();
  // A --param that addresses nothing is bad input, not a failure of every point.
  for (const std::string& key : grid.keys) check_override_key(text, path, key, "--param");
  const MetricLayout layout = layout_for(base, analyze_modes(base), o);
  r.metric_names = layout.names;

  for (std::size_t p = o.shard_index; p < grid.size(); p += o.shard_count) r.rows.push_back({p, false, "", {}});
  std::vector<char> finished(r.rows.size(), 0);
  std::unique_ptr<detail::SweepJournal> journal;
  if (!o.journal.empty()) journal = open_journal(grid, o, r, finished);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < r.rows.size(); ++i)
    if (!finished[i]) todo.push_back(i);
  run_rows(text, path, grid, o, layout, todo, journal.get(), r);
  for (const auto& row : r.rows) r.failures += row.ok ? 0 : 1;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void write_sweep_csv(std::ostream& os, const SweepGrid& grid, const SweepResult& r, const SweepOptions& o) {
  if (o.shard_count > 1) os << identity_line(r, o) << "\n";
  os << header_row(grid, r.metric_names) << "\n";
  for (const SweepRow& row : r.rows) os << format_row(grid, r.metric_names.size(), row) << "\n";
}

void merge_shards(const std::vector<std::string>& paths, std::ostream& out) {
  if (paths.empty()) throw InputError("merge: no shard files given");
  std::string id, header;
  std::size_t total = 0, count = 0;
  std::map<std::size_t, std::string> shards_seen;  // shard index → file
  std::map<std::size_t, std::string> rows;         // point → line
  for (const std::string& p : paths) {
    std::ifstream in(p);
    if (!in) throw InputError(p + ": cannot open the shard file");
    std::string ident, head, line;
    const std::string shard_magic = "# geardyn-sweep ";
    if (!std::getline(in, ident) || (ident.rfind(shard_magic, 0) != 0 && ident.rfind(detail::kJournalMagic, 0) != 0))
      throw InputError(p + ":1: not a geardyn sweep shard or journal (no '# geardyn-sweep' identity line; was it run with --shard?)");
    const bool journal = ident.rfind(detail::kJournalMagic, 0) == 0;
    std::map<std::string, std::string> kv;
    std::istringstream is(ident.substr(journal ? std::strlen(detail::kJournalMagic) : shard_magic.size()));
    std::string tok;
    while (is >> tok) {
      const auto eq = tok.find('=');
      if (eq != std::string::npos) kv[tok.substr(0, eq)] = tok.substr(eq + 1);
    }
    std::size_t si = 0, sn = 0, tp = 0;
    try {
      const std::string sh = kv.at("shard");
      si = std::stoul(sh.substr(0, sh.find('/')));
      sn = std::stoul(sh.substr(sh.find('/') + 1));
      tp = std::stoul(kv.at("points"));
      if (kv.at("id").empty()) throw std::out_of_range("id");
    } catch (const std::exception&) {
      throw InputError(p + ":1: malformed identity line '" + ident + "'");
    }
    if (id.empty()) {
      id = kv["id"];
      total = tp;
      count = sn;
    } else if (kv["id"] != id || tp != total || sn != count) {
      throw InputError(p + ": belongs to another sweep (id " + kv["id"] + ", " + std::to_string(sn) + " shards) than " +
                       paths[0] + " (id " + id + ", " + std::to_string(count) + " shards)");
    }
    if (si >= sn) throw InputError(p + ":1: shard " + std::to_string(si) + "/" + std::to_string(sn) + " is out of range");
    if (shards_seen.count(si)) throw InputError(p + ": duplicate shard " + std::to_string(si) + "/" + std::to_string(sn) + " (also in " + shards_seen[si] + ")");
    shards_seen[si] = p;
    if (!std::getline(in, head)) throw InputError(p + ":2: missing header row");
    if (header.empty()) header = head;
    else if (head != header) throw InputError(p + ":2: header differs from " + paths[0]);
    std::size_t lineno = 2;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.empty()) continue;
      if (journal && (in.eof() || !detail::journal_record(std::string(line), line)))
        throw InputError(p + ":" + std::to_string(lineno) + ": a torn or damaged journal line; run that shard again with --journal " +
                         p + " to finish it");
      std::size_t point = 0;
      const auto res = std::from_chars(line.data(), line.data() + line.size(), point);
      if (res.ec != std::errc() || *res.ptr != ',') throw InputError(p + ":" + std::to_string(lineno) + ": malformed row");
      if (point >= total || point % sn != si)
        throw InputError(p + ":" + std::to_string(lineno) + ": point " + std::to_string(point) + " does not belong to shard " +
                         std::to_string(si) + "/" + std::to_string(sn));
      if (!rows.emplace(point, line).second) throw InputError(p + ":" + std::to_string(lineno) + ": duplicate point " + std::to_string(point));
    }
  }
  std::string missing_shards;
  for (std::size_t s = 0; s < count; ++s)
    if (!shards_seen.count(s)) missing_shards += (missing_shards.empty() ? "" : ", ") + std::to_string(s) + "/" + std::to_string(count);
  if (!missing_shards.empty()) throw InputError("merge: missing shard(s) " + missing_shards);
  if (rows.size() != total)
    throw InputError("merge: " + std::to_string(total - rows.size()) + " of " + std::to_string(total) +
                     " points are missing (was a shard cut short?)");
  out << header << "\n";
  for (const auto& [p, line] : rows) out << line << "\n";
}

}  // namespace geardyn
