// geardyn fit — estimate model values from a measured response (time history or FRF) by
// nonlinear least squares: estimates, standard errors, 95 % intervals, residuals per column.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/fit.hpp"
#include "geardyn/io.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn::cli {
namespace {

const char* kind_name(MeasurementKind k) { return k == MeasurementKind::TimeHistory ? "time history" : "frequency response"; }

std::string unit_or_si(const std::string& u) { return u.empty() ? "(SI)" : u; }

void print_table(const Model& m, const Measurement& data, const FitResult& r, const std::string& out) {
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  std::printf("data: %s, %s, %ld %s %g..%g %s, %zu column%s\n", data.source.c_str(), kind_name(data.kind), static_cast<long>(data.rows()),
              data.kind == MeasurementKind::TimeHistory ? "samples" : "frequencies", data.grid[0], data.grid[data.rows() - 1],
              data.kind == MeasurementKind::TimeHistory ? "s" : "Hz", data.columns.size(), data.columns.size() == 1 ? "" : "s");
  std::printf("fit: Levenberg-Marquardt (Ceres), forward differences; %d iterations, %d residual + %d Jacobian evaluations, "
              "%ld model solves, %.3f s\n", r.iterations, r.residual_evaluations, r.jacobian_evaluations, r.model_solves, r.seconds);
  std::printf("termination: %s\n\n", r.termination.c_str());
  std::printf("%-30s %-10s %13s %13s %12s %13s %13s  %s\n", "parameter", "unit", "guess", "estimate", "std_error", "lower_95",
              "upper_95", "space");
  for (const FitEstimate& e : r.parameters) {
    if (e.identified)
      std::printf("%-30s %-10s %13.6g %13.8g %12.4g %13.8g %13.8g  %s%s\n", e.key.c_str(), unit_or_si(e.unit).c_str(), e.guess, e.value,
                  e.standard_error, e.lower95, e.upper95, e.log_space ? "log" : "linear", e.at_bound ? " (at a bound)" : "");
    else
      std::printf("%-30s %-10s %13.6g %13.8g %12s %13s %13s  %s (not identified)\n", e.key.c_str(), unit_or_si(e.unit).c_str(), e.guess,
                  e.value, "-", "-", "-", e.log_space ? "log" : "linear");
  }
  std::printf("\n%-38s %-10s %13s %-8s %14s %14s\n", "column", "unit", "sigma", "from", "rms_measured", "rms_residual");
  for (const FitColumn& c : r.columns)
    std::printf("%-38s %-10s %13.6g %-8s %14.6g %14.6g\n", c.name.c_str(), c.unit.c_str(), c.sigma, c.sigma_given ? "--sigma" : "rms",
                c.rms_measured, c.rms_residual);
  std::printf("\nweighted residuals (dimensionless): N = %ld, RSS = %.6g (at the guess %.6g), rms = %.6g, AIC = N ln(RSS/N) + 2p = %.6g\n",
              r.residuals, r.rss, r.rss_initial, r.rms_weighted, r.aic);
  std::printf("covariance: %s\n%s\n", fit_covariance_text(r).c_str(), fit_intervals_text().c_str());
  for (const auto& n : r.notes) std::printf("note: %s\n", n.c_str());
  if (!out.empty()) std::printf("fitted response written to %s\n", out.c_str());
}

void print_comparison(const Model& m, const Measurement& data, const std::vector<DampingModelFit>& fits, int best) {
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  std::printf("data: %s, %s, %ld rows, %zu column%s; every damping model fitted to it with the same weights\n\n", data.source.c_str(),
              kind_name(data.kind), static_cast<long>(data.rows()), data.columns.size(), data.columns.size() == 1 ? "" : "s");
  std::printf("%-18s %2s %-9s %14s %14s %14s", "damping model", "p", "converged", "RSS", "rms_weighted", "AIC");
  for (const auto& c : data.columns) std::printf(" %24s", ("rms " + c).c_str());
  std::printf("\n%-18s %2s %-9s %14s %14s %14s", "", "", "", "(1)", "(1)", "(1)");
  for (const auto& u : data.units) std::printf(" %24s", ("(" + u + ")").c_str());
  std::printf("\n");
  for (std::size_t i = 0; i < fits.size(); ++i) {
    const DampingModelFit& f = fits[i];
    if (!f.fitted) {
      std::printf("%-18s %2zu %-9s not fitted: %s\n", f.name.c_str(), f.parameters.size(), "-", f.message.c_str());
      continue;
    }
    const FitResult& r = f.result;
    std::printf("%-18s %2zu %-9s %14.6g %14.6g %14.6g", f.name.c_str(), f.parameters.size(), r.converged ? "yes" : "no", r.rss,
                r.rms_weighted, r.aic);
    for (const FitColumn& c : r.columns) std::printf(" %24.6g", c.rms_residual);
    std::printf("%s\n", static_cast<int>(i) == best ? "  <- lowest AIC" : "");
  }
  std::printf("\nestimates (SE; 95 %% interval):\n");
  for (const DampingModelFit& f : fits) {
    if (!f.fitted) continue;
    std::printf("%s (--set %s):\n", f.name.c_str(), overrides_text(f.overrides).c_str());
    for (const FitEstimate& e : f.result.parameters) {
      if (e.identified)
        std::printf("  %-28s %13.8g %-4s (SE %.3g; %.6g .. %.6g)%s\n", e.key.c_str(), e.value, unit_or_si(e.unit).c_str(), e.standard_error,
                    e.lower95, e.upper95, e.at_bound ? " at a bound" : "");
      else std::printf("  %-28s %13.8g %-4s (not identified)\n", e.key.c_str(), e.value, unit_or_si(e.unit).c_str());
    }
    if (!f.result.converged) std::printf("  did not converge: %s\n", f.result.termination.c_str());
  }
  std::printf("\nAIC = N ln(RSS/N) + 2p over the N weighted residuals (lower is better; a difference above ~10 is decisive)\n");
  if (!fits.empty() && fits[0].fitted) std::printf("covariance: %s\n", fit_covariance_text(fits[0].result).c_str());
}

}  // namespace

