// geardyn — the non-linear gear mesh law: backlash (tooth separation and back-flank impacts),
// time-varying mesh stiffness and static transmission error.
//
// The mesh phase φ (rad) counts tooth pairs: one mesh cycle is 2π. Angle phase (the default)
// follows the pinion, φ = z_p θ_p + φ0, so the mesh frequency follows the speed; frequency phase
// is φ = 2π f t + φ0 (constant-speed studies). The relative displacement along the line of action
// is the dynamic transmission error minus the static one,
//     x = δ − e(φ),  δ = rb_p θ_p − rb_w θ_w,  e(φ) = Σ e_n cos(nφ + ψ_n)  (m; e = 0 without TE),
// and the damper sees ẋ = δ̇ − e'(φ) φ̇. With b = backlash/2 (b = 0 and no clearance without a
// backlash key), contact is decided by displacement only (Kahraman & Singh 1990):
//     drive flank   x >  b:   F = k(φ) (x − b) + c ẋ
//     apart        |x| ≤ b:   F = c ẋ if damping_in_clearance, else 0
//     back flank    x < −b:   F = k(φ) (x + b) + c ẋ
// Same k and c on both flanks. With damping_in_clearance = false (the default; Modelica's
// ElastoBacklash2) the force jumps by c·ẋ where contact begins or ends, and just before a
// separation the damper may pull. The stiffness k(φ) has cycle mean k_m (the mesh's stiffness):
//     none:         k = k_m
//     rectangular:  two tooth pairs in contact for the share c_r − 1 of each cycle (Lin & Parker
//                   2002): k = k_m (1 + ε(2 − c_r)) while (φ mod 2π) < 2π(c_r − 1), else
//                   k_m (1 − ε(c_r − 1));
//     fourier:      k = k_m (1 + Σ a_n cos(nφ + ψ_n)), k > 0 everywhere.
// The linear part (k_m, c) builds M, C, K and the modes (drive-flank contact, mean stiffness).
//
// Modes. A mode number carries the contact state (kDrive, kApart, kBack), the stiffness state of
// a rectangular stiffness (kDouble, kSingle) and, under angle phase, the mesh cycle it is in:
//     mode = (cycle · S + stiffness) · 3 + contact,   S = 2 for rectangular stiffness, else 1,
// so that the right-hand side reads every switching quantity from the mode, never from the state.
// Guards of a mode: the contact guards x − b and x + b (as in backlash: drive x − b falling →
// apart; apart x − b rising → drive, x + b falling → back; back x + b rising → apart), then, for a
// rectangular stiffness under angle phase, the cycle's next boundary φ − φ_up (rising) and its
// previous one φ − φ_down (falling). Under frequency phase the stiffness switches are at known
// times (switch_times), stop times for the integrator, not roots.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "geardyn/element_law.hpp"
#include "geardyn/harmonics.hpp"

namespace geardyn {

/// Everything a model file may say about one mesh's non-linear law.
struct MeshLawSpec {
  double stiffness = 0.0;  ///< k_m, N/m (> 0): the cycle mean
  double damping = 0.0;    ///< c, N·s/m (≥ 0)
  bool clearance = false;  ///< a backlash key was given (then contact states and events)
  double backlash = 0.0;   ///< 2b, m (≥ 0)
  bool damping_in_clearance = false;

  enum class Phase { Angle, Frequency };
  Phase phase = Phase::Angle;
  int teeth_pinion = 0;          ///< z_p (angle phase)
  double mesh_frequency_hz = 0;  ///< f (frequency phase), Hz (> 0)
  double phase_offset = 0.0;     ///< φ0, rad

  enum class Stiffness { Constant, Rectangular, Fourier };
  Stiffness variation = Stiffness::Constant;
  double contact_ratio = 0.0;    ///< c_r in (1, 2] (rectangular)
  double amplitude = 0.0;        ///< ε in [0, 1) (rectangular)
  std::vector<MeshHarmonic> stiffness_harmonics;  ///< a_n (fourier)
  std::vector<MeshHarmonic> transmission_error;   ///< e_n, m

  bool needs_phase() const { return variation != Stiffness::Constant || !transmission_error.empty(); }
};

class GearMeshLaw final : public ElementLaw {
 public:
  enum Contact : int { kDrive = 0, kApart = 1, kBack = 2 };
  enum StiffnessState : int { kDouble = 0, kSingle = 1 };
  /// Contact value of a mode: +1 drive flank, 0 apart, −1 back flank.
  static int contact(int mode);
  /// The contact state (kDrive, kApart, kBack) of a mode.
  static int contact_state(int mode);
  /// "drive", "apart" or "back".
  static const char* contact_name(int contact_state);

