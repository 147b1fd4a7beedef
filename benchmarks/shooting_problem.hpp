// geardyn benchmarks — the shooting problem: one Newton iteration of `geardyn periodic` on the
// Kahraman–Singh gear pair (data/gear_pair_backlash.toml), i.e. P(y) over one excitation period
// together with the monodromy M = ∂P/∂y, at the converged orbit (the cost of an iteration does not
// depend on where Newton stands, its events do a little).
//
// Cases (each a model variant; the orbit found once by find_periodic, outside any timed loop):
//   single  — the bundled pair: 60 N·m at 1921.78 Hz, single-sided impacts, flip-unstable
//             period-1 orbit (μ ≈ −1.995), damper everywhere;
//   double  — 90 N·m at 1500 Hz, damper only in contact: double-sided impacts, the field jumps at
//             every switch (saltation matrices that are not the identity);
//   fourier — `double` with a Fourier mesh stiffness at the forcing frequency (harmonics 0.1 and
//             0.03): not piecewise affine, so the exact propagator refuses it and CVODES is the
//             solver monodromy.
// Methods: exact (the exact propagator's products of exponentials and saltation matrices),
// cvodes (CVODE with forward sensitivities, rtol given), and central differences of P, 2N + 1
// solves (exact_fd, cvode_fd).
// Accuracy: max |M − M_ref| / max |M_ref| over the periodic coordinates, M_ref the exact
// propagator's monodromy in long double (single, double) or CVODES at rtol 1e-13 (fourier).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/solver.hpp"

namespace geardyn::bench {

struct ShootingCase {
  std::string name;             ///< single, double, fourier
  Model model;
  Coordinates co;
  PeriodicOrbit orbit;          ///< found once
  Eigen::MatrixXd reference;    ///< M_ref on the periodic coordinates
};

/// The case by name (built once per process, thread-safe static).
const ShootingCase& shooting_case(const std::string& name);
const std::vector<std::string>& shooting_case_names();

/// One Newton iteration's work: P and M at the orbit by `kind` at relative tolerance rtol (ignored
/// by exact); by 2N + 1 solves of P when `differences`. Returns M on the periodic coordinates;
/// `steps` gets the integrator's steps (all solves), `events` the events of the solve of P.
Eigen::MatrixXd newton_iteration(const ShootingCase& c, SolverKind kind, double rtol, bool differences,
                                 long* steps = nullptr, long* events = nullptr);

/// max |M − M_ref| / max |M_ref|.
double monodromy_error(const ShootingCase& c, const Eigen::MatrixXd& M);

}  // namespace geardyn::bench
