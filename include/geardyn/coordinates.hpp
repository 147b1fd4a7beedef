// geardyn — the integration coordinates shared by every time-domain solver.
//
// The trap: the free rigid-body mode lets absolute angles grow to ~1e4 rad while the mesh
// deflection stays ~1e-5 m. Computing δ = rb_p·θ_p − rb_w·θ_w from absolute angles cancels ~10
// digits. So no solver integrates absolute angles. Every solver integrates *scaled modal
// coordinates* q (rad) and their rates q̇ (rad/s):
//
//     θ = Ψ q,    Ψ_j = φ_j / max_i |φ_ij|   (φ_j the mass-normalised mode, so each column of Ψ
//                                            has largest component +1 and q_j is in rad)
//     q̈ + Ĉ q̇ + Λ q = B u(t)
//       Λ = diag(ω_j²) (exactly 0 for rigid modes),  Ĉ = S ΦᵀCΦ S⁻¹,  B = S Φᵀ,  S = diag(max|φ_j|).
//
// This is an exact change of variables of M θ̈ + C θ̇ + K θ = u, not an approximation: Ĉ is kept
// full (non-classical damping couples the modes). Deflections of shafts and meshes use the elastic
// columns only:  deflection_e = G_e q  with G_e,j = g_e·Ψ_j for elastic j and exactly 0 for rigid j
// (a rigid mode deflects no element joining two rotors; its tiny round-off contribution, multiplied
// by a 1e4 rad coordinate, is what must not enter). A ground joins a rotor to the frame: its row
// keeps every column, so a ground damper sees the rigid-body speed. Absolute angles θ = Ψ q are
// derived for output only; element loads: element_loads.hpp.
//
// State vector of the first-order form (used by CVODE, the exact solver and the benchmarks):
//     x = [q_1 … q_n, q̇_1 … q̇_n]   (rad, rad/s), modes in ascending frequency order.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "geardyn/modal.hpp"
#include "geardyn/model.hpp"

namespace geardyn {

struct Coordinates {
  std::size_t n = 0;           ///< number of rotors = number of modes
  Eigen::MatrixXd Psi;         ///< n×n, θ = Ψ q
  Eigen::VectorXd omega;       ///< ω_j, rad/s (0 for rigid)
  Eigen::VectorXd omega2;      ///< Λ diagonal, 1/s² (0 for rigid)
  Eigen::MatrixXd Chat;        ///< n×n, 1/s; rigid-mode rows/columns exactly 0 unless a ground damper exists
  /// Hysteretic damping's imaginary stiffness H = Σ η_e k_e g_eᵀg_e (Element::loss_factor) in the
  /// same scaled modal coordinates, 1/s² (the frequency response uses i·Ĥ in place of iωĈ); empty
  /// (0×0) when no element has a loss factor.
  Eigen::MatrixXd Hhat;
  Eigen::MatrixXd B;           ///< n×n, maps rotor torques (N·m) to q̈ (rad/s²)
  std::vector<bool> rigid;     ///< per mode
  std::vector<Element> elems;  ///< shafts, meshes, grounds (model order), each with its law
  Eigen::MatrixXd G;           ///< elements×n: element deflection = G q (rigid columns 0 for shafts and meshes)
  std::vector<std::size_t> shaft_rows;  ///< rows of G that are shafts, in model order
  std::vector<std::size_t> mesh_rows;   ///< rows of G that are meshes, in model order
  std::vector<std::size_t> ground_rows; ///< rows of G that are grounds, in model order

  /// Builds everything from a model (assembles and analyses it).
  static Coordinates from_model(const Model& m);
  static Coordinates from(const Model& m, const Matrices& mats, const ModalAnalysis& modes);

  /// Initial state x0 = [q0, q̇0] (length 2n) for the model's [simulation] settings:
  ///   rest:         q = 0; q̇ = rigid-body motion matching simulation.initial_speed (least squares
  ///                 over the rigid modes; throws InputError if speeds are given and there is no
  ///                 rigid mode), else 0.
  ///   quasi-static: as rest, plus the elastic deflections that u(0) produces in steady rigid
  ///                 acceleration: q_j = (B u(0))_j / ω_j² and q̇_j = (B u̇(0))_j / ω_j², elastic j.
  ///   deflections:  q from the listed element deflections (simulation.initial_deflection,
  ///                 unlisted 0) and q̇ from their rates plus the initial_speed rigid motion;
  ///                 InputError if a closed loop cannot take them.
  ///   Laws with a clearance or a transmission error (mesh_law.hpp) start where contact begins
  ///   (ElementLaw::contact_deflection): at rest x = δ − e = +b on the drive flank; quasi-static,
  ///   the static deflection plus that edge on the flank that carries the load at t = 0.
  Eigen::VectorXd initial_state(const Model& m, const SimulationSettings& s) const;
  /// The q (length n) whose element deflections G q are d (one per element), minimum norm (no
  /// rigid-body part); InputError naming `what` if d is inconsistent (a closed loop).
  Eigen::VectorXd from_deflections(const Model& m, const Eigen::VectorXd& d, const std::string& what) const;
  /// True if "KIND.NAME" names an element.
  bool has_element(const std::string& key) const;
  /// Same with the model's own settings (m.simulation).
  Eigen::VectorXd initial_state(const Model& m) const { return initial_state(m, m.simulation); }

  /// Quasi-static element loads (N·m or N) under torques u (N·m): the loads the same torques
  /// transmit through the rigid (infinitely stiff) network in steady acceleration,
  /// k_e·G_e·diag(1/ω²)·B·u over elastic modes. Length = elements.
  Eigen::VectorXd quasi_static_loads(const Eigen::VectorXd& u) const;
};

}  // namespace geardyn
