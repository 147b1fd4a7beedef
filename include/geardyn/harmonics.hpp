// geardyn — a Fourier series over the mesh cycle, as model files give it ([[n, amplitude, phase], …]):
// the mesh stiffness variation and the static transmission error of a gear mesh (mesh_law.hpp).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace geardyn {

/// A harmonic n, amplitude, phase (rad): amplitude · cos(n φ + phase).
struct MeshHarmonic {
  int n = 1;
  double amplitude = 0.0;  ///< 1 (stiffness, relative to k_m) or m (transmission error)
  double phase = 0.0;      ///< rad
};

/// min over one cycle of 1 + Σ a_n cos(nφ + ψ_n) and where it is (rad), sampled finely and
/// refined: a Fourier stiffness must stay > 0.
std::pair<double, double> fourier_minimum(const std::vector<MeshHarmonic>& h);

/// A series as numbers of a law's parameters (element_law.hpp: LawArgs::parameters): KEY.I.n,
/// KEY.I.amplitude, KEY.I.phase for I = 0, 1, …, so that a law reads it back in the same order.
void put_harmonics(std::map<std::string, double>& parameters, const std::string& key, const std::vector<MeshHarmonic>& h);
/// The series put_harmonics() wrote under `key`, removing its numbers from `parameters` (empty when none).
std::vector<MeshHarmonic> take_harmonics(std::map<std::string, double>& parameters, const std::string& key);

}  // namespace geardyn
