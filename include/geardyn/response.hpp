// geardyn — a time response, its summary, and its CSV form. Shared by every solver.
#pragma once

#include <Eigen/Dense>
#include <iosfwd>
#include <string>
#include <vector>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"

namespace geardyn {

/// Integrator statistics over a whole run (summed over every restart). Fields a solver does not
/// have stay 0.
struct SolverStats {
  long steps = 0;
  long rhs_evals = 0;
  long jac_evals = 0;
  long lin_setups = 0;
  long err_test_fails = 0;
  long nonlin_iters = 0;
  long nonlin_conv_fails = 0;
  long restarts = 0;               ///< re-initialisations at load breakpoints
  std::vector<double> stop_times;  ///< times the solver stopped exactly at a breakpoint, s
  long matrix_exponentials = 0;    ///< exact solver: distinct step lengths exponentiated
  long events = 0;                 ///< mode switches of element laws (contact events)
  long switch_stops = 0;           ///< restarts at the laws' known switch times (frequency-phase stiffness)
  long grazes = 0;                 ///< guard extrema within the graze tolerance of zero
  long root_returns = 0;           ///< integrator returns at a located root (events, grazes, guard extrema)
  long root_evals = 0;             ///< evaluations of the root (guard) functions
};

/// A switch of an element law's mode (a contact event), or a graze: located by an integrator.
struct ModeEvent {
  double t = 0.0;           ///< s
  std::size_t element = 0;  ///< row of Coordinates::elems
  int from = 0, to = 0;     ///< the law's modes (equal for a graze)
  double deflection = 0.0;  ///< the element's deflection at t, m (mesh) or rad
  double rate = 0.0;        ///< its rate, m/s or rad/s
  bool graze = false;       ///< the guard touched zero within the law's graze tolerance, no switch
  double guard = 0.0;       ///< the fired guard's value at the event (0 to rounding; its unit: m or rad)
};

/// A response on an output grid. Rows are samples; columns follow the model's order.
struct Response {
  std::string solver;               ///< "cvode", "exact", "modal", ...
  std::vector<std::string> rotors;  ///< column names of theta/omega
  std::vector<std::string> shafts;
  std::vector<std::string> meshes;
  std::vector<std::string> grounds;
  Eigen::VectorXd t;                ///< s
  Eigen::MatrixXd theta;            ///< rad
  Eigen::MatrixXd omega;            ///< rad/s
  Eigen::MatrixXd mesh_deflection;  ///< m
  Eigen::MatrixXd mesh_force;       ///< N, Ka·δ + Ca·δ̇
  Eigen::MatrixXd shaft_torque;     ///< N·m, K·φ + C·φ̇
  Eigen::MatrixXd ground_torque;    ///< N·m, the ground's law on φ = θ_rotor (its damper sees the rigid-body speed)
  std::vector<std::string> law_columns;  ///< names of the columns element laws add (element_loads.hpp)
  Eigen::MatrixXd law_outputs;           ///< samples × law_columns
  std::vector<std::size_t> law_column_elements;  ///< the element row (Coordinates::elems) of each law column
  /// Extra samples of the element loads between output times: the solver's own step points and
  /// located extrema (roots of the load's time derivative). One row of load_columns() values per
  /// extra_t entry (shafts then meshes), stored flat: a CVODE run appends ~5e5 of them, and one
  /// heap block each would make the sweep's threads contend on the allocator.
  /// Used by summarize() so that peaks are not limited to the output grid.
  std::vector<double> extra_t;
  std::vector<double> extra_loads;  ///< N·m (shafts), N (meshes); row i at i·load_columns()
  std::size_t load_columns() const { return shafts.size() + meshes.size(); }
  double extra_load(std::size_t i, std::size_t col) const { return extra_loads[i * load_columns() + col]; }
  /// Appends one extra sample: time t (s) and load_columns() loads.
  void add_extra(double t, const double* loads) {
    extra_t.push_back(t);
    extra_loads.insert(extra_loads.end(), loads, loads + load_columns());
  }
  std::vector<double> breakpoints;  ///< load breakpoints inside (0, t_end), s
  /// The modal state [q, q̇] (rad, rad/s; coordinates.hpp) at the last output time and each law's
  /// mode there (rows of Coordinates::elems): where a later solve can start from (continuation,
  /// shooting). Written with the last sample; empty when the solver stopped before it.
  Eigen::VectorXd final_state;
  std::vector<int> final_modes;
  /// ∂final_state/∂x(0) (2n × 2n) when the request asked for it (OutputRequest::sensitivity):
  /// through events by saltation matrices S = I + (f⁺ − f⁻) nᵀ / (nᵀ f⁻) where the field jumps.
  Eigen::MatrixXd final_sensitivity;
  SolverStats stats;
  double solve_seconds = 0.0;       ///< wall time of the solve, excluding I/O
  /// Laws with modes: each element's mode at t = 0 (rows of Coordinates::elems; 0 for one-mode
  /// laws) and every event in time order. Empty for a model without such laws.
  std::vector<int> initial_modes;
  std::vector<ModeEvent> events;
};

/// Allocates a response for `samples` output times and fills the names (law columns from `co`).
/// Breakpoints are left empty: a solver sets those of its own run.
Response make_response(const Model& m, const Coordinates& co, const std::string& solver, Eigen::Index samples);

/// Writes the output row `i` of `r` from the modal state x = [q, q̇] (coordinates.hpp) at time t (s):
/// angles, speeds and every element's deflection and load through element_loads.hpp, each law in
/// modes[e] (e a row of co.elems; null: mode 0). The last row also sets final_state and final_modes.
void store_sample(const Coordinates& co, const Eigen::VectorXd& x, Eigen::Index i, Response& r, double t,
                  const int* modes = nullptr);

/// Output grid 0, dt, 2dt, … up to t_end (t_end itself included when it is not a multiple).
/// Throws InputError when it would have more than max_samples rows.
Eigen::VectorXd output_grid(double t_end, double dt, long max_samples);

/// Contact statistics of one contact-law element (ElementLaw::has_contact; a backlash mesh) over
/// [t0, t1), from a response's initial modes and events (Response::events), read through the law's
/// contact_of(): a separation is contact (±1) → apart; an impact apart → contact (either flank); a
/// back-side impact apart → back flank.
struct ContactStats {
  long separations = 0;
  long impacts = 0;
  long back_side_impacts = 0;
  long events = 0;                     ///< every mode switch
  long stiffness_switches = 0;         ///< switches of a rectangular stiffness (the contact unchanged)
  long grazes = 0;
  double time_fraction_apart = 0.0;    ///< share of [t0, t1) with the teeth apart
  double max_impact_speed_m_s = 0.0;   ///< largest |ẋ| at an impact, m/s
};

/// `element` is the row of co.elems (its law has_contact()); events at t1 count only when t1 is the
/// end of the run (last = true).
ContactStats contact_stats(const Coordinates& co, const Response& r, std::size_t element, double t0, double t1, bool last);

struct SignalSegmentStats {
  double t0 = 0.0, t1 = 0.0;  ///< segment bounds, s
  double max = 0.0, t_max = 0.0, min = 0.0, t_min = 0.0;
  double mean = 0.0, rms = 0.0;  ///< time averages (trapezoid on the output grid)
  double quasi_static_max_abs = 0.0;
  double dynamic_factor = 0.0;   ///< max|F| / max|F_qs|; NaN when max|F_qs| < 1e-3 of its run maximum
  ContactStats contact;          ///< backlash meshes (SignalSummary::has_contact) only
};

struct SignalSummary {
  std::string name;  ///< e.g. "mesh_force_main_N"
  std::string unit;  ///< "N" or "N*m"
  std::vector<SignalSegmentStats> segments;
  long sign_changes = 0;           ///< contact loss (meshes): times F changes sign
  double first_sign_change = 0.0;  ///< s, NaN if none
  /// A backlash mesh: contact statistics per segment (SignalSegmentStats::contact) and over the
  /// run (contact); these replace the linear model's contact loss.
  bool has_contact = false;
  ContactStats contact;
};

struct Summary {
  std::vector<SignalSummary> shafts;
  std::vector<SignalSummary> meshes;
};

/// Per load segment (between breakpoints) max/min/mean/RMS of every shaft torque and mesh force,
/// peaks taken over the output grid *and* the extra samples; dynamic factors per mesh and
/// segment; contact loss per mesh.
Summary summarize(const Model& m, const Coordinates& co, const Response& r);

/// Error of one quantity against a reference on the same grid: max |x − ref| over samples and
/// columns, and max |ref| (the normaliser). relative() = max_abs / max_ref (NaN if max_ref = 0).
struct ErrorMetric {
  double max_abs = 0.0;
  double max_ref = 0.0;
  double t_at_max = 0.0;  ///< s, where the largest difference occurs
  double relative() const;
};

/// Errors of r against ref, quantity by quantity (all columns of that quantity together; the
/// per-column vectors are in model order). Throws Error if the grids or names differ.
struct ResponseErrors {
  ErrorMetric theta, omega, mesh_deflection, mesh_force, shaft_torque;
  std::vector<ErrorMetric> mesh_force_each;    ///< per mesh
  std::vector<ErrorMetric> shaft_torque_each;  ///< per shaft
};
ResponseErrors compare_responses(const Response& r, const Response& ref);

/// CSV: header names every column with its unit (t_s, theta_*_rad, omega_*_rad_s,
/// mesh_deflection_*_m, mesh_force_*_N, shaft_torque_*_Nm, ground_torque_*_Nm, then law columns);
/// values in shortest round-trip form.
void write_csv(std::ostream& os, const Response& r);

/// write_csv's column names, in order (its header).
std::vector<std::string> csv_columns(const Response& r);
/// write_csv's values: one row per sample, one column per csv_columns(r) entry.
Eigen::MatrixXd csv_table(const Response& r);

/// The event log of a run with contact laws: one row per mode switch or graze, in time order,
/// t_s,element,from,to,x_m,xdot_m_s,graze with element KIND_NAME (mesh_main); from and to the
/// contact (+1 drive flank, 0 apart, −1 back flank) of backlash meshes, the law's mode index
/// otherwise; x and ẋ the element's deflection and rate at the event (rad, rad/s for a shaft or
/// ground law); graze 1 for a graze (from = to).
void write_events_csv(std::ostream& os, const Coordinates& co, const Response& r);

/// One row of write_events_csv (its columns: t_s, element, from, to, x_m, xdot_m_s, graze, and
/// from_state, to_state when `has_states`).
struct EventRow {
  double t_s = 0.0;
  std::string element;      ///< KIND_NAME, e.g. mesh_main
  int from = 0, to = 0;     ///< contact (+1, 0, −1) of a backlash mesh, the law's mode index otherwise
  double x = 0.0, xdot = 0.0;  ///< deflection (m or rad) and its rate (m/s or rad/s) at the event
  bool graze = false;
  std::string from_state, to_state;  ///< the law's mode labels (has_states only)
};
struct EventTable {
  bool has_states = false;  ///< a rectangular mesh stiffness: the rows carry the whole states
  std::vector<EventRow> rows;
};
/// The rows write_events_csv writes, in time order.
EventTable event_table(const Coordinates& co, const Response& r);

}  // namespace geardyn
