#include "common.hpp"

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <unistd.h>

#include "geardyn/data_dir.hpp"
#include "geardyn/error.hpp"
#include "geardyn/io.hpp"
#include "geardyn/suggest.hpp"

namespace geardyn::cli {

std::string default_model_path() { return geardyn::data_dir() + "/paper2022.toml"; }

void add_model_options(po::options_description& opts, po::positional_options_description& pos) {
  opts.add_options()
      ("model", po::value<std::string>(), "model file (TOML); default: the bundled data/paper2022.toml")
      ("set", po::value<std::vector<std::string>>()->composing(),
       "override a model value, KEY=VALUE (repeatable), e.g. mesh.main.damping_ratio=0.1, "
       "'shaft.*.damping_ratio=0.005', 'shaft.I.diameter=15 mm'");
  pos.add("model", 1);
}

namespace {

// The --list-options lines (common.hpp). A description has no tab or newline of its own.
void list_options(const po::options_description& opts, const po::positional_options_description& pos) {
  const auto description_of = [&](const std::string& name) {
    const po::option_description* d = opts.find_nothrow(name, false);
    return d ? d->description() : std::string();
  };
  for (const auto& o : opts.options())
    std::cout << "option\t--" << o->long_name() << '\t' << (o->semantic()->max_tokens() > 0 ? "value" : "flag") << '\t'
              << o->description() << "\n";
  const unsigned count = pos.max_total_count();
  const bool unlimited = count == std::numeric_limits<unsigned>::max();
  const std::string trailing = unlimited ? pos.name_for_position(count - 1) : std::string();
  for (unsigned i = 0; unlimited || i < count; ++i) {
    const std::string& name = pos.name_for_position(i);
    const bool many = unlimited && name == trailing;
    std::cout << "positional\t" << name << '\t' << (many ? "many" : "1") << '\t' << description_of(name) << "\n";
    if (many) break;
  }
}

}  // namespace

bool parse_args(const std::vector<std::string>& args, const std::string& usage, const po::options_description& opts,
                const po::positional_options_description& pos, po::variables_map& vm) {
  po::options_description all(opts);
  all.add_options()("help,h", "show this help");
  if (args.size() == 1 && args[0] == "--list-options") {
    list_options(all, pos);
    return false;
  }
  try {
    po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  } catch (const po::unknown_option& e) {  // every command's unknown --option, with the did-you-mean
    const std::string given = e.get_option_name();
    std::vector<std::string> known;
    if (given.rfind("--", 0) == 0)
      for (const auto& o : all.options()) known.push_back("--" + o->long_name());
    throw po::error(e.what() + did_you_mean(given, known));
  }
  if (vm.count("help")) {
    std::cout << usage << "\n\n" << all << "\n";
    return false;
  }
  po::notify(vm);
  return true;
}

std::vector<Override> set_overrides(const po::variables_map& vm) {
  std::vector<Override> out;
  if (vm.count("set"))
    for (const auto& s : vm["set"].as<std::vector<std::string>>()) out.push_back(parse_override(s));
  return out;
}

Model load_model(const po::variables_map& vm, const std::vector<Shortcut>& shortcuts) {
  const std::string path = vm.count("model") ? vm["model"].as<std::string>() : default_model_path();
  std::vector<Override> overrides = set_overrides(vm);
  // Command-line shortcuts are overrides of [simulation], validated like the file's own values.
  for (const Shortcut& sc : shortcuts)
    if (vm.count(sc.option))
      overrides.emplace_back(std::string("simulation.") + sc.key, vm[sc.option].as<std::string>(),
                             std::string("--") + sc.option + " " + vm[sc.option].as<std::string>());
  return load_model_file(path, overrides);
}

std::vector<std::string> input_files(const po::variables_map& vm) {
  std::vector<std::string> in;
  const auto add = [&](const char* option) {
    if (!vm.count(option)) return;
    const boost::any& v = vm[option].value();
    if (const auto* s = boost::any_cast<std::string>(&v)) in.push_back(*s);
    if (const auto* l = boost::any_cast<std::vector<std::string>>(&v)) in.insert(in.end(), l->begin(), l->end());
  };
  in.push_back(vm.count("model") ? vm["model"].as<std::string>() : default_model_path());
  for (const char* option : {"input", "csv", "from-state", "points", "measured", "shards"}) add(option);
  return in;
}

void check_outputs(const po::variables_map& vm, const std::vector<std::string>& outputs) {
  for (const std::string& o : outputs) check_writable(o);
  check_outputs_not_inputs(outputs, input_files(vm));
}

namespace {

extern "C" void on_terminating_signal(int sig) {
  // Only async-signal-safe calls here: remove_temporary_files (kill, waitpid, unlink), write, _exit.
  remove_temporary_files();
  const char* msg = sig == SIGINT ? "geardyn: interrupted by SIGINT; no partial output file is left behind\n"
                                  : "geardyn: terminated by SIGTERM; no partial output file is left behind\n";
  const ssize_t ignored = ::write(STDERR_FILENO, msg, std::strlen(msg));
  (void)ignored;
  ::_exit(128 + sig);
}

}  // namespace

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_terminating_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void print_json(nlohmann::json j) {
  j["schema_version"] = kJsonSchemaVersion;
  std::cout << j.dump(2) << "\n";
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

int run(const std::string& command, const std::function<int()>& body) {
  install_signal_handlers();
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "geardyn " << command << ": error: " << e.what() << "\n";
    return kBadInput;
  } catch (const po::error& e) {
    std::cerr << "geardyn " << command << ": usage error: " << e.what() << " (see geardyn " << command << " --help)\n";
    return kBadInput;
  } catch (const SolverError& e) {
    std::cerr << "geardyn " << command << ": solver failed: " << e.what() << "\n";
    return kFailure;
  } catch (const ToolError& e) {
    std::cerr << "geardyn " << command << ": " << e.what() << "\n";
    return kFailure;
  } catch (const std::exception& e) {
    std::cerr << "geardyn " << command << ": internal error: " << e.what() << "\n";
    return kFailure;
  }
}

}  // namespace geardyn::cli
