// make_golden — regenerates the golden regression data (data/golden/*.csv); see golden.hpp and
// data/golden/README.md. Usually run through the CMake target:  cmake --build BUILD --target golden
//
// usage: geardyn_make_golden OUT_DIR MODEL.toml [MODEL.toml ...]
// For each model writes OUT_DIR/<model file stem>.csv = write_csv(golden_reference(model)),
// atomically (temporary file, then rename). Exit status 0 ok, 1 failure, 2 usage.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <unistd.h>

#include "geardyn/error.hpp"
#include "geardyn/golden.hpp"
#include "geardyn/model_file.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: geardyn_make_golden OUT_DIR MODEL.toml [MODEL.toml ...]\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    for (int a = 2; a < argc; ++a) {
      const std::string path = argv[a];
      std::string stem = path.substr(path.find_last_of('/') + 1);
      if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".toml") == 0) stem.resize(stem.size() - 5);
      const auto t0 = std::chrono::steady_clock::now();
      const geardyn::Response r = geardyn::golden_reference(geardyn::load_model_file(path));
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string out = dir + "/" + stem + ".csv", tmp = out + ".tmp" + std::to_string(::getpid());
      {
        std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
        if (!os) throw geardyn::Error(tmp + ": cannot create");
        geardyn::write_csv(os, r);
        os.flush();
        if (!os) {
          std::remove(tmp.c_str());
          throw geardyn::Error(tmp + ": write failed");
        }
      }
      if (std::rename(tmp.c_str(), out.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw geardyn::Error(out + ": cannot rename the temporary file into place");
      }
      std::printf("%s: %ld samples, every %g s to %g s, long-double exact solve %.2f s -> %s\n", stem.c_str(),
                  static_cast<long>(r.t.size()), geardyn::kGoldenEverySec, r.t[r.t.size() - 1], sec, out.c_str());
    }
  } catch (const geardyn::InputError& e) {
    std::cerr << "geardyn_make_golden: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "geardyn_make_golden: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
