// geardyn — the JSON form of results: what `geardyn COMMAND --json` prints and what the Python
// module returns as dicts (python/). One builder per result, shared by both, so the CLI and Python
// cannot drift apart. Keys carry their units (_s, _hz, _N, ...); NaN and infinity become null.
#pragma once

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geardyn/compare.hpp"
#include "geardyn/frf.hpp"
#include "geardyn/contact_state.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/model.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

/// Version of the layout of every JSON report, the "schema_version" key of each object. Raise it
/// when a key is removed or renamed or changes meaning; adding a key does not change it.
constexpr int kJsonSchemaVersion = 1;

/// A double as JSON: NaN and infinity become null.
nlohmann::json json_number(double v);
/// A vector as a JSON array (json_number per entry).
nlohmann::json json_vector(const Eigen::VectorXd& v);
/// A matrix as a JSON array of rows (json_number per entry).
nlohmann::json json_matrix(const Eigen::MatrixXd& m);

/// The model's damping in one line (DampingModel::describe; "elements: the element dampers" when it
/// has no model-level one): the text header ("damping: …") and the JSON key "damping".
std::string damping_text(const Model& m);

/// Integrator statistics: "statistics" of `geardyn simulate --json`.
nlohmann::json solver_stats_json(const SolverStats& s);
/// Contact statistics of a backlash mesh.
nlohmann::json contact_stats_json(const ContactStats& c);
/// One signal's per-segment statistics; `mesh` adds dynamic factors and contact.
nlohmann::json signal_summary_json(const SignalSummary& s, bool mesh);
/// {"meshes": [...], "shafts": [...]}: "summary" of `geardyn simulate --json`.
nlohmann::json summary_json(const Summary& s);

/// `geardyn simulate --json` without the two keys naming output files ("output", "events_output",
/// which the CLI adds) and without "schema_version" (added on printing): model, damping, solver,
/// grid, tolerances (adaptive solvers), breakpoints_s, statistics, solve_seconds, us_per_step,
/// summary.
nlohmann::json simulate_json(const Model& m, const Response& r, const Summary& sum);

// ---- modes, frf, compare, periodic (src/report/report_json_linear.cpp) ----

/// The two stiffness levels of a mesh's rectangular stiffness variation (GearMeshLaw), N/m.
struct RectangularStiffness {
  std::string mesh;
  double contact_ratio = 0.0;         ///< c_r in (1, 2]
  double stiffness_double_N_m = 0.0;  ///< two tooth pairs in contact
  double stiffness_single_N_m = 0.0;  ///< one pair
  double stiffness_mean_N_m = 0.0;    ///< the cycle mean k_m (the mesh's stiffness)
};

/// What `geardyn modes` prints: the model in one contact state of its non-linear meshes, its
/// matrices and its modes.
struct ModesReport {
  Model model;             ///< the file model in `state` (with_contact_state)
  Matrices mats;           ///< of `model`: M kg*m^2, C N*m*s/rad, K N*m/rad
  ModalAnalysis analysis;  ///< analyze_modes(model, mats)
  std::string contact;     ///< "drive", "apart", "single" or "double"
  ContactState state = ContactState::Drive;
  bool mesh_law = false;   ///< the file model has a non-linear mesh (has_mesh_law): the state applies
  std::vector<RectangularStiffness> stiffness_variation;  ///< its meshes with a rectangular stiffness
};

/// The modes of `file_model` (as loaded, with its overrides) in the contact state `contact`
/// ("drive", "apart", "single", "double"; `contact_given` false: the default "drive", accepted
/// for any model). Throws InputError "--contact NAME: ..." for an unknown state, apart without a
/// backlash mesh, a given state without a non-linear mesh, or single/double without a
/// rectangular stiffness; InputError from analyze_modes for a bad model.
ModesReport modes_report(const Model& file_model, const std::string& contact = "drive", bool contact_given = false);

/// `geardyn modes --json` without "schema_version": model, damping, contact_state and
/// stiffness_variation (non-linear meshes only), dofs, rigid_tolerance, modes (frequency_hz,
/// omega_rad_s, rigid_body, damping_ratio, shapes, strain_energy_share), elements,
/// modal_damping_coupling, non_proportionality_index, matrices (with their units).
nlohmann::json modes_json(const ModesReport& r);

