// Private: everything a SUNDIALS driver does that does not depend on the integrator. Shared by
// cvode_solver.cpp and arkode_solver.cpp, which supply only the integrator's own calls.
//
//   ModalOde     the first-order modal system ẋ = [q̇; B u(t) − Λ q − Ĉ q̇ + law forcing] as plain
//                arrays for the C callbacks (right-hand side, Jacobian, error handler), with the
//                forcing of the current load segment; non-linear element laws add their excess over
//                the linear part through LawForcing (element_loads.hpp), linear models skip it;
//   LoadMap      element loads (shafts then meshes) as one dense map on x, when every law is linear;
//   ModalIvp<I>  one solve of a SolveRequest: the output grid, the load segments (a restart at every
//                breakpoint, the stop time exactly on it), output samples from the dense output,
//                element loads at every step and at located extrema, step limit, wall budget and
//                progress.
//
// Not installed; public headers expose no SUNDIALS types.
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "solvers/sundials/sundials_common.hpp"
#include "geardyn/coordinates.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/model.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn::detail {

/// What the callbacks read (user_data of both integrators): no allocation in the hot path.
struct ModalOde {
  int n = 0;                   ///< modes; the state has 2n entries
  std::vector<double> omega2;  ///< Λ diagonal, 1/s²
  /// Ĉ row-major n×n, 1/s, exactly as Coordinates holds it: rigid-body rows/columns are zero unless
  /// a ground damper (road load) gives them real damping, which must stay.
  std::vector<double> chat;
  // Forcing B·u(t) on the current segment: f0 + f1·(t − t0) + Σ_h coef_h · sin(Ω_h t + φ_h)
  double t0 = 0.0;
  std::vector<double> f0, f1;                    ///< rad/s², rad/s³
  std::vector<double> h_omega, h_phase, h_coef;  ///< h_coef row h = B column of its rotor · amplitude
  std::string message;    ///< last message from the integrator's error handler
  std::string rhs_error;  ///< what an exception in the right-hand side said
  const Coordinates* coords = nullptr;
  LawForcing laws;        ///< non-linear element laws (empty for a linear model)
  /// The current mode of every element's law (rows of co.elems). The right-hand side and the
  /// Jacobian read it and never decide it: the driver switches it at located events.
  std::vector<int> modes;
  /// Root functions of the laws with modes: for event element k (row ev_elems[k]) with at most
  /// ev_width[k] guards in any mode, slots ev_base[k] + i are guard i and ev_base[k] + width + i
  /// its rate (a root there is an extremum of the guard). Unused slots hold 1 (never a root).
  std::vector<std::size_t> ev_elems;
  std::vector<int> ev_width, ev_base;
  int root_count = 0;

  ModalOde(const Coordinates& co, const LoadSet& loads);
  /// Forcing of the segment that starts at t0 (s).
  void set_segment(const Coordinates& co, const LoadSet& loads, double t0);
  void rhs(double t, const double* x, double* f) const;
  /// The Jacobian at (t, x) into every entry of a column-major 2n×2n array: [[0, I], [−Λ, −Ĉ]]
  /// (constant for a linear model) plus the tangents of non-linear laws.
  void jacobian(double t, const double* x, double* J) const;
  /// Forward sensitivities (CVODES): Ṡ_j = J(t, x) S_j for the ns columns S_j (each 2n long).
  void sensitivity_rhs(double t, const double* x, int ns, const double* const* S, double* const* Sdot) const;
  bool linear() const { return laws.empty(); }
  /// Linear between events: every non-linear law is piecewise linear in its modes.
  bool linear_within_modes() const;
  /// The root functions (root_count of them) at (t, x) in the current modes.
  void roots(double t, const double* x, double* g) const;
  /// CVODE/ARKODE root directions for the current modes: guards cross in their law's direction;
  /// a guard rate must cross towards the extremum that could hide two crossings (a minimum for a
  /// falling guard, a maximum for a rising one).
  void root_directions(int* dir) const;
  /// True if root slot `slot` is a guard (not a guard rate, not unused) in the current modes;
  /// slot_guard gives its value and rate at (t, x).
  bool is_guard_slot(int slot) const;
  void slot_guard(int slot, double t, const double* x, double& g, double& rate) const;

 private:
  std::vector<double> u0_, s0_;  // set_segment scratch
  mutable std::vector<double> jac_;  // sensitivity_rhs scratch (2n × 2n)
};

}  // namespace geardyn::detail

