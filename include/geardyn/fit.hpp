// geardyn — estimating model values from a measured response by nonlinear least squares.
//
// What is minimised: the weighted residual sum of squares
//     RSS(p) = Σ_columns Σ_samples |y_model(p) − y_measured|² / σ_column²
// over the model values p (override keys of model_file.hpp, e.g. shaft.I.damping_ratio). Each
// evaluation rebuilds the model from its text with the overrides (load_model_string) and solves it:
//   time history  the exact solver (exact_solver.hpp, no peak search) on the data's own uniform
//                 grid (simulation.t_end = the last t, simulation.dt = the spacing), under the
//                 model's own loads; y = the geardyn CSV columns (response.hpp write_csv names).
//   FRF           frf_direct (frf.hpp) at each measured frequency, unit torque at `rotor`;
//                 y = the complex response abs·e^{i·phase}; |difference|² = re² + im².
// Weights: σ per column in the column's unit when given, else the column's RMS (every column
// weighs the same).
//
// Fitted space: a value with guess > 0 and no negative lower bound is fitted as log(value) (it
// stays positive, and the step is relative; without bounds it is kept within kFitDefaultRange of
// its guess); any other as value/|guess|. The Levenberg–Marquardt trust region of Ceres Solver
// does the minimisation with Ceres' bounds. Its Jacobian is by
// forward differences in the fitted space (Ceres NumericDiffCostFunction, relative step 1e-6):
// p + 1 model solves per Jacobian instead of 2p + 1. That is accurate enough because the exact
// solver's own error is ~1e-13 relative: the difference quotient is then good to ~1e-6 relative
// (truncation, O(h)), which moves a standard error by a millionth of itself; it does not move the
// optimum at all where the residual vanishes, and Gauss–Newton still converges from it.
//
// Statistics, from the Jacobian J of the weighted residuals at the optimum (fitted space):
//   covariance = s²·(JᵀJ)⁻¹,  s² = RSS/(N − p) (the reduced χ²; N residuals: time samples ×
//   columns, FRF points × columns × 2) unless every column has an explicit σ, where s² = 1;
//   a log-space value x = e^u has SE(x) = x·SE(u) (delta method) and the 95 % interval
//   [e^{u − 1.96 SE(u)}, e^{u + 1.96 SE(u)}]; a linear one x ± 1.96·SE(x).
//   AIC = N·ln(RSS/N) + 2p.
// Identifiability: J's columns are scaled to unit norm; a column that is zero, or a singular value
// below kFitSingularTolerance times the largest, is a direction the data cannot see. Before the fit
// (at the guess) that is an InputError naming the parameters; at the optimum those parameters are
// reported as not identified, without SE or interval.
#pragma once

#include <Eigen/Dense>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geardyn/model_file.hpp"

