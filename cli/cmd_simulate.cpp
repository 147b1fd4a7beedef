// geardyn simulate — integrate a model in time: CSV of the response, summary and statistics.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/report_json.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"
#include "progress.hpp"

namespace geardyn::cli {
namespace {

void print_contact(const char* indent, const ContactStats& c) {
  std::printf("%scontact: %ld separations, %ld impacts (%ld on the back flank), apart %.4g %% of the time, "
              "max impact speed %.4g m/s, %ld events (%ld stiffness switches), %ld grazes\n",
              indent, c.separations, c.impacts, c.back_side_impacts, 100.0 * c.time_fraction_apart, c.max_impact_speed_m_s,
              c.events, c.stiffness_switches, c.grazes);
}

void print_summary(const Model& m, const Response& r, const Summary& sum, const std::string& out) {
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  if (m.damping_model) std::printf("damping: %s\n", damping_text(m).c_str());
  std::printf("solver: %s, %ld output samples 0..%g s, solve %.3f s (excluding I/O)\n", r.solver.c_str(), static_cast<long>(r.t.size()), r.t.size() ? r.t[r.t.size() - 1] : 0.0,
              r.solve_seconds);
  const SolverStats& s = r.stats;
  if (s.steps > 0)
    std::printf("statistics: %ld steps (%.2f us/step), %ld RHS evals, %ld Jacobian evals, %ld linear-solver setups,\n"
                "            %ld error-test failures, %ld nonlinear iterations, %ld convergence failures, %ld restarts at breakpoints\n",
                s.steps, 1e6 * r.solve_seconds / static_cast<double>(s.steps), s.rhs_evals, s.jac_evals, s.lin_setups, s.err_test_fails,
                s.nonlin_iters, s.nonlin_conv_fails, s.restarts);
  if (s.events > 0 || s.root_returns > 0)
    std::printf("events: %ld mode events (contact changes and stiffness switches, each a restart), %ld grazes, %ld root returns, %ld guard evaluations\n", s.events,
                s.grazes, s.root_returns, s.root_evals);
  if (!s.stop_times.empty()) {
    std::printf("stopped exactly at breakpoints:");
    for (double t : s.stop_times) std::printf(" %.17g s", t);
    std::printf("\n");
  }
  auto table = [&](const SignalSummary& sig, bool mesh) {
    std::printf("\n%s [%s]\n%-17s %13s %11s %13s %11s %13s %13s%s\n", sig.name.c_str(), sig.unit.c_str(), "segment (s)", "max", "t_max (s)",
                "min", "t_min (s)", "mean", "rms", mesh ? "  dynamic_factor" : "");
    for (const auto& g : sig.segments) {
      char seg[40];
      std::snprintf(seg, sizeof seg, "[%g, %g)", g.t0, g.t1);
      std::printf("%-17s %13.6g %11.6f %13.6g %11.6f %13.6g %13.6g", seg, g.max, g.t_max, g.min, g.t_min, g.mean, g.rms);
      if (mesh) {
        if (std::isnan(g.dynamic_factor)) std::printf("  %14s", "- (F_qs ~ 0)");
        else std::printf("  %14.4f", g.dynamic_factor);
      }
      std::printf("\n");
    }
    if (mesh && sig.has_contact) {
      for (const auto& g : sig.segments) {
        char seg[48];
        std::snprintf(seg, sizeof seg, "[%g, %g) ", g.t0, g.t1);
        std::printf("%-17s ", seg);
        print_contact("", g.contact);
      }
      print_contact("whole run:        ", sig.contact);
    } else if (mesh) {
      if (sig.sign_changes > 0)
        std::printf("contact loss: the mesh force changes sign %ld times, first at t = %.6f s (real teeth would separate;\n"
                    "              the linear model ignores it)\n",
                    sig.sign_changes, sig.first_sign_change);
      else std::printf("contact loss: none (the mesh force keeps its sign)\n");
    }
  };
  for (const auto& g : sum.meshes) table(g, true);
  for (const auto& g : sum.shafts) table(g, false);
  std::printf("\ndynamic factor = max|F| / max|F_qs| per segment, F_qs the force of the same loads through the rigid network "
              "(not ISO 6336 Kv)\n");
  if (!out.empty()) std::printf("response written to %s\n", out.c_str());
}

}  // namespace

int cmd_simulate(const Args& args) {
  return run("simulate", [&] {
    po::options_description opts("geardyn simulate options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("solver", po::value<std::string>(), ("one of " + solver_names() + " (default: [simulation] solver, cvode)").c_str())
        ("t-end", po::value<std::string>(), "end time (s, or with a unit: '500 ms')")
        ("dt", po::value<std::string>(), "output step (s, or with a unit: '0.1 ms')")
        ("rtol", po::value<std::string>(), "CVODE relative tolerance, in [1e-14, 1)")
        ("atol", po::value<std::string>(), "CVODE absolute tolerance on modal coordinates, rad (see the manual: theory/solvers)")
        ("method", po::value<std::string>(), "CVODE method: bdf or adams")
        ("out", po::value<std::string>(), "write the response CSV here (atomically; units in the header)")
        ("events", po::value<std::string>(), "write the contact-event log CSV here (t_s,element,from,to,x_m,xdot_m_s,graze)")
        ("json", "print the summary and statistics as one JSON object");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn simulate [MODEL.toml] [--solver " + solver_names("|") +
                        "] [--t-end T] [--dt DT] [--rtol R] [--atol A]\n"
                        "                        [--method bdf|adams] [--out response.csv] [--events events.csv]\n"
                        "                        [--json] [--set KEY=VALUE ...]",
                    opts, pos, vm))
      return 0;
    const Model m = load_model(vm, {{"t-end", "t_end"}, {"dt", "dt"}, {"rtol", "rtol"}, {"atol", "atol"},
                                    {"method", "method"}, {"solver", "solver"}});
    const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
    const std::string events = vm.count("events") ? vm["events"].as<std::string>() : "";
    std::vector<std::string> outputs;
    for (const std::string& f : {out, events})
      if (!f.empty()) outputs.push_back(f);
    check_outputs(vm, outputs);
    const Coordinates co = Coordinates::from_model(m);
    const SolverInfo& solver = solver_info(m.simulation.solver);

    ProgressBar bar("s simulated");
    SolveRequest req = SolveRequest::make(m, co, m.simulation);
    check_settings_solver(co, req);  // a refusal names the key or option that chose the solver
    if (solver.capabilities.adaptive) req.progress = [&](double t, double t_end) { bar.update(t, t_end); };
    const Response r = make_solver(solver.kind)->solve(m, co, req);
    bar.finish();
    const Summary sum = summarize(m, co, r);
    if (!out.empty()) write_file_atomically(out, [&](std::ostream& os) { write_csv(os, r); });
    if (!events.empty()) write_file_atomically(events, [&](std::ostream& os) { write_events_csv(os, co, r); });

    if (!vm.count("json")) {
      print_summary(m, r, sum, out);
      return 0;
    }
    nlohmann::json j = simulate_json(m, r, sum);
    j["output"] = out.empty() ? nlohmann::json(nullptr) : nlohmann::json(out);
    j["events_output"] = events.empty() ? nlohmann::json(nullptr) : nlohmann::json(events);
    print_json(j);
    return 0;
  });
}

}  // namespace geardyn::cli
