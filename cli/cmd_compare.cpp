// geardyn compare — exact, CVODE and modal superposition on the same grid; errors against exact.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/solver.hpp"

namespace geardyn::cli {
namespace {

struct Row {
  const char* quantity;
  const char* unit;
  ErrorMetric ResponseErrors::*field;
};

const Row kRows[] = {
    {"mesh_deflection", "m", &ResponseErrors::mesh_deflection},
    {"mesh_force", "N", &ResponseErrors::mesh_force},
    {"shaft_torque", "N*m", &ResponseErrors::shaft_torque},
    {"rotor_speed", "rad/s", &ResponseErrors::omega},
};

nlohmann::json metric_json(const ErrorMetric& e) {
  return {{"max_abs", number(e.max_abs)}, {"relative", number(e.relative())}, {"max_reference", number(e.max_ref)},
          {"t_at_max_s", number(e.t_at_max)}};
}

// The first `n` output samples of r (errors over an initial window).
Response first_samples(const Response& r, Eigen::Index n) {
  Response h = r;
  h.t = r.t.head(n);
  h.theta = r.theta.topRows(n);
  h.omega = r.omega.topRows(n);
  h.mesh_deflection = r.mesh_deflection.topRows(n);
  h.mesh_force = r.mesh_force.topRows(n);
  h.shaft_torque = r.shaft_torque.topRows(n);
  h.ground_torque = r.ground_torque.topRows(n);
  h.law_outputs = r.law_outputs.topRows(n);
  return h;
}

// Events of two runs paired in time order (grazes left out): how many each has and the largest
// |Δt| over the pairs.
struct EventPairing {
  long count_difference = 0;
  long paired = 0;
  double largest_time_difference_s = 0.0;
};

EventPairing pair_events(const Response& a, const Response& ref) {
  std::vector<double> ta, tr;
  for (const ModeEvent& e : a.events)
    if (!e.graze) ta.push_back(e.t);
  for (const ModeEvent& e : ref.events)
    if (!e.graze) tr.push_back(e.t);
  EventPairing p;
  p.count_difference = static_cast<long>(ta.size()) - static_cast<long>(tr.size());
  p.paired = static_cast<long>(std::min(ta.size(), tr.size()));
  for (long i = 0; i < p.paired; ++i)
    p.largest_time_difference_s = std::max(p.largest_time_difference_s, std::abs(ta[i] - tr[i]));
  return p;
}

// A model with contact laws (backlash, rectangular stiffness). Piecewise-affine laws: exact (events
// on the exact flow) is the reference and CVODE and ARKODE are compared with it; otherwise CVODE
// is, against ARKODE. Over the whole run and up to the first event (before it every solver
// integrates the same smooth system; after it impacts amplify every difference), with the events
// paired in time order.
int compare_with_events(const Model& m, const Coordinates& co, const Element& el, double gate, bool json) {
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const std::string affine = piecewise_affine_reason(*el.law);
  bool exact_ok = true;
  for (const Element& e : co.elems)
    if (!e.law->is_linear() && !piecewise_affine_reason(*e.law).empty()) exact_ok = false;
  const SolverKind ref_kind = exact_ok ? SolverKind::Exact : SolverKind::Cvode;
  const std::vector<SolverKind> others = exact_ok ? std::vector<SolverKind>{SolverKind::Cvode, SolverKind::Arkode}
                                                  : std::vector<SolverKind>{SolverKind::Arkode};
  const std::string ref_name = solver_info(ref_kind).name;
  const Response ref = make_solver(ref_kind)->solve(m, co, req);
  std::vector<Response> runs;
  for (SolverKind k : others) runs.push_back(make_solver(k)->solve(m, co, req));
  double t_first = m.simulation.t_end;
  auto first_event = [&](const Response& r) {
    for (const ModeEvent& ev : r.events)
      if (!ev.graze) {
        t_first = std::min(t_first, ev.t);
        break;
      }
  };
  first_event(ref);
  for (const Response& r : runs) first_event(r);
  Eigen::Index n_before = 0;
  while (n_before < ref.t.size() && ref.t[n_before] < t_first) ++n_before;
  const bool window = n_before > 1 && n_before < ref.t.size();
  double worst = 0.0;
  std::vector<ResponseErrors> whole, before;
  std::vector<EventPairing> pairs;
  for (const Response& r : runs) {
    whole.push_back(compare_responses(r, ref));
    before.push_back(window ? compare_responses(first_samples(r, n_before), first_samples(ref, n_before)) : whole.back());
    pairs.push_back(pair_events(r, ref));
    for (const Row& row : kRows) worst = std::max(worst, (whole.back().*row.field).relative());
  }
  const bool gate_failed = gate > 0.0 && !(worst <= gate);
  const std::string why = exact_ok ? el.label() + " has a " + el.law->name() + " law; modal represents linear laws only"
                                   : el.label() + " has a " + el.law->name() + " law that " + affine +
                                         "; exact and modal represent linear and piecewise-affine laws only";
  const std::vector<std::string> skipped = exact_ok ? std::vector<std::string>{"modal"} : std::vector<std::string>{"exact", "modal"};
  if (json) {
    nlohmann::json j;
    j["model"] = {{"name", m.name}, {"source", m.source}};
    j["grid"] = {{"t_end_s", m.simulation.t_end}, {"dt_s", m.simulation.dt}, {"samples", ref.t.size()}};
    j["reference"] = ref_name;
    j["skipped"] = {{"solvers", skipped}, {"reason", why}};
    j["tolerances"] = {{"rtol", m.simulation.rtol}, {"atol_rad", m.simulation.atol}};
    j["runs"][ref_name] = {{"steps", ref.stats.steps}, {"events", ref.stats.events}, {"grazes", ref.stats.grazes}};
    j["wall_time_s"][ref_name] = ref.solve_seconds;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::string name = solver_info(others[i]).name;
      j["runs"][name] = {{"steps", runs[i].stats.steps}, {"events", runs[i].stats.events}, {"grazes", runs[i].stats.grazes}};
      j["wall_time_s"][name] = runs[i].solve_seconds;
      nlohmann::json q = nlohmann::json::object();
      for (const Row& r : kRows)
        q[r.quantity] = {{"unit", r.unit}, {"whole_run", metric_json(whole[i].*r.field)}, {"before_first_event", metric_json(before[i].*r.field)}};
      j["errors_" + name + "_vs_" + ref_name] = q;
      j["events_" + name + "_vs_" + ref_name] = {{"count_difference", pairs[i].count_difference},
                                                 {"paired", pairs[i].paired},
                                                 {"largest_time_difference_s", number(pairs[i].largest_time_difference_s)}};
    }
    j["first_event_s"] = number(t_first);
    j["worst_relative_difference"] = number(worst);
    if (gate > 0.0) j["fail_above"] = {{"threshold", gate}, {"failed", gate_failed}};
    print_json(j);
  } else {
    std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
    std::string list;
    for (const std::string& x : skipped) list += (list.empty() ? "" : " and ") + x;
    std::printf("%s skipped: %s.\nreference: %s; compared:", list.c_str(), why.c_str(), ref_name.c_str());
    for (SolverKind k : others) std::printf(" %s", solver_info(k).name);
    std::printf(" (rtol = %g, atol = %g rad)\nfirst contact event at t = %.9g s\n", m.simulation.rtol, m.simulation.atol, t_first);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const char* name = solver_info(others[i]).name;
      std::printf("\n%s against %s (relative = max |difference| / max |%s|):\n", name, ref_name.c_str(), ref_name.c_str());
      std::printf("%-16s %-6s %13s %13s %15s %15s\n", "quantity", "unit", "whole_abs", "whole_rel", "before_ev_abs", "before_ev_rel");
      for (const Row& r : kRows) {
        const ErrorMetric &a = whole[i].*r.field, &b = before[i].*r.field;
        std::printf("%-16s %-6s %13.3e %13.3e %15.3e %15.3e\n", r.quantity, r.unit, a.max_abs, a.relative(), b.max_abs, b.relative());
      }
      std::printf("events: %s %ld (%ld grazes, %ld steps), %s %ld; paired in time order: %ld, largest time difference %.3e s\n", name,
                  runs[i].stats.events, runs[i].stats.grazes, runs[i].stats.steps, ref_name.c_str(), ref.stats.events, pairs[i].paired,
                  pairs[i].largest_time_difference_s);
    }
    std::printf("\nimpacts amplify differences: after the first event compare the event statistics as well as the samples\n");
    std::printf("wall time: %s %.1f ms", ref_name.c_str(), ref.solve_seconds * 1e3);
    for (std::size_t i = 0; i < runs.size(); ++i) std::printf(", %s %.1f ms", solver_info(others[i]).name, runs[i].solve_seconds * 1e3);
    std::printf("\n");
    if (gate > 0.0)
      std::printf("regression gate --fail-above %g: worst relative difference %.3e -> %s\n", gate, worst, gate_failed ? "FAILED" : "ok");
  }
  return gate_failed ? static_cast<int>(kGateFailed) : 0;
}

}  // namespace

