// geardyn benchmarks — the C++ peers, which exist only for comparison: Boost.Odeint rosenbrock4 and
// runge_kutta_dopri5 on the LinearOde of problem.hpp (the right-hand side and coordinates of
// geardyn's CVODE and ARKODE solvers), restarted at every load breakpoint, dense output on the grid.
//
// Tolerances mean what they mean for geardyn's CVODE and ARKODE paths: rtol relative, atol in rad on every
// modal coordinate and atol·ω_j on its rate (cvode_absolute_tolerances()). Odeint takes one scalar
// absolute tolerance, so its drivers integrate the diagonally scaled state y_i = x_i / w_i with
// w_i = atol_i / atol (J_y = W⁻¹ J W): the same per-state weights. Norms still differ (SUNDIALS:
// weighted RMS; odeint: max norm), which is why results are compared by error, not by tolerance.
#pragma once

#include <string>

#include "geardyn/response.hpp"
#include "problem.hpp"

namespace geardyn::bench {

/// Boost.Odeint rosenbrock4 (dense output), analytic Jacobian and ∂f/∂t. stats.steps = steps,
/// stats.rhs_evals = RHS calls, stats.jac_evals = Jacobian calls.
Response run_rosenbrock4(const Problem& p, double rtol, double atol);
/// Boost.Odeint runge_kutta_dopri5 (dense output), explicit.
Response run_dopri5(const Problem& p, double rtol, double atol);

}  // namespace geardyn::bench