// C callbacks; user_data is a geardyn::detail::ModalOde.
extern "C" int geardyn_modal_ode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data);
extern "C" int geardyn_modal_ode_roots(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data);
extern "C" int geardyn_modal_ode_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data,
                                     N_Vector, N_Vector, N_Vector);
/// CVSensRhsFn: all ns sensitivity right-hand sides at once (ModalOde::sensitivity_rhs).
extern "C" int geardyn_modal_ode_sens(int ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector* yS, N_Vector* ySdot,
                                      void* user_data, N_Vector, N_Vector);
#if SUNDIALS_VERSION_MAJOR < 7
extern "C" void geardyn_modal_ode_err_handler(int code, const char* module, const char* function, char* msg,
                                              void* user_data);
#endif

namespace geardyn::detail {

/// Element loads (shafts then meshes) as a dense rows × 2n map on x = [q, q̇], built from
/// linear_load_row() when every law is linear: L = [k_e G_e, c_e G_e]. Applied to ẋ it gives
/// d(load)/dt. For a model with non-linear laws `linear` is false and each load is evaluated by
/// its law (element_load, element_load_rate).
struct LoadMap {
  int rows = 0, cols = 0;
  bool linear = true;
  std::vector<std::size_t> elems;  ///< element rows: shafts then meshes
  std::vector<double> a;  ///< row-major (linear only)
  explicit LoadMap(const Coordinates& co);
  void apply(const double* x, double* out) const {
    for (int r = 0; r < rows; ++r) {
      const double* ar = a.data() + static_cast<std::ptrdiff_t>(r) * cols;
      double s = 0.0;
      for (int j = 0; j < cols; ++j) s += ar[j] * x[j];
      out[r] = s;
    }
  }
  /// Loads at (t, x), each law in modes[e] (rows of co.elems).
  void loads(const Coordinates& co, double t, const double* x, const int* modes, double* out) const {
    if (linear) return apply(x, out);
    for (int r = 0; r < rows; ++r) {
      const std::size_t e = elems[static_cast<std::size_t>(r)];
      out[r] = element_load(co, e, t, x, modes[e]);
    }
  }
  /// d(load)/dt at (t, x) with ẋ = xdot.
  void rates(const Coordinates& co, double t, const double* x, const double* xdot, const int* modes, double* out) const {
    if (linear) return apply(xdot, out);
    for (int r = 0; r < rows; ++r) {
      const std::size_t e = elems[static_cast<std::size_t>(r)];
      out[r] = element_load_rate(co, e, t, x, xdot, modes[e]);
    }
  }
};

/// The modes of the laws with events during one solve: the initial modes, the switch at each
/// located root, and the consistency check after it (a guard of the new mode that is already past
/// zero fires at once: with backlash 0 the apart state is crossed in one instant). Records every
/// switch and graze into the response. The integrator is restarted by the caller when a mode
/// switched, so the right-hand side never straddles a switch.
class ModeTracker {
 public:
  /// A switch as the sensitivities see it: element row, modes, the fired guard (−1: a switch at a
  /// known time, whose saltation matrix is the identity).
  struct Hop {
    std::size_t element;
    int from, to, guard;
  };
  /// With track_hops, every switch since the caller last cleared it, in order (chains of instant
  /// switches included).
  std::vector<Hop> hops;
  bool track_hops = false;
  explicit ModeTracker(ModalOde& ode);
  int roots() const { return ode_.root_count; }
  /// True when some law has modes (root guards, known switch times, or both).
  bool active() const { return !ode_.ev_elems.empty(); }
  /// Modes at the start: each law's initial_mode of its state at (t, x), then settled.
  void start(double t, const double* x, Response& r);
  /// A root return at (t, x); `found` is the integrator's root info (±1 where a root was found).
  /// True if the integrator must restart at t: a mode switched, or a crossing was rejected as
  /// rounding noise (the guard moving against its direction; the integrator would otherwise stop
  /// at the same zero again).
  bool on_root(double t, const double* x, const int* found, Response& r);
  /// Fires every guard of the current modes that is past zero at (t, x), or at zero and moving
  /// past it (rate, else acceleration); repeats until none fires. True if a mode switched.
  bool settle(double t, const double* x, Response& r);
  /// Known switch times of the laws (stop times, not roots) in (t0, t1], appended to out.
  void switch_times(double t0, double t1, std::vector<double>& out) const;
  /// Modes from time t on (a known switch time); true if one changed.
  bool at_time(double t, const double* x, Response& r);
  std::vector<int> found, directions;  ///< scratch for the integrator's root info and directions

