// geardyn benchmarks — the one problem definition every benchmark driver uses.
//
// The problem: the bundled paper model (data/paper2022.toml) in its default scenario (8 s, output
// every 0.1 ms = 80 001 samples, start at rest, motor torque switched off at 2 s and on at 4 s).
// Every integrator works on the same first-order system in geardyn's scaled modal coordinates
// (include/geardyn/coordinates.hpp):
//     x = [q, q̇] (rad, rad/s),   ẋ = [q̇, −Λ q − Ĉ q̇ + B u(t)],   J = [[0, I], [−Λ, −Ĉ]],
// restarted at every load breakpoint with that segment's torque expression (no jump inside a step).
// The accuracy reference is the exact solver's response on the same grid, computed once.
//
// Errors are relative, as `geardyn compare` and `geardyn sweep` report them:
//     max over samples and columns |x − x_exact| / max |x_exact|
// for the mesh force (N) and the rotor speeds (rad/s).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn::bench {

/// Path of the bundled default model (compile definition GEARDYN_BENCH_DATA_DIR).
std::string default_model_path();
/// Its text (what `geardyn sweep` and run_sweep() take).
std::string default_model_text();

struct Problem {
  Model model;
  Coordinates co;
  Eigen::VectorXd x0;           ///< initial modal state [q, q̇]
  Eigen::VectorXd grid;         ///< output times, s
  std::vector<double> bounds;   ///< 0, load breakpoints, t_end (s): integrators restart at each
  Response reference;           ///< exact solver, no peak location
  double exact_seconds = 0.0;   ///< wall time of that exact solve (informative only)
};

/// The default scenario; built and solved exactly once (thread-safe static).
const Problem& default_problem();
/// A parameterised variant: the bundled model with --set overrides (e.g. damping ratios).
Problem make_problem(const std::vector<Override>& overrides);

/// Relative errors of r against the problem's exact reference.
struct Accuracy {
  double mesh_force = 0.0;  ///< max|ΔF| / max|F_exact|
  double omega = 0.0;       ///< max|Δω| / max|ω_exact|
};
Accuracy accuracy(const Problem& p, const Response& r);

/// The linear right-hand side above, with raw arrays (the hot path of every benchmark-only integrator).
class LinearOde {
 public:
  explicit LinearOde(const Problem& p);
  int size() const { return 2 * n_; }  ///< state length 2n
  /// Switches to the torque expression of the load segment that starts at t0 (s).
  void set_segment(double t0);
  /// f = ẋ(t, x).
  void rhs(double t, const double* x, double* f) const;
  /// ∂f/∂t (the forcing's time derivative; 0 in the rate rows' q-part).
  void dfdt(double t, double* df) const;
  /// The constant Jacobian, dense column-major 2n×2n, written into J (overwrites every entry).
  void jacobian_colmajor(double* J) const;
  /// Per-state absolute tolerances (geardyn's CVODE convention, cvode_absolute_tolerances()).
  std::vector<double> absolute_tolerances(double atol) const;

 private:
  const Problem& p_;
  int n_;
  std::vector<double> omega2_, chat_;  // Λ, Ĉ row-major
  double t0_ = 0.0;
  std::vector<double> f0_, f1_;        // B·u(t0), B·u̇ on the segment
  std::vector<double> h_omega_, h_phase_, h_coef_;
};

/// Writes output rows of r for every grid time in (t_prev, t] (or [t_prev, t] when first) from a
/// dense-output callback; helper shared by the integrator drivers.
Response make_grid_response(const Problem& p, const std::string& solver);

/// The sweep benchmark's fixed grid: 10 shaft damping ratios (0.005…0.007) × 10 mesh damping
/// ratios (0.03…0.17) = 100 points, the paper's ranges.
SweepGrid damping_grid_100();

}  // namespace geardyn::bench
