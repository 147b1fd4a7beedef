// geardyn — command-line front end. Parses the subcommand and hands over; no model logic here.
#include <cstring>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/suggest.hpp"
#include "geardyn/sweep.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(const geardyn::cli::Args&);
  const char* summary;
};

const Command kCommands[] = {
    {"modes", geardyn::cli::cmd_modes, "natural frequencies, mode shapes, modal damping and its coupling"},
    {"simulate", geardyn::cli::cmd_simulate, "integrate the damped system in time (CVODE, ARKODE, exact or modal): CSV + summary"},
    {"compare", geardyn::cli::cmd_compare, "exact, CVODE and modal superposition on one grid: errors against exact"},
    {"frf", geardyn::cli::cmd_frf, "frequency response per unit torque: full damping vs classical modal damping"},
    {"sweep", geardyn::cli::cmd_sweep, "run a model over a parameter grid on all cores (shardable)"},
    {"periodic", geardyn::cli::cmd_periodic, "periodic steady state by shooting: Floquet multipliers, stability, impact regime"},
    {"frc", geardyn::cli::cmd_frc, "frequency-response curves: continuation with bifurcations, sweeps up and down, stability charts"},
    {"damping", geardyn::cli::cmd_damping, "the damping-assumption report: damping models side by side against the element dampers"},
    {"fit", geardyn::cli::cmd_fit, "estimate model values (e.g. damping) from a measured response by nonlinear least squares"},
    {"merge", geardyn::cli::cmd_merge, "reassemble the shard files of a sweep into one CSV"},
    {"plot", geardyn::cli::cmd_plot, "figures (SVG + PNG, gnuplot): modes, response, compare, contact, runup, stiffness, sweep, work-precision, frc, stability"},
};

void usage(std::ostream& os) {
  os << "geardyn " GEARDYN_VERSION " — time-domain dynamics of geared torsional drivetrains\n\n"
        "usage: geardyn COMMAND [MODEL.toml] [options]   (MODEL defaults to the bundled paper model)\n\n"
        "commands:\n";
  for (const Command& c : kCommands) {
    os << "  " << c.name;
    for (std::size_t i = std::strlen(c.name); i < 10; ++i) os << ' ';
    os << c.summary << "\n";
  }
  os << "\n'geardyn COMMAND --help' lists a command's options. Units are SI; the manual: docs/ (man geardyn).\n\n"
        "exit status: 0 ok, 1 solver/internal failure, 2 bad input or usage, 3 regression gate exceeded,\n"
        "             4 sweep finished with failed points\n";
}

}  // namespace

int main(int argc, char** argv) {
  // The library leaves the allocator alone; this program owns its process, so it keeps the ~10 MB
  // response arrays of every sweep point in the heap instead of letting glibc mmap and unmap them
  // per point (2.6x slower sweeps otherwise; see tune_heap_for_sweeps in geardyn/sweep.hpp).
  geardyn::tune_heap_for_sweeps();
  if (argc < 2) {
    usage(std::cerr);
    return geardyn::cli::kBadInput;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(std::cout);
    return 0;
  }
  if (cmd == "--version" || cmd == "-V") {
    std::cout << "geardyn " GEARDYN_VERSION "\n";
    return 0;
  }
  // Maintenance output, not in the help: the command table, NAME<TAB>SUMMARY per line, read at
  // build time for the man pages and the bash completion (cmake/gen_manpages.sh,
  // cmake/gen_completion.sh). Each command's options: geardyn COMMAND --list-options.
  if (cmd == "--list-commands") {
    for (const Command& c : kCommands) std::cout << c.name << '\t' << c.summary << "\n";
    return 0;
  }
  const geardyn::cli::Args args(argv + 2, argv + argc);
  for (const Command& c : kCommands)
    if (cmd == c.name) return c.run(args);
  std::vector<std::string> names;
  for (const Command& c : kCommands) names.emplace_back(c.name);
  std::cerr << "geardyn: unknown command '" << cmd << "'" << geardyn::did_you_mean(cmd, names) << " (see geardyn --help)\n";
  return geardyn::cli::kBadInput;
}
