// geardyn — direct time integration of the damped network with SUNDIALS CVODE.
//
// What is integrated: the first-order form of the scaled modal equations of coordinates.hpp,
//     x = [q, q̇]  (rad, rad/s),   ẋ = [q̇,  −Λ q − Ĉ q̇ + B u(t)],
// an exact change of variables of M θ̈ + C θ̇ + K θ = u. The Jacobian is constant and analytic,
//     J = [[0, I], [−Λ, −Ĉ]].
// Element loads (mesh forces, shaft torques) come from the elastic coordinates only, so they stay
// accurate while the rigid-body coordinate grows to ~1e4 rad (the numerical trap).
//
// Loads: on each segment between load breakpoints (loads.hpp) the torque is a polynomial of degree
// ≤ 1 plus harmonics; the right-hand side uses *that segment's* expression, never a jump. CVODE stops
// exactly at each breakpoint (CVodeSetStopTime) and is re-initialised there (CVodeReInit, counted in
// SolverStats::restarts; the times are SolverStats::stop_times).
//
// Tolerances. CVODE's local error test uses, per state i, the weight 1 / (rtol·|x_i| + atol_i):
//   rtol     relative tolerance, the same for every state (dimensionless).
//   atol     absolute tolerance on every modal coordinate q_j, in rad. Because each column of Ψ has
//            largest component +1, q_j is the rotation (rad) of the rotor that moves most in mode j,
//            so atol bounds the local error of mode j's contribution to any rotor angle.
//   q̇_j      gets atol·ω_j (rad/s) for an elastic mode j: the rate of an oscillation of amplitude atol
//            at that mode's frequency, so potential and kinetic parts of a mode weigh alike. A rigid
//            mode's rate gets atol·ω_min (ω_min the lowest elastic frequency; 1 rad/s if there is none).
// See cvode_absolute_tolerances(). These are local (per-step) tolerances; the global error on the
// output grid is typically 10–100× larger, which is why the defaults are tight.
//
// Step-size cap (opt-in: [simulation] max_step = "auto"). BDF orders 3–5 are not A-stable: along
// the ray of an oscillatory eigenvalue λ = ω(−ζ ± i√(1−ζ²)) they are unstable for h|λ| in a band
// [r_lo, r_hi]. The paper model's mesh mode (8.3 kHz, ζ ≈ 0.1) enters BDF4/5's band at
// h ≈ 1.6e-5 s, while the accuracy-limited step for the lightly damped shaft modes at rtol ≤ 1e-5 is
// about that size, so an unconstrained BDF keeps stepping into the band, failing error tests and
// recovering. The automatic cap (max_step < 0) keeps h|λ| ≤ 0.9·r_lo for every oscillatory elastic
// eigenvalue (orders 3 up to the maximum order): error-test failures vanish and the error follows
// the tolerance. Measured on the default scenario at rtol 1e-6, atol 1e-11 (test
// CvodeSolver.StepCapFromTheModelFileRemovesTheErrorTestFailures): 1 error-test failure instead of
// 614, mesh-force error 2.8e-7 instead of 1.7e-6, 540k steps instead of 486k. The step count is
// then pinned at t_end / cap (≈ 5.4e5) whatever the tolerance, ~12 % more than the uncapped solver
// needs at rtol 1e-11 for the same accuracy. So it is opt-in: for a given accuracy, tightening rtol
// without the cap is cheaper; the cap makes loose-tolerance runs trustworthy.
//
// max_steps: steps allowed between two consecutive output times (CVODE's mxstep semantics, applied
// to the whole output interval also when stepping with CV_ONE_STEP). Exceeding it raises a
// SolverError naming CV_TOO_MUCH_WORK.
//
// Output: every output time is interpolated from CVODE's dense output (CVodeGetDky), never by
// constraining the step. With `record_steps` (default), the element loads at every internal step and
// at every located extremum (root of d(load)/dt on the step's dense output) are appended to
// Response::extra_t / extra_loads (columns: shafts then meshes), so peaks are found between samples.
//
// Non-linear element laws (element_law.hpp) without discrete modes are integrated as well: their
// excess over the linear part enters the right-hand side as a generalised force and their tangents
// the Jacobian (element_loads.hpp: LawForcing). Laws with modes (events) are refused.
//
// Errors: every negative CVODE flag becomes a SolverError "CVODE_FUNCTION failed with FLAG_NAME at
// t = … s: CVODE's message; hint". Invalid settings raise InputError.
#pragma once

