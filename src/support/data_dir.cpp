#include "geardyn/data_dir.hpp"

#include <dlfcn.h>
#include <link.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <string>

// Set by CMakeLists.txt for this file only: absolute paths of the build and source trees' data,
// the configured installed data folder, and the relative paths from the install bin/ and lib/
// folders to it.
#ifndef GEARDYN_SOURCE_DATA_DIR
#error "GEARDYN_SOURCE_DATA_DIR must be defined"
#endif

namespace geardyn {
namespace {

bool is_dir(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string dirname_of(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : p.substr(0, slash));
}

std::string real_path(const std::string& p) {
  char buf[PATH_MAX];
  return ::realpath(p.c_str(), buf) ? std::string(buf) : std::string();
}

// Absolute, symlink-free path of the executable or shared library that contains this function;
// empty if unknown. For the main program dladdr reports argv[0], hence /proc/self/exe there.
std::string this_binary() {
  Dl_info info{};
  link_map* lm = nullptr;
  if (::dladdr1(reinterpret_cast<void*>(&this_binary), &info, reinterpret_cast<void**>(&lm), RTLD_DL_LINKMAP) != 0 &&
      lm != nullptr && lm->l_name != nullptr && lm->l_name[0] != '\0')
    return real_path(lm->l_name);
  return real_path("/proc/self/exe");
}

bool inside(const std::string& path, const std::string& dir) {
  return !dir.empty() && path.size() > dir.size() && path.compare(0, dir.size(), dir) == 0 && path[dir.size()] == '/';
}

}  // namespace

std::string data_dir() {
  if (const char* d = std::getenv("GEARDYN_DATA_DIR"); d && *d) return d;
  const std::string bin = this_binary();
  if (!bin.empty()) {
    const std::string dir = dirname_of(bin);
    for (const char* rel : {GEARDYN_BINDIR_TO_DATA, GEARDYN_LIBDIR_TO_DATA}) {
      const std::string candidate = real_path(dir + "/" + rel);
      if (!candidate.empty() && is_dir(candidate)) return candidate;
    }
  }
  const std::string build_tree = real_path(GEARDYN_BUILD_TREE_DIR);
  if (inside(bin, build_tree) && is_dir(GEARDYN_SOURCE_DATA_DIR)) return GEARDYN_SOURCE_DATA_DIR;
  if (is_dir(GEARDYN_INSTALL_DATA_DIR)) return GEARDYN_INSTALL_DATA_DIR;
  if (is_dir(GEARDYN_SOURCE_DATA_DIR)) return GEARDYN_SOURCE_DATA_DIR;
  return GEARDYN_INSTALL_DATA_DIR;
}

}  // namespace geardyn
