// geardyn periodic — the periodic steady state of a time-periodic excitation by shooting, with its
// Floquet multipliers, stability and impact regime per mesh (periodic.hpp).
#include <cmath>
#include <complex>
#include <cstdio>
#include <optional>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/report_json.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"
#include "geardyn/units.hpp"

namespace geardyn::cli {
namespace {

// The orbit, its multipliers, stability, regimes and output extents as text.
void print_periodic_orbit(const PeriodicReport& r, const std::optional<std::string>& from_state, const std::string& out) {
  const Model& m = r.model;
  const PeriodicOrbit& orb = r.orbit;
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  if (m.damping_model) std::printf("damping: %s\n", damping_text(hysteretic_at_excitation(m)).c_str());
  std::printf("periodic orbit: period %.10g s (%d x the base period), %s solver, monodromy from %s\n", orb.period_s,
              r.options.subharmonic, solver_info(orb.solver).name,
              orb.monodromy_method == "exact_propagator"       ? "the exact propagator (saltation matrices at events)"
              : orb.monodromy_method == "cvodes_sensitivities" ? "CVODES forward sensitivities (saltation matrices at events)"
                                                               : "central finite differences");
  std::printf("Newton: %d iterations, residual %.3g (max |P(y) - y|, modal units)\n", orb.newton_iterations, orb.residual);
  std::printf("Floquet multipliers (without the trivial ones of the rigid-body coordinates):\n");
  for (Eigen::Index i = 0; i < orb.multipliers.size(); ++i)
    std::printf("  %+.6f %+.6fi   |mu| = %.6f\n", orb.multipliers[i].real(), orb.multipliers[i].imag(), std::abs(orb.multipliers[i]));
  std::printf("stability: %s (max |mu| = %.6f; stable when every |mu| < 1 - %g)\n", orb.stable ? "stable" : "UNSTABLE",
              orb.max_abs_multiplier, orb.stability_tolerance);
  for (std::size_t k = 0; k < m.meshes.size(); ++k)
    std::printf("impact regime, mesh %s: %s\n", m.meshes[k].name.c_str(), regime_name(orb.regime[k]));
  std::printf("\n%-28s %-6s %14s %14s %14s\n", "output", "unit", "max", "min", "rms");
  for (const OutputExtent& e : r.extents)
    std::printf("%-28s %-6s %14.6g %14.6g %14.6g\n", e.name.c_str(), e.unit.c_str(), e.max, e.min, e.rms);
  if (r.start_time_s >= 0.0) std::printf("started from the state at t = %.10g s of %s\n", r.start_time_s, from_state->c_str());
  if (!out.empty()) std::printf("orbit written to %s\n", out.c_str());
}

}  // namespace

int cmd_periodic(const Args& args) {
  return run("periodic", [&] {
    po::options_description opts("geardyn periodic options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("period", po::value<std::string>(), "the orbit's base period (s, or with a unit: '2 ms'); default: the excitation's")
        ("subharmonic", po::value<int>()->default_value(1), "look for an orbit of N base periods (N >= 1)")
        ("samples", po::value<int>()->default_value(400), "output samples over one orbit (>= 2)")
        ("max-iterations", po::value<int>()->default_value(25), "Newton iterations before giving up (exit 1)")
        ("monodromy", po::value<std::string>()->default_value("solver"),
         "'solver': the solver's own sensitivities (exact propagator or CVODES, saltation matrices at switches); "
         "'differences': central finite differences of P (the fallback, for checks)")
        ("from-state", po::value<std::string>(), "start Newton from a simulate CSV: its latest row at a whole multiple of the period "
                                                 "(default: the end of a 20-period transient)")
        ("out", po::value<std::string>(), "write the orbit's samples here (atomically; the simulate CSV columns)")
        ("json", "print the result as one JSON object");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn periodic [MODEL.toml] [--period T] [--subharmonic N] [--samples N] [--from-state CSV]\n"
                    "                        [--max-iterations N] [--monodromy solver|differences] [--out orbit.csv] [--json]\n"
                    "                        [--set KEY=VALUE ...]\n\n"
                    "The periodic steady state under a time-periodic excitation (harmonic torques, frequency-phase mesh\n"
                    "stiffness or transmission error), found by shooting (Newton on P(y) - y over one period of the elastic\n"
                    "state), its Floquet multipliers (eigenvalues of the monodromy matrix), stability and impact regime\n"
                    "per mesh. Exit status 1 when Newton does not converge (the residual is printed).",
                    opts, pos, vm))
      return 0;
    const Model m = load_model(vm);
    const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!out.empty()) check_outputs(vm, {out});
    PeriodicOptions o;
    if (vm.count("period")) o.period = parse_periodic_period(vm["period"].as<std::string>());
    o.subharmonic = vm["subharmonic"].as<int>();
    o.samples = vm["samples"].as<int>();
    o.max_iterations = vm["max-iterations"].as<int>();
    o.finite_differences = parse_periodic_monodromy(vm["monodromy"].as<std::string>());
    std::optional<std::string> from_state;
    if (vm.count("from-state")) from_state = vm["from-state"].as<std::string>();
    const PeriodicReport rep = periodic_report(m, o, from_state);
    if (!out.empty()) write_file_atomically(out, [&](std::ostream& os) { write_csv(os, rep.orbit.orbit); });
    if (vm.count("json")) {
      nlohmann::json j = periodic_json(rep);
      j["output"] = out.empty() ? nlohmann::json(nullptr) : nlohmann::json(out);
      print_json(j);
      return 0;
    }
    print_periodic_orbit(rep, from_state, out);
    return 0;
  });
}

}  // namespace geardyn::cli
