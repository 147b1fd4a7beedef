// geardyn — periodic steady states and their Floquet stability, by shooting (issue 16).
//
// Under a time-periodic excitation (harmonic torques, a frequency-phase mesh stiffness or
// transmission error) a steady state is an orbit y(t + T) = y(t) of the *elastic* state: the
// modal coordinates and rates of the elastic modes (coordinates.hpp), and the rigid-body rates
// only where a ground damper couples them. The rigid-body angle never enters (it grows without
// bound), nor the rigid-body rate otherwise: no element sees it (C·φ_rigid = 0 for shafts and
// meshes), and under unbalanced mean torques it may grow uniformly while the drivetrain's
// deflections repeat.
//
// Shooting: Newton on r(y₀) = P(y₀) − y₀, P the map over one period from a solver run
// (Response::final_state), with the Jacobian M − I, M = ∂P/∂y₀ the monodromy matrix. Where the
// model is linear or piecewise affine M is the exact propagator's own sensitivity: products of
// the states' exponentials and, at each event, the saltation matrix S = I + (f⁺ − f⁻) nᵀ/ġ⁻
// (Response::final_sensitivity). Otherwise (a Fourier stiffness) CVODES forward sensitivities
// Ṡ = J S, re-initialised at every switch with the same saltation matrix. Central finite
// differences of P are the fallback on request (PeriodicOptions::finite_differences). Its
// eigenvalues are the Floquet multipliers: the orbit is stable when all lie inside the unit
// circle by the stated tolerance. Non-convergence is a SolverError naming
// the residual: never a wrong orbit.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {

/// One part of the excitation that repeats in time.
struct ExcitationPart {
  std::string what;  ///< e.g. "the harmonic torque on motor (50 Hz)"
  double period;     ///< s
};
/// Everything in the model that repeats in time (harmonic torques with an amplitude, laws with a
/// time_period), each with its period. Throws InputError (one line) for what does not repeat: a
/// torque schedule or ramp, a law phased by a rotor angle.
std::vector<ExcitationPart> excitation_parts(const Model& m, const Coordinates& co);

/// The period of the model's excitation, s: the common period of every harmonic torque and every
/// element law's time pattern (ElementLaw::time_period). Throws InputError, one line, when the
/// excitation is not periodic in time: a torque schedule or ramp (breakpoints, slopes), a law
/// phased by a rotor angle, nothing periodic at all, or frequencies without a common period
/// (none within kMaxCycles cycles of the slowest, to 1e-9 relative).
double excitation_period(const Model& m, const Coordinates& co);

/// Checks that `period` (s) is a whole multiple of every period of the excitation; throws
/// InputError naming the first that is not.
void check_period(const Model& m, const Coordinates& co, double period);

struct PeriodicOptions {
  double period = 0.0;        ///< s; 0: excitation_period()
  int subharmonic = 1;        ///< orbits of subharmonic × period (≥ 1)
  Eigen::VectorXd x0;         ///< start, modal [q, q̇]; empty: the end of a transient
  int transient_periods = 20; ///< periods of the transient when x0 is empty
  int max_iterations = 25;
  double tolerance = 1e-10;   ///< converged when max |P(y) − y| ≤ tolerance · max(max |y|, floor)
  double stability_tolerance = 1e-6;  ///< stable when every |μ| < 1 − this
  int samples = 400;          ///< output samples of the returned orbit, over one orbit period
  /// The monodromy by central differences of P even where the solver has sensitivities.
  bool finite_differences = false;
};

/// Where a regime per mesh comes from: the contact states its law visits on the orbit.
enum class ImpactRegime { None, SingleSided, DoubleSided };
const char* regime_name(ImpactRegime r);  ///< "none", "single_sided", "double_sided"

struct PeriodicOrbit {
  double period_s = 0.0;               ///< the orbit's period (subharmonic × excitation period)
  SolverKind solver = SolverKind::Exact;  ///< the solver behind P
  Eigen::VectorXd x0;                  ///< modal state on the orbit at t = 0 (rigid angles 0)
  std::vector<Eigen::Index> coordinates;  ///< indices into x = [q, q̇] of the periodic state y
  Eigen::MatrixXd monodromy;           ///< ∂y(T)/∂y(0)
  std::string monodromy_method;        ///< "exact_propagator", "cvodes_sensitivities" or "finite_differences"
  Eigen::VectorXcd multipliers;        ///< eigenvalues of the monodromy, by decreasing |μ|
  double max_abs_multiplier = 0.0;
  bool stable = false;
  double stability_tolerance = 0.0;
  std::vector<ImpactRegime> regime;    ///< per mesh (Model::meshes order)
  int newton_iterations = 0;
  double residual = 0.0;               ///< max |P(y) − y| at the orbit, in y's units
  Response orbit;                      ///< one orbit period from x0, `samples` samples, with peaks
};

/// A start for shooting from a response (e.g. a `simulate` CSV read by read_csv): the modal state
/// x = [Ψ⁻¹θ, Ψ⁻¹ω] of the latest row whose time is nearest a whole multiple of `period` (s),
/// so that the excitation's phase matches t = 0. The trap of coordinates.hpp applies: the
/// elastic part comes from absolute angles (~1e4 rad) and keeps ~1e-12 of them; a Newton start
/// needs no more. Throws InputError when the rotors do not match the model's or no row lies
/// within a tenth of a period of a multiple.
Eigen::VectorXd start_from_response(const Model& m, const Coordinates& co, const Response& r, double period,
                                    double* row_time = nullptr);

/// The periodic orbit nearest the start (options), by shooting with `solver` (exact for linear
/// and piecewise-affine models, else cvode; SolverCapabilities decide, as in simulate). Throws
/// InputError for a non-periodic excitation or bad options, SolverError when Newton does not
/// converge (the message carries the residual and the iterations).
PeriodicOrbit find_periodic(const Model& m, const Coordinates& co, const PeriodicOptions& o);

/// geardyn periodic's --period (s, or with a unit: "2 ms") and --monodromy (solver or differences:
/// PeriodicOptions::finite_differences); InputError "--period = V: ..." / "--monodromy = V: ...".
double parse_periodic_period(const std::string& text);
bool parse_periodic_monodromy(const std::string& name);

/// `m` with hysteretic damping (damping.hpp) taken as its equivalent viscous dampers at the
/// excitation frequency 1/excitation_period (exact for a harmonic excitation); any other model as it
/// is. find_periodic and frc do this for every orbit.
Model hysteretic_at_excitation(const Model& m);

/// Completes an orbit whose period_s, x0, solver, stability_tolerance and monodromy are set: its
/// multipliers (by decreasing |μ|), stability, `samples` samples over one period, and regimes. An
/// empty monodromy (an orbit that did not close) gives no multipliers and stable = false.
void describe_orbit(const Model& m, const Coordinates& co, PeriodicOrbit& orb, int samples);

/// Max, min and RMS over a response of every mesh force then every shaft torque (samples and
/// located extrema; the response must have one load segment, as an orbit has).
struct OutputExtent {
  std::string name, unit;
  double max = 0.0, min = 0.0, rms = 0.0;
};
std::vector<OutputExtent> output_extents(const Model& m, const Coordinates& co, const Response& r);

}  // namespace geardyn
