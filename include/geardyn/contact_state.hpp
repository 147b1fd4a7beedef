// geardyn — a model held in one contact state, for linear analyses (modes, FRF, fits to an FRF).
//
// Each law says what it becomes in a state (ElementLaw::linear_law_in, element_law.hpp); this file
// applies a state to every mesh of a model and answers which contact laws a model has.
#pragma once

#include <string>

#include "geardyn/element_law.hpp"

namespace geardyn {

struct Model;

/// "drive", "apart", "single" or "double" → ContactState; InputError otherwise.
ContactState parse_contact_state(const std::string& name);
/// m with every mesh whose law has contact states (ElementLaw::has_contact) replaced by its linear
/// law in `state` (ElementLaw::linear_law_in); InputError "--contact single: mesh 'NAME' has no
/// rectangular stiffness variation" for single/double on a contact mesh without stiffness states.
/// Other elements unchanged. The apart model has one more rigid-body mode per separated mesh that
/// cut the network in two.
Model with_contact_state(const Model& m, ContactState state);
/// True if m has a mesh with a clearance (backlash key; ElementLaw::has_clearance).
bool has_backlash(const Model& m);
/// True if m has any mesh with a contact law (backlash, varying stiffness or transmission error;
/// ElementLaw::has_contact).
bool has_mesh_law(const Model& m);

}  // namespace geardyn