/// What `geardyn frf` computes: the frequency response of the linear (or linearised) model.
struct FrfReport {
  Model model;              ///< the file model with every non-linear mesh linearised (ContactState::Drive)
  bool linearised = false;  ///< the file model had a non-linear mesh (has_mesh_law)
  FrfOptions options;       ///< as used: rotor index, f_min_hz, f_max_hz (Hz), points
  FrfResult result;
};

/// frequency_response of `file_model` per unit torque at rotor `rotor` (none: the first rotor)
/// on `points` log-spaced frequencies f_min_hz..f_max_hz (Hz). A frequency response is linear:
/// non-linear meshes are linearised about drive-flank contact at their mean stiffness, without
/// clearance, stiffness variation or transmission error (linearised = true). Throws InputError
/// "no rotor named 'X'" or for bad options (frequency_response).
FrfReport frf_report(const Model& file_model, const std::optional<std::string>& rotor, double f_min_hz, double f_max_hz,
                     int points);

/// `geardyn frf --json` without "schema_version": model, damping, input_rotor, linearised_about
/// (null when linear), frequency_hz, outputs (name, unit, direct and modal: real, imag, peaks
/// {frequency_hz, abs}), direct_method, modal_method.
nlohmann::json frf_json(const FrfReport& r);

/// `geardyn compare --json` without "schema_version". Linear: model, grid, cvode (rtol, atol,
/// steps), errors_vs_exact (per quantity: unit, cvode and modal {max_abs, relative,
/// max_reference, t_at_max_s}), modal_error_is, non_proportionality_index,
/// modal_damping_coupling, wall_time_s, worst_cvode_relative_error. With events: model, grid,
/// reference, skipped, tolerances, runs, wall_time_s, errors_RUN_vs_REF (whole_run,
/// before_first_event), events_RUN_vs_REF, first_event_s, worst_relative_difference. Both:
/// fail_above {threshold, failed} when `fail_above` > 0 (0 = no gate).
nlohmann::json compare_json(const CompareReport& r, double fail_above = 0.0);

/// What `geardyn periodic` computes: the orbit, its outputs' extents and where Newton started.
struct PeriodicReport {
  Model model;                        ///< as given (periodic_json's damping: hysteretic_at_excitation(model))
  PeriodicOptions options;            ///< as used (x0 set from the start state, if any)
  PeriodicOrbit orbit;
  std::vector<OutputExtent> extents;  ///< output_extents of the orbit (N, N*m)
  double start_time_s = -1.0;         ///< time of the start state's row, s; < 0 without one
};

/// t and every rotor's θ (rad) and ω (rad/s) of `m` from a CSV with a write_csv header (the
/// `simulate` columns t_s, theta_NAME_rad, omega_NAME_rad_s; other columns ignored). Throws
/// InputError, one line, naming the file (and line): "--from-state = PATH: cannot open the
/// file", a missing column, a row of the wrong width, a field that is not a number, no rows.
Response read_rotor_states(const Model& m, const std::string& path);

/// find_periodic of `m` with the options `o`, started from `from_state` (the path of a
/// `simulate` CSV: read_rotor_states, then start_from_response at its latest row at a whole
/// multiple of the period, o.period checked against the excitation first when given) or, without
/// one, from o.x0 / the end of a transient. Throws as those and find_periodic (InputError,
/// SolverError).
PeriodicReport periodic_report(const Model& m, const PeriodicOptions& o, const std::optional<std::string>& from_state = std::nullopt);

/// `geardyn periodic --json` without "output" (the orbit file, which the CLI adds) and
/// "schema_version": model, damping (hysteretic as its equivalent at the excitation), period_s,
/// subharmonic, solver, monodromy, multipliers ([re, im]), max_abs_multiplier, stable,
/// stability_tolerance, regime (per mesh), newton_iterations, residual, outputs (name, unit,
/// max, min, rms), start_time_s (null without a start state).
nlohmann::json periodic_json(const PeriodicReport& r);

// ---- sweep, frc, damping, fit (src/report/report_json_studies.cpp) ----
// Each takes `output`: the file the CLI wrote with --out, the "output" key ("" gives null).
// Their types are only declared here; sweep.hpp, frc.hpp, damping_report.hpp and fit.hpp define them.
struct SweepGrid;
struct SweepOptions;
struct SweepResult;
struct FrcPoint;
struct FrcResult;
struct DampingReport;
struct Measurement;
struct FitResult;
struct DampingModelFit;
struct Override;

