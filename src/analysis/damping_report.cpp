// geardyn — the damping-assumption report (see damping_report.hpp).
#include "geardyn/damping_report.hpp"

#include <chrono>
#include <cmath>
#include <ostream>
#include <limits>

#include "geardyn/columns.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/damping.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

using Eigen::Index;

struct Candidate {
  std::string name, set;
  Model model;
};

// The report's assumptions on model `m` (its own [damping] last, when it has one).
std::vector<Candidate> candidates(const Model& m, std::vector<std::string>& notes) {
  Model ref = m;
  ref.damping_model = nullptr;
  auto with = [&](DampingKind k) {
    Model x = ref;
    DampingSpec s;
    s.kind = k;
    s.source = m.source;
    x.damping_model = make_damping_model(s, ref);
    return x;
  };
  const ModalAnalysis a = analyze_modes(ref);
  std::vector<Candidate> out{{"elements", "damping.model=elements", ref},
                             {"classical", "damping.model=classical", with(DampingKind::Classical)}};
  // A Rayleigh fit needs two elastic modes, and ratios it can fit without damping another mode negatively.
  if (a.rigid.size() - a.rigid_count < 2) {
    notes.push_back("rayleigh left out: the model has one elastic mode");
  } else {
    try {
      out.push_back({"rayleigh", "damping.model=rayleigh", with(DampingKind::Rayleigh)});
    } catch (const InputError& e) {
      notes.push_back(std::string("rayleigh left out: ") + e.what());
    }
  }
  out.push_back({"modal", "damping.model=modal", with(DampingKind::Modal)});
  if (m.damping_model) out.push_back({"file", "", m});
  return out;
}

// |H| of every output at f (Hz).
Eigen::VectorXd frf_abs(const Model& m, const Coordinates& co, std::size_t rotor, double f) {
  return frf_direct(m, co, rotor, 2.0 * kPi * f).cwiseAbs();
}

// The largest interior local maximum of |H_o| on the scan f (between the neighbouring modes), refined
// by golden-section search on the bracket around it. No peak (NaN) when |H_o| has none there.
FrfPeak locate_peak(const Model& m, const Coordinates& co, std::size_t rotor, Index o, const std::vector<double>& f,
                    const std::vector<Eigen::VectorXd>& h) {
  Index best = -1;
  for (Index i = 1; i + 1 < static_cast<Index>(f.size()); ++i) {
    const double v = h[static_cast<std::size_t>(i)][o];
    if (v > h[static_cast<std::size_t>(i - 1)][o] && v >= h[static_cast<std::size_t>(i + 1)][o] &&
        (best < 0 || v > h[static_cast<std::size_t>(best)][o]))
      best = i;
  }
  if (best < 0) return {kNaN, kNaN};
  double a = std::log(f[static_cast<std::size_t>(best - 1)]), b = std::log(f[static_cast<std::size_t>(best + 1)]);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  auto value = [&](double x) { return frf_abs(m, co, rotor, std::exp(x))[o]; };
  double x1 = b - g * (b - a), x2 = a + g * (b - a), v1 = value(x1), v2 = value(x2);
  while (b - a > 1e-11) {
    if (v1 > v2) {
      b = x2; x2 = x1; v2 = v1; x1 = b - g * (b - a); v1 = value(x1);
    } else {
      a = x1; x1 = x2; v1 = v2; x2 = a + g * (b - a); v2 = value(x2);
    }
  }
  const double x = 0.5 * (a + b);
  return {std::exp(x), value(x)};
}

// Per output and elastic mode, the peak between the neighbouring modes' geometric means.
std::vector<std::vector<FrfPeak>> frf_peaks(const Model& m, const Coordinates& co, std::size_t rotor, const std::vector<double>& mode_hz,
                                            Index outputs) {
  constexpr int kScan = 400;
  std::vector<std::vector<FrfPeak>> peaks(static_cast<std::size_t>(outputs), std::vector<FrfPeak>(mode_hz.size()));
  for (std::size_t j = 0; j < mode_hz.size(); ++j) {
    const double lo = j == 0 ? mode_hz[0] / 3.0 : std::sqrt(mode_hz[j - 1] * mode_hz[j]);
    const double hi = j + 1 == mode_hz.size() ? 3.0 * mode_hz[j] : std::sqrt(mode_hz[j] * mode_hz[j + 1]);
    std::vector<double> f(kScan);
    std::vector<Eigen::VectorXd> h(kScan);
    for (int i = 0; i < kScan; ++i) {
      f[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, static_cast<double>(i) / (kScan - 1));
      try {
        h[static_cast<std::size_t>(i)] = frf_abs(m, co, rotor, f[static_cast<std::size_t>(i)]);
      } catch (const SolverError&) {  // exactly on an undamped resonance: no finite peak there
        h[static_cast<std::size_t>(i)] = Eigen::VectorXd::Constant(outputs, kNaN);
      }
    }
    for (Index o = 0; o < outputs; ++o) peaks[static_cast<std::size_t>(o)][j] = locate_peak(m, co, rotor, o, f, h);
  }
  return peaks;
}