#include <memory>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {

/// Reusable CVODE state: one SUNDIALS context with its CVODE memory, vectors, matrix and linear
/// solver. A solve with a workspace of the same size, method and max_order re-initialises it
/// (CVodeReInit) instead of creating everything anew; sweeps keep one per worker thread. A
/// workspace serves one solve at a time (it is not thread-safe); opaque, no SUNDIALS types here.
class CvodeWorkspace {
 public:
  CvodeWorkspace();
  ~CvodeWorkspace();
  CvodeWorkspace(CvodeWorkspace&&) noexcept;
  CvodeWorkspace& operator=(CvodeWorkspace&&) noexcept;
  CvodeWorkspace(const CvodeWorkspace&) = delete;
  CvodeWorkspace& operator=(const CvodeWorkspace&) = delete;
  /// Number of solves this workspace has served.
  long solves() const;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// CVODE behind the Solver interface (registry name "cvode"): settings from the request
/// (rtol, atol, method, max_order, max_steps, stab_lim_det, max_step, wall budget); its workspace
/// is kept between solves.
class CvodeSolver final : public Solver {
 public:
  SolverKind kind() const override { return SolverKind::Cvode; }
  CvodeWorkspace& workspace() { return ws_; }

 protected:
  Response run(const Model& m, const Coordinates& co, const SolveRequest& req) override;

 private:
  CvodeWorkspace ws_;
};

/// The settings plus what a direct call may choose (thin wrapper over CvodeSolver for tests and
/// programs): all of SimulationSettings, and the extra outputs and a progress callback.
struct CvodeOptions : SimulationSettings {
  /// Step with CV_ONE_STEP and record element loads at every internal step and located extremum
  /// (Response::extra_t/extra_loads). false: CV_NORMAL to each output time, no extra samples.
  bool record_steps = true;
  /// Locate extrema of each shaft torque / mesh force inside steps (needs record_steps).
  bool locate_extrema = true;
  ProgressFn progress;  ///< may be empty

  static CvodeOptions from_settings(const SimulationSettings& s) { return options_from_settings<CvodeOptions>(s); }
};

/// Integrates `m` (coordinates `co` = Coordinates::from_model(m)) from co.initial_state(m, opt) on
/// output_grid(opt.t_end, opt.dt, opt.max_samples). Throws InputError for invalid settings,
/// SolverError when CVODE fails.
Response solve_cvode(const Model& m, const Coordinates& co, const CvodeOptions& opt);
/// As above, reusing `ws` (re-initialised when its size, method and max_order match).
Response solve_cvode(const Model& m, const Coordinates& co, const CvodeOptions& opt, CvodeWorkspace& ws);
/// Same with the model's settings.
Response solve_cvode(const Model& m, const Coordinates& co);

/// Runs CVODE on a request with the given workspace (what CvodeSolver::run does).
Response run_cvode(const Model& m, const Coordinates& co, const SolveRequest& req, CvodeWorkspace& ws);

/// The automatic step cap for BDF of maximum order `max_order` (0 = 5), s; 0 when no elastic mode
/// needs one (e.g. every mode overdamped, or max_order ≤ 2: BDF1/2 are A-stable). See above.
double cvode_auto_max_step(const Coordinates& co, int max_order);

/// The per-state absolute tolerances used for x = [q, q̇] (length 2n), see the header comment.
std::vector<double> cvode_absolute_tolerances(const Coordinates& co, double atol);

}  // namespace geardyn
