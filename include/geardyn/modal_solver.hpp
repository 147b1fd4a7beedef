// geardyn — modal superposition (the seed paper's method, its equations (13)–(24)).
//
// The undamped modes decouple M θ̈ + K θ = u. With damping, decoupling needs an assumption: this
// solver keeps only the diagonal of the modal damping matrix (classical / proportional damping),
// or uses damping ratios given per mode. In the scaled modal coordinates of coordinates.hpp
// (θ = Ψ q, q_j = max|φ_j|·η_j with η_j the mass-normalised modal coordinate):
//     q̈_j + ĉ_j q̇_j + ω_j² q_j = (B u)_j,   ĉ_j = Ĉ_jj = (ΦᵀCΦ)_jj      (classical)
//                                             ĉ_j = 2 ζ_j ω_j               (ratios)
// Rigid-body modes (ω_j = 0) keep ĉ_j = Ĉ_jj only if a ground damper exists (otherwise C·φ_j = 0
// exactly and ĉ_j = 0). The error of this solver against solve_exact() is the error of the
// classical-damping assumption; it vanishes for C = αM + βK.
//
// Per mode and per load segment (loads.hpp: u = p + s·(t − t0) + Σ harmonics) the response is in
// closed form (the Duhamel integral evaluated analytically): a particular solution for the
// constant, linear and harmonic parts plus the free response with matching initial conditions,
// for under-, critically and over-damped modes, rigid-body modes (undamped: F t²/2 + F' t³/6) and
// undamped modes under harmonic loads at or near resonance (a cancellation-free beat form). The
// state at each breakpoint is the end of the previous segment, so breakpoints between output times
// are exact. Values are evaluated at the output times (no peak search between samples:
// Response::extra_t is empty). On the uniform grid an underdamped mode's free-response phasor
// e^{−στ}(cos ω_d τ + i sin ω_d τ) advances by one complex multiplication per step and is re-anchored
// to the closed form every 64 samples (measured against the per-sample closed form: ≤ 4e-13
// relative on the bundled model; against exact with Rayleigh damping 2.2e-13, as before).
//
// Truncation: `modes = N` keeps the lowest N modes (N ≥ number of rigid-body modes). With
// `static_correction` the discarded modes follow the loads quasi-statically (mode-acceleration
// method): q_j = (B u)_j / ω_j², q̇_j = (B u̇)_j / ω_j²; without it they are 0.
#pragma once

#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {

enum class ModalDamping {
  Classical,  ///< ĉ_j = (ΦᵀCΦ)_jj: drop the off-diagonal coupling
  Ratios,     ///< ĉ_j = 2 ζ_j ω_j with ModalOptions::damping_ratios
};

/// The modal solver's own knobs.
struct ModalTuning {
  ModalDamping damping = ModalDamping::Classical;
  /// ζ_j per mode in ascending frequency order (length = dofs, entries for rigid modes ignored;
  /// each ≥ 0), used with ModalDamping::Ratios.
  std::vector<double> damping_ratios;
  std::size_t modes = 0;        ///< keep the lowest N modes; 0 = all
  bool static_correction = true;  ///< quasi-static response of the discarded modes
};

/// Modal superposition behind the Solver interface (registry name "modal"). Linear laws only.
class ModalSolver final : public Solver {
 public:
  explicit ModalSolver(ModalTuning tuning = {}) : tuning_(std::move(tuning)) {}
  SolverKind kind() const override { return SolverKind::Modal; }

 protected:
  Response run(const Model& m, const Coordinates& co, const SolveRequest& req) override;

 private:
  ModalTuning tuning_;
};

/// The settings plus the modal solver's knobs (thin wrapper over ModalSolver).
struct ModalOptions : SimulationSettings, ModalTuning {
  static ModalOptions from_settings(const SimulationSettings& s) { return options_from_settings<ModalOptions>(s); }
};

/// Modal-superposition response from co.initial_state(m). Response::solver = "modal".
/// Throws InputError for invalid options (bad ratios, N below the rigid-mode count, ...).
Response solve_modal(const Model& m, const Coordinates& co, const ModalOptions& opt);
/// Same with ModalOptions::from_settings(m.simulation).
Response solve_modal(const Model& m, const Coordinates& co);
/// Same from an explicit initial modal state x0 = [q0, q̇0] (length 2n).
Response solve_modal(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ModalOptions& opt);

/// The per-mode damping ĉ_j (1/s) the solver uses for these options (length n).
Eigen::VectorXd modal_damping_coefficients(const Model& m, const Coordinates& co, const ModalTuning& opt);

}  // namespace geardyn