// Outputs meshes then shafts, samples × outputs.
Eigen::MatrixXd loads_of(const Response& r) {
  Eigen::MatrixXd x(r.t.size(), r.mesh_force.cols() + r.shaft_torque.cols());
  x << r.mesh_force, r.shaft_torque;
  return x;
}

// max |load| per output over the output grid and the located extrema between samples.
std::vector<double> peak_loads(const Response& r) {
  const Eigen::MatrixXd x = loads_of(r);
  std::vector<double> peak(static_cast<std::size_t>(x.cols()));
  const std::size_t ns = r.shafts.size(), nm = r.meshes.size();
  for (Index o = 0; o < x.cols(); ++o) {
    double p = x.col(o).cwiseAbs().maxCoeff();
    // extra samples: shafts then meshes; outputs: meshes then shafts
    const std::size_t col = static_cast<std::size_t>(o) < nm ? ns + static_cast<std::size_t>(o) : static_cast<std::size_t>(o) - nm;
    for (std::size_t i = 0; i < r.extra_t.size(); ++i) p = std::max(p, std::abs(r.extra_load(i, col)));
    peak[static_cast<std::size_t>(o)] = p;
  }
  return peak;
}

Response scenario(const Model& m) {
  ExactOptions eo = ExactOptions::from_settings(m.simulation);
  eo.locate_peaks = true;
  return solve_exact(m, Coordinates::from_model(m), eo);
}

}  // namespace

void write_damping_frf_csv(std::ostream& os, const DampingReport& r) {
  os.precision(10);
  os << "frequency_hz";
  for (std::size_t o = 0; o < r.outputs.size(); ++o)
    for (const DampingAssumption& a : r.assumptions)
      os << ',' << r.outputs[o] << '_' << a.name << "_abs_" << (r.frf_units[o] == "N/(N*m)" ? "N_per_Nm" : "Nm_per_Nm");
  os << '\n';
  for (Index i = 0; i < r.frequency_hz.size(); ++i) {
    os << r.frequency_hz[i];
    for (std::size_t o = 0; o < r.outputs.size(); ++o)
      for (const DampingAssumption& a : r.assumptions) os << ',' << a.frf_abs(i, static_cast<Index>(o));
    os << '\n';
  }
}

void write_damping_peaks_csv(std::ostream& os, const DampingReport& r) {
  os.precision(10);
  os << "output,unit,reference_peak";
  for (std::size_t k = 1; k < r.assumptions.size(); ++k) os << ',' << r.assumptions[k].name << "_error_pct";
  os << '\n';
  const DampingAssumption& ref = r.assumptions.front();
  for (std::size_t o = 0; o < r.outputs.size(); ++o) {
    os << r.outputs[o] << ',' << r.load_units[o] << ',';
    if (ref.time_domain) os << ref.peak_load[o];
    for (std::size_t k = 1; k < r.assumptions.size(); ++k) {
      os << ',';
      const DampingAssumption& a = r.assumptions[k];
      if (a.time_domain && ref.time_domain) os << 100.0 * relative_error(a.peak_load[o], ref.peak_load[o]);
    }
    os << '\n';
  }
}

double relative_error(double x, double ref) {
  if (!std::isfinite(x) || !std::isfinite(ref) || ref == 0.0) return kNaN;
  return (x - ref) / ref;
}

void check_damping_report_options(const DampingReportOptions& opt) {
  if (!(opt.f_min_hz >= 0.0) || !(opt.f_max_hz >= 0.0) || !std::isfinite(opt.f_min_hz) || !std::isfinite(opt.f_max_hz))
    throw InputError("--f-min/--f-max must be finite and >= 0 Hz");
}

