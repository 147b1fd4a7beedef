// geardyn — element laws: what load an element carries for a given deflection.
//
// Every element (shaft, mesh, ground; model.hpp) has a scalar deflection that is linear in the
// rotor angles (twist φ in rad, or mesh deflection δ in m along the line of action) and a *law*
// that turns the element's state into its load (torque in N·m, or force in N):
//
//     F = law.load(state)     state = {deflection, rate, t, phase, mode, the whole modal state}
//
// The law also declares its *linear part* (k, c): M, C, K, the modes and the integration
// coordinates are built from it, and a solver that only handles linear networks (exact, modal,
// FRF) may use F = k·deflection + c·rate in closed form — but only for a law that says
// is_linear(). Every other solver evaluates load() and tangent() (∂F/∂deflection, ∂F/∂rate,
// ∂F/∂t: the Jacobian), and adds F − F_linear to the linear equations of motion as a generalised
// force. LinearLaw is the law of today's models and the only place that writes k·δ + c·δ̇.
//
// Piecewise laws (backlash, contact loss) have discrete *modes* (contact states). In mode m the
// law has guard_count(m) guard functions g_i(state); a crossing of g_i in guard_direction(m, i)
// switches to next_mode(m, i), and the load may jump there (jump()). A solver that cannot locate
// events must refuse a law with more than one mode (solver.hpp: capabilities). The guard's time
// derivative guard_rate() lets a solver stop at every extremum of a guard, so that a guard that
// crosses zero and returns inside one step is still caught, and one that only touches zero is
// reported as a graze (|guard| ≤ graze_tolerance() at the extremum).
//
// Laws are immutable and shared (std::shared_ptr<const ElementLaw>) between copies of a model: a
// sweep copies models per point and per thread. A law may add output columns (names with units)
// to the response.
//
// Sign convention and units: model.hpp. SI everywhere.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace geardyn {

/// What a law sees of one element at one instant.
struct ElementState {
  double deflection = 0.0;  ///< φ (rad) or δ (m)
  double rate = 0.0;        ///< dφ/dt (rad/s) or dδ/dt (m/s)
  double t = 0.0;           ///< time, s
  /// Absolute angle of the element's reference rotor (mesh: the pinion, shaft: `from`, ground: its
  /// rotor), rad: a mesh's tooth-passing phase follows it, not the deflection.
  double phase = 0.0;
  double phase_rate = 0.0;  ///< its rate, rad/s
  int mode = 0;             ///< the law's discrete state (contact state), 0 for a one-mode law
  /// The whole modal state x = [q, q̇] (length 2·dofs, coordinates.hpp), for laws that need more
  /// than their own element; may be null where a solver has no state (quasi-static evaluations).
  const double* x = nullptr;
  std::size_t dofs = 0;
};

/// The linear part of a law: the k and c that build K and C (and so the modes).
struct LinearPart {
  double stiffness = 0.0;  ///< N·m/rad (shaft, ground) or N/m (mesh)
  double damping = 0.0;    ///< N·m·s/rad or N·s/m
};

/// Partial derivatives of the load: the law's contribution to a Jacobian.
struct Tangent {
  double d_deflection = 0.0;  ///< ∂F/∂deflection
  double d_rate = 0.0;        ///< ∂F/∂rate
  double d_time = 0.0;        ///< ∂F/∂t at fixed deflection and rate (time-varying laws)
  double d_phase = 0.0;       ///< ∂F/∂phase (the reference rotor's angle), N/rad or N·m/rad
  double d_phase_rate = 0.0;  ///< ∂F/∂(phase rate)
};

/// The gradient of a guard in the element's state: ∂g/∂deflection, ∂g/∂phase (the reference
/// rotor's angle), ∂g/∂rate. With the guard's rate it gives a switch's saltation matrix
/// S = I + (f⁺ − f⁻) nᵀ / ġ (n: this gradient carried to the modal state) for sensitivities.
struct GuardGradient {
  double deflection = 0.0;
  double phase = 0.0;
  double rate = 0.0;
};

/// Direction in which a guard function must cross zero to switch modes.
enum class Crossing { Either = 0, Rising = 1, Falling = -1 };

/// A law's load in one mode as an affine map, for solvers that propagate each mode exactly:
///   F = stiffness·deflection + damping·rate + constant + Σ_h (c_h cos(ω_h t) + s_h sin(ω_h t)).
struct ModeAffine {
  struct Harmonic {
    double omega = 0.0;  ///< rad/s
    double cos = 0.0, sin = 0.0;  ///< N or N·m
  };
  double stiffness = 0.0;  ///< N/m or N·m/rad
  double damping = 0.0;    ///< N·s/m or N·m·s/rad
  double constant = 0.0;   ///< N or N·m
  std::vector<Harmonic> harmonics;
};

