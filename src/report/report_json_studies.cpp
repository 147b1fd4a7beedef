// The JSON of the studies (report_json.hpp): sweep, frc, damping, fit. Helpers of this file carry
// their study's name, so that a unity build can batch it with the other report_json files.
#include "geardyn/report_json.hpp"

#include <cmath>
#include <cstdio>

#include "geardyn/damping_report.hpp"
#include "geardyn/fit.hpp"
#include "geardyn/frc.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn {
namespace {

nlohmann::json studies_text_or_null(const std::string& s) { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); }

// Per metric with a value at some ok row: the first row with its largest value.
nlohmann::json sweep_argmax_json(const SweepResult& r, const SweepGrid& grid) {
  nlohmann::json best = nlohmann::json::object();
  for (std::size_t c = 0; c < r.metric_names.size(); ++c) {
    const SweepRow* arg = nullptr;
    for (const auto& row : r.rows)
      if (row.ok && !std::isnan(row.metrics[c]) && (!arg || row.metrics[c] > arg->metrics[c])) arg = &row;
    if (!arg) continue;
    nlohmann::json params = nlohmann::json::object();
    for (std::size_t k = 0; k < grid.keys.size(); ++k) params[grid.keys[k]] = grid.points[arg->point][k];
    best[r.metric_names[c]] = {{"point", arg->point}, {"value", arg->metrics[c]}, {"params", params}};
  }
  return best;
}

nlohmann::json frc_bifurcation_json(const FrcPoint& p) {
  return {{"type", p.type},
          {"param", json_number(p.params[0])},
          {"branch", p.branch},
          {"max_abs_multiplier", json_number(p.max_abs_multiplier)},
          {"refinement", json_number(p.refinement)}};
}

nlohmann::json frc_sweeps_json(const FrcResult& r) {
  nlohmann::json sweeps = nlohmann::json::object();
  for (const char* s : {"sweep_up", "sweep_down"}) {
    nlohmann::json jumps = nlohmann::json::array();
    for (const FrcJump& jp : r.jumps)
      if (jp.sweep == s)
        jumps.push_back({{"from", json_number(jp.from)},
                         {"to", json_number(jp.to)},
                         {"before", json_number(jp.before)},
                         {"after", json_number(jp.after)}});
    sweeps[s] = {{"jumps", jumps}};
  }
  return sweeps;
}

nlohmann::json damping_peaks_json(const DampingReport& r, const DampingAssumption& a) {
  const DampingAssumption& ref = r.assumptions.front();
  nlohmann::json peaks = nlohmann::json::array();
  for (std::size_t o = 0; o < r.outputs.size(); ++o)
    for (std::size_t m = 0; m < r.modes.size(); ++m) {
      const FrfPeak& p = a.peaks[o][m];
      const FrfPeak& q = ref.peaks[o][m];
      peaks.push_back({{"output", r.outputs[o]},
                       {"mode", r.modes[m]},
                       {"frequency_hz", json_number(p.frequency_hz)},
                       {"amplitude", json_number(p.amplitude)},
                       {"frequency_error", json_number(relative_error(p.frequency_hz, q.frequency_hz))},
                       {"amplitude_error", json_number(relative_error(p.amplitude, q.amplitude))}});
    }
  return peaks;
}

nlohmann::json damping_time_scenario_json(const DampingReport& r, const DampingAssumption& a) {
  if (!a.time_domain) return nullptr;
  const DampingAssumption& ref = r.assumptions.front();
  nlohmann::json loads = nlohmann::json::array();
  for (std::size_t o = 0; o < r.outputs.size(); ++o)
    loads.push_back({{"output", r.outputs[o]},
                     {"unit", r.load_units[o]},
                     {"peak", json_number(a.peak_load[o])},
                     {"peak_error", json_number(ref.time_domain ? relative_error(a.peak_load[o], ref.peak_load[o]) : NAN)},
                     {"response_error", json_number(a.response_error[o])}});
  return loads;
}

nlohmann::json damping_assumption_json(const DampingReport& r, const DampingAssumption& a) {
  nlohmann::json x;
  x["name"] = a.name;
  x["set"] = studies_text_or_null(a.set);
  x["description"] = a.description;
  nlohmann::json ratios = nlohmann::json::array();
  for (double z : a.ratios) ratios.push_back(json_number(z));
  x["damping_ratios"] = ratios;
  x["non_proportionality"] = json_number(a.non_proportionality);
  x["frf_peaks"] = damping_peaks_json(r, a);
  x["time_scenario"] = damping_time_scenario_json(r, a);
  x["note"] = studies_text_or_null(a.note);
  return x;
}