DampingReport damping_report(const std::string& text, const std::string& path, const std::vector<Override>& base,
                             const DampingReportOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  check_damping_report_options(opt);
  const Model m = load_model_string(text, path, base);
  const Coordinates co0 = Coordinates::from_model(m);
  if (const Element* e = first_nonlinear_element(co0))
    throw InputError(path + ": the damping report compares linear damping models; " + e->label() + " has the law '" + e->law->name() +
                     "' (nonlinear elements keep their element dampers)");
  DampingReport rep;
  rep.model_name = m.name;
  rep.source = path;
  const std::size_t rotor = opt.rotor.empty() ? 0 : m.rotor_index(opt.rotor);
  rep.input_rotor = m.rotors[rotor].name;
  for (const Mesh& x : m.meshes) { rep.outputs.push_back(output_name(kMeshForceColumn, x.name)); rep.frf_units.push_back("N/(N*m)"); rep.load_units.push_back(kMeshForceColumn.unit); }
  for (const Shaft& x : m.shafts) { rep.outputs.push_back(output_name(kShaftTorqueColumn, x.name)); rep.frf_units.push_back("N*m/(N*m)"); rep.load_units.push_back(kShaftTorqueColumn.unit); }
  const ModalAnalysis a0 = analyze_modes(m);
  for (Index j = 0; j < a0.frequency_hz.size(); ++j)
    if (!a0.rigid[static_cast<std::size_t>(j)]) {
      rep.modes.push_back(static_cast<int>(j + 1));
      rep.mode_hz.push_back(a0.frequency_hz[j]);
    }
  if (rep.modes.empty()) throw InputError(path + ": the model has no elastic mode: nothing to damp");
  const double f_lo = opt.f_min_hz > 0.0 ? opt.f_min_hz : rep.mode_hz.front() / 3.0;
  const double f_hi = opt.f_max_hz > 0.0 ? opt.f_max_hz : 3.0 * rep.mode_hz.back();
  if (!(f_hi > f_lo) || opt.points < 2) throw InputError("damping: the FRF range needs f_max > f_min > 0 and points >= 2");
  rep.frequency_hz.resize(opt.points);
  for (int i = 0; i < opt.points; ++i) rep.frequency_hz[i] = f_lo * std::pow(f_hi / f_lo, static_cast<double>(i) / (opt.points - 1));
  rep.t_end_s = m.simulation.t_end;
  const Index no = static_cast<Index>(rep.outputs.size());
  Eigen::MatrixXd reference;
  for (Candidate& c : candidates(m, rep.notes)) {
    DampingAssumption as;
    as.name = c.name;
    as.set = c.set;
    as.description = c.model.damping_model ? c.model.damping_model->describe() : "elements: the element dampers (the reference)";
    const ModalAnalysis a = analyze_modes(c.model);
    const Coordinates co = Coordinates::from(c.model, assemble(c.model), a);
    // Hysteretic damping: the ratio at resonance, η_j/2 = Ĥ_jj/(2ω_j²), not its viscous equivalent's.
    for (Index j = 0; j < a.damping_ratio.size(); ++j)
      if (!a.rigid[static_cast<std::size_t>(j)])
        as.ratios.push_back(co.Hhat.size() > 0 ? co.Hhat(j, j) / (2.0 * co.omega2[j]) : a.damping_ratio[j]);
    as.non_proportionality = a.non_proportionality_index;
    as.peaks = frf_peaks(c.model, co, rotor, rep.mode_hz, no);
    as.frf_abs.resize(opt.points, no);
    for (int i = 0; i < opt.points; ++i) as.frf_abs.row(i) = frf_abs(c.model, co, rotor, rep.frequency_hz[i]).transpose();
    const std::string why = c.model.damping_model ? c.model.damping_model->time_domain_problem() : "";
    if (opt.time_domain && why.empty()) {
      const Response r = scenario(c.model);
      as.time_domain = true;
      as.peak_load = peak_loads(r);
      const Eigen::MatrixXd x = loads_of(r);
      if (reference.size() == 0) reference = x;
      for (Index o = 0; o < no; ++o) {
        const double norm = reference.col(o).cwiseAbs().maxCoeff();
        as.response_error.push_back(norm > 0.0 ? (x.col(o) - reference.col(o)).cwiseAbs().maxCoeff() / norm : kNaN);
      }
    } else if (!why.empty()) {
      as.note = "time scenario not run: " + why;
    }
    rep.assumptions.push_back(std::move(as));
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace geardyn
