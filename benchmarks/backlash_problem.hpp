// geardyn benchmarks — the event problems: data/paper2022_backlash.toml and
// data/paper2022_mesh_stiffness.toml, the shared definition of the event work–precision harness
// (backlash_precision.cpp) and its peers (peers/scipy_backlash.py).
//
// backlash: paper2022 with a 100 µm clearance on the mesh (b = 50 µm, damper in contact only),
// 8 s, output every 0.1 ms (80 001 samples), start at rest on the drive flank (x = +b). Before
// 2 s the teeth stay in contact (the response is the linear one shifted by b); after the motor
// torque drops at 2 s they separate and rattle (~750 contact events at geardyn's defaults).
//
// mesh_stiffness: the same with a rectangular mesh stiffness under angle phase (φ = 18 θ_pinion,
// c_r = 1.6052, ε = 0.516): two stiffness switches per mesh cycle, ~1.9·10³ in the first 0.5 s and
// ~2·10⁵ over 8 s (plus the contact events after the torque drop). The harness runs it on a
// shortened window (--t-end, the scipy peer's 0.5 s) and on the full 8 s.
//
// Coordinates: geardyn's scaled modal state x = [q, q̇] (coordinates.hpp) for every integrator, so
// the mesh deflection δ = G_mesh q (elastic columns only, ~1e-5 m) never comes from absolute angles
// (~1e4 rad). The mesh law enters as a generalised force on the linear modal equations
// (element_loads.hpp, LawForcing):
//     q̈ = B u − Λ q − Ĉ q̇ − b (F(δ, δ̇, φ, mode) − k δ − c δ̇),   b = B gᵀ (rigid entries 0),
// with F the law of mesh_law.hpp (dead zone; stiffness level of the mode). Under angle phase
// φ = z Ψ_pinion q + φ0 is linear in q as well, so every mode is an affine system.
//
// Reference: geardyn's CVODE (BDF) at rtol = the problem's reference_rtol and the default atol,
// outputs by CV_NORMAL, or (--reference exact) geardyn's exact event-driven solver in long double;
// computed once per process outside every timed loop.
//
// Errors of the mesh force F on the output grid, each window normalised by its own max |F_ref|:
//     err_full = max_{t ≤ t_end} |F − F_ref| / max_{t ≤ t_end} |F_ref|
//     err_pre  = max_{t ≤ t_pre} |F − F_ref| / max_{t ≤ t_pre} |F_ref|   (before the first separation)
// with t_pre = 2 s (backlash; the first separation is at 2.0017 s) or the reference's first
// separation (mesh_stiffness; t_end if none), and t_diverge: the first output time where
// |F − F_ref| exceeds 1 % of max |F_ref|.
#pragma once

#include <memory>
#include <string>

#include "geardyn/response.hpp"
#include "geardyn/settings.hpp"
#include "geardyn/arkode_solver.hpp"
#include "problem.hpp"

namespace geardyn {
class GearMeshLaw;
}