  /// Throws InputError when the spec is inconsistent (the model file checks it first, with lines).
  explicit GearMeshLaw(MeshLawSpec spec);
  /// The backlash law of issue 13: stiffness k, damping c, clearance 2b, no stiffness variation.
  GearMeshLaw(double stiffness, double damping, double backlash, bool damping_in_clearance);

  const MeshLawSpec& spec() const { return spec_; }
  std::string name() const override;
  LinearPart linear() const override { return {spec_.stiffness, spec_.damping}; }
  double backlash() const { return spec_.backlash; }
  double half_backlash() const { return b_; }
  bool damping_in_clearance() const { return spec_.damping_in_clearance; }
  bool rectangular() const { return spec_.variation == MeshLawSpec::Stiffness::Rectangular; }

  /// Contact hooks (element_law.hpp): every gear mesh law reports contact; a clearance with a
  /// backlash key; stiffness states with a rectangular stiffness.
  bool has_contact() const override { return true; }
  bool has_clearance() const override { return spec_.clearance; }
  bool has_stiffness_states() const override { return rectangular(); }
  int contact_of(int mode) const override { return contact(mode); }
  /// Drive: the linear part (k_m, c; the back flank has the same law); apart: no stiffness, and
  /// the damper c only if damping_in_clearance (a law without a clearance stays in contact);
  /// single/double: the rectangular stiffness's level (Error without one).
  LawPtr linear_law_in(ContactState state) const override;

  /// Stiffness state of a mode (kDouble, kSingle; kDouble without rectangular stiffness).
  int stiffness_state(int mode) const;
  /// Mesh cycle index of a mode (angle phase, rectangular stiffness; 0 otherwise).
  int cycle(int mode) const;
  int make_mode(int cycle, int stiffness_state, int contact_state) const;
  /// The two stiffness levels of a rectangular stiffness, N/m: {double pair, single pair}.
  std::array<double, 2> rectangular_levels() const;
  /// Mesh phase φ (rad) and its rate (rad/s) at state s.
  double phase(const ElementState& s) const;
  double phase_rate(const ElementState& s) const;
  /// Mesh stiffness (N/m) in `mode` at phase φ; static transmission error e(φ) (m) and its φ-derivatives.
  double stiffness(int mode, double phi) const;
  double transmission_error(double phi, int derivative = 0) const;

  double load(const ElementState& s) const override;
  Tangent tangent(const ElementState& s) const override;
  bool linear_in_mode() const override;

  int mode_count() const override { return 3 * (rectangular() ? 2 : 1); }
  bool has_events() const override { return spec_.clearance || rectangular(); }
  int max_guards() const override;
  int initial_mode(const ElementState& s) const override;
  int guard_count(int mode) const override;
  double guard(int mode, int i, const ElementState& s) const override;
  double guard_rate(int mode, int i, const ElementState& s) const override;
  Crossing guard_direction(int mode, int i) const override;
  int next_mode(int mode, int i) const override;
  double jump(int from, int to, const ElementState& s) const override;
  double graze_tolerance(int mode, int i) const override;
  GuardGradient guard_gradient(int mode, int i, const ElementState& s) const override;
  /// ±b (the drive flank for a load ≥ 0, the back flank for a negative one) plus e(φ0), φ0 the
  /// phase at t = 0 with the pinion at `reference_angle`: x = δ − e = ±b, contact at zero force.
  double contact_deflection(double load, double reference_angle) const override;
  double time_period() const override {
    if (!spec_.needs_phase()) return 0.0;
    return spec_.phase == MeshLawSpec::Phase::Frequency ? 1.0 / spec_.mesh_frequency_hz : -1.0;
  }
  /// Within a mode (no Fourier stiffness; a transmission error only under frequency phase): the
  /// stiffness level and damper of the contact state, ∓k b on a flank, and −k e(t) − c ė(t) as
  /// harmonics of n·2πf.
  bool mode_affine(int mode, ModeAffine& out) const override;
  /// Contact guards x ∓ b (with a frequency-phase transmission error: −e(t) as harmonics); phase
  /// guards z θ_pinion + φ0 − boundary.
  bool guard_affine(int mode, int i, GuardAffine& out) const override;
  std::string mode_label(int mode) const override;
  void switch_times(double t0, double t1, std::vector<double>& out) const override;
  int mode_at_time(int mode, double t) const override;

  /// Columns: contact (with a clearance; mesh_contact_NAME), stiffness (with a variation;
  /// mesh_stiffness_NAME_N_m), transmission_error (with TE; transmission_error_NAME_m).
  std::vector<OutputColumn> output_columns() const override;
  void outputs(const ElementState& s, double* out) const override;

 private:
  // Elastic part's offset: x − b (drive), x + b (back), and whether the teeth touch.
  int contact_guards(int mode) const;
  int rectangular_state_at(double phi) const;
  MeshLawSpec spec_;
  double b_ = 0.0;
  double two_pi_f_ = 0.0;  // frequency phase: dφ/dt
};

}  // namespace geardyn
