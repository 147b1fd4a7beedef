// geardyn — figures rendered with gnuplot (Debian package gnuplot-nox).
//
// Every figure is written as PREFIX.svg and PREFIX.png from a CSV that is the source of truth:
// either a file the user already has (a `simulate` response, a `sweep` or `frc` table, a benchmark
// table) or PREFIX.data.csv (plot_data_path) written first by the function that needs it (modes,
// compare, sweep, runup). The `.data.csv` ending is one no other geardyn command writes by default,
// so a plot's own data never replaces the user's `simulate`, `sweep` or `frc` CSV of the same stem
// (`plot sweep sweep.csv --out sweep` writes sweep.data.csv beside it); a prefix that would still
// write over an input is refused (check_outputs_not_inputs, io.hpp). Outputs appear
// atomically (gnuplot renders to temporary names that are renamed); every temporary file and the
// running gnuplot are registered for remove_temporary_files() (io.hpp), so a signal handler that
// calls it leaves none behind. Line styles differ in dash
// pattern and point type as well as colour, so the figures stay readable in grey-scale.
//
// If gnuplot is not on PATH the data files are still written and a ToolMissing is thrown, naming
// the package to install.
#pragma once

#include <string>
#include <vector>

#include "geardyn/error.hpp"
#include "geardyn/damping_report.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

/// A required external program is missing (CLI exit status 2).
class ToolMissing : public InputError {
 public:
  using InputError::InputError;
};

/// gnuplot ran and failed on valid input: "gnuplot failed on the figure PREFIX.svg/.png: MESSAGE"
/// (gnuplot's last line, without its script's name); a ToolError (error.hpp).
class GnuplotError : public ToolError {
 public:
  using ToolError::ToolError;
};

/// The data CSV a plot writes for itself under `prefix`: PREFIX.data.csv.
std::string plot_data_path(const std::string& prefix);

/// The damping report's figures from PREFIX_frf.csv and PREFIX_peaks.csv (damping_report.hpp): PREFIX_frf.svg/.png, |H| of
/// every output against frequency, one panel per output and one line per assumption (log-log);
/// PREFIX_peaks.svg/.png, each assumption's error in every output's peak |load| against the
/// reference (bars, %).
void plot_damping(const DampingReport& r, const std::string& prefix);

/// Full path of gnuplot on PATH, or "" if there is none.
std::string find_gnuplot();

/// Mode shapes: one panel per mode, shape against rotor; frequency (Hz) and ζ in each title.
/// Writes PREFIX.data.csv (rotor, shape of each mode), PREFIX.svg, PREFIX.png.
void plot_modes(const Model& m, const ModalAnalysis& a, const std::string& prefix);

/// A response CSV (write_csv format): rotor speeds, shaft twists (θ_from − θ_to) and mesh
/// deflection, mesh forces, shaft torques against time with the load breakpoints marked
/// (PREFIX.svg/.png), and zoom windows of ±`zoom_s` around each breakpoint and the start
/// (PREFIX_zoom.svg/.png), within the data: breakpoints past its last time (a run shorter than
/// the model's t_end) are left out, and a window holding fewer than two samples is widened to the
/// samples either side. Backlash meshes' contact states (mesh_contact_* columns) are drawn on
/// the right axis of the mesh-force panels.
void plot_response(const Model& m, const std::string& response_csv, const std::string& prefix, double zoom_s = 0.02);

/// Each solver's difference from the exact reference against time (log scale): mesh force and
/// rotor speeds. `solvers` are responses on the reference's grid. Writes PREFIX.data.csv too.
void plot_compare(const Response& exact, const std::vector<Response>& solvers, const std::string& prefix);

/// A run-up (response CSV): the peak |mesh force| of each `window_s` window against the window's
/// mean mesh frequency z_p ω_pinion / 2π, with the mesh mode `mode_hz` and twice it marked.
/// Writes PREFIX.data.csv (the windows) and PREFIX.svg/.png.
void plot_runup(const std::string& response_csv, const std::string& pinion, int teeth_pinion, const std::string& mesh,
                double mode_hz, const std::string& prefix, double window_s = 0.01);