/// `geardyn sweep --json` of `r`, the sweep of `grid` with options `o` of the model file
/// `model_path` (the "model" key): id, model, points_total, points_run, points_ok, points_failed,
/// points_resumed (read back from the journal), journal (o.journal, or null), shard ("I/N"),
/// threads (workers used), wall_seconds, points_per_second (points run per wall second; 0 without
/// wall time), output, failures ([{point, message}]), argmax: per metric column (named with its
/// unit, as in the CSV) whose ok rows have a value, {point, value, params: {KEY: value text}} of
/// its largest value (the first such point).
nlohmann::json sweep_json(const SweepResult& r, const SweepGrid& grid, const SweepOptions& o, const std::string& model_path,
                          const std::string& output);

/// One point of a frequency-response curve or a chart cell: kind, params ({KEY: value in its
/// unit}), branch (null off continuation), stable, max_abs_multiplier, period_multiple, settled,
/// outputs ([{name, unit, max, min, rms}] in the outputs' units), regime ({MESH: regime_name}),
/// poincare (unsettled sweep points only: the last marks' loads, N or N*m).
nlohmann::json frc_point_json(const FrcResult& r, const FrcPoint& p);
/// `geardyn frc --json` of the curve or chart `r` of the model file `model_path`: model,
/// parameters ([{key, unit, from, to, points}]), monodromy, branches, points (frc_point_json of
/// every point but the bifurcations), bifurcations ([{type, param (in the parameter's unit),
/// branch, max_abs_multiplier, refinement}]), sweeps ({sweep_up, sweep_down}: {jumps: [{from, to
/// (the parameter's unit), before, after (the first output's maximum)}]}), output_measured (the
/// jumps' output), notes, output.
nlohmann::json frc_json(const FrcResult& r, const std::string& model_path, const std::string& output);

/// `geardyn damping --json` of `r`: model ({name, source}), input_rotor, t_end_s, seconds (wall
/// time), outputs ([{name, frf_unit, load_unit}]), elastic_modes ([{mode, frequency_hz}]),
/// assumptions: per assumption {name, set (null for the file's own), description,
/// damping_ratios (per elastic mode), non_proportionality, frf_peaks ([{output, mode,
/// frequency_hz, amplitude (the output's FRF unit), frequency_error, amplitude_error (relative to
/// elements)}]), time_scenario ([{output, unit, peak, peak_error, response_error}], or null when it
/// did not run), note (or null)}, notes, output (the --out PREFIX).
nlohmann::json damping_report_json(const DampingReport& r, const std::string& output);

/// The covariance's scaling in one line: "covariance" of fit_json, "covariance:" of the text.
std::string fit_covariance_text(const FitResult& r);
/// How the 95 % intervals are formed, in one line: "intervals" of fit_json and the text.
std::string fit_intervals_text();
/// Overrides as "KEY=VALUE KEY=VALUE" (one space between): the "set" of each damping model of
/// fit_comparison_json, the "--set …" of the text.
std::string overrides_text(const std::vector<Override>& overrides);

/// `geardyn fit --json` of the fit `r` of model `m` (the "model" key: {name, source}) to `data`:
/// model, data ({source, kind: time_history or frequency_response, rows, grid_unit: s or Hz,
/// columns}), method, converged, termination, iterations, residual_evaluations,
/// jacobian_evaluations, model_solves, seconds (wall time), parameters ([{key, unit (SI, or null),
/// guess, estimate, standard_error, lower_95, upper_95 (SI; null when not identified), space: log
/// or linear, identified, at_bound}]), columns ([{name, unit, sigma (the column's unit),
/// sigma_from: --sigma or rms, rms_measured, rms_residual}]), residuals (N), rss, rss_at_guess,
/// rms_weighted, reduced_chi2, aic (dimensionless), covariance_scaled, covariance
/// (fit_covariance_text), intervals (fit_intervals_text), notes, output.
nlohmann::json fit_json(const Model& m, const Measurement& data, const FitResult& r, const std::string& output);
/// `geardyn fit --compare-models --json` of `fits` (compare_damping_models) of model `m` to `data`:
/// model ({name, source}), models: per damping model fit_json of its result without "model" and
/// "output" ({} when not fitted) with damping_model (its name), set (overrides_text of what
/// selects it), fitted, message (why not fitted, else null); lowest_aic (the name of
/// lowest_aic_fit, or null).
nlohmann::json fit_comparison_json(const Model& m, const Measurement& data, const std::vector<DampingModelFit>& fits);

}  // namespace geardyn