 private:
  // Appends the event; `guard` ≥ 0 names the fired guard of `from`, whose value at x it keeps.
  void record(double t, const double* x, std::size_t e, int from, int to, bool graze, Response& r, int guard = -1);
  ModalOde& ode_;
  std::vector<double> f_;  // right-hand side scratch (accelerations at a guard touching zero)
};

/// Carries the sensitivity S = ∂x/∂x0 (2n × 2n) across the switches `hops` at (t, x), starting from
/// the modes `before`: S ← (I + (f⁺ − f⁻) nᵀ / ġ⁻) S per guard switch (n the guard's gradient in x,
/// ġ⁻ its rate before the switch, f∓ the fields of the modes before and after); the identity for a
/// switch at a known time or a tangential one (ġ⁻ = 0). Leaves ode.modes as it found them.
void apply_saltation(ModalOde& ode, double t, const double* x, const std::vector<int>& before,
                     const std::vector<ModeTracker::Hop>& hops, Eigen::MatrixXd& S);

/// Throws the one-line SolverError of a failed integrator call: the function, the flag's name, the
/// time, the integrator's own message, what the right-hand side threw, and a hint.
[[noreturn]] void throw_solver_error(const char* function, const std::string& flag_name, double t, const ModalOde& d,
                                     const char* hint);

/// One solve with integrator I, which supplies (all report failure through check()):
///   int  evolve(double tout, N_Vector y, double* t, bool one_step)   CVode / ARKStepEvolve
///   bool stopped(int flag)                       flag is the stop-time return
///   int  dky(double t, int k, N_Vector out)      k-th derivative of the dense output
///   void set_stop_time(double t)
///   void restart(double t, N_Vector y)           re-initialise at a breakpoint or an event
///   void root_init(int n)                        n root functions (geardyn_modal_ode_roots), 0 = none
///   void set_root_directions(int* dir)           CVodeSetRootDirection / ARKStepSetRootDirection
///   void root_info(int* found)                   which roots were found at a root return
///   bool rooted(int flag)                        flag is the root return
///   void last_step(double& lo, double& hi)       the last step's interval (dense output valid there)
///   void add_stats(SolverStats& s)               counters since the last (re)start
///   bool sensitive()                             forward sensitivities ∂x/∂x0 are integrated; then
///   void get_sensitivity(double t, Eigen::MatrixXd& S)   S at t on the last step's dense output
///   void set_sensitivity(const Eigen::MatrixXd& S)       S for the next restart()
///   void check(int flag, const char* function, double t)   throws SolverError on flag < 0
///   too_much_work_flag, too_much_work_hint()                for the step-limit message
///   const char* evolve_name, dky_name                       for messages
/// Usage: construct (validates nothing: the driver does), hand ode() to the integrator as user
/// data and x0() as its initial state, then run().
template <class I>
class ModalIvp {
 public:
  ModalIvp(const Model& m, const Coordinates& co, const SolveRequest& req, const char* solver)
      : co_(co),
        req_(req),
        loads_(m),
        start_(std::chrono::steady_clock::now()),
        ode_(co, loads_),
        lmap_(co),
        modes_(ode_),
        grid_(req.grid),
        x0_(req.x0) {
    r_ = make_response(m, co, solver, grid_.size());
    r_.t = grid_;
    r_.breakpoints = req.breakpoints;
    const auto E = static_cast<std::size_t>(lmap_.rows);
    dl0_.assign(E, 0.0);
    dl1_.assign(E, 0.0);
    dlm_.assign(E, 0.0);
    lv_.assign(E, 0.0);
    xs_.resize(2 * ode_.n);
    xr_.assign(static_cast<std::size_t>(2 * ode_.n), 0.0);
    ode_.set_segment(co_, loads_, 0.0);
  }

  ModalOde& ode() { return ode_; }
  const Eigen::VectorXd& x0() const { return x0_; }