/// The mesh stiffness (mesh_stiffness_MESH_N_m) and force of a response CSV over [t0, t1] s.
void plot_stiffness(const std::string& response_csv, const std::string& mesh, const std::string& prefix, double t0, double t1);

/// Mesh force of `mesh` from a linear run and a backlash run (response CSVs on any grids), and the
/// backlash run's contact state (mesh_contact_MESH), over [t0, t1] s: PREFIX.svg/.png.
void plot_contact(const std::string& linear_csv, const std::string& backlash_csv, const std::string& mesh, const std::string& prefix,
                  double t0, double t1);

/// Heat map of `metric` over two swept parameters of a sweep CSV (x = first parameter column,
/// y = second, unless named). Writes PREFIX.data.csv (the cells) and PREFIX.svg/.png.
void plot_sweep(const std::string& sweep_csv, const std::string& metric, const std::string& prefix,
                const std::string& x_key = "", const std::string& y_key = "");

/// Error against time per method from a work–precision CSV with columns method, median_s and an
/// error column (default "mesh_force_error").
void plot_work_precision(const std::string& csv, const std::string& prefix, const std::string& error_column = "mesh_force_error");

/// What `plot_frc` draws of an output: its max, min or RMS over the orbit, or half its peak-to-peak
/// (max − min)/2, the amplitude about the mean.
enum class FrcMeasure { Max, Min, Rms, HalfPeakToPeak };

/// "max", "min", "rms" or "p2p"; anything else is an InputError naming the value.
FrcMeasure parse_frc_measure(const std::string& name);

/// Frequency-response curves from a `geardyn frc` CSV (columns kind, one parameter "KEY (unit)",
/// branch, type, stable, max_abs_multiplier, period_multiple, settled, OUTPUT_max/_min/_rms per
/// output, regime_MESH per mesh): `measure` of `output` (default: the first OUTPUT_max column's
/// output; its unit from the name's suffix, e.g. _N, _Nm) against the parameter. Continuation rows:
/// each branch in the file's row order its own polyline (branches are never joined), solid where
/// stable and dashed where unstable, coloured by the impact regime of the first mesh (its
/// regime_MESH column: none black, single_sided orange, double_sided blue, empty grey), each run of
/// equal regime and stability drawn up to the next run's first point so a branch stays continuous;
/// one legend entry per (regime, stability) present ("no impact, stable", "single-sided impacts,
/// unstable", ...). Without a regime column each branch has its own colour ("branch 1, stable").
/// sweep_up / sweep_down rows: up / down triangles, outlined in their regime's colour (black /
/// vermilion without a regime column), points that did not settle (settled = 0) as grey crosses.
/// Bifurcation rows: one marker per type (fold, flip, neimark_sacker, grazing), labelled F, PD,
/// NS, G. Any subset of these kinds may be present; a file of kind=chart rows only is refused
/// (see plot_stability). The series are regrouped into the gnuplot script: only PREFIX.svg and
/// PREFIX.png are written, so PREFIX may be the CSV's own stem.
void plot_frc(const std::string& frc_csv, const std::string& prefix, const std::string& output = "",
              FrcMeasure measure = FrcMeasure::Max);

/// Stability chart from the kind=chart rows of a `geardyn frc` CSV (two parameter columns): a heat
/// map of max_abs_multiplier (max |μ| of the Floquet multipliers) over the grid, one cell per
/// point bounded by the midpoints to its neighbours (as plot_sweep), with the |μ| = 1 contour when
/// the grid is complete (every x with every y, all finite) and crosses 1, and the unstable points
/// (stable = 0) marked on grids of up to 400 points (or incomplete grids). Colours diverge from white
/// at |μ| = 1 (blue stable, red unstable), on a logarithmic scale when max |μ| spans more than a
/// factor of 100. A file without chart rows is refused. Writes PREFIX.svg and PREFIX.png only.
void plot_stability(const std::string& frc_csv, const std::string& prefix);

}  // namespace geardyn
