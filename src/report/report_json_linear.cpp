// geardyn — the reports of the linear analyses and solver checks: modes, frf, compare, periodic
// (report_json.hpp), shared by the CLI and the Python module.
#include <algorithm>
#include <charconv>
#include <fstream>

#include "geardyn/columns.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/report_json.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

// The meshes of m with a rectangular stiffness variation, with their two levels.
std::vector<RectangularStiffness> rectangular_stiffnesses(const Model& m) {
  std::vector<RectangularStiffness> out;
  for (const Mesh& g : m.meshes)
    if (const auto* law = dynamic_cast<const GearMeshLaw*>(g.law.get()); law && law->rectangular()) {
      const auto lv = law->rectangular_levels();
      out.push_back({g.name, law->spec().contact_ratio, lv[0], lv[1], law->spec().stiffness});
    }
  return out;
}

// One mode of a modal analysis: index (1-based), frequency, rigid flag, damping, shapes.
nlohmann::json mode_json(const ModalAnalysis& a, Eigen::Index k) {
  return {{"index", k + 1},
          {"frequency_hz", a.frequency_hz[k]},
          {"omega_rad_s", a.omega_rad_s[k]},
          {"rigid_body", static_cast<bool>(a.rigid[static_cast<std::size_t>(k)])},
          {"damping_ratio", json_number(a.damping_ratio[k])},
          {"shape", json_vector(a.shapes.col(k))},
          {"shape_mass_normalized", json_vector(a.shapes_mass_normalized.col(k))},
          {"strain_energy_share", json_vector(a.strain_energy_share.col(k))}};
}

// {"name", "source"} of a model.
nlohmann::json name_source_json(const Model& m) { return {{"name", m.name}, {"source", m.source}}; }

// One quantity's error against the reference (NaN: null).
nlohmann::json error_metric_json(const ErrorMetric& e) {
  return {{"max_abs", json_number(e.max_abs)},
          {"relative", json_number(e.relative())},
          {"max_reference", json_number(e.max_ref)},
          {"t_at_max_s", json_number(e.t_at_max)}};
}

// compare_json of a linear model: CVODE and modal against exact.
nlohmann::json compare_linear_json(const CompareReport& r) {
  const SimulationSettings& s = r.model.simulation;
  const CompareAgainst &cvode = r.compared.at(0), &modal = r.compared.at(1);
  nlohmann::json j;
  j["model"] = name_source_json(r.model);
  j["grid"] = {{"t_end_s", s.t_end}, {"dt_s", s.dt}, {"samples", r.samples}};
  j["cvode"] = {{"rtol", s.rtol}, {"atol", s.atol}, {"steps", cvode.run.steps}};
  nlohmann::json q = nlohmann::json::object();
  for (const CompareQuantity& x : kCompareQuantities)
    q[x.name] = {{"unit", x.unit},
                 {"cvode", error_metric_json(cvode.whole_run.*x.field)},
                 {"modal", error_metric_json(modal.whole_run.*x.field)}};
  j["errors_vs_exact"] = q;
  j["modal_error_is"] = "the error of the classical (proportional) damping assumption";
  j["non_proportionality_index"] = json_number(r.non_proportionality_index);
  j["modal_damping_coupling"] = json_matrix(r.modal_damping_coupling);
  j["wall_time_s"] = {{r.reference.solver, r.reference.solve_seconds},
                      {cvode.run.solver, cvode.run.solve_seconds},
                      {modal.run.solver, modal.run.solve_seconds}};
  j["worst_cvode_relative_error"] = json_number(r.worst_relative);
  return j;
}

// A run's steps, events and grazes.
nlohmann::json compare_run_json(const CompareRun& run) {
  return {{"steps", run.steps}, {"events", run.events}, {"grazes", run.grazes}};
}

