// geardyn — solvers against each other on the same grid (see compare.hpp).
#include "geardyn/compare.hpp"

#include <algorithm>
#include <cmath>

#include "geardyn/coordinates.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {
namespace {

CompareRun compare_run(SolverKind kind, const Response& r) {
  return {solver_info(kind).name, r.stats.steps, r.stats.events, r.stats.grazes, r.solve_seconds};
}

// The largest relative error over the compared quantities (NaN ones, e.g. no shaft, left out).
double worst_relative_error(const ResponseErrors& e, double worst) {
  for (const CompareQuantity& q : kCompareQuantities) worst = std::max(worst, (e.*q.field).relative());
  return worst;
}

// The first `n` output samples of r (errors over an initial window).
Response compare_first_samples(const Response& r, Eigen::Index n) {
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

// Time of the first event (not a graze) of r, or `t` if earlier or none.
double first_event_before(const Response& r, double t) {
  for (const ModeEvent& ev : r.events)
    if (!ev.graze) return std::min(t, ev.t);
  return t;
}

// The linear comparison: exact, CVODE and modal superposition, against exact.
CompareReport compare_linear(const Model& m, const Coordinates& co, const ModalAnalysis& modes) {
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  auto run_solver = [&](SolverKind k) { return make_solver(k)->solve(m, co, req); };
  const Response exact = run_solver(SolverKind::Exact);
  const Response cvode = run_solver(SolverKind::Cvode);
  const Response modal = run_solver(SolverKind::Modal);
  CompareReport rep;
  rep.model = m;
  rep.samples = exact.t.size();
  rep.reference = compare_run(SolverKind::Exact, exact);
  for (const auto& [kind, r] : {std::pair<SolverKind, const Response*>{SolverKind::Cvode, &cvode}, {SolverKind::Modal, &modal}}) {
    CompareAgainst a;
    a.run = compare_run(kind, *r);
    a.whole_run = a.before_first_event = compare_responses(*r, exact);
    rep.compared.push_back(a);
  }
  rep.worst_relative = worst_relative_error(rep.compared[0].whole_run, 0.0);
  rep.non_proportionality_index = modes.non_proportionality_index;
  rep.modal_damping_coupling = modes.coupling;
  return rep;
}

// What the model with contact laws skips and why, from its first such element `el`.
void describe_skipped(CompareReport& rep, const Element& el, bool exact_ok) {
  if (exact_ok) {
    rep.skipped = {"modal"};
    rep.skipped_reason = el.label() + " has a " + el.law->name() + " law; modal represents linear laws only";
  } else {
    rep.skipped = {"exact", "modal"};
    rep.skipped_reason = el.label() + " has a " + el.law->name() + " law that " + piecewise_affine_reason(*el.law) +
                         "; exact and modal represent linear and piecewise-affine laws only";
  }
}

// A model with contact laws (compare.hpp): exact (or CVODE) against CVODE and ARKODE (or ARKODE).
CompareReport compare_with_events(const Model& m, const Coordinates& co, const Element& el) {
  const SolveRequest req = SolveRequest::make(m, co, m.simulation);
  const bool exact_ok = can_solve(SolverKind::Exact, co);
  const SolverKind ref_kind = exact_ok ? SolverKind::Exact : SolverKind::Cvode;
  const std::vector<SolverKind> others = exact_ok ? std::vector<SolverKind>{SolverKind::Cvode, SolverKind::Arkode}
                                                  : std::vector<SolverKind>{SolverKind::Arkode};
  const Response ref = make_solver(ref_kind)->solve(m, co, req);
  std::vector<Response> runs;
  for (SolverKind k : others) runs.push_back(make_solver(k)->solve(m, co, req));
  CompareReport rep;
  rep.model = m;
  rep.with_events = true;
  rep.samples = ref.t.size();
  rep.reference = compare_run(ref_kind, ref);
  describe_skipped(rep, el, exact_ok);
  rep.first_event_s = first_event_before(ref, m.simulation.t_end);
  for (const Response& r : runs) rep.first_event_s = first_event_before(r, rep.first_event_s);
  Eigen::Index n_before = 0;
  while (n_before < ref.t.size() && ref.t[n_before] < rep.first_event_s) ++n_before;
  const bool window = n_before > 1 && n_before < ref.t.size();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    CompareAgainst a;
    a.run = compare_run(others[i], runs[i]);
    a.whole_run = compare_responses(runs[i], ref);
    a.before_first_event = window ? compare_responses(compare_first_samples(runs[i], n_before), compare_first_samples(ref, n_before))
                                  : a.whole_run;
    a.events = pair_events(runs[i], ref);
    rep.worst_relative = worst_relative_error(a.whole_run, rep.worst_relative);
    rep.compared.push_back(a);
  }
  return rep;
}

}  // namespace

EventPairing pair_events(const Response& run, const Response& ref) {
  std::vector<double> ta, tr;
  for (const ModeEvent& e : run.events)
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

CompareReport run_compare(const Model& m) {
  const Matrices mats = assemble(m);
  const ModalAnalysis modes = analyze_modes(m, mats);
  const Coordinates co = Coordinates::from(m, mats, modes);
  // exact and modal represent linear laws only: a model with another law compares CVODE and ARKODE.
  const Element* el = first_element_with_events(co);
  if (!el) el = first_nonlinear_element(co);
  return el ? compare_with_events(m, co, *el) : compare_linear(m, co, modes);
}

void check_fail_above(double gate) {
  if (!(std::isfinite(gate) && gate > 0.0)) throw InputError("--fail-above must be finite and > 0, got " + std::to_string(gate));
}

bool compare_gate_failed(const CompareReport& r, double fail_above) {
  return fail_above > 0.0 && !(r.worst_relative <= fail_above);
}

}  // namespace geardyn