int cmd_fit(const Args& args) {
  return run("fit", [&] {
    po::options_description opts("geardyn fit options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("measured", po::value<std::string>(), "the measured response CSV: t_s + geardyn output columns, or geardyn frf's columns")
        ("param", po::value<std::vector<std::string>>()->composing(),
         "fitted value (repeatable): KEY[=GUESS][@LO:HI], KEY as for --set ('*' = one value for every match); "
         "GUESS defaults to the model's value; numbers SI or with a unit")
        ("sigma", po::value<std::vector<std::string>>()->composing(),
         "measurement error of a column, COL=VALUE in the column's unit (repeatable; default: weigh each column by its RMS)")
        ("rotor", po::value<std::string>(), "FRF data: the rotor the unit torque acts on (default: the first rotor, as geardyn frf)")
        ("max-iterations", po::value<int>()->default_value(100), "Levenberg-Marquardt iterations (>= 1); not converged: exit 1")
        ("out", po::value<std::string>(), "write the fitted response here (atomically), in the data's own columns and grid")
        ("compare-models", "fit the data under each damping model (elements, rayleigh, uniform modal, per-mode modal) "
                           "and list residuals, parameters and AIC side by side (no --param)")
        ("json", "print the result as one JSON object");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn fit [MODEL.toml] --measured DATA.csv --param KEY[=GUESS][@LO:HI] [--param ...]\n"
                    "                   [--sigma COL=VALUE ...] [--rotor NAME] [--max-iterations N] [--out FILE.csv] [--json]\n"
                    "                   [--set KEY=VALUE ...]\n"
                    "       geardyn fit [MODEL.toml] --measured DATA.csv --compare-models [--sigma ...] [--json] [--set ...]\n\n"
                    "Fits model values to a measured time history (the exact solver on the data's grid) or FRF (geardyn frf's\n"
                    "direct columns) by weighted nonlinear least squares; prints estimates, standard errors and 95 % intervals.",
                    opts, pos, vm))
      return 0;
    const std::string path = vm.count("model") ? vm["model"].as<std::string>() : default_model_path();
    if (!vm.count("measured")) throw InputError("give the measured response: --measured DATA.csv");
    FitOptions o;
    o.overrides = set_overrides(vm);
    if (vm.count("param"))
      for (const auto& s : vm["param"].as<std::vector<std::string>>()) o.parameters.push_back(parse_fit_parameter(s));
    if (vm.count("sigma"))
      for (const auto& s : vm["sigma"].as<std::vector<std::string>>()) o.sigma.push_back(parse_fit_sigma(s));
    if (vm.count("rotor")) o.rotor = vm["rotor"].as<std::string>();
    o.max_iterations = vm["max-iterations"].as<int>();
    const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!out.empty()) check_outputs(vm, {out});
    const std::string text = read_model_text(path);
    const Model m = load_model_string(text, path, o.overrides);
    const Measurement data = read_measurement(vm["measured"].as<std::string>());
    for (const auto& n : data.notes) std::fprintf(stderr, "geardyn fit: note: %s: %s\n", data.source.c_str(), n.c_str());

    if (vm.count("compare-models")) {
      if (!o.parameters.empty()) throw InputError("--compare-models chooses the parameters itself: give no --param");
      if (!out.empty()) throw InputError("--out writes one fitted response: it is not used with --compare-models");
      const std::vector<DampingModelFit> fits = compare_damping_models(text, path, data, o);
      const int best = lowest_aic_fit(fits);
      bool all_converged = true;
      for (const DampingModelFit& f : fits) all_converged = all_converged && (!f.fitted || f.result.converged);
      if (vm.count("json")) print_json(fit_comparison_json(m, data, fits));
      else print_comparison(m, data, fits, best);
      for (const DampingModelFit& f : fits)
        if (f.fitted && !f.result.converged)
          std::fprintf(stderr, "geardyn fit: %s %s\n", f.name.c_str(), not_converged_text(f.result).c_str());
      return static_cast<int>(all_converged && best >= 0 ? kOk : kFailure);
    }
    const FitResult r = fit(text, path, data, o);
    if (!r.converged) {
      std::fprintf(stderr, "geardyn fit: %s\n", not_converged_text(r).c_str());
      return static_cast<int>(kFailure);
    }
    if (!out.empty()) write_file_atomically(out, [&](std::ostream& os) { write_measurement_csv(os, r.fitted); });
    if (vm.count("json")) print_json(fit_json(m, data, r, out));
    else print_table(m, data, r, out);
    return 0;
  });
}

}  // namespace geardyn::cli