// compare_json of a model with contact laws: each solver against the reference.
nlohmann::json compare_events_json(const CompareReport& r) {
  const SimulationSettings& s = r.model.simulation;
  const std::string& ref = r.reference.solver;
  nlohmann::json j;
  j["model"] = name_source_json(r.model);
  j["grid"] = {{"t_end_s", s.t_end}, {"dt_s", s.dt}, {"samples", r.samples}};
  j["reference"] = ref;
  j["skipped"] = {{"solvers", r.skipped}, {"reason", r.skipped_reason}};
  j["tolerances"] = {{"rtol", s.rtol}, {"atol_rad", s.atol}};
  j["runs"][ref] = compare_run_json(r.reference);
  j["wall_time_s"][ref] = r.reference.solve_seconds;
  for (const CompareAgainst& a : r.compared) {
    const std::string& name = a.run.solver;
    j["runs"][name] = compare_run_json(a.run);
    j["wall_time_s"][name] = a.run.solve_seconds;
    nlohmann::json q = nlohmann::json::object();
    for (const CompareQuantity& x : kCompareQuantities)
      q[x.name] = {{"unit", x.unit},
                   {"whole_run", error_metric_json(a.whole_run.*x.field)},
                   {"before_first_event", error_metric_json(a.before_first_event.*x.field)}};
    j["errors_" + name + "_vs_" + ref] = q;
    j["events_" + name + "_vs_" + ref] = {{"count_difference", a.events.count_difference},
                                          {"paired", a.events.paired},
                                          {"largest_time_difference_s", json_number(a.events.largest_time_difference_s)}};
  }
  j["first_event_s"] = json_number(r.first_event_s);
  j["worst_relative_difference"] = json_number(r.worst_relative);
  return j;
}

// The rotor-state columns of a simulate CSV header: t_s, every theta_NAME_rad, every omega_NAME_rad_s.
std::vector<std::size_t> rotor_state_columns(const Model& m, const std::vector<std::string>& head, const std::string& path) {
  auto column = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw InputError(path + ":1: no column '" + name + "' (a simulate CSV of this model's rotors)");
    return static_cast<std::size_t>(it - head.begin());
  };
  std::vector<std::size_t> cols{column("t_s")};
  for (const ColumnKind& k : {kThetaColumn, kOmegaColumn})
    for (const Rotor& ro : m.rotors) cols.push_back(column(column_name(k, ro.name)));
  return cols;
}

// The fields `cols` of one CSV data line (line number `lineno` of `path`), appended to v.
void read_rotor_state_row(const std::string& line, const std::vector<std::string>& head, const std::vector<std::size_t>& cols,
                      const std::string& path, long lineno, std::vector<double>& v) {
  const std::vector<std::string> f = split_csv_line(line);
  if (f.size() != head.size())
    throw InputError(path + ":" + std::to_string(lineno) + ": " + std::to_string(f.size()) + " fields, the header has " +
                     std::to_string(head.size()));
  for (const std::size_t c : cols) {
    double x = 0.0;
    const auto res = std::from_chars(f[c].data(), f[c].data() + f[c].size(), x);
    if (res.ec != std::errc() || res.ptr != f[c].data() + f[c].size())
      throw InputError(path + ":" + std::to_string(lineno) + ": column '" + head[c] + "' = '" + f[c] + "' is not a number");
    v.push_back(x);
  }
}

}  // namespace

ModesReport modes_report(const Model& file_model, const std::string& contact, bool contact_given) {
  ModesReport r;
  r.contact = contact;
  r.state = parse_contact_state(contact);
  if (r.state == ContactState::Apart && !has_backlash(file_model))
    throw InputError("--contact " + contact + ": the model has no backlash mesh (every mesh is always in contact)");
  r.mesh_law = has_mesh_law(file_model);
  if (contact_given && !r.mesh_law)
    throw InputError("--contact " + contact + ": the model has no non-linear mesh (backlash or varying stiffness)");
  r.model = with_contact_state(file_model, r.state);
  r.mats = assemble(r.model);
  r.analysis = analyze_modes(r.model, r.mats);
  r.stiffness_variation = rectangular_stiffnesses(file_model);
  return r;
}

