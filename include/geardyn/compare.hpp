// geardyn — solvers against each other on the same output grid: what `geardyn compare` computes
// (and the Python module's compare()). JSON form: compare_json (report_json.hpp).
//
// A linear model: the exact LTI solver is the reference, CVODE and modal superposition (classical
// damping) are compared with it; modal's error is the error of the classical-damping assumption.
// A model with contact laws (backlash, rectangular stiffness: any law with events, or any other
// non-linear law): piecewise-affine laws run exact (events on the exact flow) as the reference
// against CVODE and ARKODE; otherwise CVODE is the reference against ARKODE. Errors over the whole
// run and up to the first event (before it every solver integrates the same smooth system; after
// it impacts amplify every difference), events paired in time order.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "geardyn/model.hpp"
#include "geardyn/response.hpp"

namespace geardyn {

/// One compared quantity: its name (JSON key, text row), unit, and its field of ResponseErrors.
struct CompareQuantity {
  const char* name;
  const char* unit;
  ErrorMetric ResponseErrors::*field;
};
/// The compared quantities, in the order printed: mesh deflection (m), mesh force (N), shaft
/// torque (N*m), rotor speed (rad/s).
inline constexpr CompareQuantity kCompareQuantities[] = {
    {"mesh_deflection", "m", &ResponseErrors::mesh_deflection},
    {"mesh_force", "N", &ResponseErrors::mesh_force},
    {"shaft_torque", "N*m", &ResponseErrors::shaft_torque},
    {"rotor_speed", "rad/s", &ResponseErrors::omega},
};

/// One solver's run: its name ("exact", "cvode", ...), integrator statistics and wall time.
struct CompareRun {
  std::string solver;
  long steps = 0;
  long events = 0;  ///< mode switches (SolverStats::events)
  long grazes = 0;
  double solve_seconds = 0.0;  ///< wall time of the solve, s
};

/// Events of two runs paired in time order (grazes left out): how many more the run has than the
/// reference, how many pairs, and the largest |Δt| over the pairs (s).
struct EventPairing {
  long count_difference = 0;
  long paired = 0;
  double largest_time_difference_s = 0.0;
};
EventPairing pair_events(const Response& run, const Response& ref);

/// One solver against the reference.
struct CompareAgainst {
  CompareRun run;
  ResponseErrors whole_run;           ///< over every output sample
  ResponseErrors before_first_event;  ///< with_events only: the samples before first_event_s (else = whole_run)
  EventPairing events;                ///< with_events only
};

/// Everything `geardyn compare` prints (text and JSON).
struct CompareReport {
  Model model;                   ///< as compared (its [simulation] gives grid and tolerances)
  bool with_events = false;      ///< the model has a law with events or another non-linear law
  Eigen::Index samples = 0;      ///< output samples of every run
  CompareRun reference;          ///< linear: exact; with_events: exact, or cvode where exact cannot run
  std::vector<CompareAgainst> compared;  ///< linear: cvode, modal; with_events: cvode, arkode (or arkode)
  /// The largest relative error over kCompareQuantities (whole run): linear, of CVODE only; with
  /// events, of every compared solver. What --fail-above gates.
  double worst_relative = 0.0;
  // Linear models only (analyze_modes of the model):
  double non_proportionality_index = 0.0;  ///< NaN when fewer than two damped elastic modes
  Eigen::MatrixXd modal_damping_coupling;  ///< modes × modes, NaN where undefined
  // with_events only:
  std::vector<std::string> skipped;  ///< solvers not run: {"modal"} or {"exact", "modal"}
  std::string skipped_reason;        ///< one sentence naming the element and its law
  double first_event_s = 0.0;        ///< first mode switch (not a graze) of any run, s; t_end if none
};

/// Runs the comparison for `m` as above (the model's [simulation] settings: t_end, dt, rtol,
/// atol). Throws InputError for a bad model or settings, SolverError when a solver fails.
CompareReport run_compare(const Model& m);

/// True when a regression gate `fail_above` (> 0; 0 = no gate) is exceeded: worst_relative is
/// above it or NaN.
/// Checks geardyn compare's --fail-above: finite and > 0, else InputError "--fail-above must be ...".
void check_fail_above(double fail_above);
bool compare_gate_failed(const CompareReport& r, double fail_above);

}  // namespace geardyn
