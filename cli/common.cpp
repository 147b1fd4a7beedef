#include "common.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <unistd.h>

#include "geardyn/error.hpp"

namespace geardyn::cli {

std::string data_dir() {
  if (const char* d = std::getenv("GEARDYN_DATA_DIR"); d && *d) return d;
  return GEARDYN_DATA_DIR;
}

std::string default_model_path() { return data_dir() + "/paper2022.toml"; }

void add_model_options(po::options_description& opts, po::positional_options_description& pos) {
  opts.add_options()
      ("model", po::value<std::string>(), "model file (TOML); default: the bundled data/paper2022.toml")
      ("set", po::value<std::vector<std::string>>()->composing(),
       "override a model value, KEY=VALUE (repeatable), e.g. mesh.main.damping_ratio=0.1, "
       "'shaft.*.damping_ratio=0.005', 'shaft.I.diameter=15 mm'");
  pos.add("model", 1);
}

bool parse_args(const std::vector<std::string>& args, const std::string& usage, const po::options_description& opts,
                const po::positional_options_description& pos, po::variables_map& vm) {
  po::options_description all(opts);
  all.add_options()("help,h", "show this help");
  po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << usage << "\n\n" << all << "\n";
    return false;
  }
  po::notify(vm);
  return true;
}

Model load_model(const po::variables_map& vm) {
  const std::string path = vm.count("model") ? vm["model"].as<std::string>() : default_model_path();
  std::vector<Override> overrides;
  if (vm.count("set"))
    for (const auto& s : vm["set"].as<std::vector<std::string>>()) overrides.push_back(parse_override(s));
  return load_model_file(path, overrides);
}

void check_writable(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(path + ": cannot write here (directory '" + dir + "' is missing or not writable)");
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  check_writable(path);
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(rd() % 1000000);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(path + ": cannot create the temporary file " + tmp);
      write(out);
      out.flush();
      if (!out) throw Error(path + ": write failed (disk full?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) throw Error(path + ": cannot rename the temporary file into place");
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

int run(const std::string& command, const std::function<int()>& body) {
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
  } catch (const std::exception& e) {
    std::cerr << "geardyn " << command << ": internal error: " << e.what() << "\n";
    return kFailure;
  }
}

}  // namespace geardyn::cli
