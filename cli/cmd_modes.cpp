// geardyn modes — modal analysis of a model: table or JSON.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/error.hpp"
#include "common.hpp"
#include "geardyn/modal.hpp"

namespace geardyn::cli {
namespace {

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void print_table(const Model& m, const Matrices& mats, const ModalAnalysis& a) {
  const Eigen::Index n = a.omega_rad_s.size();
  std::printf("model: %s (%s)\n", m.name.c_str(), m.source.c_str());
  if (!m.description.empty()) std::printf("%s\n", m.description.substr(0, m.description.find('\n')).c_str());
  if (m.damping_model) std::printf("damping: %s\n", damping_text(m).c_str());
  std::printf("%zu degrees of freedom (rotor angles, rad):", a.dofs.size());
  for (const auto& d : a.dofs) std::printf(" %s", d.c_str());
  std::printf("\n\n%4s  %16s  %16s  %5s  %13s\n", "mode", "frequency_hz", "omega_rad_s", "rigid", "damping_ratio");
  for (Eigen::Index j = 0; j < n; ++j)
    std::printf("%4ld  %16.9g  %16.9g  %5s  %13s\n", static_cast<long>(j + 1), a.frequency_hz[j], a.omega_rad_s[j],
                a.rigid[static_cast<std::size_t>(j)] ? "yes" : "no", fmt("%.6g", a.damping_ratio[j]).c_str());

  auto header = [&](const char* first) {
    std::printf("%-14s", first);
    for (Eigen::Index j = 0; j < n; ++j) std::printf("  %12s", ("mode " + std::to_string(j + 1)).c_str());
    std::printf("\n");
  };
  std::printf("\nmode shapes (unit Euclidean norm, largest component positive):\n");
  header("rotor");
  for (std::size_t i = 0; i < a.dofs.size(); ++i) {
    std::printf("%-14s", a.dofs[i].c_str());
    for (Eigen::Index j = 0; j < n; ++j) std::printf("  %12.7f", a.shapes(static_cast<Eigen::Index>(i), j));
    std::printf("\n");
  }
  if (a.strain_energy_share.rows() > 0) {
    std::printf("\nstrain-energy share per mode [%%]:\n");
    header("element");
    for (Eigen::Index e = 0; e < a.strain_energy_share.rows(); ++e) {
      std::printf("%-14s", a.element_names[static_cast<std::size_t>(e)].c_str());
      for (Eigen::Index j = 0; j < n; ++j) std::printf("  %12s", fmt("%.4f", 100.0 * a.strain_energy_share(e, j)).c_str());
      std::printf("\n");
    }
  }
  std::printf("\nmodal damping coupling |c_ij|/sqrt(c_ii*c_jj) of PhiT*C*Phi (elastic modes; '-' undefined):\n");
  header("");
  for (Eigen::Index i = 0; i < n; ++i) {
    std::printf("%-14s", ("mode " + std::to_string(i + 1)).c_str());
    for (Eigen::Index j = 0; j < n; ++j) std::printf("  %12s", fmt("%.6f", a.coupling(i, j)).c_str());
    std::printf("\n");
  }
  std::printf("\nnon-proportionality index (largest off-diagonal coupling; 0 = classical damping is exact): %s\n",
              fmt("%.6g", a.non_proportionality_index).c_str());
  (void)mats;
}

}  // namespace

int cmd_modes(const Args& args) {
  return run("modes", [&] {
    po::options_description opts("geardyn modes options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()("json", "print one JSON object instead of the table")(
        "contact", po::value<std::string>(),
        "non-linear meshes: the modes of one state, drive (teeth in contact at the mean stiffness, the default), apart "
        "(backlash), single or double (a rectangular stiffness's one- or two-pair level)");
    po::variables_map vm;
    if (!parse_args(args, "usage: geardyn modes [MODEL.toml] [--contact drive|apart|single|double] [--json] [--set KEY=VALUE ...]", opts,
                    pos, vm))
      return 0;
    const Model file_model = load_model(vm);
    const std::string contact = vm.count("contact") ? vm["contact"].as<std::string>() : "drive";
    const ContactState state = parse_contact_state(contact);
    if (state == ContactState::Apart && !has_backlash(file_model))
      throw InputError("--contact " + contact + ": the model has no backlash mesh (every mesh is always in contact)");
    if (vm.count("contact") && !has_mesh_law(file_model))
      throw InputError("--contact " + contact + ": the model has no non-linear mesh (backlash or varying stiffness)");
    const Model m = with_contact_state(file_model, state);
    const Matrices mats = assemble(m);
    const ModalAnalysis a = analyze_modes(m, mats);
    if (!vm.count("json")) {
      if (has_mesh_law(file_model)) {
        const char* what = state == ContactState::Drive    ? " (teeth in contact at the mean stiffness; the back flank has the same modes)"
                           : state == ContactState::Apart  ? " (no mesh stiffness: the gears turn freely within the clearance)"
                           : state == ContactState::Single ? " (the rectangular stiffness's single-pair level)"
                                                           : " (the rectangular stiffness's double-pair level)";
        std::printf("state of the non-linear meshes: %s%s\n", contact.c_str(), what);
        for (const Mesh& g : file_model.meshes)
          if (const auto* law = dynamic_cast<const GearMeshLaw*>(g.law.get()); law && law->rectangular()) {
            const auto lv = law->rectangular_levels();
            std::printf("mesh '%s': contact ratio %.6g, stiffness %.6g N/m (double pair) / %.6g N/m (single pair), mean %.6g N/m\n",
                        g.name.c_str(), law->spec().contact_ratio, lv[0], lv[1], law->spec().stiffness);
          }
      }
      print_table(m, mats, a);
      return 0;
    }
    nlohmann::json j;
    j["model"] = {{"name", m.name}, {"description", m.description}, {"source", m.source}};
    j["damping"] = damping_text(m);
    if (has_mesh_law(file_model)) {
      j["contact_state"] = contact;
      nlohmann::json ms = nlohmann::json::array();
      for (const Mesh& g : file_model.meshes)
        if (const auto* law = dynamic_cast<const GearMeshLaw*>(g.law.get()); law && law->rectangular()) {
          const auto lv = law->rectangular_levels();
          ms.push_back({{"mesh", g.name}, {"contact_ratio", law->spec().contact_ratio}, {"stiffness_double_N_m", lv[0]},
                        {"stiffness_single_N_m", lv[1]}, {"stiffness_mean_N_m", law->spec().stiffness}});
        }
      j["stiffness_variation"] = ms;
    }
    j["dofs"] = a.dofs;
    j["rigid_tolerance"] = kRigidTolerance;
    nlohmann::json modes = nlohmann::json::array();
    for (Eigen::Index k = 0; k < a.omega_rad_s.size(); ++k) {
      modes.push_back({{"index", k + 1},
                       {"frequency_hz", a.frequency_hz[k]},
                       {"omega_rad_s", a.omega_rad_s[k]},
                       {"rigid_body", static_cast<bool>(a.rigid[static_cast<std::size_t>(k)])},
                       {"damping_ratio", number(a.damping_ratio[k])},
                       {"shape", json_vector(a.shapes.col(k))},
                       {"shape_mass_normalized", json_vector(a.shapes_mass_normalized.col(k))},
                       {"strain_energy_share", json_vector(a.strain_energy_share.col(k))}});
    }
    j["modes"] = modes;
    j["elements"] = a.element_names;
    j["modal_damping_coupling"] = json_matrix(a.coupling);
    j["non_proportionality_index"] = number(a.non_proportionality_index);
    j["matrices"] = {{"M", json_matrix(mats.M)}, {"C", json_matrix(mats.C)}, {"K", json_matrix(mats.K)},
                     {"units", {{"M", "kg*m^2"}, {"C", "N*m*s/rad"}, {"K", "N*m/rad"}}}};
    print_json(j);
    return 0;
  });
}

}  // namespace geardyn::cli
