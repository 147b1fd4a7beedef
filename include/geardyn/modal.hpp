// geardyn — modal analysis of the undamped network and its damping.
//
// Solves K φ = ω² M φ (M checked positive definite with a Cholesky factorisation first). Modes are
// sorted by ascending frequency; rigid-body modes are reported first, with ω = 0 exactly.
//
// The rigid-body modes are the null space of the deflection matrix D of the elements that carry
// stiffness (rows g_e/|g_e|, Matrices::Kf): a rigid motion deflects none of them. Its dimension is
// found by a singular value decomposition of D (rank: the singular values above
// kDeflectionRankTolerance · the largest), whose conditioning is the gear geometry's (ratios, radii),
// not the stiffness ratio. The trap this avoids: an eigenvalue test on K alone (λ ≤ kRigidTolerance ·
// λ_max of L⁻¹KL⁻ᵀ, M = LLᵀ) sees eigenvalues that span the stiffness ratio *squared*, so a network
// whose highest mode is ~10⁶ × its lowest (stiff meshes standing in for rigid gears, a soft ground
// spring) loses real elastic modes as "rigid" (the peer case of Gunter & Chen's steam-turbine train:
// 3 rigid modes where the train has 1).
//   - Where D's nullity equals the eigenvalue test's count (every model of data/ and tests/data/),
//     the modes are the eigenvectors of L⁻¹KL⁻ᵀ, as they always were.
//   - Where it does not, the rigid modes are D's null space, mass-normalised, and the elastic ones
//     the singular values ω_j and right singular vectors of the stiffness factor Kf L⁻ᵀ restricted to
//     the mass-weighted complement of that null space: a singular value's error is ~eps·ω_max, an
//     eigenvalue's ~eps·ω_max², so a mode 10⁻⁶ × the highest keeps ~9 digits instead of ~4.
// Without a factor (Matrices::Kf empty, matrices not from assemble()) the eigenvalue test decides.
//
// Shapes: `shapes_mass_normalized` Φ with ΦᵀMΦ = I; `shapes` the same columns scaled to unit
// Euclidean norm. Sign: each column's largest-magnitude component is positive.
//
// Damping: the modal damping matrix Ĉ = ΦᵀCΦ. Classical (proportional) modal damping keeps only
// its diagonal: ζ_j = Ĉ_jj / (2 ω_j), undefined for rigid modes. The coupling matrix over elastic
// modes is |Ĉ_ij| / sqrt(Ĉ_ii Ĉ_jj) (undefined when Ĉ_ii or Ĉ_jj is 0); its largest off-diagonal
// entry is the non-proportionality index (0 for C = αM + βK). Undefined values are NaN here and
// `null` in JSON.
//
// Strain-energy share: for elastic mode j and element e, ½ k_e (g_e·φ_j)² over the mode's total
// ½ φ_jᵀKφ_j (= ½ ω_j² for mass-normalised φ). It explains why ζ_j differs from the element ratios:
// for a lightly coupled mode ζ_j ≈ Σ_e share_e · ζ_e-ish, weighted by where the energy sits.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "geardyn/model.hpp"

namespace geardyn {

/// Relative eigenvalue threshold below which a mode counts as rigid in the eigenvalue test (see above).
inline constexpr double kRigidTolerance = 1e-12;
/// Relative singular value of the deflection matrix D (unit rows) at or below which a direction is
/// in its null space, i.e. a rigid-body mode (see above).
inline constexpr double kDeflectionRankTolerance = 1e-10;

struct ModalAnalysis {
  std::vector<std::string> dofs;           ///< rotor names, state order
  std::vector<std::string> element_names;  ///< "shaft I", "mesh main", ... (rows of strain_energy_share)
  Eigen::VectorXd omega_rad_s;             ///< ω_j, rad/s, ascending; 0 for rigid modes
  Eigen::VectorXd frequency_hz;            ///< ω_j / 2π, Hz
  std::vector<bool> rigid;                 ///< rigid-body flag per mode
  std::size_t rigid_count = 0;
  Eigen::MatrixXd shapes_mass_normalized;  ///< Φ (columns), ΦᵀMΦ = I, units 1/sqrt(kg·m²)
  Eigen::MatrixXd shapes;                  ///< unit Euclidean norm columns
  Eigen::MatrixXd modal_damping;           ///< ΦᵀCΦ, 1/s
  Eigen::VectorXd damping_ratio;           ///< ζ_j, NaN for rigid modes
  Eigen::MatrixXd coupling;                ///< modes × modes, NaN where undefined (rigid rows/cols)
  double non_proportionality_index = 0.0;  ///< NaN when fewer than two damped elastic modes
  Eigen::MatrixXd strain_energy_share;     ///< elements × modes, fractions summing to 1 per elastic mode; NaN for rigid
};

/// The undamped modes of (M, K) alone, as above (the rigid-body modes from K's factor Kf): ω
/// (rad/s, 0 for rigid), the rigid flags and the mass-normalised shapes Φ. What analyze_modes starts
/// from; damping models use it. Throws InputError "WHERE: …" like analyze_modes.
struct ModalBasis {
  Eigen::VectorXd omega_rad_s;
  std::vector<bool> rigid;
  std::size_t rigid_count = 0;
  Eigen::MatrixXd Phi;  ///< ΦᵀMΦ = I
};
ModalBasis undamped_modes(const Matrices& mats, const std::string& where);

/// Throws InputError if M is not positive definite or K is indefinite (an eigenvalue below
/// −kRigidTolerance·λ_max).
ModalAnalysis analyze_modes(const Model& model, const Matrices& mats);
inline ModalAnalysis analyze_modes(const Model& model) { return analyze_modes(model, assemble(model)); }

}  // namespace geardyn