namespace geardyn::bench {

/// The reference's relative tolerance (its atol is geardyn's default, 1e-14 rad).
inline constexpr double kReferenceRtol = 1e-12;
/// The end of the backlash problem's pre-separation window, s (the first separation is at 2.0017 s).
inline constexpr double kPreWindowEnd = 2.0;

enum class EventModel { Backlash, MeshStiffness };
struct EventProblemOptions {
  EventModel model = EventModel::Backlash;
  double t_end = 0.0;                     ///< s; 0: the model file's
  double reference_rtol = kReferenceRtol;
  /// The reference from geardyn's exact event-driven solver in long double instead of CVODE (its
  /// event times are not limited by an integrator's tolerance: see exact_events_test.cpp).
  bool exact_reference = false;
};
/// |ΔF| above this share of max |F_ref| counts as diverged (t_diverge).
inline constexpr double kDivergeShare = 0.01;

struct BacklashProblem {
  /// model, co, x0, grid, bounds as for the linear problem; `reference` is the CVODE reference
  /// (exact_seconds: its wall time). LinearOde (problem.hpp) works on it as on the linear problem.
  Problem base;
  std::size_t mesh = 0;        ///< row of co.elems of the backlash mesh
  /// Its law (shared by base.co, which keeps it alive): the benchmark transcribes its parameters
  /// and reads its mode numbering (mesh_law.hpp).
  const GearMeshLaw* law = nullptr;
  double k = 0.0;              ///< N/m
  double c = 0.0;              ///< N·s/m
  double half_backlash = 0.0;  ///< b, m
  bool damping_in_clearance = false;
  Eigen::VectorXd b_force;     ///< B gᵀ (rigid entries 0): q̈ per N of mesh-force excess
  Eigen::VectorXd G;           ///< the mesh's row of co.G: δ = G q
  double max_ref_full = 0.0, max_ref_pre = 0.0;  ///< N
  double pre_window_end = 0.0; ///< t_pre, s
  Eigen::Index pre_rows = 0;   ///< output rows with t ≤ t_pre
  double reference_rtol = kReferenceRtol;
  bool exact_reference = false;  ///< the reference is exact in long double (else CVODE)
  std::string model_file;      ///< data/… name, for reports
  /// The linear counterpart: data/paper2022.toml (the same model without the mesh law) on the
  /// same run, for the exact solver's fixed cost (what every event comes on top of).
  Model linear_model;
  Coordinates linear_co;
  /// Rectangular stiffness (mesh_stiffness): the levels {double pair, single pair} (N/m), the
  /// double-pair share of a cycle 2π(c_r − 1) (rad), teeth z and offset φ0 of φ = z Ψ_pinion q + φ0.
  bool rectangular = false;
  double k_double = 0.0, k_single = 0.0, split = 0.0, teeth = 0.0, phase_offset = 0.0;
  Eigen::VectorXd phase_row;   ///< Ψ's row of the pinion (the phase's reference rotor)
};

/// Path of a bundled event model.
std::string event_model_path(EventModel m);
/// Built with its reference (solved here; base.exact_seconds is its wall time).
BacklashProblem event_problem(const EventProblemOptions& o);
/// The backlash problem, built once (thread-safe static); `reference_rtol` applies to that first call.
const BacklashProblem& backlash_problem(double reference_rtol = kReferenceRtol);

/// Phase boundaries (2πk and 2πk + split) the mesh phase crossed, from the pinion's absolute angle
/// on the output grid: the boundaries between consecutive samples, in either direction. The
/// stiffness switches a run must make, unless its pinion turns back within one output interval
/// (an independent count: no solver state).
long phase_boundaries_crossed(const BacklashProblem& p, const Response& r);

struct BacklashAccuracy {
  double err_full = 0.0;   ///< max|ΔF| / max|F_ref|, 0–8 s
  double err_pre = 0.0;    ///< the same over 0–2 s
  double t_diverge = -1.0; ///< s; −1: never diverged
};
BacklashAccuracy backlash_accuracy(const BacklashProblem& p, const Response& r);

/// geardyn's CVODE (BDF) or ARKODE as a library user calls it: SolveRequest::make on the model's
/// settings with rtol/atol replaced, make_solver(kind)->solve(); outputs on the grid only
/// (no step recording, no extrema: CV_NORMAL / ARK_NORMAL), contact events by root finding.
/// `peaks`: extrema of the loads between samples located too (SolveOutputs::extrema).
Response run_backlash_geardyn(const BacklashProblem& p, SolverKind kind, double rtol, double atol, bool peaks = false);
/// ARKODE with one of its implicit tables (arkode_solver.hpp), same request.
Response run_backlash_arkode(const BacklashProblem& p, ArkodeTable table, double rtol, double atol);

/// geardyn's exact solver on the linear counterpart (BacklashProblem::linear_model), same grid.
Response run_linear_counterpart_exact(const BacklashProblem& p, bool peaks);

/// Boost.Odeint rosenbrock4 (dense output) on the non-smooth right-hand side as a user writes it:
/// the contact mode decided inside the RHS from the state (δ > b drive, δ < −b back, else apart),
/// and for a rectangular stiffness its level from the pinion angle (φ mod 2π below the split:
/// double pair); Jacobian in that mode, no event location; restarted at the load breakpoints like the linear
/// driver; scaled state y = W⁻¹x (geardyn's per-state atol weights). stats.steps: accepted steps;
/// stats.events: mode changes (contact, stiffness level or cycle) between consecutive accepted step
/// ends (a lower bound: a mode shorter than a step is not seen); stats.rhs_evals, stats.jac_evals.
Response run_backlash_rosenbrock4(const BacklashProblem& p, double rtol, double atol);

}  // namespace geardyn::bench
