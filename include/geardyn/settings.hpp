// geardyn — run settings: the one source of truth for t_end, dt, tolerances, limits and the initial
// state. A model file's [simulation] table fills it (model_file.hpp, every value validated there
// with its file and line); every solver receives it (solver.hpp builds a SolveRequest from it per
// solve). Per-solver option structs (CvodeOptions, …) *are* these settings plus the solver's own
// knobs, so there is no second copy of a default that could drift.
#pragma once

#include <map>
#include <string>

namespace geardyn {

enum class InitialState {
  Rest,         ///< all angles 0, all deflections 0, speeds 0 unless given
  QuasiStatic,  ///< elastic deflections that the t = 0 loads produce in steady (rigid) acceleration
  Deflections,  ///< element deflections and rates as listed (initial_deflection, initial_deflection_rate)
};

/// The time-domain solvers (names and capabilities: solver_registry.hpp; constructors: solver.hpp).
enum class SolverKind { Cvode, Arkode, Exact, Modal };

enum class CvodeMethod {
  Bdf,    ///< backward differentiation formulas, orders 1–5 (stiff; the default)
  Adams,  ///< Adams–Moulton, orders 1–12 (non-stiff; for comparison). Newton iteration in both.
};

/// Parses "bdf" / "adams" (case-sensitive). Throws InputError naming the value.
CvodeMethod parse_cvode_method(const std::string& name);
/// "bdf" or "adams".
const char* cvode_method_name(CvodeMethod m);

/// The [simulation] table. Every field is validated when a file is read.
struct SimulationSettings {
  double t_end = 8.0;     ///< s, end time (> 0)
  double dt = 1e-4;       ///< s, output step (0 < dt ≤ t_end)
  double rtol = 1e-10;    ///< relative tolerance (0 < rtol < 1)
  /// rad, absolute tolerance on modal coordinates (> 0), see cvode_solver.hpp. Default 1e-14: on
  /// the default scenario the mesh mode's coordinate never exceeds 2.4e-7 rad, so atol = 1e-12
  /// (4e-6 of it) would set the mesh-force error (2.5e-8 at rtol 1e-11); at 1e-14 rtol does
  /// (6.4e-9), for < 1 % more steps.
  double atol = 1e-14;
  SolverKind solver = SolverKind::Cvode;  ///< the solver `geardyn simulate` runs
  /// Where `solver` was chosen, as messages about it begin: "FILE:LINE: simulation.solver =
  /// \"modal\"", "--solver modal: simulation.solver = \"modal\"" (an override), the file alone
  /// (the default); empty for settings built in code. check_settings_solver (solver.hpp) uses it.
  std::string solver_source;
  CvodeMethod method = CvodeMethod::Bdf;  ///< CVODE linear multistep family
  int max_order = 0;             ///< 0 = CVODE's default (5 for BDF, 12 for Adams)
  long max_steps = 2000000;      ///< integrator steps allowed per output interval
  bool stab_lim_det = false;     ///< CVODE BDF stability-limit detection
  double max_step = 0.0;         ///< s, CVODE's largest step; 0 = no limit; < 0 = "auto" (cvode_auto_max_step)
  long max_samples = 10000000;   ///< refuse runs that would write more output rows than this
  double wall_budget = 0.0;      ///< s, wall-clock budget of a CVODE or ARKODE solve (SolverError beyond it); 0 = none
  InitialState initial_state = InitialState::Rest;
  std::map<std::string, double> initial_speed;  ///< rotor name → rad/s
  /// initial_state = deflections: "KIND.NAME" (mesh.main, shaft.I, ground.load) → deflection (m
  /// for meshes, rad otherwise) and its rate (m/s, rad/s); unlisted elements start at 0.
  std::map<std::string, double> initial_deflection;
  std::map<std::string, double> initial_deflection_rate;
};

/// A solver's options (CvodeOptions, …: a struct deriving from SimulationSettings) from the
/// settings `s`, with the solver's own knobs at their defaults: every XOptions::from_settings.
template <class Options>
Options options_from_settings(const SimulationSettings& s) {
  Options o;
  static_cast<SimulationSettings&>(o) = s;
  return o;
}

/// Checks settings built in code (a model file's are checked as they are read, with file and line):
/// t_end, dt, rtol, atol, max_steps, max_order, max_step, wall_budget and the output-sample count.
/// Throws InputError "WHO settings: KEY = VALUE …" naming the first bad value.
void validate_settings(const SimulationSettings& s, const std::string& who);

/// Number of output samples of the grid 0, dt, 2dt, …, t_end (t_end included when it is not a
/// multiple of dt), as a double: t_end / dt may exceed every integer type. The one formula behind
/// output_grid() and the model file's max_samples check.
double output_sample_count(double t_end, double dt);

}  // namespace geardyn
