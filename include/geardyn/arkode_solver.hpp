// geardyn — direct time integration with SUNDIALS ARKODE (ARKStep, an implicit ESDIRK method).
//
// Why a second integrator: the paper model's shaft modes are lightly damped (ζ ≈ 0.004) and its
// mesh mode (8.3 kHz, ζ = 0.1) lies 84° from the negative real axis. BDF orders 3–5 are not
// A-stable there, so CVODE's step is stability-bound and its cost hardly falls as the tolerance is
// loosened (~5e5 steps at every rtol from 1e-5 to 1e-11). This L-stable one-step method of order 4
// needs 5–80× fewer steps for the same mesh-force error; each step costs more (7 stages), and in the
// work–precision benchmark it is faster than CVODE BDF at every accuracy level measured.
// BENCHMARKS.md has the numbers and says which integrator to use when.
//
// What is integrated: exactly the system of cvode_solver.hpp (x = [q, q̇] in the scaled modal
// coordinates of coordinates.hpp, constant analytic Jacobian [[0, I], [−Λ, −Ĉ]]), declared linear to
// ARKODE (ARKStepSetLinear: one Newton iteration per stage, exact for a linear system; the stage
// RHS is deduced from the solve, ARKStepSetDeduceImplicitRhs).
// Loads, breakpoints (stop exactly, re-initialise: SolverStats::restarts, stop_times), tolerances
// (cvode_absolute_tolerances()), max_steps (per output interval), outputs (dense output at every
// output time; with record_steps the loads at every internal step and located extrema in
// Response::extra_t / extra_loads), statistics and errors follow cvode_solver.hpp one to one, with
// ARKODE's names: every negative ARKODE flag becomes a SolverError "ARKStepFUNCTION failed with
// ARK_FLAG at t = … s: ARKODE's message; hint".
#pragma once

#include <functional>
#include <string>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

/// Implicit Butcher tables offered (all from SUNDIALS 6.4; the name says stages_order_embedded-order).
enum class ArkodeTable {
  Esdirk547L2sa2,  ///< ARKODE_ESDIRK547L2SA2_7_4_5: 7 stages, order 4 (embedded 5), L-stable, stage-order 2 (default)
  Esdirk436L2sa,   ///< ARKODE_ESDIRK436L2SA_6_3_4: 6 stages, order 3 (embedded 4), L-stable
  Ark548L2sa,      ///< ARKODE_ARK548L2SA_DIRK_8_4_5: 8 stages, order 4 (embedded 5)
};

/// Parses "esdirk547" / "esdirk436" / "ark548" (case-sensitive). Throws InputError naming the value.
ArkodeTable parse_arkode_table(const std::string& name);

struct ArkodeOptions {
  double t_end = 8.0;           ///< s, end time (> 0)
  double dt = 1e-4;             ///< s, output step (0 < dt ≤ t_end)
  long max_samples = 10000000;  ///< refuse grids with more rows than this
  double rtol = 1e-10;          ///< relative tolerance (0 < rtol < 1)
  double atol = 1e-12;          ///< rad, absolute tolerance on modal coordinates (> 0), as CVODE's
  ArkodeTable table = ArkodeTable::Esdirk547L2sa2;
  long max_steps = 2000000;     ///< steps allowed per output interval (> 0)
  /// Step with ARK_ONE_STEP and record element loads at every internal step and located extremum
  /// (Response::extra_t/extra_loads). false: ARK_NORMAL to each output time, no extra samples.
  bool record_steps = true;
  bool locate_extrema = true;   ///< extrema of each shaft torque / mesh force inside steps (needs record_steps)
  double wall_budget_seconds = 0.0;  ///< wall-clock budget, s; 0 = unlimited (SolverError when exceeded)
  /// Called with the current time (s) about every 0.5 % of t_end and at the end; may be empty.
  std::function<void(double t, double t_end)> progress;

  /// t_end, dt, max_samples, rtol, atol, max_steps, wall_budget from [simulation].
  static ArkodeOptions from_settings(const SimulationSettings& s);
};

/// Integrates `m` (coordinates `co` = Coordinates::from_model(m)) from co.initial_state(m) on
/// output_grid(opt.t_end, opt.dt, opt.max_samples). Response::solver = "arkode". stats: steps,
/// rhs_evals (implicit-side evaluations), jac_evals, lin_setups, err_test_fails, nonlin_iters,
/// nonlin_conv_fails, restarts, stop_times. Throws InputError for invalid options, SolverError when
/// ARKODE fails.
Response solve_arkode(const Model& m, const Coordinates& co, const ArkodeOptions& opt);
/// Same with ArkodeOptions::from_settings(m.simulation).
Response solve_arkode(const Model& m, const Coordinates& co);

}  // namespace geardyn