  /// Integrates from x0 (already in y) to t_end; tmp is dense-output scratch of the same length.
  /// Laws with modes: the integrator's root finding locates their guards (ModeTracker); at each
  /// switch the integrator is restarted at the event, so no step straddles one.
  Response run(I& integ, N_Vector y, N_Vector tmp) {
    integ_ = &integ;
    tmp_ = tmp;
    const double* yv = N_VGetArrayPointer(y);
    // Segment bounds: load breakpoints and the laws' known switch times (both stop times).
    std::vector<double> law_times;
    modes_.switch_times(0.0, req_.t_end, law_times);
    std::vector<double> bounds{0.0};
    std::vector<bool> load_bound{true};
    std::size_t li = 0;
    for (std::size_t bi = 0; bi <= r_.breakpoints.size(); ++bi) {
      const double next_load = bi < r_.breakpoints.size() ? r_.breakpoints[bi] : req_.t_end;
      for (; li < law_times.size() && law_times[li] <= next_load; ++li)
        if (law_times[li] < next_load && law_times[li] > bounds.back()) {
          bounds.push_back(law_times[li]);
          load_bound.push_back(false);
        }
      bounds.push_back(next_load);
      load_bound.push_back(true);
    }
    integ.root_init(modes_.roots());
    modes_.track_hops = integ.sensitive();
    if (modes_.active()) {
      modes_.start(0.0, x0_.data(), r_);
      modes_.hops.clear();  // no saltation at the start: a state on a guard is taken as in its mode
      integ.set_root_directions(modes_.directions.data());
    }
    // Sample at t = 0 straight from the initial state.
    while (next_out_ < grid_.size() && grid_[next_out_] <= 0.0) {
      store_sample(co_, x0_, next_out_, r_, grid_[next_out_], ode_.modes.data());
      ++next_out_;
    }
    push_loads(0.0, x0_.data());

    double t = 0.0;
    const std::size_t segments = bounds.size() - 1;
    for (std::size_t s = 0; s < segments; ++s) {
      const double ta = bounds[s], tb = bounds[s + 1];
      if (s > 0) {
        integ.add_stats(r_.stats);  // a restart resets the counters
        ode_.set_segment(co_, loads_, ta);
        begin_switches();
        if (modes_.active()) {
          const bool switched = modes_.at_time(ta, yv, r_);
          if (modes_.settle(ta, yv, r_) || switched) integ.set_root_directions(modes_.directions.data());
        }
        carry_sensitivity(ta, yv);
        integ.restart(ta, y);
        if (load_bound[s]) ++r_.stats.restarts;
        else ++r_.stats.switch_stops;
      }
      integ.set_stop_time(tb);
      const bool last = s + 1 == segments;
      t = req_.outputs.step_loads ? step_segment(ta, tb, last, y) : output_segment(tb, last, y);
      if (!last && load_bound[s + 1]) r_.stats.stop_times.push_back(t);
    }
    integ.add_stats(r_.stats);
    if (integ.sensitive()) {
      integ.get_sensitivity(t, sens_);
      apply_saltation(ode_, t, yv, modes_before_, modes_.hops, sens_);  // switches at t_end itself
      r_.final_sensitivity = sens_;
    }
    if (req_.progress) req_.progress(req_.t_end, req_.t_end);
    r_.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    integ_ = nullptr;
    tmp_ = nullptr;
    return std::move(r_);
  }

 private:
  void dky(double t, int k) { integ_->check(integ_->dky(t, k, tmp_), integ_->dky_name, t); }

  // Sensitivities across a restart at t: the modes before the switches there (kept while switches
  // are pending: a root on a segment's end tb switches there, and the next segment's restart at tb
  // carries them), then (after them) S at t carried through their saltation matrices and handed
  // back for the restart.
  void begin_switches() {
    if (integ_->sensitive() && modes_.hops.empty()) modes_before_ = ode_.modes;
  }
  void carry_sensitivity(double t, const double* x) {
    if (!integ_->sensitive()) return;
    integ_->get_sensitivity(t, sens_);
    apply_saltation(ode_, t, x, modes_before_, modes_.hops, sens_);
    integ_->set_sensitivity(sens_);
    modes_.hops.clear();
  }

  // One load segment (ta, tb] step by step: element loads at every step and located extrema, output
  // samples from the dense output, contact events at root returns. Returns tb.
  double step_segment(double ta, double tb, bool last, N_Vector y) {
    I& integ = *integ_;
    const double* yv = N_VGetArrayPointer(y);
    double t = ta, t_prev = ta;
    for (;;) {
      const int flag = integ.evolve(tb, y, &t, true);
      integ.check(flag, integ.evolve_name, t_prev);
      if (++steps_since_output_ > req_.settings.max_steps) too_much_work(t);
      const bool root = integ.rooted(flag);
      // The stop time is returned as itself (SUNDIALS 6.4 interpolates there).
      bool at_stop = !root && (integ.stopped(flag) || t >= tb);
      if (at_stop) t = tb;
      if (req_.outputs.extrema) locate_extrema(t_prev, t);
      push_loads(t, yv);
      emit_outputs(t, at_stop && last, yv);
      if (++step_count_ % 256 == 0) check_budget(t);
      t_prev = t;
      if (root) at_stop = on_root(t, tb, y, last);
      if (at_stop) return tb;
    }
  }

