// The same data fitted under each damping model (fit.hpp compare_damping_models): the models,
// their parameters and the guesses from the element dampers.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "geardyn/damping.hpp"
#include "geardyn/error.hpp"
#include "geardyn/fit.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn {
namespace {

constexpr double kFloor = 1e-3;          // Rayleigh guesses: each term at least this share of the ratio it alone would give
constexpr double kFallbackRatio = 0.01;  // a guess for a ratio when nothing in the model gives one

std::string digits(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

FitParameter parameter(const std::string& key, double guess) {
  FitParameter p;
  p.key = key;
  p.guess = guess;
  return p;
}

/// The element dampers' view of the model: its elements, elastic modes and their ratios.
struct ElementDampers {
  Model model;
  std::vector<double> omega, zeta;  ///< elastic modes, ascending (rad/s, 1)
  double mean_zeta = kFallbackRatio;
  double ratio_or_mean(double z) const { return z > 0.0 && std::isfinite(z) ? z : mean_zeta; }
};

ElementDampers element_dampers(const std::string& text, const std::string& source, std::vector<Override> base) {
  base.emplace_back("damping.model", "elements", "--compare-models (the element dampers)");
  ElementDampers d{load_model_string(text, source, base), {}, {}, kFallbackRatio};
  const ModalAnalysis ma = analyze_modes(d.model);
  double sum = 0.0;
  for (Eigen::Index j = 0; j < ma.omega_rad_s.size(); ++j) {
    if (ma.rigid[static_cast<std::size_t>(j)]) continue;
    d.omega.push_back(ma.omega_rad_s[j]);
    d.zeta.push_back(ma.damping_ratio[j]);
    sum += ma.damping_ratio[j];
  }
  if (!d.zeta.empty() && sum > 0.0) d.mean_zeta = sum / static_cast<double>(d.zeta.size());
  return d;
}

std::vector<FitParameter> element_parameters(const ElementDampers& d) {
  const Model& m = d.model;
  std::vector<FitParameter> ps;
  for (const Shaft& s : m.shafts) {
    const double unit = shaft_damping_from_ratio(1.0, s.stiffness, m.rotors[s.from].inertia, m.rotors[s.to].inertia);
    ps.push_back(parameter("shaft." + s.name + ".damping_ratio", d.ratio_or_mean(s.damping / unit)));
  }
  for (const Mesh& g : m.meshes) {
    const double unit = mesh_damping_from_ratio(1.0, g.stiffness, g.base_radius_pinion, m.rotors[g.pinion].inertia,
                                                g.base_radius_wheel, m.rotors[g.wheel].inertia);
    ps.push_back(parameter("mesh." + g.name + ".damping_ratio", d.ratio_or_mean(g.damping / unit)));
  }
  for (const Ground& g : m.grounds) {
    if (!(g.damping > 0.0)) continue;
    const std::string rotor = m.rotors[g.rotor].name;
    if (g.stiffness > 0.0)
      ps.push_back(parameter("ground." + rotor + ".damping_ratio", g.damping / (2.0 * std::sqrt(g.stiffness * m.rotors[g.rotor].inertia))));
    else ps.push_back(parameter("ground." + rotor + ".damping", g.damping));
  }
  return ps;
}

/// α (1/s), β (s) from the two lowest elastic modes, each at least kFloor of what it alone would give.
std::pair<double, double> rayleigh_guess(const ElementDampers& d) {
  double alpha = 0.0, beta = 0.0;
  const double w1 = d.omega.empty() ? 1.0 : d.omega.front(), w2 = d.omega.size() > 1 ? d.omega[1] : w1;
  const double z = d.mean_zeta;
  if (d.omega.size() >= 2) std::tie(alpha, beta) = rayleigh_fit({w1, w2}, {d.ratio_or_mean(d.zeta[0]), d.ratio_or_mean(d.zeta[1])}, "");
  return {std::max(alpha, kFloor * 2.0 * z * w1), std::max(beta, kFloor * 2.0 * z / w2)};
}

DampingModelFit run_one(const std::string& text, const std::string& source, const Measurement& data, const FitOptions& opt,
                        DampingModelFit f) {
  FitOptions o = opt;
  o.overrides.insert(o.overrides.end(), f.overrides.begin(), f.overrides.end());
  o.parameters = f.parameters;
  try {
    f.result = fit(text, source, data, o);
    f.fitted = true;
  } catch (const Error& e) {
    f.message = e.what();
  }
  return f;
}

}  // namespace

std::vector<DampingModelFit> compare_damping_models(const std::string& text, const std::string& source, const Measurement& data,
                                                    const FitOptions& opt) {
  if (!opt.parameters.empty()) throw InputError("--compare-models chooses the parameters itself: give no --param");
  const ElementDampers d = element_dampers(text, source, opt.overrides);
  const std::string origin = "--compare-models";
  std::vector<DampingModelFit> models(4);
  models[0].name = "elements";
  models[0].overrides = {{"damping.model", "elements", origin}};
  models[0].parameters = element_parameters(d);

  models[1].name = "rayleigh";
  models[1].overrides = {{"damping.model", "rayleigh", origin}};
  const auto [alpha, beta] = rayleigh_guess(d);
  models[1].parameters = {parameter("damping.alpha", alpha), parameter("damping.beta", beta)};

  models[2].name = "modal (uniform)";
  models[2].overrides = {{"damping.model", "modal", origin}};
  models[2].parameters = {parameter("damping.ratios", d.mean_zeta)};

  models[3].name = "modal (per mode)";
  std::string list;
  for (std::size_t j = 0; j < d.zeta.size(); ++j) {
    const double z = d.ratio_or_mean(d.zeta[j]);
    list += (j ? ", " : "") + digits(z);
    models[3].parameters.push_back(parameter("damping.ratios." + std::to_string(j), z));
  }
  models[3].overrides = {{"damping.model", "modal", origin}, {"damping.ratios", "[" + list + "]", origin}};

  for (DampingModelFit& f : models) {
    if (f.parameters.empty()) {
      f.message = "nothing to fit (no damped element or no elastic mode)";
      continue;
    }
    f = run_one(text, source, data, opt, std::move(f));
  }
  return models;
}

int lowest_aic_fit(const std::vector<DampingModelFit>& fits) {
  int best = -1;
  for (std::size_t i = 0; i < fits.size(); ++i)
    if (fits[i].fitted && (best < 0 || fits[i].result.aic < fits[static_cast<std::size_t>(best)].result.aic)) best = static_cast<int>(i);
  return best;
}

}  // namespace geardyn
