// geardyn as a library: load a model, print its natural frequencies, run the exact solver and
// CVODE on a short scenario and print how far apart their mesh forces are.
//
// Build against an installed geardyn (README "Using geardyn as a library"):
//     cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
//     ./build-examples/modes_and_solvers [MODEL.toml]     (default: data_dir()/paper2022.toml)
#include <cstdio>
#include <exception>
#include <string>

#include "geardyn/geardyn.hpp"

int main(int argc, char** argv) {
  try {
    const std::string path = argc > 1 ? argv[1] : geardyn::data_dir() + "/paper2022.toml";
    geardyn::Model m = geardyn::load_model_file(path);
    std::printf("model: %s (%s)\n", m.name.c_str(), path.c_str());

    const geardyn::ModalAnalysis a = geardyn::analyze_modes(m);
    for (Eigen::Index k = 0; k < a.frequency_hz.size(); ++k)
      std::printf("mode %d: %.2f Hz%s\n", static_cast<int>(k + 1), a.frequency_hz[k], a.rigid[k] ? " (rigid)" : "");

    m.simulation.t_end = 0.5;  // s: a short run of the model's own scenario
    const geardyn::Coordinates co = geardyn::Coordinates::from_model(m);
    const geardyn::Response exact = geardyn::solve_exact(m, co, geardyn::ExactOptions::from_settings(m.simulation));
    const geardyn::Response cvode = geardyn::solve_cvode(m, co, geardyn::CvodeOptions::from_settings(m.simulation));
    const geardyn::ErrorMetric e = geardyn::compare_responses(cvode, exact).mesh_force;
    std::printf("CVODE vs exact over 0..%g s: max mesh-force difference %.3e N (relative %.3e, at t = %.6f s)\n",
                m.simulation.t_end, e.max_abs, e.relative(), e.t_at_max);
    return 0;
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "modes_and_solvers: %s\n", ex.what());
    return 1;
  }
}
