// geardyn damping — the damping-assumption report: each usual damping model against the element
// dampers (damping_report.hpp): modal ratios, FRF peaks, peak loads of the time scenario.
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/damping_report.hpp"
#include "geardyn/io.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/plot.hpp"

namespace geardyn::cli {
namespace {

std::string pct(double e) {
  if (!std::isfinite(e)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%+.3g%%", 100.0 * e);
  return b;
}

void print_ratios(const DampingReport& r) {
  std::printf("\ndamping ratio of each elastic mode, and the non-proportionality index:\n%-11s", "assumption");
  for (std::size_t m = 0; m < r.modes.size(); ++m) {
    char h[40];
    std::snprintf(h, sizeof h, "mode %d (%.4g Hz)", r.modes[m], r.mode_hz[m]);
    std::printf(" %18s", h);
  }
  std::printf(" %18s\n", "non-proportional");
  for (const DampingAssumption& a : r.assumptions) {
    std::printf("%-11s", a.name.c_str());
    for (double z : a.ratios) std::printf(" %18.6g", z);
    std::printf(" %18.4g\n", a.non_proportionality);
  }
}

void print_peaks(const DampingReport& r) {
  const DampingAssumption& ref = r.assumptions.front();
  for (std::size_t o = 0; o < r.outputs.size(); ++o) {
    std::printf("\nFRF peaks of %s [%s] per unit torque at '%s': |H| (its error against elements), and the largest frequency shift:\n%-11s",
                r.outputs[o].c_str(), r.frf_units[o].c_str(), r.input_rotor.c_str(), "assumption");
    for (int mode : r.modes) std::printf("  %-26s", ("mode " + std::to_string(mode)).c_str());
    std::printf("  %s\n", "max |df|");
    for (const DampingAssumption& a : r.assumptions) {
      std::printf("%-11s", a.name.c_str());
      double df = 0.0;
      for (std::size_t m = 0; m < r.modes.size(); ++m) {
        const FrfPeak& p = a.peaks[o][m];
        char c[64];
        if (std::isfinite(p.amplitude)) std::snprintf(c, sizeof c, "%.6g (%s)", p.amplitude, pct(relative_error(p.amplitude, ref.peaks[o][m].amplitude)).c_str());
        else std::snprintf(c, sizeof c, "no peak");
        std::printf("  %-26s", c);
        const double e = std::abs(relative_error(p.frequency_hz, ref.peaks[o][m].frequency_hz));
        if (std::isfinite(e)) df = std::max(df, e);
      }
      std::printf("  %.3g%%\n", 100.0 * df);
    }
  }
}

void print_loads(const DampingReport& r) {
  const DampingAssumption& ref = r.assumptions.front();
  if (!ref.time_domain) return;
  std::printf("\ntime scenario 0..%g s (exact solver): peak |load| (its error against elements), and the largest response "
              "difference max|x - x_elements| / max|x_elements| over the outputs:\n%-11s", r.t_end_s, "assumption");
  for (std::size_t o = 0; o < r.outputs.size(); ++o) std::printf("  %-28s", (r.outputs[o] + " [" + r.load_units[o] + "]").c_str());
  std::printf("  %s\n", "response error");
  for (const DampingAssumption& a : r.assumptions) {
    std::printf("%-11s", a.name.c_str());
    if (!a.time_domain) {
      std::printf("  %s\n", a.note.c_str());
      continue;
    }
    double worst = 0.0;
    for (std::size_t o = 0; o < r.outputs.size(); ++o) {
      char c[64];
      std::snprintf(c, sizeof c, "%.6g (%s)", a.peak_load[o], pct(relative_error(a.peak_load[o], ref.peak_load[o])).c_str());
      std::printf("  %-28s", c);
      if (std::isfinite(a.response_error[o])) worst = std::max(worst, a.response_error[o]);
    }
    std::printf("  %.3g\n", worst);
  }
}

void print_text(const DampingReport& r) {
  std::printf("model: %s (%s)\ndamping report: FRF per unit torque at rotor '%s'; %s; %.3f s\n\n", r.model_name.c_str(), r.source.c_str(),
              r.input_rotor.c_str(), r.assumptions.front().time_domain ? "time scenario by the exact solver" : "no time scenario", r.seconds);
  std::printf("%-11s %-30s %s\n", "assumption", "run it with", "damping");
  for (const DampingAssumption& a : r.assumptions)
    std::printf("%-11s %-30s %s\n", a.name.c_str(), a.set.empty() ? "(the file's [damping])" : ("--set " + a.set).c_str(), a.description.c_str());
  for (const std::string& n : r.notes) std::printf("note: %s\n", n.c_str());
  print_ratios(r);
  print_peaks(r);
  print_loads(r);
}

}  // namespace

int cmd_damping(const Args& args) {
  return run("damping", [&] {
    po::options_description opts("geardyn damping options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("rotor", po::value<std::string>(), "rotor the FRF's unit torque acts on (default: the first rotor)")
        ("f-min", po::value<double>()->default_value(0.0), "lowest frequency of the FRF curves, Hz (default: a third of the lowest elastic mode's)")
        ("f-max", po::value<double>()->default_value(0.0), "highest frequency, Hz (default: three times the highest mode's)")
        ("points", po::value<int>()->default_value(1200), "log-spaced points of the FRF curves (>= 2)")
        ("no-time", "skip the time scenario (FRF and modal ratios only)")
        ("out", po::value<std::string>(), "write PREFIX_frf.csv, PREFIX_peaks.csv and the figures PREFIX_frf.svg/.png, PREFIX_peaks.svg/.png")
        ("json", "print the report as one JSON object");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn damping [MODEL.toml] [--rotor NAME] [--f-min HZ] [--f-max HZ] [--points N] [--no-time]\n"
                    "                       [--out PREFIX] [--json] [--set KEY=VALUE ...]\n\n"
                    "The damping-assumption report: the element dampers (the reference) against classical modal damping,\n"
                    "Rayleigh damping fitted to the two lowest elastic modes, one modal ratio for all (their mean) and the\n"
                    "file's own [damping]: modal damping ratios, FRF peaks, and the time scenario's peak loads.",
                    opts, pos, vm))
      return 0;
    const std::string path = vm.count("model") ? vm["model"].as<std::string>() : default_model_path();
    const std::vector<Override> base = set_overrides(vm);
    DampingReportOptions o;
    if (vm.count("rotor")) o.rotor = vm["rotor"].as<std::string>();
    o.f_min_hz = vm["f-min"].as<double>();
    o.f_max_hz = vm["f-max"].as<double>();
    o.points = vm["points"].as<int>();
    o.time_domain = !vm.count("no-time");
    check_damping_report_options(o);  // before the model file's own errors
    const std::string prefix = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!prefix.empty())
      check_outputs(vm, {prefix + "_frf.csv", prefix + "_peaks.csv", prefix + "_frf.svg", prefix + "_frf.png", prefix + "_peaks.svg",
                         prefix + "_peaks.png"});
    const DampingReport r = damping_report(read_model_text(path), path, base, o);
    if (!prefix.empty()) {
      write_file_atomically(prefix + "_frf.csv", [&](std::ostream& os) { write_damping_frf_csv(os, r); });
      write_file_atomically(prefix + "_peaks.csv", [&](std::ostream& os) { write_damping_peaks_csv(os, r); });
      plot_damping(r, prefix);
    }
    if (vm.count("json")) {
      print_json(damping_report_json(r, prefix));
    } else {
      print_text(r);
      if (!prefix.empty()) std::printf("\nwritten: %s_frf.csv, %s_peaks.csv, %s_frf.svg/.png, %s_peaks.svg/.png\n", prefix.c_str(), prefix.c_str(), prefix.c_str(), prefix.c_str());
    }
    return 0;
  });
}

}  // namespace geardyn::cli
