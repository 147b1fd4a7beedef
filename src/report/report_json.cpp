#include "geardyn/report_json.hpp"

#include <cmath>

#include "geardyn/damping.hpp"
#include "geardyn/settings.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json json_vector(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(json_number(v[i]));
  return a;
}

nlohmann::json json_matrix(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(json_vector(m.row(i).transpose()));
  return rows;
}

std::string damping_text(const Model& m) {
  return m.damping_model ? m.damping_model->describe() : std::string("elements: the element dampers");
}

nlohmann::json solver_stats_json(const SolverStats& s) {
  return {{"steps", s.steps},
          {"rhs_evals", s.rhs_evals},
          {"jac_evals", s.jac_evals},
          {"lin_setups", s.lin_setups},
          {"err_test_fails", s.err_test_fails},
          {"nonlin_iters", s.nonlin_iters},
          {"nonlin_conv_fails", s.nonlin_conv_fails},
          {"restarts", s.restarts},
          {"events", s.events},
          {"switch_stops", s.switch_stops},
          {"grazes", s.grazes},
          {"root_returns", s.root_returns},
          {"root_evals", s.root_evals},
          {"stop_times_s", s.stop_times},
          {"matrix_exponentials", s.matrix_exponentials}};
}

nlohmann::json contact_stats_json(const ContactStats& c) {
  return {{"separations", c.separations},
          {"impacts", c.impacts},
          {"back_side_impacts", c.back_side_impacts},
          {"time_fraction_apart", json_number(c.time_fraction_apart)},
          {"max_impact_speed_m_s", json_number(c.max_impact_speed_m_s)},
          {"events", c.events},
          {"stiffness_switches", c.stiffness_switches},
          {"grazes", c.grazes}};
}

nlohmann::json signal_summary_json(const SignalSummary& s, bool mesh) {
  nlohmann::json segs = nlohmann::json::array();
  for (const auto& g : s.segments) {
    nlohmann::json j = {{"t0_s", g.t0},
                        {"t1_s", g.t1},
                        {"max", json_number(g.max)},
                        {"t_max_s", json_number(g.t_max)},
                        {"min", json_number(g.min)},
                        {"t_min_s", json_number(g.t_min)},
                        {"mean", json_number(g.mean)},
                        {"rms", json_number(g.rms)}};
    if (mesh) {
      j["quasi_static_max_abs"] = json_number(g.quasi_static_max_abs);
      j["dynamic_factor"] = json_number(g.dynamic_factor);
      if (s.has_contact) j["contact"] = contact_stats_json(g.contact);
    }
    segs.push_back(j);
  }
  nlohmann::json j = {{"name", s.name}, {"unit", s.unit}, {"segments", segs}};
  if (mesh && s.has_contact) j["contact"] = contact_stats_json(s.contact);
  else if (mesh)
    j["contact_loss"] = {{"sign_changes", s.sign_changes}, {"first_sign_change_s", json_number(s.first_sign_change)}};
  return j;
}

nlohmann::json summary_json(const Summary& s) {
  nlohmann::json meshes = nlohmann::json::array(), shafts = nlohmann::json::array();
  for (const auto& g : s.meshes) meshes.push_back(signal_summary_json(g, true));
  for (const auto& g : s.shafts) shafts.push_back(signal_summary_json(g, false));
  return {{"meshes", meshes}, {"shafts", shafts}};
}

nlohmann::json simulate_json(const Model& m, const Response& r, const Summary& sum) {
  const SolverInfo& solver = solver_info(m.simulation.solver);
  nlohmann::json j;
  j["model"] = {{"name", m.name}, {"source", m.source}};
  j["damping"] = damping_text(m);
  j["solver"] = r.solver;
  j["grid"] = {{"t_end_s", m.simulation.t_end}, {"dt_s", m.simulation.dt}, {"samples", r.t.size()}};
  if (solver.capabilities.adaptive)
    j["tolerances"] = {{"rtol", m.simulation.rtol},
                       {"atol_rad", m.simulation.atol},
                       {"method", solver.kind == SolverKind::Arkode ? std::string("esdirk547")
                                                                     : std::string(cvode_method_name(m.simulation.method))}};
  j["breakpoints_s"] = r.breakpoints;
  j["statistics"] = solver_stats_json(r.stats);
  j["solve_seconds"] = r.solve_seconds;
  j["us_per_step"] = r.stats.steps > 0 ? nlohmann::json(1e6 * r.solve_seconds / static_cast<double>(r.stats.steps))
                                       : nlohmann::json(nullptr);
  j["summary"] = summary_json(sum);
  return j;
}

}  // namespace geardyn
