// geardyn frf — frequency response of mesh forces and shaft torques per unit torque at one rotor:
// direct complex solve and classical modal damping side by side (CSV, table of peaks, or JSON).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "common.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/contact_state.hpp"
#include "geardyn/report_json.hpp"

namespace geardyn::cli {
namespace {

// The table of resonance peaks (`--out`: the CSV went to the file).
void print_frf_peaks(const FrfReport& rep, const std::string& out) {
  const FrfResult& r = rep.result;
  if (rep.model.damping_model) std::printf("damping: %s\n", damping_text(rep.model).c_str());
  std::printf("frequency response per unit torque at rotor '%s', %d points %g..%g Hz -> %s\n", r.input_rotor.c_str(),
              rep.options.points, rep.options.f_min_hz, rep.options.f_max_hz, out.c_str());
  std::printf("resonance peaks on the grid (|H|; direct = full damping matrix, modal = classical damping):\n");
  std::printf("%-22s %-10s %14s %14s %14s %14s\n", "output", "unit", "f_direct_hz", "abs_direct", "f_modal_hz", "abs_modal");
  auto cell = [](const std::vector<FrfGridPeak>& p, std::size_t i, bool freq) {
    char b[32];
    if (i >= p.size()) return std::string("-");
    std::snprintf(b, sizeof b, "%.6g", freq ? p[i].frequency_hz : p[i].abs);
    return std::string(b);
  };
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    const auto pd = frf_grid_peaks(r, r.direct, static_cast<Eigen::Index>(k)), pm = frf_grid_peaks(r, r.modal, static_cast<Eigen::Index>(k));
    for (std::size_t i = 0; i < std::max(pd.size(), pm.size()); ++i)
      std::printf("%-22s %-10s %14s %14s %14s %14s\n", i == 0 ? r.outputs[k].c_str() : "", i == 0 ? r.units[k].c_str() : "",
                  cell(pd, i, true).c_str(), cell(pd, i, false).c_str(), cell(pm, i, true).c_str(), cell(pm, i, false).c_str());
  }
}

}  // namespace

int cmd_frf(const Args& args) {
  return run("frf", [&] {
    po::options_description opts("geardyn frf options");
    po::positional_options_description pos;
    add_model_options(opts, pos);
    opts.add_options()
        ("rotor", po::value<std::string>(), "rotor the unit torque acts on (default: the first rotor)")
        ("f-min", po::value<double>()->default_value(1.0), "lowest frequency, Hz (> 0)")
        ("f-max", po::value<double>()->default_value(20000.0), "highest frequency, Hz (> f-min)")
        ("points", po::value<int>()->default_value(400), "log-spaced frequencies (>= 2)")
        ("out", po::value<std::string>(), "write the CSV here (atomically) instead of to standard output")
        ("json", "print one JSON object (frequencies, complex responses, peaks) instead of CSV");
    po::variables_map vm;
    if (!parse_args(args,
                    "usage: geardyn frf [MODEL.toml] [--rotor NAME] [--f-min HZ] [--f-max HZ] [--points N] "
                    "[--out FILE.csv] [--json] [--set KEY=VALUE ...]\n\n"
                    "Mesh forces (N per N*m) and shaft torques (N*m per N*m) per unit torque at a rotor, from the\n"
                    "complex solve with the full damping matrix ('direct') and from classical modal damping\n"
                    "('modal', diagonal of PhiT*C*Phi). Where they differ, the classical assumption is wrong.",
                    opts, pos, vm))
      return 0;
    const Model file_model = load_model(vm);
    // A frequency response is linear: non-linear meshes are linearised about drive-flank contact
    // at their mean stiffness, without transmission error (frf_report).
    if (has_mesh_law(file_model) && !vm.count("json"))
      std::fprintf(stderr, "geardyn frf: linearised about drive-flank contact at the mean mesh stiffness: clearance, stiffness "
                           "variation and transmission error are ignored\n");
    const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "";
    if (!out.empty()) check_outputs(vm, {out});
    std::optional<std::string> rotor;
    if (vm.count("rotor")) rotor = vm["rotor"].as<std::string>();
    const FrfReport rep = frf_report(file_model, rotor, vm["f-min"].as<double>(), vm["f-max"].as<double>(), vm["points"].as<int>());
    auto write_out = [&] { write_file_atomically(out, [&](std::ostream& os) { write_frf_csv(os, rep.result); }); };
    if (vm.count("json")) {
      if (!out.empty()) write_out();
      print_json(frf_json(rep));
      return 0;
    }
    if (out.empty()) {
      write_frf_csv(std::cout, rep.result);
      return 0;
    }
    write_out();
    print_frf_peaks(rep, out);
    return 0;
  });
}

}  // namespace geardyn::cli
