// libFuzzer target: the model loader end to end. TOML text → load_model_string (parse, validate,
// derive) → assemble → analyze_modes → Coordinates::from → initial_state (and the apart-state
// modes of a backlash model). Any input must either
// give a model or raise InputError (SolverError is not expected here); everything else — a crash,
// a sanitizer report, another exception type, a hang — is a finding.
#include <cstdint>
#include <string>

#include "geardyn/contact_state.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/error.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return -1;  // model files are small; larger inputs only slow the search
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const geardyn::Model m = geardyn::load_model_string(text, "fuzz.toml");
    const geardyn::Matrices mats = geardyn::assemble(m);
    const geardyn::ModalAnalysis a = geardyn::analyze_modes(m, mats);
    const geardyn::Coordinates co = geardyn::Coordinates::from(m, mats, a);
    (void)co.initial_state(m);
    if (geardyn::has_backlash(m)) {  // the contact states' linear models (modes --contact)
      const geardyn::Model apart = geardyn::with_contact_state(m, geardyn::ContactState::Apart);
      (void)geardyn::analyze_modes(apart, geardyn::assemble(apart));
    }
  } catch (const geardyn::InputError&) {
  }
  return 0;
}
