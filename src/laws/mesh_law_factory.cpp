// geardyn — the gear mesh law in the law registry (element_law.hpp): model files name it through
// the registry, as `law = "gear_mesh"`, and the reader builds a mesh with backlash or stiffness
// keys through it (src/model/model_file.cpp), so that the model layer never sees GearMeshLaw.
//
// Its parameters (SI, named by the mesh's model-file keys; MeshLawSpec in mesh_law.hpp): backlash
// (m; present = a clearance), damping_in_clearance (0 or 1), teeth_pinion (angle phase) or
// mesh_frequency (Hz, frequency phase), phase_offset (rad), stiffness_variation.contact_ratio and
// stiffness_variation.amplitude (rectangular stiffness), stiffness_variation.harmonics.I.* (Fourier
// stiffness) and transmission_error.harmonics.I.* (m) as put_harmonics() (harmonics.hpp) writes them.
#include <string>

#include "geardyn/element_law.hpp"
#include "geardyn/error.hpp"
#include "geardyn/mesh_law.hpp"

namespace geardyn {
namespace {

LawPtr make_gear_mesh_law(const LawArgs& a) {
  std::map<std::string, double> p = a.parameters;
  auto take = [&](const char* key, double& out) {
    const auto it = p.find(key);
    if (it == p.end()) return false;
    out = it->second;
    p.erase(it);
    return true;
  };
  MeshLawSpec spec;
  spec.stiffness = a.linear.stiffness;
  spec.damping = a.linear.damping;
  spec.clearance = take("backlash", spec.backlash);
  double flag = 0.0;
  if (take("damping_in_clearance", flag)) spec.damping_in_clearance = flag != 0.0;
  double teeth = 0.0;
  if (take("teeth_pinion", teeth)) spec.teeth_pinion = static_cast<int>(teeth);
  if (take("mesh_frequency", spec.mesh_frequency_hz)) spec.phase = MeshLawSpec::Phase::Frequency;
  take("phase_offset", spec.phase_offset);
  const bool ratio = take("stiffness_variation.contact_ratio", spec.contact_ratio);
  const bool amplitude = take("stiffness_variation.amplitude", spec.amplitude);
  if (ratio || amplitude) spec.variation = MeshLawSpec::Stiffness::Rectangular;
  spec.stiffness_harmonics = take_harmonics(p, "stiffness_variation.harmonics");
  if (!spec.stiffness_harmonics.empty()) {
    if (spec.variation != MeshLawSpec::Stiffness::Constant)
      throw InputError(a.element + ": law 'gear_mesh': give either a rectangular or a Fourier stiffness, not both");
    spec.variation = MeshLawSpec::Stiffness::Fourier;
  }
  spec.transmission_error = take_harmonics(p, "transmission_error.harmonics");
  if (!p.empty()) throw InputError(a.element + ": law 'gear_mesh' takes no parameter '" + p.begin()->first + "'");
  try {
    return std::make_shared<GearMeshLaw>(spec);
  } catch (const InputError& e) {
    throw InputError(a.element + ": " + e.what());
  }
}

}  // namespace

// Registers the law before main(); the library's consumers link this object whatever they
// reference (CMakeLists.txt: --undefined=geardyn_gear_mesh_law_registered).
extern "C" const bool geardyn_gear_mesh_law_registered = (register_element_law("gear_mesh", make_gear_mesh_law), true);

}  // namespace geardyn