nlohmann::json fit_data_json(const Measurement& data) {
  const bool time = data.kind == MeasurementKind::TimeHistory;
  return {{"source", data.source},
          {"kind", time ? "time_history" : "frequency_response"},
          {"rows", data.rows()},
          {"grid_unit", time ? "s" : "Hz"},
          {"columns", data.columns}};
}

nlohmann::json fit_parameters_json(const FitResult& r) {
  nlohmann::json ps = nlohmann::json::array();
  for (const FitEstimate& e : r.parameters)
    ps.push_back({{"key", e.key},
                  {"unit", studies_text_or_null(e.unit)},
                  {"guess", e.guess},
                  {"estimate", e.value},
                  {"standard_error", json_number(e.standard_error)},
                  {"lower_95", json_number(e.lower95)},
                  {"upper_95", json_number(e.upper95)},
                  {"space", e.log_space ? "log" : "linear"},
                  {"identified", e.identified},
                  {"at_bound", e.at_bound}});
  return ps;
}

nlohmann::json fit_columns_json(const FitResult& r) {
  nlohmann::json cs = nlohmann::json::array();
  for (const FitColumn& c : r.columns)
    cs.push_back({{"name", c.name},
                  {"unit", c.unit},
                  {"sigma", c.sigma},
                  {"sigma_from", c.sigma_given ? "--sigma" : "rms"},
                  {"rms_measured", c.rms_measured},
                  {"rms_residual", c.rms_residual}});
  return cs;
}

}  // namespace

nlohmann::json sweep_json(const SweepResult& r, const SweepGrid& grid, const SweepOptions& o, const std::string& model_path,
                          const std::string& output) {
  nlohmann::json j;
  j["id"] = r.id;
  j["model"] = model_path;
  j["points_total"] = r.total_points;
  j["points_run"] = r.rows.size();
  j["points_ok"] = r.rows.size() - r.failures;
  j["points_failed"] = r.failures;
  j["points_resumed"] = r.resumed_points;
  j["journal"] = studies_text_or_null(o.journal);
  j["shard"] = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
  j["threads"] = r.threads;
  j["wall_seconds"] = r.wall_seconds;
  j["points_per_second"] = r.wall_seconds > 0 ? static_cast<double>(r.rows.size()) / r.wall_seconds : 0.0;
  j["output"] = studies_text_or_null(output);
  nlohmann::json fails = nlohmann::json::array();
  for (const auto& row : r.rows)
    if (!row.ok) fails.push_back({{"point", row.point}, {"message", row.message}});
  j["failures"] = fails;
  j["argmax"] = sweep_argmax_json(r, grid);
  return j;
}

nlohmann::json frc_point_json(const FrcResult& r, const FrcPoint& p) {
  nlohmann::json j;
  j["kind"] = p.kind;
  nlohmann::json params = nlohmann::json::object();
  for (std::size_t k = 0; k < r.parameters.size() && k < p.params.size(); ++k) params[r.parameters[k].key] = json_number(p.params[k]);
  j["params"] = params;
  j["branch"] = p.branch >= 0 ? nlohmann::json(p.branch) : nlohmann::json(nullptr);
  j["stable"] = p.stable;
  j["max_abs_multiplier"] = json_number(p.max_abs_multiplier);
  j["period_multiple"] = p.period_multiple;
  j["settled"] = p.settled;
  nlohmann::json outs = nlohmann::json::array();
  for (const OutputExtent& e : p.outputs)
    outs.push_back({{"name", e.name}, {"unit", e.unit}, {"max", json_number(e.max)}, {"min", json_number(e.min)}, {"rms", json_number(e.rms)}});
  j["outputs"] = outs;
  nlohmann::json reg = nlohmann::json::object();
  for (std::size_t k = 0; k < r.meshes.size() && k < p.regime.size(); ++k) reg[r.meshes[k]] = regime_name(p.regime[k]);
  j["regime"] = reg;
  if (!p.poincare.empty()) j["poincare"] = p.poincare;
  return j;
}

nlohmann::json frc_json(const FrcResult& r, const std::string& model_path, const std::string& output) {
  nlohmann::json j;
  j["model"] = model_path;
  nlohmann::json params = nlohmann::json::array();
  for (const FrcParameter& p : r.parameters)
    params.push_back({{"key", p.key}, {"unit", p.unit}, {"from", json_number(p.from)}, {"to", json_number(p.to)}, {"points", p.points}});
  j["parameters"] = params;
  j["monodromy"] = r.monodromy_method;
  j["branches"] = r.branches;
  nlohmann::json pts = nlohmann::json::array(), bif = nlohmann::json::array();
  for (const FrcPoint& p : r.points) {
    if (p.kind == "bifurcation") bif.push_back(frc_bifurcation_json(p));
    else pts.push_back(frc_point_json(r, p));
  }
  j["points"] = pts;
  j["bifurcations"] = bif;
  j["sweeps"] = frc_sweeps_json(r);
  j["output_measured"] = r.output;
  j["notes"] = r.notes;
  j["output"] = studies_text_or_null(output);
  return j;
}

