// geardyn — frequency response of element loads to a harmonic torque at one rotor.
//
// For a torque u = e_r·e^{iωt} (N·m) at rotor r, the steady response θ = H(ω)·e^{iωt} solves
//     (K − ω²M + iωC) H = e_r.
// Outputs per unit input torque: every mesh force (k + iωc)·δ, in N per N·m (1/m), and every shaft
// torque (k + iωc)·φ, in N·m per N·m (dimensionless); columns: meshes then shafts.
//
//   direct  the complex solve with the full damping matrix. It is carried out in the scaled modal
//           coordinates of coordinates.hpp, (Λ − ω² I + iωĈ) Q = B e_r, θ = Ψ Q — the same linear
//           system after an exact change of variables — because the physical form cancels digits:
//           at low frequency the rigid-body motion (~1/ω²) swamps the deflections (see the
//           numerical trap). Element loads use the elastic columns G only.
//   modal   classical damping: Q_j = (B e_r)_j / (ω_j² − ω² + iω Ĉ_jj), the diagonal of Ĉ only.
// Where they differ, the classical-damping assumption is wrong for this model.
// Hysteretic damping (damping.hpp): the complex stiffness K + iH, H = Σ η_e k_e g_eᵀg_e, takes the
// place of iωC (i·Ĥ in the modal form, its diagonal for `modal`), and element loads are k(1 + iη)·δ.
#pragma once

#include <complex>
#include <iosfwd>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"

namespace geardyn {

struct FrfOptions {
  std::size_t rotor = 0;     ///< index of the rotor the unit torque acts on
  double f_min_hz = 1.0;     ///< Hz (> 0)
  double f_max_hz = 20000.0; ///< Hz (> f_min_hz)
  int points = 400;          ///< log-spaced frequencies (≥ 2)
};

struct FrfResult {
  std::string input_rotor;
  std::vector<std::string> outputs;  ///< "mesh_force_main", "shaft_torque_I", ...
  std::vector<std::string> units;    ///< "N/(N*m)" or "N*m/(N*m)"
  Eigen::VectorXd frequency_hz;
  Eigen::MatrixXcd direct;           ///< points × outputs
  Eigen::MatrixXcd modal;            ///< points × outputs
};

/// Log grid f_min … f_max (both included). Throws InputError on bad options.
FrfResult frequency_response(const Model& m, const Coordinates& co, const FrfOptions& opt);

/// Element loads (meshes then shafts) per unit torque at `rotor`, at ω (rad/s ≥ 0; ω = 0 only
/// without a rigid-body mode): direct complex solve with the full damping matrix.
Eigen::VectorXcd frf_direct(const Model& m, const Coordinates& co, std::size_t rotor, double omega_rad_s);
/// Same with classical modal damping.
Eigen::VectorXcd frf_modal(const Model& m, const Coordinates& co, std::size_t rotor, double omega_rad_s);

/// A resonance peak on the grid: a local maximum of |H| (|H(f-)| < |H(f)| >= |H(f+)|).
struct FrfGridPeak {
  double frequency_hz = 0.0;  ///< Hz
  double abs = 0.0;           ///< |H|, N/(N*m) or N*m/(N*m)
};
/// The peaks of column `col` (an output) of `h` (r.direct or r.modal), by increasing frequency.
std::vector<FrfGridPeak> frf_grid_peaks(const FrfResult& r, const Eigen::MatrixXcd& h, Eigen::Index col);

/// `geardyn frf`'s CSV: frequency_hz, then per output OUT_direct_abs_UNIT, OUT_direct_phase_deg,
/// OUT_modal_abs_UNIT, OUT_modal_phase_deg (UNIT N_per_Nm or Nm_per_Nm; phase in degrees),
/// values in shortest round-trip form.
void write_frf_csv(std::ostream& os, const FrfResult& r);

}  // namespace geardyn
