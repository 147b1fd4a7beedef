// geardyn — frequency-response curves of periodic orbits, their bifurcations, the sweeps an
// experiment would run, and stability charts (issue 17). Built on periodic.hpp.
//
// A curve follows one model value λ (any --set KEY, in its own unit) over [A, B]:
//
// - Continuation: pseudo-arclength in (y, λ), y the periodic state of periodic.hpp, on
//   F(y, λ) = P_λ(y) − y = 0, P_λ over the excitation period T(λ). Unknowns are scaled (y by the
//   start orbit's size per kind — angles, rates —, λ by B − A); the Jacobian is [M − I, ∂F/∂λ] with
//   M the solver's monodromy and ∂F/∂λ by central differences in λ. The tangent keeps its
//   orientation; the step starts at 1/N of the range, grows ×1.5 after an easy corrector (≤ 2
//   iterations), shrinks ×0.5 after a failed one or a turn of the tangent over 30°, up to 2/N.
//   Where λ changes the network's modes (an inertia, a stiffness), y is carried between the
//   models' modal bases through the rotor angles and rates (src/analysis/frc_family.hpp).
// - Bifurcations between consecutive points, each refined along the arclength to 1e-8 relative
//   in λ (or to the corrector's limit, reported): fold (the tangent's λ component changes sign:
//   a multiplier at +1), flip (det(M + I) changes sign: a real multiplier at −1), Neimark–Sacker
//   (Π_{i<j}(μ_i μ_j − 1) changes sign with the crossing pair complex), grazing (a mesh's impact
//   regime changes: an extreme of the relative displacement touches a flank). A branch ends at a
//   grazing point; a new branch starts from the first orbit past it, in the same direction.
// - Sweeps up and down over the N values A … B, as an experiment runs them: each point starts
//   from the previous point's final state (at A from the model's initial state) and integrates
//   whole periods, in blocks of 50, until the state at the period marks repeats (`settled`):
//   |s_k − s_{k−m}| ≤ settle_tolerance · max |s| for each of the last 2m marks and each channel s
//   (mesh forces, mesh deflections, shaft torques; the max over the kept marks), for m = 1 …
//   max_subharmonic (the smallest such m is `period_multiple`). Points that do not
//   settle within max_settle_periods are marked and carry their last Poincaré samples. A jump is a
//   step between consecutive sweep points whose change in the first output's maximum exceeds
//   10 % of its range over the sweep and 3× the median step.
// - Charts: two KEYs over a grid for a model without forcing: the rest state (or the nearest
//   orbit Newton finds from it) and its max |μ| per cell (an Ince–Strutt chart).
//
// Commensurate excitation: every part of the excitation (periodic.hpp: excitation_parts) must move
// with λ in proportion, or not at all while λ moves none; a KEY that moves one part and leaves
// another is refused (one line), e.g. a torque frequency next to a frequency-phase mesh law. Under
// frequency phase the mesh stiffness and transmission error follow the same mesh_frequency, so
// sweeping mesh.M.mesh_frequency moves both together.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "geardyn/model_file.hpp"
#include "geardyn/periodic.hpp"

namespace geardyn {

/// A curve's parameter: KEY=A:B:N (linear), A and B in `unit`.
struct FrcParameter {
  std::string key, unit;
  double from = 0.0, to = 0.0;
  int points = 0;
};
/// Parses KEY=A:B:N (N ≥ 2; no log ranges, no lists). Throws InputError naming the spec.
FrcParameter parse_frc_parameter(const std::string& spec);
/// Parses every --param of geardyn frc; none is the InputError "nothing to follow: ...".
std::vector<FrcParameter> parse_frc_parameters(const std::vector<std::string>& specs);

enum class FrcMethod { Continuation, SweepUp, SweepDown, All };
/// "continuation", "sweep-up", "sweep-down", "all"; InputError otherwise.
FrcMethod parse_frc_method(const std::string& name);
/// The monodromy method `geardyn frc --monodromy NAME` names, as FrcOptions::finite_differences:
/// "solver" (the solver's own: exact propagator or CVODES sensitivities) gives false, "differences"
/// (central differences of the period map, periodic.hpp) true.
/// Throws InputError "--monodromy = NAME: must be 'solver' or 'differences'" otherwise.
bool parse_frc_monodromy(const std::string& name);

struct FrcOptions {
  std::vector<Override> base_overrides;  ///< --set applied before the parameters
  FrcMethod method = FrcMethod::Continuation;
  unsigned threads = 1;                  ///< sweeps and chart cells run in parallel (0: all cores)
  double tolerance = 1e-12;              ///< corrector: max |P(y) − y| ≤ tolerance · scale (integrators: ≥ 10 rtol)
  int max_corrector_iterations = 8;
  int max_points_per_branch = 4000;
  int max_branches = 8;
  double bifurcation_tolerance = 1e-8;   ///< relative in λ
  double settle_tolerance = 1e-7;
  int max_settle_periods = 3000;
  int max_subharmonic = 4;
  int transient_periods = 20;            ///< before the first continuation point
  int samples = 200;                     ///< per orbit, for max/min/RMS
  bool finite_differences = false;       ///< the monodromy by differences (periodic.hpp)
  /// Called with a stage name ("continuation", "sweep_up", …) and its fraction done, from any thread.
  std::function<void(const std::string&, double)> progress;
};

/// One point of a curve or a chart cell.
struct FrcPoint {
  std::string kind;            ///< continuation, sweep_up, sweep_down, chart, bifurcation
  std::vector<double> params;  ///< the KEYs' values, in their units
  int branch = -1;             ///< continuation and bifurcation points, else −1
  std::string type;            ///< bifurcation points: fold, flip, neimark_sacker, grazing
  bool stable = false;
  double max_abs_multiplier = 0.0;
  Eigen::VectorXcd multipliers;  ///< Floquet multipliers by decreasing |μ| (empty: not settled)
  int period_multiple = 1;     ///< sweeps: the settled period in excitation periods; 0 = not settled
  bool settled = true;
  std::vector<OutputExtent> outputs;
  std::vector<ImpactRegime> regime;         ///< per mesh
  std::vector<std::vector<double>> poincare;  ///< unsettled sweep points: last marks' loads (N, N·m)
  double refinement = 0.0;     ///< bifurcations: |Δλ| of the last refinement step, in λ's unit
};

struct FrcJump {
  std::string sweep;           ///< sweep_up or sweep_down
  double from = 0.0, to = 0.0; ///< λ before and after the jump
  double before = 0.0, after = 0.0;  ///< the first output's maximum there
};

struct FrcResult {
  std::vector<FrcParameter> parameters;
  std::vector<std::string> meshes;
  std::string output;          ///< the first output (jumps, plots): e.g. mesh_force_main_N
  std::vector<FrcPoint> points;
  std::vector<FrcJump> jumps;
  int branches = 0;
  std::string monodromy_method;
  std::vector<std::string> notes;  ///< why a branch ended, refinements that stopped short, …
};

/// The curve (one parameter) or chart (two) of the model text at `path` (for messages). Throws
/// InputError for bad input (one line), SolverError when the first orbit cannot be found.
FrcResult run_frc(const std::string& model_text, const std::string& path, const std::vector<FrcParameter>& params,
                  const FrcOptions& o);

/// The CSV: kind, the KEYs "KEY (unit)", branch, type, stable, max_abs_multiplier,
/// period_multiple, settled, per output NAME_max, NAME_min, NAME_rms, per mesh regime_MESH.
void write_frc_csv(std::ostream& os, const FrcResult& r);

}  // namespace geardyn
