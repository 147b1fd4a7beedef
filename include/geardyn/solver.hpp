// geardyn — one interface for every time-domain solver, and the registry that names them.
//
// Who owns what. The user's settings (t_end, dt, tolerances, limits, initial state) are one
// SimulationSettings value (settings.hpp), read from [simulation] and overridden by --set. Per solve
// a SolveRequest is built from it: the output grid, the load breakpoints, the initial modal state,
// which extra outputs are wanted, a progress callback and the wall budget. A Solver object holds
// only what it reuses between solves (CVODE and ARKODE memory: one object per thread) and its own
// knobs (e.g. the exact solver's precision).
//
// Capabilities. Each solver declares what it can represent. Solver::solve() checks the model's
// element laws (element_law.hpp) against them first and refuses, with one line naming the solver
// and the element (InputError: CLI exit status 2), anything it cannot represent — a linear-only
// solver never returns a silent linear answer for a non-linear model.
//
// The registry (solver_registry.hpp) is the one list of solver names: the model file's
// simulation.solver, `geardyn simulate --solver`, `sweep --solver`, `compare`, the golden tests and
// the benchmarks look solvers up there.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/settings.hpp"
#include "geardyn/solver_registry.hpp"

namespace geardyn {

/// Called with the current time and the end time (s) about every 0.5 % of progress and at the end;
/// runs on the solving thread; an exception it throws aborts the solve and propagates.
using ProgressFn = std::function<void(double t, double t_end)>;

/// Which samples beyond the output grid a solve should add (Response::extra_t / extra_loads).
struct OutputRequest {
  /// Integrators: step in one-step mode and record the element loads at every internal step;
  /// false: step to each output time (normal mode), no extra samples.
  bool step_loads = true;
  /// Locate extrema of every shaft torque and mesh force between samples (integrators: needs
  /// step_loads; exact: the sub-grid scan of exact_solver.hpp). Modal superposition has none.
  bool extrema = true;
  /// The sensitivity ∂x(t_end)/∂x(0) of the modal state into Response::final_sensitivity
  /// (solvers with SolverCapabilities::sensitivity; shooting's monodromy).
  bool sensitivity = false;
};

/// One solve: everything a solver needs besides the model and its coordinates.
struct SolveRequest {
  SimulationSettings settings;     ///< tolerances, method, limits (the user's settings)
  Eigen::VectorXd grid;            ///< output times, s (output_grid of the settings)
  double t_end = 0.0;              ///< s, the last output time
  std::vector<double> breakpoints; ///< load breakpoints inside (0, t_end), s
  Eigen::VectorXd x0;              ///< initial modal state [q, q̇] (length 2n)
  bool explicit_initial_state = false;  ///< x0 was given by the caller, not derived from the settings
  OutputRequest outputs;
  ProgressFn progress;             ///< may be empty
  double wall_budget() const { return settings.wall_budget; }

  /// The request for settings `s`: validates them (validate_settings), builds the grid (refusing
  /// more than s.max_samples rows), the breakpoints of m's loads up to t_end and
  /// x0 = co.initial_state(m, s). Throws InputError.
  static SolveRequest make(const Model& m, const Coordinates& co, const SimulationSettings& s);
  /// As make(), from an explicit initial state (e.g. an impulse response); checks its length and
  /// finiteness.
  static SolveRequest make(const Model& m, const Coordinates& co, const SimulationSettings& s,
                           const Eigen::VectorXd& x0);
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual SolverKind kind() const = 0;
  /// The registry name ("cvode", …).
  std::string name() const;
  SolverCapabilities capabilities() const;
  /// Throws InputError "<solver> cannot solve <element>: …" when the model or request needs a
  /// capability this solver lacks.
  void check_supports(const Coordinates& co, const SolveRequest& req) const;
  /// check_supports(), then the solve. Response::breakpoints = req.breakpoints.
  Response solve(const Model& m, const Coordinates& co, const SolveRequest& req);

 protected:
  virtual Response run(const Model& m, const Coordinates& co, const SolveRequest& req) = 0;
};

std::unique_ptr<Solver> make_solver(SolverKind kind);
inline std::unique_ptr<Solver> make_solver(const std::string& name) { return make_solver(find_solver(name).kind); }

/// Why solver `kind` cannot represent the element laws of `co` ("" when it can): "<solver> cannot
/// solve <element>: …". The one place that decides which solver can solve a model (the checks
/// below, compare's reference, sweep's default solvers, the exact solver's event layout).
std::string solver_refusal(SolverKind kind, const Coordinates& co);
inline bool can_solve(SolverKind kind, const Coordinates& co) { return solver_refusal(kind, co).empty(); }
/// What Solver::check_supports does, for solver `kind` without an instance.
void check_solver_supports(SolverKind kind, const Coordinates& co, const SolveRequest& req);
/// check_solver_supports for the solver the settings chose (req.settings.solver), a refusal
/// beginning with where they chose it (SimulationSettings::solver_source): "FILE:LINE:
/// simulation.solver = \"modal\": modal cannot solve mesh 'm': …". Callers that run the settings'
/// own solver (geardyn simulate) check with it before Solver::solve.
void check_settings_solver(const Coordinates& co, const SolveRequest& req);

/// One solve with a fresh solver and the model's own settings (m.simulation).
Response solve(const Model& m, const Coordinates& co, SolverKind kind);

}  // namespace geardyn
