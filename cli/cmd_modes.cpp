// geardyn modes — modal analysis of a model: table or JSON.
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn::cli {
namespace {

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The state of the non-linear meshes and the levels of their rectangular stiffnesses.
void print_modes_contact_state(const ModesReport& r) {
  const char* what = r.state == ContactState::Drive    ? " (teeth in contact at the mean stiffness; the back flank has the same modes)"
                     : r.state == ContactState::Apart  ? " (no mesh stiffness: the gears turn freely within the clearance)"
                     : r.state == ContactState::Single ? " (the rectangular stiffness's single-pair level)"
                                                       : " (the rectangular stiffness's double-pair level)";
  std::printf("state of the non-linear meshes: %s%s\n", r.contact.c_str(), what);
  for (const RectangularStiffness& s : r.stiffness_variation)
    std::printf("mesh '%s': contact ratio %.6g, stiffness %.6g N/m (double pair) / %.6g N/m (single pair), mean %.6g N/m\n",
                s.mesh.c_str(), s.contact_ratio, s.stiffness_double_N_m, s.stiffness_single_N_m, s.stiffness_mean_N_m);
}

void print_table(const Model& m, const ModalAnalysis& a) {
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
    const ModesReport rep = modes_report(load_model(vm), vm.count("contact") ? vm["contact"].as<std::string>() : "drive",
                                         vm.count("contact") > 0);
    if (vm.count("json")) {
      print_json(modes_json(rep));
      return 0;
    }
    if (rep.mesh_law) print_modes_contact_state(rep);
    print_table(rep.model, rep.analysis);
    return 0;
  });
}

}  // namespace geardyn::cli
