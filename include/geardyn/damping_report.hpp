// geardyn — the damping-assumption report: how much each usual damping model moves this
// drivetrain's resonances and peak loads, against its element dampers.
//
// Assumptions (damping.hpp), in this order:
//   elements   the element dampers: the reference
//   classical  their modal damping with the coupling dropped (what modal superposition assumes)
//   rayleigh   α M_e + β K fitted to the element dampers' ratios of the two lowest elastic modes
//              (left out, with a note, of a network with one elastic mode or whose ratios that
//              fit cannot match without damping another mode negatively)
//   modal      one ratio on every elastic mode: the mean of those two ratios
//   file       the model file's own [damping] table, when it names another model
// Per assumption: the elastic modes' damping ratios (hysteretic: η_j/2, the ratio at resonance)
// and the non-proportionality index; per output
// (mesh forces, then shaft torques, per unit torque at one rotor) and elastic mode, the FRF peak's
// frequency and amplitude, located by golden-section search on |H| between the neighbouring modes'
// geometric means; and on the model's own time scenario (exact solver, extrema between samples
// located) each output's peak |load| and the largest difference from the reference response,
// max |x − x_ref| / max |x_ref| over the output grid.
//
// Element loads are the model's (damping.hpp: each assumption reports the damper it attributes to
// an element; modal damping has none, so its loads are k·δ).
#pragma once

#include <Eigen/Dense>
#include <ostream>
#include <string>
#include <vector>

#include "geardyn/model_file.hpp"

namespace geardyn {

struct DampingReportOptions {
  std::string rotor;       ///< the FRF's input rotor; "" = the first rotor
  double f_min_hz = 0.0;   ///< FRF curve range, Hz; 0 = a third of the lowest elastic frequency
  double f_max_hz = 0.0;   ///< 0 = three times the highest
  int points = 1200;       ///< log-spaced points of the FRF curves (the figure; peaks are searched apart)
  bool time_domain = true; ///< run the model's time scenario under each assumption
};

struct FrfPeak {
  double frequency_hz = 0.0;  ///< NaN when the output shows no peak near the mode
  double amplitude = 0.0;     ///< |H| there, in the output's FRF unit; NaN likewise
};

struct DampingAssumption {
  std::string name;                 ///< "elements", "classical", "rayleigh", "modal", "file"
  std::string description;          ///< DampingModel::describe() of the model as run
  std::string set;                  ///< the --set that runs it on a file without [damping] ("" for file)
  std::vector<double> ratios;       ///< damping ratio of each elastic mode
  double non_proportionality = 0.0; ///< NaN when undefined (modal.hpp)
  std::vector<std::vector<FrfPeak>> peaks;  ///< [output][elastic mode]
  Eigen::MatrixXd frf_abs;          ///< points × outputs, |H| on DampingReport::frequency_hz
  bool time_domain = false;         ///< the scenario ran (false: not asked, or why in `note`)
  std::vector<double> peak_load;    ///< per output, max |load| over the scenario, N or N·m
  std::vector<double> response_error;  ///< per output, relative to the reference's max |x_ref|
  std::string note;
};

struct DampingReport {
  std::string model_name, source, input_rotor;
  std::vector<std::string> outputs;      ///< "mesh_force_main", "shaft_torque_I", ...
  std::vector<std::string> frf_units;    ///< "N/(N*m)", "N*m/(N*m)"
  std::vector<std::string> load_units;   ///< "N", "N*m"
  std::vector<int> modes;                ///< elastic mode numbers (1-based, as `geardyn modes`)
  std::vector<double> mode_hz;           ///< their undamped frequencies
  double t_end_s = 0.0;
  Eigen::VectorXd frequency_hz;          ///< the FRF curves' grid
  std::vector<DampingAssumption> assumptions;  ///< [0] = elements, the reference
  std::vector<std::string> notes;        ///< assumptions left out, and why
  double seconds = 0.0;                  ///< wall time
};

/// Checks the FRF range of `opt`: f_min_hz and f_max_hz finite and >= 0 (0: the default). Throws
/// InputError "--f-min/--f-max must be finite and >= 0 Hz" otherwise. damping_report() calls it
/// first; the CLI also calls it before it reads the model file, so that message comes first.
void check_damping_report_options(const DampingReportOptions& opt);

/// The report for the model in `model_text` (read as `path`) with `base` overrides. Throws
/// InputError for bad options (check_damping_report_options; an FRF range with f_max <= f_min or
/// points < 2) and for a model whose laws are not linear (the report compares linear assumptions).
DampingReport damping_report(const std::string& model_text, const std::string& path, const std::vector<Override>& base,
                             const DampingReportOptions& opt);

/// The FRF curves: frequency_hz, then OUTPUT_ASSUMPTION_abs_UNIT (N_per_Nm or Nm_per_Nm) for every
/// output and assumption.
void write_damping_frf_csv(std::ostream& os, const DampingReport& r);
/// One row per output: output, unit, the reference's peak |load|, then each other assumption's
/// error against it in % (empty when the scenario did not run).
void write_damping_peaks_csv(std::ostream& os, const DampingReport& r);

/// Relative error (x − ref)/ref, NaN when either is NaN or ref is 0.
double relative_error(double x, double ref);

}  // namespace geardyn
