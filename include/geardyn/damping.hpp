// geardyn — damping models: how the damping matrix C is formed (the model file's [damping] table).
//
//   elements    C = Σ c_e g_eᵀ g_e, the element dampers (the default; Model::damping_model null).
//   rayleigh    C = α M_e + β K with M_e = M Φ_e Φ_eᵀ M, the mass matrix projected on the elastic
//               modes (Φ_e their mass-normalised shapes): a free drivetrain's rigid-body motion is not
//               damped by a modelling choice. Elastic mode j gets ζ_j = α/(2ω_j) + β ω_j/2. α and β
//               are given, or fitted to the ratios of listed modes (two modes: exactly; more: least
//               squares); the ratios are given or are the element dampers' modal ratios of those modes.
//               With none of α, β, fit_modes: fitted to the element dampers' ratios of the two
//               lowest elastic modes.
//   modal       C = M Φ_e diag(2 ζ_j ω_j) Φ_eᵀ M: the given ratio on every elastic mode (one value
//               for all, or one per elastic mode); none given: one ratio for all, the mean of the
//               element dampers' ratios of the two lowest elastic modes.
//   classical   C = M Φ diag(Ĉ_jj) Φᵀ M with Ĉ = Φᵀ C_elements Φ: the element dampers with their
//               modal coupling dropped — what `--solver modal` assumes, as a full C every solver runs.
//   hysteretic  a complex stiffness k_e(1 + iη_e) per element. The frequency response uses it as it
//               is; time-domain tools use the equivalent viscous dampers c_e = η_e k_e / ω_eq at a
//               stated frequency (damping.equivalent_at, or the excitation frequency in periodic/frc).
//
// Element loads: each element reports k·δ + c·δ̇ with the damper the model puts on it: its own
// (elements, classical), β k (rayleigh; the α part acts on rotors, on no element), η k / ω_eq
// (hysteretic), none (modal: that C is made of no element dampers, so its loads are k·δ).
//
// Nonlinear element laws (backlash, varying mesh stiffness) keep their element dampers: a model-level
// damping model with one of them is refused (validate()).
//
// Mode numbers are those `geardyn modes` prints: 1-based, ascending frequency, rigid modes counted.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "geardyn/model.hpp"

namespace geardyn {

enum class DampingKind { Elements, Rayleigh, Modal, Classical, Hysteretic };

/// "elements", "rayleigh", "modal", "classical", "hysteretic" (one list: also the reader's).
const std::vector<std::pair<std::string, DampingKind>>& damping_kinds();
std::string damping_kind_name(DampingKind k);

/// What a [damping] table says (SI units).
struct DampingSpec {
  DampingKind kind = DampingKind::Elements;
  std::string source;            ///< where it was read ("FILE" or "FILE:LINE"), for messages
  std::map<std::string, std::string> key_source;  ///< where each key was given ("FILE:LINE", "--set …"), if known
  // rayleigh
  double alpha = 0.0;            ///< 1/s
  double beta = 0.0;             ///< s
  bool given_coefficients = false;  ///< alpha or beta given (else fitted)
  bool defaulted = false;        ///< set by make_damping_model when the defaults below were taken
  std::vector<int> fit_modes;    ///< 1-based mode numbers; empty: α, β given
  // rayleigh (ratios of fit_modes; empty: the element dampers') and modal (one per elastic mode, or one for all)
  std::vector<double> ratios;
  // hysteretic
  double eta = 0.0;                                        ///< loss factor of every element not listed
  std::map<std::pair<std::string, std::string>, double> element_eta;  ///< (kind, name) → η
  double equivalent_at_hz = 0.0;                          ///< 0: not given
};

/// The model for `spec` on model `m` (null for elements). A fitted Rayleigh model is resolved here,
/// once, on m's elements as given (its α, β then stay fixed: build it again after changing m's
/// elements); the other models read M, K and the element dampers whenever C is assembled. Throws
/// InputError "SOURCE: damping.KEY = VALUE: …" for a rigid, repeated or out-of-range fit mode, a
/// ratio count that does not match, a negative ratio, or a fit that damps an elastic mode negatively.
std::shared_ptr<const DampingModel> make_damping_model(const DampingSpec& spec, const Model& m);

/// The spec behind m.damping_model, with a fitted Rayleigh model's α and β filled in (kind
/// Elements when there is none or it was not made by make_damping_model).
DampingSpec damping_spec(const Model& m);

/// The Rayleigh α (1/s), β (s) whose ratios ζ = α/(2ω) + βω/2 fit `ratios` at `omega_rad_s` (both
/// elastic): two frequencies exactly, more by least squares. Throws InputError (prefixed `where`)
/// for fewer than two or repeated frequencies.
std::pair<double, double> rayleigh_fit(const std::vector<double>& omega_rad_s, const std::vector<double>& ratios,
                                       const std::string& where);

/// `m` with a hysteretic model's equivalent viscous dampers taken at f_hz (periodic and frc use the
/// excitation frequency); any other model is returned as it is.
Model with_equivalent_frequency(const Model& m, double f_hz);

/// InputError "SOURCE: damping.equivalent_at: …" when m's damping cannot run in the time domain as
/// it stands (DampingModel::time_domain_problem); every time-domain solve calls it.
void require_time_domain_damping(const Model& m);

}  // namespace geardyn