  // One load segment in normal mode: one call per output time in (ta, tb], then on to tb; contact
  // events at root returns. Returns tb.
  double output_segment(double tb, bool last, N_Vector y) {
    I& integ = *integ_;
    const double* yv = N_VGetArrayPointer(y);
    double t = 0.0;
    for (;;) {
      const bool has_out = next_out_ < grid_.size() && grid_[next_out_] <= tb;
      const double tout = has_out ? grid_[next_out_] : tb;
      const int flag = integ.evolve(tout, y, &t, false);
      integ.check(flag, integ.evolve_name, t);
      const bool root = integ.rooted(flag);
      // An output time equal to the stop time may come back as an ordinary output (success, state
      // interpolated at tb), and later calls with tout = tb return at once without the stop-time
      // flag (SUNDIALS 6.4): reaching tb is the stop either way.
      bool at_stop = !root && (integ.stopped(flag) || t >= tb);
      if (at_stop) t = tb;
      // A root before the output time leaves that sample for a later call.
      if (has_out && (!root || grid_[next_out_] <= t)) {
        std::copy(yv, yv + 2 * ode_.n, xs_.data());
        store_sample(co_, xs_, next_out_, r_, grid_[next_out_], ode_.modes.data());
        ++next_out_;
      }
      if (at_stop && last) emit_outputs(t, true, yv);
      check_budget(t);
      if (root) at_stop = on_root(t, tb, y, last);
      if (at_stop) return tb;
    }
  }

  // A root return at t: switch modes; restart the integrator there when one switched. True when t
  // is the segment's end tb (then the segment is done; at the last one the remaining samples
  // are written).
  bool on_root(double t, double tb, N_Vector y, bool last) {
    const double* yv = N_VGetArrayPointer(y);
    integ_->root_info(modes_.found.data());
    t = polish(t, y);
    begin_switches();
    const bool switched = modes_.on_root(t, yv, modes_.found.data(), r_);
    if (t >= tb) {
      if (last) emit_outputs(tb, true, yv);
      return true;
    }
    if (switched) {
      integ_->add_stats(r_.stats);  // a restart resets the counters
      carry_sensitivity(t, yv);
      integ_->restart(t, y);
      integ_->set_stop_time(tb);
      integ_->set_root_directions(modes_.directions.data());
    }
    return false;
  }

  // The integrator returns a root to ~100 ulp of t; on a phase guard (φ̇ ~ 1e5 rad/s) that is
  // ~1e-8 rad. Newton on the fired guard along the last step's dense output puts the event on
  // the guard's zero to a few ulp of the guard; y becomes the state there. Returns the time.
  double polish(double t, N_Vector y) {
    int slot = -1;
    for (int i = 0; i < modes_.roots() && slot < 0; ++i)
      if (modes_.found[static_cast<std::size_t>(i)] != 0 && ode_.is_guard_slot(i)) slot = i;
    if (slot < 0) return t;
    double lo = 0.0, hi = 0.0;
    integ_->last_step(lo, hi);
    double* yv = N_VGetArrayPointer(y);
    const double* tv = N_VGetArrayPointer(tmp_);
    for (int it = 0; it < 4; ++it) {
      double g = 0.0, rate = 0.0;
      ode_.slot_guard(slot, t, yv, g, rate);
      if (g == 0.0 || !(std::abs(rate) > 0.0)) break;
      const double next = std::clamp(t - g / rate, lo, hi);
      if (next == t) break;
      t = next;
      dky(t, 0);
      std::copy(tv, tv + 2 * ode_.n, yv);
    }
    return t;
  }

  // The integrators' own step limit applies per call; in one-step mode the limit between output
  // times is enforced here, with the integrator's flag name.
  [[noreturn]] void too_much_work(double t) const {
    std::ostringstream os;
    os.precision(17);
    os << integ_->evolve_name << " failed with " << I::too_much_work_flag << " at t = " << t
       << " s: more than max_steps = " << req_.settings.max_steps << " steps since the last output time; hint: "
       << I::too_much_work_hint();
    throw SolverError(os.str());
  }

  void push_loads(double t, const double* x) {
    if (lmap_.rows == 0) return;
    lmap_.loads(co_, t, x, ode_.modes.data(), lv_.data());
    r_.add_extra(t, lv_.data());
  }

