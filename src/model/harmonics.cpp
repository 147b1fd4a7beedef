// geardyn — the Fourier series of the mesh cycle (harmonics.hpp).
#include "geardyn/units.hpp"
#include "geardyn/harmonics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace geardyn {
namespace {


}  // namespace

std::pair<double, double> fourier_minimum(const std::vector<MeshHarmonic>& h) {
  auto f = [&](double phi) {
    double v = 1.0;
    for (const MeshHarmonic& k : h) v += k.amplitude * std::cos(k.n * phi + k.phase);
    return v;
  };
  int n_max = 1;
  for (const MeshHarmonic& k : h) n_max = std::max(n_max, std::abs(k.n));
  const int samples = 64 * n_max;
  double best = f(0.0), at = 0.0;
  for (int i = 1; i < samples; ++i) {
    const double phi = kTwoPi * i / samples;
    if (const double v = f(phi); v < best) best = v, at = phi;
  }
  // Golden-section refinement around the best sample.
  double lo = at - kTwoPi / samples, hi = at + kTwoPi / samples;
  for (int it = 0; it < 60; ++it) {
    const double a = hi - 0.618033988749895 * (hi - lo), b = lo + 0.618033988749895 * (hi - lo);
    (f(a) < f(b) ? hi : lo) = f(a) < f(b) ? b : a;
  }
  at = 0.5 * (lo + hi);
  return {std::min(best, f(at)), std::fmod(at + kTwoPi, kTwoPi)};
}

void put_harmonics(std::map<std::string, double>& parameters, const std::string& key, const std::vector<MeshHarmonic>& h) {
  for (std::size_t i = 0; i < h.size(); ++i) {
    const std::string k = key + "." + std::to_string(i) + ".";
    parameters[k + "n"] = h[i].n;
    parameters[k + "amplitude"] = h[i].amplitude;
    parameters[k + "phase"] = h[i].phase;
  }
}

std::vector<MeshHarmonic> take_harmonics(std::map<std::string, double>& parameters, const std::string& key) {
  std::vector<MeshHarmonic> out;
  for (std::size_t i = 0;; ++i) {
    const std::string k = key + "." + std::to_string(i) + ".";
    const auto n = parameters.find(k + "n"), a = parameters.find(k + "amplitude"), ph = parameters.find(k + "phase");
    if (n == parameters.end() || a == parameters.end() || ph == parameters.end()) return out;
    out.push_back({static_cast<int>(n->second), a->second, ph->second});
    parameters.erase(n), parameters.erase(a), parameters.erase(ph);
  }
}

}  // namespace geardyn