nlohmann::json modes_json(const ModesReport& r) {
  const Model& m = r.model;
  const ModalAnalysis& a = r.analysis;
  nlohmann::json j;
  j["model"] = {{"name", m.name}, {"description", m.description}, {"source", m.source}};
  j["damping"] = damping_text(m);
  if (r.mesh_law) {
    j["contact_state"] = r.contact;
    nlohmann::json ms = nlohmann::json::array();
    for (const RectangularStiffness& s : r.stiffness_variation)
      ms.push_back({{"mesh", s.mesh},
                    {"contact_ratio", s.contact_ratio},
                    {"stiffness_double_N_m", s.stiffness_double_N_m},
                    {"stiffness_single_N_m", s.stiffness_single_N_m},
                    {"stiffness_mean_N_m", s.stiffness_mean_N_m}});
    j["stiffness_variation"] = ms;
  }
  j["dofs"] = a.dofs;
  j["rigid_tolerance"] = kRigidTolerance;
  nlohmann::json modes = nlohmann::json::array();
  for (Eigen::Index k = 0; k < a.omega_rad_s.size(); ++k) modes.push_back(mode_json(a, k));
  j["modes"] = modes;
  j["elements"] = a.element_names;
  j["modal_damping_coupling"] = json_matrix(a.coupling);
  j["non_proportionality_index"] = json_number(a.non_proportionality_index);
  j["matrices"] = {{"M", json_matrix(r.mats.M)},
                   {"C", json_matrix(r.mats.C)},
                   {"K", json_matrix(r.mats.K)},
                   {"units", {{"M", "kg*m^2"}, {"C", "N*m*s/rad"}, {"K", "N*m/rad"}}}};
  return j;
}

FrfReport frf_report(const Model& file_model, const std::optional<std::string>& rotor, double f_min_hz, double f_max_hz,
                     int points) {
  FrfReport r;
  r.linearised = has_mesh_law(file_model);
  r.model = with_contact_state(file_model, ContactState::Drive);
  const Coordinates co = Coordinates::from_model(r.model);
  r.options.rotor = rotor ? r.model.rotor_index(*rotor) : 0;
  r.options.f_min_hz = f_min_hz;
  r.options.f_max_hz = f_max_hz;
  r.options.points = points;
  r.result = frequency_response(r.model, co, r.options);
  return r;
}

nlohmann::json frf_json(const FrfReport& rep) {
  const FrfResult& r = rep.result;
  nlohmann::json j;
  j["model"] = name_source_json(rep.model);
  j["damping"] = damping_text(rep.model);
  j["input_rotor"] = r.input_rotor;
  j["linearised_about"] = rep.linearised ? nlohmann::json("drive-flank contact at the mean stiffness (backlash, stiffness variation "
                                                          "and transmission error ignored)")
                                         : nlohmann::json(nullptr);
  j["frequency_hz"] = std::vector<double>(r.frequency_hz.data(), r.frequency_hz.data() + r.frequency_hz.size());
  nlohmann::json outs = nlohmann::json::array();
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    nlohmann::json o{{"name", r.outputs[k]}, {"unit", r.units[k]}};
    for (const auto& [name, h] : {std::pair<const char*, const Eigen::MatrixXcd*>{"direct", &r.direct}, {"modal", &r.modal}}) {
      nlohmann::json re = nlohmann::json::array(), im = nlohmann::json::array(), pk = nlohmann::json::array();
      for (Eigen::Index i = 0; i < h->rows(); ++i) {
        re.push_back(json_number((*h)(i, c).real()));
        im.push_back(json_number((*h)(i, c).imag()));
      }
      for (const FrfGridPeak& p : frf_grid_peaks(r, *h, c)) pk.push_back({{"frequency_hz", p.frequency_hz}, {"abs", p.abs}});
      o[name] = {{"real", re}, {"imag", im}, {"peaks", pk}};
    }
    outs.push_back(o);
  }
  j["outputs"] = outs;
  j["direct_method"] = "complex solve (K - w^2 M + i w C) with the full damping matrix, in scaled modal coordinates";
  j["modal_method"] = "classical modal damping: diagonal of PhiT*C*Phi";
  return j;
}

