// geardyn periodic — the periodic steady state of a time-periodic excitation by shooting, with its
// Floquet multipliers, stability and impact regime per mesh (periodic.hpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/response.hpp"
#include "geardyn/units.hpp"

namespace geardyn::cli {
namespace {

// t, θ and ω of every rotor of `m` from a CSV with a write_csv header (other columns ignored).
Response read_rotor_states(const Model& m, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("--from-state = " + path + ": cannot open the file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty file (expected a simulate CSV)");
  const std::vector<std::string> head = split_csv_line(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw InputError(path + ":1: no column '" + name + "' (a simulate CSV of this model's rotors)");
    return static_cast<std::size_t>(it - head.begin());
  };
  std::vector<std::size_t> cols{column("t_s")};
  Response r;
  for (const Rotor& ro : m.rotors) r.rotors.push_back(ro.name);
  for (const char* q : {"theta_", "omega_"})
    for (const Rotor& ro : m.rotors) cols.push_back(column(q + ro.name + (q[0] == 't' ? "_rad" : "_rad_s")));
  std::vector<double> v;
  long rows = 0, lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv_line(line);
    if (f.size() != head.size())
      throw InputError(path + ":" + std::to_string(lineno) + ": " + std::to_string(f.size()) + " fields, the header has " + std::to_string(head.size()));
    for (const std::size_t c : cols) {
      double x = 0.0;
      const auto res = std::from_chars(f[c].data(), f[c].data() + f[c].size(), x);
      if (res.ec != std::errc() || res.ptr != f[c].data() + f[c].size())
        throw InputError(path + ":" + std::to_string(lineno) + ": column '" + head[c] + "' = '" + f[c] + "' is not a number");
      v.push_back(x);
    }
    ++rows;
  }
  if (rows == 0) throw InputError(path + ": no rows");
  const Eigen::Index n = static_cast<Eigen::Index>(m.rotors.size()), w = 1 + 2 * n;
  r.t.resize(rows);
  r.theta.resize(rows, n);
  r.omega.resize(rows, n);
  for (Eigen::Index i = 0; i < rows; ++i) {
    r.t[i] = v[static_cast<std::size_t>(i * w)];
    for (Eigen::Index j = 0; j < n; ++j) {
      r.theta(i, j) = v[static_cast<std::size_t>(i * w + 1 + j)];
      r.omega(i, j) = v[static_cast<std::size_t>(i * w + 1 + n + j)];
    }
  }
  return r;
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
    if (!out.empty()) check_writable(out);
    const Coordinates co = Coordinates::from_model(m);
    PeriodicOptions o;
    if (vm.count("period")) {
      const std::string v = vm["period"].as<std::string>();
      try {
        o.period = parse_quantity(v, Quantity::Time);
      } catch (const InputError& e) {
        throw InputError("--period = " + v + ": " + e.what());
      }
    }
    o.subharmonic = vm["subharmonic"].as<int>();
    o.samples = vm["samples"].as<int>();
    o.max_iterations = vm["max-iterations"].as<int>();
    const std::string mono = vm["monodromy"].as<std::string>();
    if (mono != "solver" && mono != "differences")
      throw InputError("--monodromy = " + mono + ": must be 'solver' or 'differences'");
    o.finite_differences = mono == "differences";
    double start_t = -1.0;
    if (vm.count("from-state")) {
      const Response start = read_rotor_states(m, vm["from-state"].as<std::string>());
      if (o.period > 0.0) check_period(m, co, o.period);
      o.x0 = start_from_response(m, co, start, o.period > 0.0 ? o.period : excitation_period(m, co), &start_t);
    }
    const PeriodicOrbit orb = find_periodic(m, co, o);
    if (!out.empty()) write_file_atomically(out, [&](std::ostream& os) { write_csv(os, orb.orbit); });
    const std::vector<OutputExtent> ext = output_extents(m, co, orb.orbit);

    if (vm.count("json")) {
      nlohmann::json j;
      j["model"] = {{"name", m.name}, {"source", m.source}};
      j["damping"] = damping_text(hysteretic_at_excitation(m));
      j["period_s"] = orb.period_s;
      j["subharmonic"] = o.subharmonic;
      j["solver"] = solver_info(orb.solver).name;
      j["monodromy"] = orb.monodromy_method;
      nlohmann::json mu = nlohmann::json::array();
      for (Eigen::Index i = 0; i < orb.multipliers.size(); ++i) mu.push_back({number(orb.multipliers[i].real()), number(orb.multipliers[i].imag())});
      j["multipliers"] = mu;
      j["max_abs_multiplier"] = number(orb.max_abs_multiplier);
      j["stable"] = orb.stable;
      j["stability_tolerance"] = orb.stability_tolerance;
      nlohmann::json reg = nlohmann::json::object();
      for (std::size_t k = 0; k < m.meshes.size(); ++k) reg[m.meshes[k].name] = regime_name(orb.regime[k]);
      j["regime"] = reg;
      j["newton_iterations"] = orb.newton_iterations;
      j["residual"] = number(orb.residual);
      nlohmann::json outs = nlohmann::json::array();
      for (const OutputExtent& e : ext)
        outs.push_back({{"name", e.name}, {"unit", e.unit}, {"max", number(e.max)}, {"min", number(e.min)}, {"rms", number(e.rms)}});
      j["outputs"] = outs;
      j["output"] = out.empty() ? nlohmann::json(nullptr) : nlohmann::json(out);
      j["start_time_s"] = start_t >= 0.0 ? nlohmann::json(start_t) : nlohmann::json(nullptr);
      print_json(j);
      return 0;
    }
    std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
    if (m.damping_model) std::printf("damping: %s\n", damping_text(hysteretic_at_excitation(m)).c_str());
    std::printf("periodic orbit: period %.10g s (%d x the base period), %s solver, monodromy from %s\n", orb.period_s, o.subharmonic, solver_info(orb.solver).name,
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
    for (const OutputExtent& e : ext) std::printf("%-28s %-6s %14.6g %14.6g %14.6g\n", e.name.c_str(), e.unit.c_str(), e.max, e.min, e.rms);
    if (start_t >= 0.0) std::printf("started from the state at t = %.10g s of %s\n", start_t, vm["from-state"].as<std::string>().c_str());
    if (!out.empty()) std::printf("orbit written to %s\n", out.c_str());
    return 0;
  });
}

}  // namespace geardyn::cli
