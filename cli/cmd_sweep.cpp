// geardyn sweep / geardyn merge — parameter sweeps, sharded for clusters.
#include <iostream>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/solver.hpp"
#include "geardyn/sweep.hpp"
#include "progress.hpp"

namespace geardyn::cli {

int cmd_sweep(const Args& args) {
  return run("sweep", [&] {
    po::options_description opts("geardyn sweep options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("param", po::value<std::vector<std::string>>()->composing(),
         "swept parameter (repeatable; Cartesian product, last varies fastest): KEY=START:STOP:N, "
         "KEY=START:STOP:Nlog or KEY=v1,v2,...; KEY as for --set, values may carry units")
        ("points", po::value<std::string>(), "CSV file with one parameter set per row (header: KEYs) instead of --param")
        ("damping-model", po::value<std::string>(), "run the grid under each damping model of this list, e.g. elements,classical,rayleigh,modal (damping.model varies slowest)")
        ("solver", po::value<std::string>(), ("solvers to run, comma-separated: any of " + solver_names() + " (exact is the reference; default exact,modal for a linear model, exact for backlash and rectangular stiffness, cvode for Fourier stiffness)").c_str())
        ("threads", po::value<unsigned>()->default_value(0), "worker threads (0 = all cores)")
        ("shard", po::value<std::string>(), "run shard I/N: every N-th point starting at I (for job arrays)")
        ("out", po::value<std::string>(), "write the CSV here (atomically); default: standard output")
        ("journal", po::value<std::string>(), "append each finished point to this file (fsync'ed); run the same command again after a kill to finish only the missing points")
        ("json", "print a JSON summary (counts, failures, wall time, points/s, argmax of each metric)")
        ("timings", "add wall-time columns (they make the CSV non-deterministic)");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn sweep [MODEL.toml] --param KEY=START:STOP:N [--param ...] [--damping-model LIST] [--solver exact,modal,...]\n"
                    "                     [--threads N] [--shard I/N] [--journal FILE] [--out FILE.csv] [--json] [--timings] [--set KEY=VALUE ...]",
                    opts, pos, vm))
      return 0;
    const std::string path = vm.count("model") ? vm["model"].as<std::string>() : default_model_path();
    SweepOptions o;
    o.base_overrides = set_overrides(vm);
    if (vm.count("solver")) o.solvers = parse_sweep_solvers(vm["solver"].as<std::string>());
    o.threads = vm["threads"].as<unsigned>();
    o.timings = vm.count("timings") > 0;
    if (vm.count("shard")) parse_sweep_shard(vm["shard"].as<std::string>(), o);
    if (vm.count("journal")) {
      o.journal = vm["journal"].as<std::string>();
      if (o.journal.empty()) throw InputError("--journal: empty file name");
      check_outputs(vm, {o.journal});
    }
    const auto list = [&](const char* name) { return vm.count(name) ? vm[name].as<std::vector<std::string>>() : std::vector<std::string>{}; };
    const auto text_of = [&](const char* name) {
      return vm.count(name) ? std::optional<std::string>(vm[name].as<std::string>()) : std::nullopt;
    };
    const SweepGrid grid = sweep_grid(list("param"), text_of("points"), text_of("damping-model"));
    const std::string out_path = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!out_path.empty()) check_outputs(vm, {out_path});
    const std::string text = read_model_text(path);

    ProgressBar bar("points");
    o.progress = [&](std::size_t done, std::size_t total) { bar.update(static_cast<double>(done), static_cast<double>(total)); };
    const SweepResult r = run_sweep(text, path, grid, o);
    bar.finish();
    if (!o.journal.empty() && (r.resumed_points || r.journal_dropped))
      std::cerr << "geardyn sweep: resumed " << r.resumed_points << " of " << r.rows.size() << " points from " << o.journal
                << (r.journal_dropped ? " (" + std::to_string(r.journal_dropped) + " torn or damaged line(s) dropped and run again)" : "")
                << "\n";

    if (!out_path.empty()) write_file_atomically(out_path, [&](std::ostream& os) { write_sweep_csv(os, grid, r, o); });
    else if (!vm.count("json")) write_sweep_csv(std::cout, grid, r, o);
    for (const auto& row : r.rows)
      if (!row.ok) std::cerr << "geardyn sweep: point " << row.point << " failed: " << row.message << "\n";

    if (vm.count("json")) print_json(sweep_json(r, grid, o, path, out_path));
    return static_cast<int>(r.failures ? kSweepFailed : kOk);
  });
}

int cmd_merge(const Args& args) {
  return run("merge", [&] {
    po::options_description opts("geardyn merge options");
    po::positional_options_description pos;
    opts.add_options()("output", po::value<std::string>(), "merged CSV to write (atomically)")
        ("shards", po::value<std::vector<std::string>>(), "shard files written by geardyn sweep --shard I/N, or their journals (--journal) once finished");
    pos.add("output", 1).add("shards", -1);
    po::variables_map vm;
    if (!parse_args(args, "usage: geardyn merge OUT.csv SHARD.csv [SHARD.csv ...]   (SHARD: a --shard CSV or the --journal of a finished shard)", opts, pos, vm)) return 0;
    if (!vm.count("output") || !vm.count("shards")) throw InputError("usage: geardyn merge OUT.csv SHARD.csv [SHARD.csv ...]");
    const auto shards = vm["shards"].as<std::vector<std::string>>();
    std::ostringstream merged;
    check_outputs(vm, {vm["output"].as<std::string>()});
    merge_shards(shards, merged);  // validate everything before touching OUT
    write_file_atomically(vm["output"].as<std::string>(), [&](std::ostream& os) { os << merged.str(); });
    std::cerr << "geardyn merge: " << shards.size() << " shards -> " << vm["output"].as<std::string>() << "\n";
    return 0;
  });
}

}  // namespace geardyn::cli