nlohmann::json compare_json(const CompareReport& r, double fail_above) {
  nlohmann::json j = r.with_events ? compare_events_json(r) : compare_linear_json(r);
  if (fail_above > 0.0) j["fail_above"] = {{"threshold", fail_above}, {"failed", compare_gate_failed(r, fail_above)}};
  return j;
}

Response read_rotor_states(const Model& m, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("--from-state = " + path + ": cannot open the file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty file (expected a simulate CSV)");
  const std::vector<std::string> head = split_csv_line(line);
  const std::vector<std::size_t> cols = rotor_state_columns(m, head, path);
  std::vector<double> v;
  long rows = 0, lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    read_rotor_state_row(line, head, cols, path, lineno, v);
    ++rows;
  }
  if (rows == 0) throw InputError(path + ": no rows");
  Response r;
  for (const Rotor& ro : m.rotors) r.rotors.push_back(ro.name);
  const Eigen::Index n = static_cast<Eigen::Index>(m.rotors.size()), w = 1 + 2 * n;
  r.t.resize(rows);
  r.theta.resize(rows, n);
  r.omega.resize(rows, n);
  for (Eigen::Index i = 0; i < rows; ++i) {
    r.t[i] = v[static_cast<std::size_t>(i * w)];
    for (Eigen::Index k = 0; k < n; ++k) {
      r.theta(i, k) = v[static_cast<std::size_t>(i * w + 1 + k)];
      r.omega(i, k) = v[static_cast<std::size_t>(i * w + 1 + n + k)];
    }
  }
  return r;
}

PeriodicReport periodic_report(const Model& m, const PeriodicOptions& o, const std::optional<std::string>& from_state) {
  PeriodicReport r;
  r.model = m;
  r.options = o;
  const Coordinates co = Coordinates::from_model(m);
  if (from_state) {
    const Response start = read_rotor_states(m, *from_state);
    if (o.period > 0.0) check_period(m, co, o.period);
    r.options.x0 = start_from_response(m, co, start, o.period > 0.0 ? o.period : excitation_period(m, co), &r.start_time_s);
  }
  r.orbit = find_periodic(m, co, r.options);
  r.extents = output_extents(m, co, r.orbit.orbit);
  return r;
}

nlohmann::json periodic_json(const PeriodicReport& r) {
  const Model& m = r.model;
  const PeriodicOrbit& orb = r.orbit;
  nlohmann::json j;
  j["model"] = name_source_json(m);
  j["damping"] = damping_text(hysteretic_at_excitation(m));
  j["period_s"] = orb.period_s;
  j["subharmonic"] = r.options.subharmonic;
  j["solver"] = solver_info(orb.solver).name;
  j["monodromy"] = orb.monodromy_method;
  nlohmann::json mu = nlohmann::json::array();
  for (Eigen::Index i = 0; i < orb.multipliers.size(); ++i)
    mu.push_back({json_number(orb.multipliers[i].real()), json_number(orb.multipliers[i].imag())});
  j["multipliers"] = mu;
  j["max_abs_multiplier"] = json_number(orb.max_abs_multiplier);
  j["stable"] = orb.stable;
  j["stability_tolerance"] = orb.stability_tolerance;
  nlohmann::json reg = nlohmann::json::object();
  for (std::size_t k = 0; k < m.meshes.size(); ++k) reg[m.meshes[k].name] = regime_name(orb.regime[k]);
  j["regime"] = reg;
  j["newton_iterations"] = orb.newton_iterations;
  j["residual"] = json_number(orb.residual);
  nlohmann::json outs = nlohmann::json::array();
  for (const OutputExtent& e : r.extents)
    outs.push_back({{"name", e.name}, {"unit", e.unit}, {"max", json_number(e.max)}, {"min", json_number(e.min)}, {"rms", json_number(e.rms)}});
  j["outputs"] = outs;
  j["start_time_s"] = r.start_time_s >= 0.0 ? nlohmann::json(r.start_time_s) : nlohmann::json(nullptr);
  return j;
}

}  // namespace geardyn