nlohmann::json damping_report_json(const DampingReport& r, const std::string& output) {
  nlohmann::json j;
  j["model"] = {{"name", r.model_name}, {"source", r.source}};
  j["input_rotor"] = r.input_rotor;
  j["t_end_s"] = r.t_end_s;
  j["seconds"] = r.seconds;
  nlohmann::json outs = nlohmann::json::array(), modes = nlohmann::json::array();
  for (std::size_t o = 0; o < r.outputs.size(); ++o)
    outs.push_back({{"name", r.outputs[o]}, {"frf_unit", r.frf_units[o]}, {"load_unit", r.load_units[o]}});
  for (std::size_t m = 0; m < r.modes.size(); ++m) modes.push_back({{"mode", r.modes[m]}, {"frequency_hz", r.mode_hz[m]}});
  j["outputs"] = outs;
  j["elastic_modes"] = modes;
  nlohmann::json as = nlohmann::json::array();
  for (const DampingAssumption& a : r.assumptions) as.push_back(damping_assumption_json(r, a));
  j["assumptions"] = as;
  j["notes"] = r.notes;
  j["output"] = studies_text_or_null(output);
  return j;
}

std::string fit_covariance_text(const FitResult& r) {
  char b[160];
  if (r.covariance_scaled)
    std::snprintf(b, sizeof b, "(J^T J)^-1 scaled by the reduced chi2 = RSS/(N-p) = %.6g (not every column has an explicit --sigma)",
                  r.reduced_chi2);
  else std::snprintf(b, sizeof b, "(J^T J)^-1, not scaled: every column has an explicit --sigma (reduced chi2 = %.6g)", r.reduced_chi2);
  return b;
}

std::string fit_intervals_text() {
  return "95 % intervals: estimate +- 1.96 SE; log-space values: exp(log x +- 1.96 SE(log x)), SE(x) = x SE(log x) (delta method)";
}

std::string overrides_text(const std::vector<Override>& overrides) {
  std::string s;
  for (const Override& x : overrides) s += (s.empty() ? "" : " ") + x.key + "=" + x.value;
  return s;
}

nlohmann::json fit_json(const Model& m, const Measurement& data, const FitResult& r, const std::string& output) {
  nlohmann::json j;
  j["model"] = {{"name", m.name}, {"source", m.source}};
  j["data"] = fit_data_json(data);
  j["method"] = "Levenberg-Marquardt (Ceres Solver), Jacobian by forward differences in the fitted space";
  j["converged"] = r.converged;
  j["termination"] = r.termination;
  j["iterations"] = r.iterations;
  j["residual_evaluations"] = r.residual_evaluations;
  j["jacobian_evaluations"] = r.jacobian_evaluations;
  j["model_solves"] = r.model_solves;
  j["seconds"] = r.seconds;
  j["parameters"] = fit_parameters_json(r);
  j["columns"] = fit_columns_json(r);
  j["residuals"] = r.residuals;
  j["rss"] = json_number(r.rss);
  j["rss_at_guess"] = json_number(r.rss_initial);
  j["rms_weighted"] = json_number(r.rms_weighted);
  j["reduced_chi2"] = json_number(r.reduced_chi2);
  j["covariance_scaled"] = r.covariance_scaled;
  j["covariance"] = fit_covariance_text(r);
  j["intervals"] = fit_intervals_text();
  j["aic"] = json_number(r.aic);
  j["notes"] = r.notes;
  j["output"] = studies_text_or_null(output);
  return j;
}

nlohmann::json fit_comparison_json(const Model& m, const Measurement& data, const std::vector<DampingModelFit>& fits) {
  nlohmann::json j;
  j["model"] = {{"name", m.name}, {"source", m.source}};
  nlohmann::json arr = nlohmann::json::array();
  for (const DampingModelFit& f : fits) {
    nlohmann::json x = f.fitted ? fit_json(m, data, f.result, "") : nlohmann::json::object();
    x["damping_model"] = f.name;
    x["set"] = overrides_text(f.overrides);
    x["fitted"] = f.fitted;
    x["message"] = f.fitted ? nlohmann::json(nullptr) : nlohmann::json(f.message);
    x.erase("model");
    x.erase("output");
    arr.push_back(x);
  }
  j["models"] = arr;
  const int best = lowest_aic_fit(fits);
  j["lowest_aic"] = best < 0 ? nlohmann::json(nullptr) : nlohmann::json(fits[static_cast<std::size_t>(best)].name);
  return j;
}

}  // namespace geardyn
