// geardyn frf — frequency response of mesh forces and shaft torques per unit torque at one rotor:
// direct complex solve and classical modal damping side by side (CSV, table of peaks, or JSON).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "geardyn/mesh_law.hpp"
#include "common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/units.hpp"

namespace geardyn::cli {
namespace {

std::string unit_tag(const std::string& unit) { return unit == "N/(N*m)" ? "N_per_Nm" : "Nm_per_Nm"; }

double phase_deg(std::complex<double> z) { return std::arg(z) * 180.0 / kPi; }

void put(std::string& line, double v) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, res.ptr);
}

void write_frf_csv(std::ostream& os, const FrfResult& r) {
  os << "frequency_hz";
  for (std::size_t k = 0; k < r.outputs.size(); ++k) {
    const std::string u = unit_tag(r.units[k]);
    for (const char* method : {"direct", "modal"})
      os << ',' << r.outputs[k] << '_' << method << "_abs_" << u << ',' << r.outputs[k] << '_' << method << "_phase_deg";
  }
  os << '\n';
  std::string line;
  for (Eigen::Index i = 0; i < r.frequency_hz.size(); ++i) {
    line.clear();
    put(line, r.frequency_hz[i]);
    for (Eigen::Index k = 0; k < r.direct.cols(); ++k)
      for (const Eigen::MatrixXcd* h : {&r.direct, &r.modal}) {
        line += ',';
        put(line, std::abs((*h)(i, k)));
        line += ',';
        put(line, phase_deg((*h)(i, k)));
      }
    line += '\n';
    os << line;
  }
}

/// Local maxima of |H| along the grid (resonance peaks), as (frequency, |H|).
std::vector<std::pair<double, double>> peaks(const FrfResult& r, const Eigen::MatrixXcd& h, Eigen::Index col) {
  std::vector<std::pair<double, double>> p;
  for (Eigen::Index i = 1; i + 1 < h.rows(); ++i) {
    const double a = std::abs(h(i - 1, col)), b = std::abs(h(i, col)), c = std::abs(h(i + 1, col));
    if (b > a && b >= c) p.emplace_back(r.frequency_hz[i], b);
  }
  return p;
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
    // at their mean stiffness, without transmission error.
    const bool linearised = has_mesh_law(file_model);
    const Model m = with_contact_state(file_model, ContactState::Drive);
    if (linearised && !vm.count("json"))
      std::fprintf(stderr, "geardyn frf: linearised about drive-flank contact at the mean mesh stiffness: clearance, stiffness "
                           "variation and transmission error are ignored\n");
    const Coordinates co = Coordinates::from_model(m);
    FrfOptions o;
    o.rotor = vm.count("rotor") ? m.rotor_index(vm["rotor"].as<std::string>()) : 0;
    o.f_min_hz = vm["f-min"].as<double>();
    o.f_max_hz = vm["f-max"].as<double>();
    o.points = vm["points"].as<int>();
    if (vm.count("out")) check_writable(vm["out"].as<std::string>());
    const FrfResult r = frequency_response(m, co, o);

    if (vm.count("json")) {
      nlohmann::json j;
      j["model"] = {{"name", m.name}, {"source", m.source}};
      j["damping"] = damping_text(m);
      j["input_rotor"] = r.input_rotor;
      j["linearised_about"] = linearised ? nlohmann::json("drive-flank contact at the mean stiffness (backlash, stiffness variation and transmission error ignored)") : nlohmann::json(nullptr);
      j["frequency_hz"] = std::vector<double>(r.frequency_hz.data(), r.frequency_hz.data() + r.frequency_hz.size());
      nlohmann::json outs = nlohmann::json::array();
      for (std::size_t k = 0; k < r.outputs.size(); ++k) {
        const Eigen::Index c = static_cast<Eigen::Index>(k);
        nlohmann::json o1{{"name", r.outputs[k]}, {"unit", r.units[k]}};
        for (const auto& [name, h] : {std::pair<const char*, const Eigen::MatrixXcd*>{"direct", &r.direct}, {"modal", &r.modal}}) {
          nlohmann::json re = nlohmann::json::array(), im = nlohmann::json::array(), pk = nlohmann::json::array();
          for (Eigen::Index i = 0; i < h->rows(); ++i) {
            re.push_back(number((*h)(i, c).real()));
            im.push_back(number((*h)(i, c).imag()));
          }
          for (const auto& [f, a] : peaks(r, *h, c)) pk.push_back({{"frequency_hz", f}, {"abs", a}});
          o1[name] = {{"real", re}, {"imag", im}, {"peaks", pk}};
        }
        outs.push_back(o1);
      }
      j["outputs"] = outs;
      j["direct_method"] = "complex solve (K - w^2 M + i w C) with the full damping matrix, in scaled modal coordinates";
      j["modal_method"] = "classical modal damping: diagonal of PhiT*C*Phi";
      if (vm.count("out"))
        write_file_atomically(vm["out"].as<std::string>(), [&](std::ostream& os) { write_frf_csv(os, r); });
      print_json(j);
      return 0;
    }
    if (!vm.count("out")) {
      write_frf_csv(std::cout, r);
      return 0;
    }
    write_file_atomically(vm["out"].as<std::string>(), [&](std::ostream& os) { write_frf_csv(os, r); });
    if (m.damping_model) std::printf("damping: %s\n", damping_text(m).c_str());
    std::printf("frequency response per unit torque at rotor '%s', %d points %g..%g Hz -> %s\n", r.input_rotor.c_str(),
                o.points, o.f_min_hz, o.f_max_hz, vm["out"].as<std::string>().c_str());
    std::printf("resonance peaks on the grid (|H|; direct = full damping matrix, modal = classical damping):\n");
    std::printf("%-22s %-10s %14s %14s %14s %14s\n", "output", "unit", "f_direct_hz", "abs_direct", "f_modal_hz", "abs_modal");
    for (std::size_t k = 0; k < r.outputs.size(); ++k) {
      const auto pd = peaks(r, r.direct, static_cast<Eigen::Index>(k)), pm = peaks(r, r.modal, static_cast<Eigen::Index>(k));
      for (std::size_t i = 0; i < std::max(pd.size(), pm.size()); ++i) {
        auto cell = [](const std::vector<std::pair<double, double>>& p, std::size_t i, bool freq) {
          char b[32];
          if (i >= p.size()) return std::string("-");
          std::snprintf(b, sizeof b, "%.6g", freq ? p[i].first : p[i].second);
          return std::string(b);
        };
        std::printf("%-22s %-10s %14s %14s %14s %14s\n", i == 0 ? r.outputs[k].c_str() : "", i == 0 ? r.units[k].c_str() : "",
                    cell(pd, i, true).c_str(), cell(pd, i, false).c_str(), cell(pm, i, true).c_str(), cell(pm, i, false).c_str());
      }
    }
    return 0;
  });
}

}  // namespace geardyn::cli
