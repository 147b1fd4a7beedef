// geardyn benchmarks — integrators that exist only for comparison: SUNDIALS ARKODE (ARKStep, an
// implicit ESDIRK/DIRK table) and Boost.Odeint (rosenbrock4, runge_kutta_dopri5), all on the
// LinearOde of problem.hpp, restarted at every load breakpoint, with dense output on the grid.
//
// Tolerances mean what they mean for geardyn's CVODE path: rtol relative, atol in rad on every
// modal coordinate and atol·ω_j on its rate (cvode_absolute_tolerances()). Odeint takes one scalar
// absolute tolerance, so its drivers integrate the diagonally scaled state y_i = x_i / w_i with
// w_i = atol_i / atol (J_y = W⁻¹ J W): the same per-state weights. Norms still differ (SUNDIALS:
// weighted RMS; odeint: max norm), which is why results are compared by error, not by tolerance.
#pragma once

#include <string>

#include "geardyn/response.hpp"
#include "problem.hpp"

namespace geardyn::bench {

struct ArkodeOptions {
  double rtol = 1e-8;
  double atol = 1e-10;           ///< rad
  int table = -1;                ///< ARKODE_DIRKTableID; -1 = ARKODE_ESDIRK547L2SA2_7_4_5
  long max_steps = 2000000;      ///< per output interval
};
/// Response::stats: steps, rhs_evals (implicit-side evaluations), lin_setups, nonlin_iters,
/// err_test_fails, restarts. Throws SolverError on a negative ARKODE flag.
Response run_arkode(const Problem& p, const ArkodeOptions& o);
/// Name of the table (e.g. "ESDIRK547L2SA2_7_4_5").
std::string arkode_table_name(int table);

/// Boost.Odeint rosenbrock4 (dense output), analytic Jacobian and ∂f/∂t. stats.steps = steps,
/// stats.rhs_evals = RHS calls, stats.jac_evals = Jacobian calls.
Response run_rosenbrock4(const Problem& p, double rtol, double atol);
/// Boost.Odeint runge_kutta_dopri5 (dense output), explicit.
Response run_dopri5(const Problem& p, double rtol, double atol);

}  // namespace geardyn::bench
