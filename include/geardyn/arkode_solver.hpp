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
// ARK_FLAG at t = … s: ARKODE's message; hint". A model with non-linear element laws (no modes) is
// declared non-linear to ARKODE (Newton iterations to convergence, Jacobian from the laws' tangents).
#pragma once

#include <memory>
#include <string>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn {

/// Implicit Butcher tables offered (all from SUNDIALS 6.4; the name says stages_order_embedded-order).
enum class ArkodeTable {
  Esdirk547L2sa2,  ///< ARKODE_ESDIRK547L2SA2_7_4_5: 7 stages, order 4 (embedded 5), L-stable, stage-order 2 (default)
  Esdirk436L2sa,   ///< ARKODE_ESDIRK436L2SA_6_3_4: 6 stages, order 3 (embedded 4), L-stable
  Ark548L2sa,      ///< ARKODE_ARK548L2SA_DIRK_8_4_5: 8 stages, order 4 (embedded 5)
};

/// Parses "esdirk547" / "esdirk436" / "ark548" (case-sensitive). Throws InputError naming the value.
ArkodeTable parse_arkode_table(const std::string& name);

/// Reusable ARKODE state (context, ARKStep memory, vectors, matrix, linear solver), re-initialised
/// (ARKStepReInit) for a solve of the same size; one per thread. Opaque.
class ArkodeWorkspace {
 public:
  ArkodeWorkspace();
  ~ArkodeWorkspace();
  ArkodeWorkspace(ArkodeWorkspace&&) noexcept;
  ArkodeWorkspace& operator=(ArkodeWorkspace&&) noexcept;
  ArkodeWorkspace(const ArkodeWorkspace&) = delete;
  ArkodeWorkspace& operator=(const ArkodeWorkspace&) = delete;
  long solves() const;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// ARKODE behind the Solver interface (registry name "arkode"), with its Butcher table.
class ArkodeSolver final : public Solver {
 public:
  explicit ArkodeSolver(ArkodeTable table = ArkodeTable::Esdirk547L2sa2) : table_(table) {}
  SolverKind kind() const override { return SolverKind::Arkode; }
  ArkodeWorkspace& workspace() { return ws_; }

 protected:
  Response run(const Model& m, const Coordinates& co, const SolveRequest& req) override;

 private:
  ArkodeTable table_;
  ArkodeWorkspace ws_;
};

/// The settings plus what a direct call may choose (thin wrapper over ArkodeSolver).
struct ArkodeOptions : SimulationSettings {
  ArkodeTable table = ArkodeTable::Esdirk547L2sa2;
  /// Step with ARK_ONE_STEP and record element loads at every internal step and located extremum
  /// (Response::extra_t/extra_loads). false: ARK_NORMAL to each output time, no extra samples.
  bool record_steps = true;
  bool locate_extrema = true;   ///< extrema of each shaft torque / mesh force inside steps (needs record_steps)
  ProgressFn progress;          ///< may be empty

  static ArkodeOptions from_settings(const SimulationSettings& s) { return options_from_settings<ArkodeOptions>(s); }
};

/// Integrates `m` (coordinates `co` = Coordinates::from_model(m)) from co.initial_state(m, opt) on
/// output_grid(opt.t_end, opt.dt, opt.max_samples). Response::solver = "arkode". stats: steps,
/// rhs_evals (implicit-side evaluations), jac_evals, lin_setups, err_test_fails, nonlin_iters,
/// nonlin_conv_fails, restarts, stop_times. Throws InputError for invalid settings, SolverError when
/// ARKODE fails.
Response solve_arkode(const Model& m, const Coordinates& co, const ArkodeOptions& opt);
/// Same with the model's settings.
Response solve_arkode(const Model& m, const Coordinates& co);
/// Runs ARKODE on a request with the given table and workspace (what ArkodeSolver::run does).
Response run_arkode(const Model& m, const Coordinates& co, const SolveRequest& req, ArkodeTable table,
                    ArkodeWorkspace& ws);

}  // namespace geardyn