namespace geardyn {

/// Relative singular value of the column-scaled Jacobian below which a direction is not identified.
inline constexpr double kFitSingularTolerance = 1e-10;
/// A log-space value without a (positive) bound on a side is kept within this factor of its guess
/// on that side: the trust region measures steps in the Jacobian's scale, so in a direction the
/// response hardly sees one step could otherwise carry a value far onto a plateau (an element
/// damper → 0 or → ∞) where the gradient vanishes and the fit stops. An estimate on such a bound
/// is flagged; give @LO:HI to widen it.
inline constexpr double kFitDefaultRange = 1e3;

/// One fitted model value, as `--param KEY[=GUESS][@LO:HI]` gives it. Numbers are SI, or carry a
/// unit of the key's quantity ("12 mm").
struct FitParameter {
  std::string key;                     ///< an override key (model_file.hpp); `*`: one value for every match
  std::optional<double> guess;         ///< SI; none: the model's value at KEY (model_value)
  std::optional<double> lower, upper;  ///< SI bounds; none: unbounded on that side
  std::string guess_text, lower_text, upper_text;  ///< as given (parsed with the key's unit by fit())
};

/// Parses "KEY[=GUESS][@LO:HI]" (either bound may be empty: "@0:" or "@:1"). Syntax only; values
/// with units are converted by fit(), which knows the key's quantity. Throws InputError
/// "--param TEXT: what is wrong".
FitParameter parse_fit_parameter(const std::string& text);

enum class MeasurementKind { TimeHistory, FrequencyResponse };

/// A measured response, as read from CSV and before it is matched to a model.
///   time history: header t_s then geardyn CSV column names (mesh_force_main_N, shaft_torque_I_Nm,
///                 omega_motor_rad_s, theta_load_rad, mesh_deflection_main_m, …); t_s starts at 0,
///                 increases strictly and uniformly (within 1e-6 of the spacing).
///   FRF:          `geardyn frf`'s columns: frequency_hz (> 0, increasing), per output
///                 OUTPUT_direct_abs_TAG and OUTPUT_direct_phase_deg (TAG N_per_Nm for a mesh
///                 force, Nm_per_Nm for a shaft torque). The _modal_ columns are a model's
///                 classical-damping assumption, not a measurement: they are dropped (a note).
struct Measurement {
  MeasurementKind kind = MeasurementKind::TimeHistory;
  std::string source;                ///< the file, for messages
  int header_line = 1;               ///< the header's line in it (after comment lines), for messages
  std::vector<std::string> columns;  ///< time: the CSV names; FRF: the output (mesh_force_main)
  std::vector<std::string> units;    ///< each column's unit ("N", "N*m", "rad/s", "N/(N*m)", …)
  Eigen::VectorXd grid;              ///< t_s (s) or frequency_hz (Hz)
  Eigen::MatrixXd samples;           ///< time history: grid × columns, in the columns' units
  Eigen::MatrixXcd response;         ///< FRF: grid × columns, complex, per unit torque
  std::vector<std::string> notes;    ///< what reading dropped, one line each
  Eigen::Index rows() const { return grid.size(); }
};

/// Reads a measurement CSV. Throws InputError "FILE:LINE: what is wrong" (first column neither
/// t_s nor frequency_hz, a duplicate or malformed column, a row of the wrong length, a value that
/// is not a finite number, time not starting at 0, not strictly increasing or not uniform).
Measurement read_measurement(const std::string& path);
/// Same from CSV text; `source` names it in messages.
Measurement parse_measurement(const std::string& csv_text, const std::string& source);
/// Writes a measurement in its own columns (t_s or frequency_hz first; FRF: abs and phase in
/// degrees per output), shortest round-trip digits: a fitted response for `geardyn fit --out`.
void write_measurement_csv(std::ostream& os, const Measurement& m);

/// Parses a column's measurement error "COL=VALUE" (`geardyn fit --sigma`), an entry of
/// FitOptions::sigma: COL as Measurement::columns (trailing spaces dropped), VALUE a plain number
/// in the column's own unit (no unit text; spaces after it allowed). Syntax only: fit() checks the
/// column and that σ is finite and > 0. Throws InputError "--sigma TEXT: expected COL=VALUE (…)"
/// or "--sigma TEXT: 'VALUE' is not a number (…)".
std::pair<std::string, double> parse_fit_sigma(const std::string& text);

struct FitOptions {
  std::vector<FitParameter> parameters;
  std::vector<Override> overrides;  ///< --set, applied before the fitted values at every evaluation
  std::vector<std::pair<std::string, double>> sigma;  ///< column (as Measurement::columns; FRF also
                                                      ///< its abs column name) → σ in its unit
  std::string rotor;           ///< FRF: the rotor the unit torque acts on; "" = the first rotor
  int max_iterations = 100;    ///< Levenberg–Marquardt iterations (≥ 1)
};

struct FitEstimate {
  std::string key;
  std::string unit;             ///< SI unit of the key's quantity ("1", "" when not known)
  double guess = 0.0;           ///< SI
  double value = 0.0;           ///< the estimate, SI
  bool log_space = false;       ///< fitted as log(value)
  bool identified = true;       ///< false: a direction the data cannot see (no SE, no interval)
  double standard_error = 0.0;  ///< SI; NaN when not identified
  double lower95 = 0.0, upper95 = 0.0;  ///< 95 % interval, SI; NaN when not identified
  double lower = 0.0, upper = 0.0;  ///< the bounds used, SI (given, or the default range of a log-space value; ±inf: none)
  bool at_bound = false;        ///< the estimate sits on a bound (the interval ignores the bound)
};

struct FitColumn {
  std::string name;             ///< as Measurement::columns
  std::string unit;
  double sigma = 0.0;           ///< the weight's σ, in the column's unit
  bool sigma_given = false;     ///< from FitOptions::sigma (else the column's RMS)
  double rms_measured = 0.0;    ///< RMS of the data (FRF: of |H|), column's unit
  double rms_residual = 0.0;    ///< RMS of model − data at the estimate (FRF: of |ΔH|), column's unit
};

struct FitResult {
  MeasurementKind kind = MeasurementKind::TimeHistory;
  std::vector<FitEstimate> parameters;
  std::vector<FitColumn> columns;
  long residuals = 0;           ///< N (time: samples × columns; FRF: points × columns × 2)
  double rss = 0.0;             ///< weighted residual sum of squares at the estimate (dimensionless)
  double rss_initial = 0.0;     ///< the same at the guess
  double rms_weighted = 0.0;    ///< sqrt(RSS/N)
  double reduced_chi2 = 0.0;    ///< RSS/(N − p)
  bool covariance_scaled = true;  ///< covariance × reduced χ² (false: every column had a σ)
  double aic = 0.0;             ///< N·ln(RSS/N) + 2p
  bool converged = false;
  std::string termination;      ///< Ceres' termination message
  int iterations = 0;           ///< Levenberg–Marquardt iterations
  int residual_evaluations = 0; ///< the minimiser's evaluations of the residuals alone (each one model solve)
  int jacobian_evaluations = 0; ///< … and of residuals with their Jacobian (each p + 1 solves)
  long model_solves = 0;        ///< model evaluations in all (each a rebuild and a solve), the checks before and after included
  double seconds = 0.0;         ///< wall time of the fit
  Measurement fitted;           ///< the model's response at the estimate, on the data's grid and columns
  std::vector<std::string> notes;  ///< e.g. "linearised about drive-flank contact" (FRF of a backlash model)
};

/// Fits opt.parameters of the model in `toml_text` (`source` names it in messages) to `data`.
/// Every --param is checked (check_override_key, bounds, guess inside them) before any solve, then
/// the columns against the model's outputs, σ, and the Jacobian at the guess (identifiability).
/// Throws InputError for bad input ("--param KEY: what", "--sigma COL: what", "FILE:LINE: what");
/// SolverError when the model cannot be solved at the guess. A fit that stops without converging
/// returns converged = false with Ceres' reason in `termination`.
FitResult fit(const std::string& toml_text, const std::string& source, const Measurement& data, const FitOptions& opt);
/// "did not converge after N iterations: REASON" of a fit that stopped without converging.
std::string not_converged_text(const FitResult& r);

/// One damping model of compare_damping_models.
struct DampingModelFit {
  std::string name;                 ///< "elements", "rayleigh", "modal (uniform)", "modal (per mode)"
  std::vector<Override> overrides;  ///< what selects it (damping.model=…, damping.ratios=[…]), after FitOptions::overrides
  std::vector<FitParameter> parameters;  ///< what was fitted, with the guesses
  bool fitted = false;              ///< false: refused or failed (message)
  std::string message;              ///< why it was not fitted
  FitResult result;                 ///< when fitted (check result.converged)
};

/// Fits `data` under each damping model (damping.hpp), the same data, weights and options:
///   elements          damping.model = "elements": shaft.NAME.damping_ratio and mesh.NAME.damping_ratio
///                     of every shaft and mesh, ground.ROTOR.damping_ratio of every ground with a
///                     damper (ground.ROTOR.damping, N·m·s/rad, where it has no stiffness);
///   rayleigh          damping.model = "rayleigh": damping.alpha (1/s), damping.beta (s);
///   modal (uniform)   damping.model = "modal": damping.ratios, one ratio for every elastic mode;
///   modal (per mode)  damping.model = "modal", damping.ratios = [ζ_1, …, ζ_E] over the elastic
///                     modes in ascending frequency: damping.ratios.0 … damping.ratios.(E−1).
/// Guesses come from the element dampers (the model with damping.model = "elements"): each
/// element's own ratio; the elastic modes' ratios ζ_j of analyze_modes (uniform: their mean,
/// per mode: each); Rayleigh's α, β solving ζ_j = α/(2ω_j) + β ω_j/2 on the two lowest elastic
/// modes, each kept ≥ 1e-3 of what it would be alone. A ratio of 0 is guessed as the modes' mean.
/// opt.parameters must be empty. A model the data cannot fit (InputError, SolverError) is returned
/// with fitted = false and its message; one that stops early has result.converged = false.
std::vector<DampingModelFit> compare_damping_models(const std::string& toml_text, const std::string& source,
                                                    const Measurement& data, const FitOptions& opt);

/// The index in `fits` of the fitted model with the lowest AIC (the first of equal ones; converged
/// or not), -1 when none was fitted: "lowest_aic" of `geardyn fit --compare-models --json`.
int lowest_aic_fit(const std::vector<DampingModelFit>& fits);

}  // namespace geardyn
