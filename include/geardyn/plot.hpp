// geardyn — figures rendered with gnuplot (Debian package gnuplot-nox).
//
// Every figure is written as PREFIX.svg and PREFIX.png from a CSV that is the source of truth:
// either a file the user already has (a `simulate` response, a `sweep` table, a benchmark table)
// or PREFIX.csv written first by the function that needs it (modes, compare). Outputs appear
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
#include "geardyn/modal.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

/// A required external program is missing (CLI exit status 2).
class ToolMissing : public InputError {
 public:
  using InputError::InputError;
};

/// Full path of gnuplot on PATH, or "" if there is none.
std::string find_gnuplot();

/// Mode shapes: one panel per mode, shape against rotor; frequency (Hz) and ζ in each title.
/// Writes PREFIX.csv (rotor, shape of each mode), PREFIX.svg, PREFIX.png.
void plot_modes(const Model& m, const ModalAnalysis& a, const std::string& prefix);

/// A response CSV (write_csv format): rotor speeds, shaft twists (θ_from − θ_to) and mesh
/// deflection, mesh forces, shaft torques against time with the load breakpoints marked
/// (PREFIX.svg/.png), and zoom windows of ±`zoom_s` around each breakpoint and the start
/// (PREFIX_zoom.svg/.png). Backlash meshes' contact states (mesh_contact_* columns) are drawn on
/// the right axis of the mesh-force panels.
void plot_response(const Model& m, const std::string& response_csv, const std::string& prefix, double zoom_s = 0.02);

/// Each solver's difference from the exact reference against time (log scale): mesh force and
/// rotor speeds. `solvers` are responses on the reference's grid. Writes PREFIX.csv too.
void plot_compare(const Response& exact, const std::vector<Response>& solvers, const std::string& prefix);

/// Mesh force of `mesh` from a linear run and a backlash run (response CSVs on any grids), and the
/// backlash run's contact state (mesh_contact_MESH), over [t0, t1] s: PREFIX.svg/.png.
/// A run-up (response CSV): the peak |mesh force| of each `window_s` window against the window's
/// mean mesh frequency z_p ω_pinion / 2π, with the mesh mode `mode_hz` and twice it marked.
/// Writes PREFIX.csv (the windows) and PREFIX.svg/.png.
void plot_runup(const std::string& response_csv, const std::string& pinion, int teeth_pinion, const std::string& mesh,
                double mode_hz, const std::string& prefix, double window_s = 0.01);

/// The mesh stiffness (mesh_stiffness_MESH_N_m) and force of a response CSV over [t0, t1] s.
void plot_stiffness(const std::string& response_csv, const std::string& mesh, const std::string& prefix, double t0, double t1);

void plot_contact(const std::string& linear_csv, const std::string& backlash_csv, const std::string& mesh, const std::string& prefix,
                  double t0, double t1);

/// Heat map of `metric` over two swept parameters of a sweep CSV (x = first parameter column,
/// y = second, unless named).
void plot_sweep(const std::string& sweep_csv, const std::string& metric, const std::string& prefix,
                const std::string& x_key = "", const std::string& y_key = "");

/// Error against time per method from a work–precision CSV with columns method, median_s and an
/// error column (default "mesh_force_error").
void plot_work_precision(const std::string& csv, const std::string& prefix, const std::string& error_column = "mesh_force_error");

}  // namespace geardyn