/// A guard as an affine map: g = deflection·δ + phase·θ_ref + constant (θ_ref: the reference
/// rotor's absolute angle, ElementState::phase).
struct GuardAffine {
  double deflection = 0.0;
  double phase = 0.0;
  double constant = 0.0;
  std::vector<ModeAffine::Harmonic> harmonics;  ///< time harmonics, in the guard's unit
};

/// A state every contact law of a model is held in for linear analyses (modes, FRF): drive-flank
/// contact at the mean stiffness, apart (a law with a clearance), or a stiffness variation's single-
/// or double-pair level (in contact). contact_state.hpp applies one to a model.
enum class ContactState { Drive, Apart, Single, Double };

class ElementLaw;
using LawPtr = std::shared_ptr<const ElementLaw>;

class ElementLaw {
 public:
  virtual ~ElementLaw() = default;

  /// Short name for messages and outputs, e.g. "linear".
  virtual std::string name() const = 0;
  /// The linear part (builds M, C, K and the modal basis).
  virtual LinearPart linear() const = 0;
  /// True only when load() ≡ k·deflection + c·rate with the linear part, for every state, time and
  /// mode: then closed-form linear solvers may represent the element.
  virtual bool is_linear() const { return false; }

  /// The load F (N·m or N).
  virtual double load(const ElementState& s) const = 0;
  /// ∂F/∂deflection, ∂F/∂rate, ∂F/∂t.
  virtual Tangent tangent(const ElementState& s) const = 0;

  // ---- discrete modes (contact states) ----
  /// Number of distinct modes; 1 = a smooth law without events. A law may number its modes
  /// beyond this (a cycle index carried in the mode number): mode_count() counts the distinct laws.
  virtual int mode_count() const { return 1; }
  /// True when a solver must locate events (guards, or switch_times) for this law.
  virtual bool has_events() const { return mode_count() > 1; }
  /// The most guards any mode has (the root functions a solver reserves for this element).
  virtual int max_guards() const {
    int w = 0;
    for (int m = 0; m < mode_count(); ++m) w = std::max(w, guard_count(m));
    return w;
  }
  /// The mode at the start of a run.
  virtual int initial_mode(const ElementState& /*s*/) const { return 0; }
  /// Guard functions active in `mode`.
  virtual int guard_count(int /*mode*/) const { return 0; }
  /// Guard i in `mode`; a zero crossing (in guard_direction) switches modes.
  virtual double guard(int /*mode*/, int /*i*/, const ElementState& /*s*/) const { return 0.0; }
  virtual Crossing guard_direction(int /*mode*/, int /*i*/) const { return Crossing::Either; }
  /// d(guard i)/dt along the motion at state s (s.rate = d(deflection)/dt).
  virtual double guard_rate(int /*mode*/, int /*i*/, const ElementState& /*s*/) const { return 0.0; }
  /// ∂(guard i)/∂(deflection, phase, rate) at s: sensitivity solvers need it at every switch. The
  /// default takes it from guard_affine(); a law whose guards are not affine must override it
  /// (otherwise the default throws SolverError).
  virtual GuardGradient guard_gradient(int mode, int i, const ElementState& s) const;
  /// A guard extremum within this distance of zero (in the guard's unit) is a graze; within it a
  /// state counts as on the guard's surface.
  virtual double graze_tolerance(int /*mode*/, int /*i*/) const { return 0.0; }
  /// Mode switches at known times in (t0, t1] (s), appended to `out` in order: a solver stops
  /// exactly there (a stop time, not a root) and sets mode_at_time().
  virtual void switch_times(double /*t0*/, double /*t1*/, std::vector<double>& /*out*/) const {}
  /// The mode from time t on, given the mode before t (for switch_times).
  virtual int mode_at_time(int mode, double /*t*/) const { return mode; }
  /// The deflection at which the element begins to carry a load of the sign of `load` (a law with
  /// a clearance: its edge on that side, shifted by a transmission error; 0 for every law that
  /// carries load from zero deflection), with the reference rotor at `reference_angle` (rad) at
  /// t = 0. Initial states put such an element there (coordinates.hpp).
  virtual double contact_deflection(double /*load*/, double /*reference_angle*/) const { return 0.0; }
  /// Name of a mode for messages and event logs.
  virtual std::string mode_label(int mode) const { return std::to_string(mode); }
  /// The mode entered when guard i of `mode` fires.
  virtual int next_mode(int mode, int /*i*/) const { return mode; }
  /// Jump of the load across a switch at state s: F(to) − F(from) (0 for a continuous law). The
  /// vector field of the network jumps by the generalised force of this jump.
  virtual double jump(int /*from*/, int /*to*/, const ElementState& /*s*/) const { return 0.0; }

  /// How the law depends on time: 0 not at all; T > 0 (s) when it repeats with period T (a
  /// frequency-phase stiffness or transmission error); −1 when it moves with a rotor angle (angle
  /// phase), so that a motion under it has no period in time.
  virtual double time_period() const { return 0.0; }

