// geardyn CLI — helpers shared by every subcommand. The CLI only parses options, calls the
// library and prints; everything a test or benchmark needs lives in the library.
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geardyn/io.hpp"
#include "geardyn/model.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn::cli {

/// Exit statuses, for every command.
enum Exit : int {
  kOk = 0,          ///< success
  kFailure = 1,     ///< solver or internal failure
  kBadInput = 2,    ///< bad input, usage, or a missing required tool
  kGateFailed = 3,  ///< a regression gate exceeded (compare --fail-above)
  kSweepFailed = 4, ///< a sweep finished with some failed points
};

namespace po = boost::program_options;

/// The bundled paper model: geardyn::data_dir() + "/paper2022.toml" ($GEARDYN_DATA_DIR overrides
/// the data folder; see include/geardyn/data_dir.hpp).
std::string default_model_path();

/// Adds the positional MODEL and --set KEY=VALUE (repeatable) to a command's options.
void add_model_options(po::options_description& opts, po::positional_options_description& pos);

/// Parses args (after the subcommand name) against opts/pos; prints help and returns false on
/// --help. Throws po::error on bad usage. Args that are exactly "--list-options" (maintenance, not
/// in the help) print the options in a machine-readable form and return false: one line per
/// option, "option<TAB>--NAME<TAB>value|flag<TAB>DESCRIPTION", then one per positional argument
/// in order, "positional<TAB>NAME<TAB>1|many<TAB>DESCRIPTION" (the man pages and the bash
/// completion are generated from it and --help).
bool parse_args(const std::vector<std::string>& args, const std::string& usage, const po::options_description& opts,
                const po::positional_options_description& pos, po::variables_map& vm);

/// A command-line option that overrides a [simulation] key (e.g. --t-end → simulation.t_end).
struct Shortcut {
  const char* option;
  const char* key;
};

/// The --set KEY=VALUE options in the order given (parse_override each; none without --set).
std::vector<Override> set_overrides(const po::variables_map& vm);

/// Loads MODEL (or the bundled default) with the --set overrides, then the shortcut options that
/// were given (as overrides "simulation.KEY", validated like the file's own values: a bad value is
/// reported as "--t-end -1: …").
Model load_model(const po::variables_map& vm, const std::vector<Shortcut>& shortcuts = {});

/// Every file the command was given, for check_outputs: the model (the bundled one when none was
/// named), and the files of --csv, input (plot's positional), --from-state, --points (sweep's CSV),
/// --measured and merge's shards, where the command has them.
std::vector<std::string> input_files(const po::variables_map& vm);

/// Before anything is computed: each output's directory is writable (check_writable) and no output
/// is a file the command was given (check_outputs_not_inputs: exit 2, nothing written).
void check_outputs(const po::variables_map& vm, const std::vector<std::string>& outputs);

/// SIGINT and SIGTERM end the program at once with status 130 / 143 and one line on stderr,
/// after removing the temporary files of writes in progress (geardyn::remove_temporary_files:
/// write_file_atomically, plots): an interrupted run leaves the previous output file (or none),
/// never a partial one. run() installs them. Every file the CLI writes is written atomically:
/// geardyn::write_file_atomically (geardyn/io.hpp), figures by plot.hpp.
void install_signal_handlers();

/// JSON of a double (NaN/inf become null) and the model's damping in one line: report_json.hpp.
inline nlohmann::json number(double v) { return json_number(v); }
using geardyn::damping_text;

/// Prints a command's --json object on stdout (indent 2, newline), with "schema_version" added.
/// Every --json output goes through here.
void print_json(nlohmann::json j);

/// Runs a command body, mapping exceptions to messages on stderr and exit statuses.
int run(const std::string& command, const std::function<int()>& body);

/// True when stderr is a terminal (progress bars are drawn only then).
bool stderr_is_terminal();

}  // namespace geardyn::cli