  // d(load)/dt of every load at t on the last step's dense output.
  void load_rates(double t, std::vector<double>& out) {
    const double* tv = N_VGetArrayPointer(tmp_);
    if (lmap_.linear) {
      dky(t, 1);
      lmap_.apply(tv, out.data());
      return;
    }
    dky(t, 0);
    std::copy(tv, tv + 2 * ode_.n, xr_.data());
    dky(t, 1);
    lmap_.rates(co_, t, xr_.data(), tv, ode_.modes.data(), out.data());
  }

  // Output samples with times in (previous step, t]; at the final stop all remaining ones.
  void emit_outputs(double t, bool final_stop, const double* y) {
    const Eigen::Index N = grid_.size();
    const double* tv = N_VGetArrayPointer(tmp_);
    while (next_out_ < N && (grid_[next_out_] <= t || final_stop)) {
      const double tq = std::min(grid_[next_out_], t);
      if (tq == t) {
        std::copy(y, y + 2 * ode_.n, xs_.data());
      } else {
        dky(tq, 0);
        std::copy(tv, tv + 2 * ode_.n, xs_.data());
      }
      store_sample(co_, xs_, next_out_, r_, tq, ode_.modes.data());
      ++next_out_;
      steps_since_output_ = 0;
    }
  }

  // Extrema of each element load inside the last step [t_prev, t]: sign changes of d(load)/dt on
  // the step's dense output, refined by the Illinois variant of regula falsi.
  void locate_extrema(double t_prev, double t) {
    const int E = lmap_.rows;
    if (E == 0 || !(t > t_prev)) return;
    const double* tv = N_VGetArrayPointer(tmp_);
    load_rates(t_prev, dl0_);
    load_rates(t, dl1_);
    constexpr int kMaxIterations = 40;
    const double t_tol = 1e-9 * (t - t_prev) + 4.0 * std::numeric_limits<double>::epsilon() * std::abs(t);
    for (int e = 0; e < E; ++e) {
      double fa = dl0_[static_cast<std::size_t>(e)], fb = dl1_[static_cast<std::size_t>(e)];
      if (!(fa * fb < 0.0)) continue;
      double a = t_prev, b = t;
      int side = 0;
      double tr = 0.5 * (a + b);
      for (int it = 0; it < kMaxIterations && (b - a) > t_tol; ++it) {
        tr = (a * fb - b * fa) / (fb - fa);
        if (!(tr > a && tr < b)) tr = 0.5 * (a + b);
        load_rates(tr, dlm_);
        const double fr = dlm_[static_cast<std::size_t>(e)];
        if (fr == 0.0) break;
        if ((fr < 0.0) == (fa < 0.0)) {
          a = tr;
          fa = fr;
          if (side == -1) fb *= 0.5;
          side = -1;
        } else {
          b = tr;
          fb = fr;
          if (side == 1) fa *= 0.5;
          side = 1;
        }
      }
      dky(tr, 0);
      push_loads(tr, tv);
    }
  }

  void check_budget(double t) {
    const double budget = req_.wall_budget();
    if (budget > 0.0) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      if (el > budget)
        throw SolverError(std::string(integ_->evolve_name) + " stopped at t = " + num(t) + " s: wall-clock budget of " +
                          num(budget) + " s exceeded; hint: raise the budget or loosen rtol");
    }
    if (req_.progress && t >= next_progress_) {
      req_.progress(t, req_.t_end);
      next_progress_ = t + 0.005 * req_.t_end;
    }
  }

  const Coordinates& co_;
  const SolveRequest& req_;
  LoadSet loads_;
  std::chrono::steady_clock::time_point start_;
  ModalOde ode_;
  LoadMap lmap_;
  ModeTracker modes_;
  Eigen::VectorXd grid_;
  Eigen::VectorXd x0_;
  Response r_;
  I* integ_ = nullptr;
  N_Vector tmp_ = nullptr;
  Eigen::Index next_out_ = 0;
  long steps_since_output_ = 0;
  long step_count_ = 0;
  double next_progress_ = 0.0;
  Eigen::VectorXd xs_;
  std::vector<double> dl0_, dl1_, dlm_, lv_, xr_;
  Eigen::MatrixXd sens_;            // ∂x/∂x0 at a restart (sensitive integrators)
  std::vector<int> modes_before_;   // the modes before a restart's switches
};

}  // namespace geardyn::detail
