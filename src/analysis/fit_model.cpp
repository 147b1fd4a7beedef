// The fit's model evaluation: see fit_model.hpp.
#include "analysis/fit_model.hpp"

#include <cmath>
#include <cstdio>

#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/columns.hpp"
#include "geardyn/contact_state.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"
#include "geardyn/units.hpp"

namespace geardyn::detail {
namespace {

std::string digits(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// A column of a response as write_csv names it.
struct ResponseColumn {
  std::string name;
  const Eigen::MatrixXd* values;
  Eigen::Index col;
};

std::vector<ResponseColumn> response_columns(const Response& r) {
  std::vector<ResponseColumn> c;
  auto add = [&](const std::vector<std::string>& names, const ColumnKind& kind, const Eigen::MatrixXd& m) {
    for (std::size_t i = 0; i < names.size(); ++i) c.push_back({column_name(kind, names[i]), &m, static_cast<Eigen::Index>(i)});
  };
  add(r.rotors, kThetaColumn, r.theta);
  add(r.rotors, kOmegaColumn, r.omega);
  add(r.meshes, kMeshDeflectionColumn, r.mesh_deflection);
  add(r.meshes, kMeshForceColumn, r.mesh_force);
  add(r.shafts, kShaftTorqueColumn, r.shaft_torque);
  add(r.grounds, kGroundTorqueColumn, r.ground_torque);
  add(r.law_columns, ColumnKind{"", "", ""}, r.law_outputs);  // law columns carry their whole names
  return c;
}

std::vector<std::string> frf_outputs(const Model& m) {
  std::vector<std::string> o;
  for (const Mesh& x : m.meshes) o.push_back(output_name(kMeshForceColumn, x.name));
  for (const Shaft& x : m.shafts) o.push_back(output_name(kShaftTorqueColumn, x.name));
  return o;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

FitModel::FitModel(std::string text, std::string source, const Measurement& data, std::vector<Override> base,
                   std::vector<std::string> keys, std::string rotor)
    : text_(std::move(text)),
      source_(std::move(source)),
      data_(data),
      base_(std::move(base)),
      keys_(std::move(keys)),
      rotor_(std::move(rotor)),
      sigma_(data.columns.size(), 1.0) {}

long FitModel::residual_count() const {
  const long n = static_cast<long>(data_.rows()) * static_cast<long>(data_.columns.size());
  return data_.kind == MeasurementKind::FrequencyResponse ? 2 * n : n;
}

Model FitModel::model(const double* values) const {
  std::vector<Override> o = base_;
  if (data_.kind == MeasurementKind::TimeHistory) {
    // The data's own grid: t_end = the last time, dt = the spacing (uniform, checked on reading).
    const double t_end = data_.grid[data_.rows() - 1];
    const std::string grid = "the time grid of " + data_.source;
    o.emplace_back("simulation.t_end", digits(t_end), grid);
    o.emplace_back("simulation.dt", digits(t_end / static_cast<double>(data_.rows() - 1)), grid);
  }
  for (std::size_t k = 0; k < keys_.size(); ++k) {
    const std::string v = digits(values[k]);
    o.emplace_back(keys_[k], v, "--param " + keys_[k] + " at " + v);
  }
  Model m = load_model_string(text_, source_, o);
  if (data_.kind == MeasurementKind::FrequencyResponse && has_mesh_law(m)) {
    if (notes_.empty())
      notes_.push_back("FRF linearised about drive-flank contact at the mean mesh stiffness (as geardyn frf)");
    m = with_contact_state(m, ContactState::Drive);
  }
  return m;
}

void FitModel::bind_time_columns(const Response& r) const {
  const std::vector<ResponseColumn> all = response_columns(r);
  column_.clear();
  for (const std::string& c : data_.columns) {
    int found = -1;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (all[k].name == c) found = static_cast<int>(k);
    if (found < 0) {
      std::vector<std::string> names;
      for (const auto& a : all) names.push_back(a.name);
      column_.clear();
      throw InputError(data_.source + ":" + std::to_string(data_.header_line) + ": unknown column '" + c +
                       "' (the model's outputs: " + joined(names) + ")");
    }
    column_.push_back(found);
  }
}

void FitModel::bind_frf_columns(const Model& m) const {
  const std::vector<std::string> outs = frf_outputs(m);
  column_.clear();
  for (std::size_t c = 0; c < data_.columns.size(); ++c) {
    int found = -1;
    for (std::size_t k = 0; k < outs.size(); ++k)
      if (outs[k] == data_.columns[c]) found = static_cast<int>(k);
    const bool mesh = found >= 0 && static_cast<std::size_t>(found) < m.meshes.size();
    if (found < 0 || data_.units[c] != (mesh ? "N/(N*m)" : "N*m/(N*m)")) {
      column_.clear();
      throw InputError(data_.source + ":" + std::to_string(data_.header_line) + ": unknown output '" + data_.columns[c] +
                       "' in unit " + data_.units[c] + " (the model's FRF outputs: " + joined(outs) +
                       "; mesh forces in N_per_Nm, shaft torques in Nm_per_Nm)");
    }
    column_.push_back(found);
  }
}

void FitModel::response(const double* values, Measurement& out) const {
  const Model m = model(values);
  const Coordinates co = Coordinates::from_model(m);
  ++solves_;
  out.kind = data_.kind;
  out.source = "the fitted model";
  out.columns = data_.columns;
  out.units = data_.units;
  out.grid = data_.grid;
  const Eigen::Index n = data_.rows(), nc = static_cast<Eigen::Index>(data_.columns.size());
  if (data_.kind == MeasurementKind::TimeHistory) {
    ExactOptions opt = ExactOptions::from_settings(m.simulation);
    opt.locate_peaks = false;
    const Response r = solve_exact(m, co, opt);
    if (column_.empty()) bind_time_columns(r);
    const double dt = data_.grid[n - 1] / static_cast<double>(n - 1);
    if (r.t.size() != n || std::abs(r.t[n - 1] - data_.grid[n - 1]) > 1e-6 * dt)
      throw InputError(data_.source + ": the model's output grid (" + std::to_string(r.t.size()) + " samples to " +
                       digits(r.t.size() ? r.t[r.t.size() - 1] : 0.0) + " s) is not the data's (" + std::to_string(n) + " samples)");
    const std::vector<ResponseColumn> all = response_columns(r);
    out.samples.resize(n, nc);
    for (Eigen::Index c = 0; c < nc; ++c) {
      const ResponseColumn& rc = all[static_cast<std::size_t>(column_[static_cast<std::size_t>(c)])];
      out.samples.col(c) = rc.values->col(rc.col);
    }
    return;
  }
  std::size_t rotor = 0;
  if (!rotor_.empty()) {
    try {
      rotor = m.rotor_index(rotor_);
    } catch (const InputError& e) {
      throw InputError("--rotor " + rotor_ + ": " + e.what());
    }
  }
  if (column_.empty()) bind_frf_columns(m);
  out.response.resize(n, nc);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXcd h = frf_direct(m, co, rotor, 2.0 * kPi * data_.grid[i]);
    for (Eigen::Index c = 0; c < nc; ++c) out.response(i, c) = h[column_[static_cast<std::size_t>(c)]];
  }
}

void FitModel::residuals(const double* values, double* r) const {
  response(values, scratch_);
  const Eigen::Index n = data_.rows(), nc = static_cast<Eigen::Index>(data_.columns.size());
  for (Eigen::Index c = 0; c < nc; ++c) {
    const double w = 1.0 / sigma_[static_cast<std::size_t>(c)];
    if (data_.kind == MeasurementKind::TimeHistory) {
      const double* y = scratch_.samples.col(c).data();
      const double* d = data_.samples.col(c).data();
      double* rc = r + c * n;
      for (Eigen::Index i = 0; i < n; ++i) rc[i] = (y[i] - d[i]) * w;
    } else {
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::complex<double> e = (scratch_.response(i, c) - data_.response(i, c)) * w;
        r[2 * (c * n + i)] = e.real();
        r[2 * (c * n + i) + 1] = e.imag();
      }
    }
  }
}

}  // namespace geardyn::detail