int cmd_compare(const Args& args) {
  return run("compare", [&] {
    po::options_description opts("geardyn compare options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("t-end", po::value<std::string>(), "end time, s or with a unit (default: [simulation] t_end)")
        ("dt", po::value<std::string>(), "output step, s or with a unit (default: [simulation] dt)")
        ("rtol", po::value<std::string>(), "CVODE relative tolerance (default: [simulation] rtol)")
        ("atol", po::value<std::string>(), "CVODE absolute tolerance on modal coordinates, rad (default: [simulation] atol)")
        ("fail-above", po::value<double>(),
         "regression gate: exit status 3 if any relative error of CVODE against exact exceeds this")
        ("json", "print one JSON object instead of the table");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn compare [MODEL.toml] [--t-end T] [--dt DT] [--rtol R] [--atol A] [--fail-above X] "
                    "[--json] [--set KEY=VALUE ...]\n\n"
                    "Runs the exact LTI solver (the reference), CVODE and modal superposition (classical damping) on\n"
                    "the same output grid and reports each one's error against exact. Relative error = max |error| over\n"
                    "the grid and columns / max |exact|. For a model with contact laws (backlash, rectangular stiffness)\n"
                    "exact (events on the exact flow) is the reference and CVODE and ARKODE are compared with it, events\n"
                    "paired in time order; modal cannot run it (nor exact a non-affine law: then CVODE is the reference).",
                    opts, pos, vm))
      return 0;
    // The shortcuts go through the model file's validation (a bad --dt is reported like a bad dt).
    const Model m = load_model(vm, {{"t-end", "t_end"}, {"dt", "dt"}, {"rtol", "rtol"}, {"atol", "atol"}});
    double gate = 0.0;
    if (vm.count("fail-above")) {
      gate = vm["fail-above"].as<double>();
      if (!(std::isfinite(gate) && gate > 0.0)) throw InputError("--fail-above must be finite and > 0, got " + std::to_string(gate));
    }
    const Matrices mats = assemble(m);
    const ModalAnalysis modes = analyze_modes(m, mats);
    const Coordinates co = Coordinates::from(m, mats, modes);
    // exact and modal represent linear laws only: a model with another law compares CVODE and ARKODE.
    const Element* el = first_element_with_events(co);
    if (!el) el = first_nonlinear_element(co);
    if (el) return compare_with_events(m, co, *el, gate, vm.count("json") > 0);

    const SolveRequest req = SolveRequest::make(m, co, m.simulation);
    auto run_solver = [&](SolverKind k) { return make_solver(k)->solve(m, co, req); };
    const Response exact = run_solver(SolverKind::Exact);
    const Response cvode = run_solver(SolverKind::Cvode);
    const Response modal = run_solver(SolverKind::Modal);
    const ResponseErrors ec = compare_responses(cvode, exact), em = compare_responses(modal, exact);

    double worst_cvode = 0.0;
    for (const Row& r : kRows) worst_cvode = std::max(worst_cvode, (ec.*r.field).relative());
    const bool gate_failed = gate > 0.0 && !(worst_cvode <= gate);

    if (vm.count("json")) {
      nlohmann::json j;
      j["model"] = {{"name", m.name}, {"source", m.source}};
      j["grid"] = {{"t_end_s", m.simulation.t_end}, {"dt_s", m.simulation.dt}, {"samples", exact.t.size()}};
      j["cvode"] = {{"rtol", m.simulation.rtol}, {"atol", m.simulation.atol}, {"steps", cvode.stats.steps}};
      nlohmann::json q = nlohmann::json::object();
      for (const Row& r : kRows)
        q[r.quantity] = {{"unit", r.unit}, {"cvode", metric_json(ec.*r.field)}, {"modal", metric_json(em.*r.field)}};
      j["errors_vs_exact"] = q;
      j["modal_error_is"] = "the error of the classical (proportional) damping assumption";
      j["non_proportionality_index"] = number(modes.non_proportionality_index);
      nlohmann::json coupling = nlohmann::json::array();
      for (Eigen::Index i = 0; i < modes.coupling.rows(); ++i) {
        nlohmann::json row = nlohmann::json::array();
        for (Eigen::Index k = 0; k < modes.coupling.cols(); ++k) row.push_back(number(modes.coupling(i, k)));
        coupling.push_back(row);
      }
      j["modal_damping_coupling"] = coupling;
      j["wall_time_s"] = {{"exact", exact.solve_seconds}, {"cvode", cvode.solve_seconds}, {"modal", modal.solve_seconds}};
      j["worst_cvode_relative_error"] = number(worst_cvode);
      if (gate > 0.0) j["fail_above"] = {{"threshold", gate}, {"failed", gate_failed}};
      print_json(j);
    } else {
      std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
      std::printf("grid: 0..%g s, dt = %g s (%ld samples); CVODE rtol = %g, atol = %g rad\n", m.simulation.t_end,
                  m.simulation.dt, static_cast<long>(exact.t.size()), m.simulation.rtol, m.simulation.atol);
      std::printf("\nerror against the exact solution (relative = max |error| / max |exact|):\n");
      std::printf("%-16s %-6s %13s %13s %13s %13s\n", "quantity", "unit", "cvode_abs", "cvode_rel", "modal_abs", "modal_rel");
      for (const Row& r : kRows) {
        const ErrorMetric &a = ec.*r.field, &b = em.*r.field;
        std::printf("%-16s %-6s %13.3e %13.3e %13.3e %13.3e\n", r.quantity, r.unit, a.max_abs, a.relative(), b.max_abs,
                    b.relative());
      }
      std::printf("\nmodal error = the error of the classical (proportional) damping assumption\n");
      std::printf("non-proportionality index (largest off-diagonal modal damping coupling): %.6g\n",
                  modes.non_proportionality_index);
      std::printf("\nwall time of each solve: exact %.3f ms (with peak location), cvode %.1f ms (%ld steps), modal %.3f ms\n",
                  exact.solve_seconds * 1e3, cvode.solve_seconds * 1e3, cvode.stats.steps, modal.solve_seconds * 1e3);
      if (gate > 0.0)
        std::printf("regression gate --fail-above %g: worst CVODE relative error %.3e -> %s\n", gate, worst_cvode,
                    gate_failed ? "FAILED" : "ok");
    }
    return gate_failed ? static_cast<int>(kGateFailed) : 0;
  });
}

}  // namespace geardyn::cli
