// geardyn compare — exact, CVODE and modal superposition on the same grid; errors against exact.
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/compare.hpp"
#include "geardyn/error.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn::cli {
namespace {

void print_compare_gate(const CompareReport& r, double gate, const char* what) {
  if (gate > 0.0)
    std::printf("regression gate --fail-above %g: worst %s %.3e -> %s\n", gate, what, r.worst_relative,
                compare_gate_failed(r, gate) ? "FAILED" : "ok");
}

// A linear model: CVODE and modal against exact.
void print_compare_linear(const CompareReport& r, double gate) {
  const Model& m = r.model;
  const CompareAgainst &cvode = r.compared.at(0), &modal = r.compared.at(1);
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  std::printf("grid: 0..%g s, dt = %g s (%ld samples); CVODE rtol = %g, atol = %g rad\n", m.simulation.t_end, m.simulation.dt,
              static_cast<long>(r.samples), m.simulation.rtol, m.simulation.atol);
  std::printf("\nerror against the exact solution (relative = max |error| / max |exact|):\n");
  std::printf("%-16s %-6s %13s %13s %13s %13s\n", "quantity", "unit", "cvode_abs", "cvode_rel", "modal_abs", "modal_rel");
  for (const CompareQuantity& q : kCompareQuantities) {
    const ErrorMetric &a = cvode.whole_run.*q.field, &b = modal.whole_run.*q.field;
    std::printf("%-16s %-6s %13.3e %13.3e %13.3e %13.3e\n", q.name, q.unit, a.max_abs, a.relative(), b.max_abs, b.relative());
  }
  std::printf("\nmodal error = the error of the classical (proportional) damping assumption\n");
  std::printf("non-proportionality index (largest off-diagonal modal damping coupling): %.6g\n", r.non_proportionality_index);
  std::printf("\nwall time of each solve: exact %.3f ms (with peak location), cvode %.1f ms (%ld steps), modal %.3f ms\n",
              r.reference.solve_seconds * 1e3, cvode.run.solve_seconds * 1e3, cvode.run.steps, modal.run.solve_seconds * 1e3);
  print_compare_gate(r, gate, "CVODE relative error");
}

// A model with contact laws: each solver against the reference, whole run and before the first event.
void print_compare_events(const CompareReport& r, double gate) {
  const Model& m = r.model;
  const char* ref = r.reference.solver.c_str();
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  std::string list;
  for (const std::string& x : r.skipped) list += (list.empty() ? "" : " and ") + x;
  std::printf("%s skipped: %s.\nreference: %s; compared:", list.c_str(), r.skipped_reason.c_str(), ref);
  for (const CompareAgainst& a : r.compared) std::printf(" %s", a.run.solver.c_str());
  std::printf(" (rtol = %g, atol = %g rad)\nfirst contact event at t = %.9g s\n", m.simulation.rtol, m.simulation.atol, r.first_event_s);
  for (const CompareAgainst& c : r.compared) {
    const char* name = c.run.solver.c_str();
    std::printf("\n%s against %s (relative = max |difference| / max |%s|):\n", name, ref, ref);
    std::printf("%-16s %-6s %13s %13s %15s %15s\n", "quantity", "unit", "whole_abs", "whole_rel", "before_ev_abs", "before_ev_rel");
    for (const CompareQuantity& q : kCompareQuantities) {
      const ErrorMetric &a = c.whole_run.*q.field, &b = c.before_first_event.*q.field;
      std::printf("%-16s %-6s %13.3e %13.3e %15.3e %15.3e\n", q.name, q.unit, a.max_abs, a.relative(), b.max_abs, b.relative());
    }
    std::printf("events: %s %ld (%ld grazes, %ld steps), %s %ld; paired in time order: %ld, largest time difference %.3e s\n", name,
                c.run.events, c.run.grazes, c.run.steps, ref, r.reference.events, c.events.paired, c.events.largest_time_difference_s);
  }
  std::printf("\nimpacts amplify differences: after the first event compare the event statistics as well as the samples\n");
  std::printf("wall time: %s %.1f ms", ref, r.reference.solve_seconds * 1e3);
  for (const CompareAgainst& c : r.compared) std::printf(", %s %.1f ms", c.run.solver.c_str(), c.run.solve_seconds * 1e3);
  std::printf("\n");
  print_compare_gate(r, gate, "relative difference");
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
      check_fail_above(gate);
    }
    const CompareReport rep = run_compare(m);
    if (vm.count("json")) print_json(compare_json(rep, gate));
    else if (rep.with_events) print_compare_events(rep, gate);
    else print_compare_linear(rep, gate);
    return compare_gate_failed(rep, gate) ? static_cast<int>(kGateFailed) : 0;
  });
}

}  // namespace geardyn::cli
