// geardyn — the reports of the linear analyses and solver checks: modes, frf, compare, periodic
// (report_json.hpp), shared by the CLI and the Python module.

#include "geardyn/error.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn {
namespace {

// The meshes of m with a rectangular stiffness variation, with their two levels.
std::vector<RectangularStiffness> rectangular_stiffnesses(const Model& m) {
  std::vector<RectangularStiffness> out;
  for (const Mesh& g : m.meshes)
    if (const auto* law = dynamic_cast<const GearMeshLaw*>(g.law.get()); law && law->rectangular()) {
      const auto lv = law->rectangular_levels();
      out.push_back({g.name, law->spec().contact_ratio, lv[0], lv[1], law->spec().stiffness});
    }
  return out;
}

// One mode of a modal analysis: index (1-based), frequency, rigid flag, damping, shapes.
nlohmann::json mode_json(const ModalAnalysis& a, Eigen::Index k) {
  return {{"index", k + 1},
          {"frequency_hz", a.frequency_hz[k]},
          {"omega_rad_s", a.omega_rad_s[k]},
          {"rigid_body", static_cast<bool>(a.rigid[static_cast<std::size_t>(k)])},
          {"damping_ratio", json_number(a.damping_ratio[k])},
          {"shape", json_vector(a.shapes.col(k))},
          {"shape_mass_normalized", json_vector(a.shapes_mass_normalized.col(k))},
          {"strain_energy_share", json_vector(a.strain_energy_share.col(k))}};
}

}  // namespace

ModesReport modes_report(const Model& file_model, const std::string& contact, bool contact_given) {
  ModesReport r;
  r.contact = contact;
  r.state = parse_contact_state(contact);
  if (r.state == ContactState::Apart && !has_backlash(file_model))
    throw InputError("--contact " + contact + ": the model has no backlash mesh (every mesh is always in contact)");
  r.mesh_law = has_mesh_law(file_model);
  if (contact_given && !r.mesh_law)
    throw InputError("--contact " + contact + ": the model has no non-linear mesh (backlash or varying stiffness)");
  r.model = with_contact_state(file_model, r.state);
  r.mats = assemble(r.model);
  r.analysis = analyze_modes(r.model, r.mats);
  r.stiffness_variation = rectangular_stiffnesses(file_model);
  return r;
}

nlohmann::json modes_json(const ModesReport& r) {
  const Model& m = r.model;
  const ModalAnalysis& a = r.analysis;
  nlohmann::json j;
  j["model"] = {{"name", m.name}, {"description", m.description}, {"source", m.source}};
  j["damping"] = damping_text(m);
  if (r.mesh_law) {
    j["contact_state"] = r.contact;
    nlohmann::json ms = nlohmann::json::array();
    for (const RectangularStiffness& s : r.stiffness_variation)
      ms.push_back({{"mesh", s.mesh},
                    {"contact_ratio", s.contact_ratio},
                    {"stiffness_double_N_m", s.stiffness_double_N_m},
                    {"stiffness_single_N_m", s.stiffness_single_N_m},
                    {"stiffness_mean_N_m", s.stiffness_mean_N_m}});
    j["stiffness_variation"] = ms;
  }
  j["dofs"] = a.dofs;
  j["rigid_tolerance"] = kRigidTolerance;
  nlohmann::json modes = nlohmann::json::array();
  for (Eigen::Index k = 0; k < a.omega_rad_s.size(); ++k) modes.push_back(mode_json(a, k));
  j["modes"] = modes;
  j["elements"] = a.element_names;
  j["modal_damping_coupling"] = json_matrix(a.coupling);
  j["non_proportionality_index"] = json_number(a.non_proportionality_index);
  j["matrices"] = {{"M", json_matrix(r.mats.M)},
                   {"C", json_matrix(r.mats.C)},
                   {"K", json_matrix(r.mats.K)},
                   {"units", {{"M", "kg*m^2"}, {"C", "N*m*s/rad"}, {"K", "N*m/rad"}}}};
  return j;
}

}  // namespace geardyn
