// geardyn — the exact solution of a linear time-invariant network (the ground truth).
//
// What is solved: the first-order form of the scaled modal equations of coordinates.hpp,
//     x = [q, q̇] (rad, rad/s),   ẋ = A x + [0; B] u(t),   A = [[0, I], [−Λ, −Ĉ]]   (Ĉ full),
// with the loads of loads.hpp. On each load segment between breakpoints the torque is
// u(t) = p + s·(t − t0) + Σ_h a_h sin(Ω_h t + φ_h); an exosystem w generates it exactly
// (w = [p_r…, s_r…, (a sin, a cos)_h…]: ṗ = s, ṡ = 0, harmonic pairs rotate), so the augmented
// system z = [x; w] is autonomous and z(t + h) = exp(A_aug·h) z(t) holds exactly (the Van Loan
// block exponential; zero- and first-order hold are its special cases). Only rotors that carry a
// polynomial load get p states, only rotors with a ramp get s states.
//
// Exactness: one matrix exponential per distinct step length (the output step dt, the partial
// steps to and from each breakpoint that lies between output times, a short last step), cached;
// breakpoints are hit exactly. The state matrix is never inverted (it is singular with a rigid-body
// mode). Outputs are linear in z, so whole blocks of samples come from one matrix product with the
// stacked powers [C·E, C·E², …] of the step exponential E (one small mat-vec per sample).
//
// Conditioning: the raw matrix spans ~16 orders of magnitude. Internally time is in units of
// 1/ω_ref (ω_ref = the highest natural frequency), rates are q̇/ω_ref and the exosystem is scaled so
// that its coupling into the rates is O(1). After the Padé exponential, entries that are zero by
// the structure of A (no path in A's graph) are set to exactly 0, and the diagonal of every state on
// no cycle of A (rigid-body angle and rate, polynomial load states) to exactly 1, so the ~1e4 rad
// rigid-body angle never leaks into an elastic coordinate and the rigid-body rate does not drift by
// an ulp per step. Ĉ's entries coupling a rigid-body mode are dropped unless a ground damper exists
// (C·φ_rigid = 0 exactly for shafts and meshes; what is there is eigenvector round-off).
// The core is templated on the scalar: `ExactPrecision::LongDouble` runs everything (exponentials,
// propagation, loads) in 80-bit long double; used to prove the double result's accuracy.
//
// Peaks: with `locate_peaks`, each step is scanned on a sub-grid (ω_max·h_sub ≤ π/4) for sign
// changes of d(load)/dt of every shaft torque and mesh force; each root is refined on the exact
// Taylor expansion of the load about the sub-grid point (Newton, safeguarded by bisection) and the
// loads of all shafts and meshes there are appended to Response::extra_t / extra_loads (columns:
// shafts then meshes), as are the states at breakpoints between output times.
//
// Piecewise-affine laws (backlash, rectangular mesh stiffness, a frequency-phase transmission
// error; ElementLaw::mode_affine): between events the network is LTI in each linear state, solved
// the same way per state with the events located on the exact flow (src/solvers/exact/exact_events.hpp).
// There, the loads at each event (before and after its jump) and at each load breakpoint are extra
// samples, and with `locate_peaks` the extrema between samples are located on the same sub-steps
// the event screen uses, refined on each state's Taylor series of the loads.
#pragma once

#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {

enum class ExactPrecision { Double, LongDouble };

/// The exact solver's own knobs.
struct ExactTuning {
  ExactPrecision precision = ExactPrecision::Double;
  /// Samples per block of the stacked-power product (performance only; results do not depend on
  /// it beyond round-off). 0 = default (64).
  int block = 0;
};

/// The exact solver behind the Solver interface (registry name "exact"). Linear and piecewise-affine
/// laws (above); peaks between samples when the request asks for extrema.
class ExactSolver final : public Solver {
 public:
  explicit ExactSolver(ExactTuning tuning = {}) : tuning_(tuning) {}
  SolverKind kind() const override { return SolverKind::Exact; }

 protected:
  Response run(const Model& m, const Coordinates& co, const SolveRequest& req) override;

 private:
  ExactTuning tuning_;
};

/// The settings plus the exact solver's knobs (thin wrapper over ExactSolver).
struct ExactOptions : SimulationSettings, ExactTuning {
  bool locate_peaks = true;     ///< find extrema of element loads between samples (see above)
  bool sensitivity = false;     ///< ∂x(t_end)/∂x(0) into Response::final_sensitivity

  static ExactOptions from_settings(const SimulationSettings& s) { return options_from_settings<ExactOptions>(s); }
};

/// Exact response of `m` (coordinates `co` = Coordinates::from_model(m)) from co.initial_state(m)
/// on output_grid(opt.t_end, opt.dt, opt.max_samples). Response::solver = "exact".
/// stats.matrix_exponentials counts the distinct step lengths exponentiated; stats.steps the
/// propagation steps (samples plus partial steps); stats.stop_times the breakpoints hit.
/// Throws InputError for invalid options.
Response solve_exact(const Model& m, const Coordinates& co, const ExactOptions& opt);
/// Same with ExactOptions::from_settings(m.simulation).
Response solve_exact(const Model& m, const Coordinates& co);
/// Same from an explicit initial modal state x0 = [q0, q̇0] (length 2n), e.g. an impulse response.
Response solve_exact(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt);

/// Output-time modal states x(t_k) = [q, q̇] (2n × samples, column k = sample k) of the same exact
/// solution; for tests and for other tools that need the state rather than the outputs.
Eigen::MatrixXd exact_states(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt);

}  // namespace geardyn
