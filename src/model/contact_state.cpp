// geardyn — a model held in one contact state (contact_state.hpp).
#include "geardyn/contact_state.hpp"

#include "geardyn/error.hpp"
#include "geardyn/model.hpp"

namespace geardyn {

ContactState parse_contact_state(const std::string& name) {
  if (name == "drive") return ContactState::Drive;
  if (name == "apart") return ContactState::Apart;
  if (name == "single") return ContactState::Single;
  if (name == "double") return ContactState::Double;
  throw InputError("--contact " + name + ": expected drive, apart, single or double");
}

Model with_contact_state(const Model& m, ContactState state) {
  Model out = m;
  for (Mesh& g : out.meshes) {
    if (!g.law || !g.law->has_contact()) continue;  // null: a LinearLaw (model.hpp)
    if ((state == ContactState::Single || state == ContactState::Double) && !g.law->has_stiffness_states())
      throw InputError("--contact " + std::string(state == ContactState::Single ? "single" : "double") + ": mesh '" + g.name +
                       "' has no rectangular stiffness variation");
    g.law = g.law->linear_law_in(state);
  }
  return out;
}

bool has_backlash(const Model& m) {
  for (const Mesh& g : m.meshes)
    if (g.law && g.law->has_clearance()) return true;
  return false;
}

bool has_mesh_law(const Model& m) {
  for (const Mesh& g : m.meshes)
    if (g.law && g.law->has_contact()) return true;
  return false;
}

}  // namespace geardyn
