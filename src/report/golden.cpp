#include "geardyn/golden.hpp"

#include <charconv>
#include <cmath>
#include <istream>
#include <vector>

#include "geardyn/columns.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/io.hpp"

namespace geardyn {

Response golden_reference(const Model& m, double every_sec) {
  const double dt = m.simulation.dt;
  const double ratio = every_sec / dt;
  const double stride = std::round(ratio);
  if (!(std::isfinite(every_sec) && every_sec > 0.0 && stride >= 1.0 && std::abs(ratio - stride) <= 1e-9 * stride))
    throw InputError("golden sample spacing " + std::to_string(every_sec) + " s is not a whole multiple of simulation.dt = " +
                     std::to_string(dt) + " s");
  const Coordinates co = Coordinates::from_model(m);
  ExactOptions o = ExactOptions::from_settings(m.simulation);
  o.precision = ExactPrecision::LongDouble;
  o.locate_peaks = false;
  Response r = decimate(solve_exact(m, co, o), static_cast<Eigen::Index>(stride));
  r.solver = "golden";
  return r;
}

Response decimate(const Response& r, Eigen::Index stride) {
  if (stride < 1) throw InputError("decimate: stride must be >= 1, got " + std::to_string(stride));
  const Eigen::Index rows = r.t.size() == 0 ? 0 : (r.t.size() - 1) / stride + 1;
  Response d;
  d.solver = r.solver;
  d.rotors = r.rotors;
  d.shafts = r.shafts;
  d.meshes = r.meshes;
  d.grounds = r.grounds;
  d.law_columns = r.law_columns;
  d.breakpoints = r.breakpoints;
  d.stats = r.stats;
  d.solve_seconds = r.solve_seconds;
  auto take = [&](const Eigen::MatrixXd& a) {
    Eigen::MatrixXd b(rows, a.cols());
    if (a.cols() == 0) return b;  // no data: a.row() of it would offset a null pointer
    for (Eigen::Index i = 0; i < rows; ++i) b.row(i) = a.row(i * stride);
    return b;
  };
  d.t.resize(rows);
  for (Eigen::Index i = 0; i < rows; ++i) d.t[i] = r.t[i * stride];
  d.theta = take(r.theta);
  d.omega = take(r.omega);
  d.mesh_deflection = take(r.mesh_deflection);
  d.mesh_force = take(r.mesh_force);
  d.shaft_torque = take(r.shaft_torque);
  d.ground_torque = take(r.ground_torque);
  d.law_outputs = take(r.law_outputs);
  return d;
}

namespace {

bool affix(const std::string& s, const std::string& pre, const std::string& suf, std::string& mid) {
  if (s.size() <= pre.size() + suf.size() || s.compare(0, pre.size(), pre) != 0 ||
      s.compare(s.size() - suf.size(), suf.size(), suf) != 0)
    return false;
  mid = s.substr(pre.size(), s.size() - pre.size() - suf.size());
  return true;
}

}  // namespace

Response read_csv(std::istream& is, const std::string& source) {
  std::string line;
  if (!std::getline(is, line)) throw InputError(source + ": empty file (expected a response CSV header)");
  const std::vector<std::string> head = split_csv_line(line);
  if (head.empty() || head[0] != "t_s") throw InputError(source + ":1: the first column must be 't_s', got '" + head[0] + "'");
  // Column groups in write_csv() order: prefix, unit suffix, the name list each fills.
  Response r;
  std::vector<std::string> omega_names;
  struct Group {
    ColumnKind kind;
    std::vector<std::string>* names;
  };
  const Group groups[] = {{kThetaColumn, &r.rotors},
                          {kOmegaColumn, &omega_names},
                          {kMeshDeflectionColumn, &r.meshes},
                          {kMeshForceColumn, nullptr},
                          {kShaftTorqueColumn, &r.shafts},
                          {kGroundTorqueColumn, &r.grounds}};
  constexpr std::size_t kGroups = sizeof groups / sizeof groups[0];
  std::vector<std::string> force_names;
  std::size_t g = 0;
  for (std::size_t c = 1; c < head.size(); ++c) {
    std::string name;
    while (g < kGroups && !affix(head[c], groups[g].kind.prefix, groups[g].kind.suffix, name)) ++g;
    if (g == kGroups)
      throw InputError(source + ":1: column " + std::to_string(c + 1) + " '" + head[c] +
                       "' is not a response column in write_csv order");
    (groups[g].names ? *groups[g].names : force_names).push_back(name);
  }
  if (omega_names != r.rotors || force_names != r.meshes)
    throw InputError(source + ":1: theta/omega and mesh_deflection/mesh_force columns must name the same rotors and meshes");

  const std::size_t n = r.rotors.size(), nm = r.meshes.size(), ns = r.shafts.size(), ng = r.grounds.size();
  std::vector<std::vector<double>> rows;
  long lineno = 1;
  while (std::getline(is, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv_line(line);
    if (f.size() != head.size())
      throw InputError(source + ":" + std::to_string(lineno) + ": " + std::to_string(f.size()) + " fields, the header has " +
                       std::to_string(head.size()));
    std::vector<double> v(f.size());
    for (std::size_t c = 0; c < f.size(); ++c) {
      const char* b = f[c].data();
      const char* e = b + f[c].size();
      const auto res = std::from_chars(b, e, v[c]);
      if (res.ec != std::errc() || res.ptr != e)
        throw InputError(source + ":" + std::to_string(lineno) + ": column '" + head[c] + "' = '" + f[c] + "' is not a number");
    }
    rows.push_back(std::move(v));
  }
  const Eigen::Index N = static_cast<Eigen::Index>(rows.size());
  r.solver = "csv";
  r.t.resize(N);
  r.theta.resize(N, static_cast<Eigen::Index>(n));
  r.omega.resize(N, static_cast<Eigen::Index>(n));
  r.mesh_deflection.resize(N, static_cast<Eigen::Index>(nm));
  r.mesh_force.resize(N, static_cast<Eigen::Index>(nm));
  r.shaft_torque.resize(N, static_cast<Eigen::Index>(ns));
  r.ground_torque.resize(N, static_cast<Eigen::Index>(ng));
  for (Eigen::Index i = 0; i < N; ++i) {
    const std::vector<double>& v = rows[static_cast<std::size_t>(i)];
    std::size_t c = 0;
    r.t[i] = v[c++];
    for (Eigen::MatrixXd* a : {&r.theta, &r.omega, &r.mesh_deflection, &r.mesh_force, &r.shaft_torque, &r.ground_torque})
      for (Eigen::Index j = 0; j < a->cols(); ++j) (*a)(i, j) = v[c++];
  }
  return r;
}

}  // namespace geardyn