  // ---- extra outputs ----
  /// The columns this law adds per element: a quantity and its unit suffix ("" for a pure
  /// number), named KIND_QUANTITY_ELEMENT[_UNIT] in outputs (e.g. mesh_contact_main).
  struct OutputColumn {
    std::string quantity;
    std::string unit;
    bool kind_prefix = true;  ///< false: QUANTITY_ELEMENT[_UNIT] (transmission_error_main_m)
  };
  virtual std::vector<OutputColumn> output_columns() const { return {}; }
  /// Values of those columns (output_columns().size() of them) at state s.
  virtual void outputs(const ElementState& /*s*/, double* /*out*/) const {}

  /// True when, within each mode, load() is affine in (deflection, rate) with a tangent that does
  /// not depend on the state or time (a piecewise-linear law such as backlash): an integrator may
  /// then treat the system as linear between events (ARKODE's linear-system shortcuts).
  virtual bool linear_in_mode() const { return is_linear(); }

  // ---- piecewise-affine laws (the exact event-driven solver) ----
  /// The load of `mode` as an affine map of the deflection, its rate and time harmonics; false
  /// when the law is not piecewise affine (a Fourier stiffness, a transmission error that moves
  /// with a rotor angle): exact propagation cannot represent it.
  virtual bool mode_affine(int /*mode*/, ModeAffine& /*out*/) const { return false; }
  /// Guard i of `mode` as an affine map; false when it is not affine.
  virtual bool guard_affine(int /*mode*/, int /*i*/, GuardAffine& /*out*/) const { return false; }

  // ---- contact (statistics of a response, linear analyses); a law without contact keeps these ----
  /// True when the law's modes are contact states (a gear mesh law): a response's summary counts
  /// its separations and impacts (ContactStats, response.hpp), the event log writes contact_of()
  /// values, and linear analyses replace it by linear_law_in().
  virtual bool has_contact() const { return false; }
  /// True when the law has a clearance: its teeth can separate (ContactState::Apart applies).
  virtual bool has_clearance() const { return false; }
  /// True when the law switches stiffness levels while in contact (a rectangular mesh stiffness):
  /// such switches keep the contact, and ContactState::Single and Double apply.
  virtual bool has_stiffness_states() const { return false; }
  /// The contact of `mode` for a has_contact() law: +1 drive flank, 0 apart, −1 back flank. Other
  /// laws: the mode itself (what an event log writes for them).
  virtual int contact_of(int mode) const { return mode; }
  /// The linear law the element has when held in `state` (a has_contact() law; Single and Double
  /// only when has_stiffness_states()); null for a law without contact states: it keeps its law.
  virtual LawPtr linear_law_in(ContactState /*state*/) const { return nullptr; }
};

/// The linear elastic + viscous law F = k·deflection + c·rate.
class LinearLaw final : public ElementLaw {
 public:
  LinearLaw(double stiffness, double damping) : k_(stiffness), c_(damping) {}
  std::string name() const override { return "linear"; }
  LinearPart linear() const override { return {k_, c_}; }
  bool is_linear() const override { return true; }
  double load(const ElementState& s) const override { return load(s.deflection, s.rate); }
  Tangent tangent(const ElementState&) const override { return {k_, c_, 0.0}; }
  double load(double deflection, double rate) const { return load({k_, c_}, deflection, rate); }
  /// The one place the linear element law is written out: k·deflection + c·rate.
  static double load(const LinearPart& p, double deflection, double rate) {
    return p.stiffness * deflection + p.damping * rate;
  }

 private:
  double k_, c_;
};

/// Why the exact event-driven solver cannot represent `law` ("" when it can): every mode affine
/// (mode_affine), every guard affine (guard_affine) with a direction.
std::string piecewise_affine_reason(const ElementLaw& law);

/// Parameters a law reader gets: the element's own linear data from the file, plus the numbers of
/// its `law_parameters` table (SI, by key).
struct LawArgs {
  std::string element;      ///< e.g. "mesh 'main'"
  LinearPart linear;        ///< the element's stiffness and damping as the file gives them
  std::map<std::string, double> parameters;
};

/// Builds a law from its arguments; throws InputError naming what is wrong.
using LawFactory = std::function<LawPtr(const LawArgs&)>;

/// Registers a law under `name` so that model files can say `law = "name"` on an element
/// (thread-safe; replaces an earlier registration of the same name). "linear" is built in.
void register_element_law(const std::string& name, LawFactory factory);
/// Builds the law registered as `name`; throws InputError listing the known names.
LawPtr make_element_law(const std::string& name, const LawArgs& args);
/// Names of every registered law, sorted.
std::vector<std::string> element_law_names();

}  // namespace geardyn
