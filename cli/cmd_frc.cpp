// geardyn frc — frequency-response curves (continuation and sweeps) and stability charts (frc.hpp).
#include <cstdio>
#include <iostream>
#include <mutex>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/frc.hpp"
#include "geardyn/io.hpp"
#include "geardyn/model_file.hpp"
#include "progress.hpp"

namespace geardyn::cli {
namespace {

void print_text(const FrcResult& r, const std::string& name, const std::string& path, const std::string& out) {
  std::printf("model: %s (%s)\n", name.c_str(), path.c_str());
  for (const FrcParameter& p : r.parameters)
    std::printf("parameter: %s from %.10g to %.10g %s (%d points)\n", p.key.c_str(), p.from, p.to, p.unit.c_str(), p.points);
  long cont = 0, up = 0, down = 0, chart = 0, unstable = 0;
  for (const FrcPoint& p : r.points) {
    cont += p.kind == "continuation";
    up += p.kind == "sweep_up";
    down += p.kind == "sweep_down";
    chart += p.kind == "chart";
    unstable += p.kind != "bifurcation" && !p.stable;
  }
  if (cont) std::printf("continuation: %ld points on %d branches (monodromy: %s)\n", cont, r.branches, r.monodromy_method.c_str());
  if (up || down) std::printf("sweeps: %ld up, %ld down\n", up, down);
  if (chart) std::printf("chart: %ld cells\n", chart);
  std::printf("unstable points: %ld\n", unstable);
  const std::string unit = r.parameters.empty() ? "" : r.parameters[0].unit;
  for (const FrcPoint& p : r.points)
    if (p.kind == "bifurcation")
      std::printf("  %-15s at %.12g %s (branch %d, max |mu| = %.8f)\n", p.type.c_str(), p.params[0], unit.c_str(), p.branch,
                  p.max_abs_multiplier);
  for (const FrcJump& j : r.jumps)
    std::printf("  jump (%s) between %.10g and %.10g %s: %s max %.6g -> %.6g\n", j.sweep.c_str(), j.from, j.to, unit.c_str(),
                r.output.c_str(), j.before, j.after);
  for (const std::string& n : r.notes) std::printf("note: %s\n", n.c_str());
  if (!out.empty()) std::printf("points written to %s\n", out.c_str());
}

}  // namespace

int cmd_frc(const Args& args) {
  return run("frc", [&] {
    po::options_description opts("geardyn frc options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("param", po::value<std::vector<std::string>>()->composing(),
         "KEY=A:B:N: the curve's parameter (a --set KEY, A and B in its unit: Hz for frequencies); N sweep points, and "
         "the first continuation step (B - A)/N. Twice, for an unforced model: a stability chart over the grid")
        ("method", po::value<std::string>()->default_value("continuation"), "continuation, sweep-up, sweep-down or all")
        ("threads", po::value<unsigned>()->default_value(1), "threads: sweeps beside the continuation, chart cells (0 = all cores)")
        ("monodromy", po::value<std::string>()->default_value("solver"), "'solver' (exact propagator or CVODES) or 'differences'")
        ("out", po::value<std::string>(), "write every point as CSV here (atomically); default: standard output unless --json")
        ("json", "print the result as one JSON object");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn frc [MODEL.toml] --param KEY=A:B:N [--param KEY2=A:B:N] [--method continuation|sweep-up|sweep-down|all]\n"
                    "                   [--threads N] [--monodromy solver|differences] [--out F.csv] [--json] [--set KEY=VALUE ...]\n\n"
                    "Frequency-response curves of periodic orbits: pseudo-arclength continuation with stability, folds, flips,\n"
                    "Neimark-Sacker and grazing points, and sweeps up and down that settle each point from the previous one (jumps,\n"
                    "hysteresis). Two --param: a stability chart (max |mu| of the rest orbit) over the grid.",
                    opts, pos, vm))
      return 0;
    const std::string path = vm.count("model") ? vm["model"].as<std::string>() : default_model_path();
    FrcOptions o;
    o.base_overrides = set_overrides(vm);
    const std::vector<FrcParameter> params =
        parse_frc_parameters(vm.count("param") ? vm["param"].as<std::vector<std::string>>() : std::vector<std::string>{});
    o.method = parse_frc_method(vm["method"].as<std::string>());
    o.threads = vm["threads"].as<unsigned>();
    o.finite_differences = parse_frc_monodromy(vm["monodromy"].as<std::string>());
    const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!out.empty()) check_outputs(vm, {out});
    const std::string text = read_model_text(path);
    ProgressBar bar("of the range");
    std::mutex mu;
    o.progress = [&](const std::string&, double f) {
      const std::lock_guard<std::mutex> lock(mu);
      bar.update(f, 1.0);
    };
    const FrcResult r = run_frc(text, path, params, o);
    bar.finish();
    if (!out.empty()) write_file_atomically(out, [&](std::ostream& os) { write_frc_csv(os, r); });
    if (vm.count("json")) {
      print_json(frc_json(r, path, out));
      return 0;
    }
    if (out.empty()) {
      write_frc_csv(std::cout, r);
      return 0;
    }
    // The model's name as every command prints it (its [model] name or the file's stem).
    print_text(r, load_model_string(text, path, o.base_overrides).name, path, out);
    return 0;
  });
}

}  // namespace geardyn::cli
