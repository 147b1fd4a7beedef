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

nlohmann::json point_json(const FrcResult& r, const FrcPoint& p) {
  nlohmann::json j;
  j["kind"] = p.kind;
  nlohmann::json params = nlohmann::json::object();
  for (std::size_t k = 0; k < r.parameters.size() && k < p.params.size(); ++k) params[r.parameters[k].key] = number(p.params[k]);
  j["params"] = params;
  j["branch"] = p.branch >= 0 ? nlohmann::json(p.branch) : nlohmann::json(nullptr);
  j["stable"] = p.stable;
  j["max_abs_multiplier"] = number(p.max_abs_multiplier);
  j["period_multiple"] = p.period_multiple;
  j["settled"] = p.settled;
  nlohmann::json outs = nlohmann::json::array();
  for (const OutputExtent& e : p.outputs)
    outs.push_back({{"name", e.name}, {"unit", e.unit}, {"max", number(e.max)}, {"min", number(e.min)}, {"rms", number(e.rms)}});
  j["outputs"] = outs;
  nlohmann::json reg = nlohmann::json::object();
  for (std::size_t k = 0; k < r.meshes.size() && k < p.regime.size(); ++k) reg[r.meshes[k]] = regime_name(p.regime[k]);
  j["regime"] = reg;
  if (!p.poincare.empty()) j["poincare"] = p.poincare;
  return j;
}

nlohmann::json result_json(const FrcResult& r, const std::string& path, const std::string& out) {
  nlohmann::json j;
  j["model"] = path;
  nlohmann::json params = nlohmann::json::array();
  for (const FrcParameter& p : r.parameters)
    params.push_back({{"key", p.key}, {"unit", p.unit}, {"from", number(p.from)}, {"to", number(p.to)}, {"points", p.points}});
  j["parameters"] = params;
  j["monodromy"] = r.monodromy_method;
  j["branches"] = r.branches;
  nlohmann::json pts = nlohmann::json::array(), bif = nlohmann::json::array();
  for (const FrcPoint& p : r.points) {
    if (p.kind == "bifurcation")
      bif.push_back({{"type", p.type}, {"param", number(p.params[0])}, {"branch", p.branch},
                     {"max_abs_multiplier", number(p.max_abs_multiplier)}, {"refinement", number(p.refinement)}});
    else
      pts.push_back(point_json(r, p));
  }
  j["points"] = pts;
  j["bifurcations"] = bif;
  nlohmann::json sweeps = nlohmann::json::object();
  for (const char* s : {"sweep_up", "sweep_down"}) {
    nlohmann::json jumps = nlohmann::json::array();
    for (const FrcJump& jp : r.jumps)
      if (jp.sweep == s)
        jumps.push_back({{"from", number(jp.from)}, {"to", number(jp.to)}, {"before", number(jp.before)}, {"after", number(jp.after)}});
    sweeps[s] = {{"jumps", jumps}};
  }
  j["sweeps"] = sweeps;
  j["output_measured"] = r.output;
  j["notes"] = r.notes;
  j["output"] = out.empty() ? nlohmann::json(nullptr) : nlohmann::json(out);
  return j;
}

void print_text(const FrcResult& r, const std::string& path, const std::string& out) {
  std::printf("model: %s\n", path.c_str());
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
    if (vm.count("set"))
      for (const auto& s : vm["set"].as<std::vector<std::string>>()) o.base_overrides.push_back(parse_override(s));
    if (!vm.count("param")) throw InputError("nothing to follow: give --param KEY=A:B:N");
    std::vector<FrcParameter> params;
    for (const auto& s : vm["param"].as<std::vector<std::string>>()) params.push_back(parse_frc_parameter(s));
    o.method = parse_frc_method(vm["method"].as<std::string>());
    o.threads = vm["threads"].as<unsigned>();
    const std::string mono = vm["monodromy"].as<std::string>();
    if (mono != "solver" && mono != "differences") throw InputError("--monodromy = " + mono + ": must be 'solver' or 'differences'");
    o.finite_differences = mono == "differences";
    const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!out.empty()) check_writable(out);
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
      print_json(result_json(r, path, out));
      return 0;
    }
    if (out.empty()) {
      write_frc_csv(std::cout, r);
      return 0;
    }
    print_text(r, path, out);
    return 0;
  });
}

}  // namespace geardyn::cli
