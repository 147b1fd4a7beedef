// Private: the exact solver for piecewise-affine models (backlash, rectangular mesh stiffness, a
// frequency-phase transmission error; element_law.hpp: mode_affine, guard_affine).
//
// Between events every *linear state* — the combination of each event element's mode load — is
// LTI in the augmented state z = [x; w] (exact_system.hpp, with the unit state and the law's
// harmonic pairs), so its flow is z(t_a + h) = exp(A h) z(t_a). Each linear state gets its own
// AugmentedSystem, built on first use; every state shares the z layout and scaling.
//
// Event location on that exact flow, from the anchor (the last sample, event or stop):
//   1. screen: every guard g = c·z (affine, so linear in z) and its rate c·A·z at sub-steps of at
//      most π/4 of the state's highest frequency (the state's exp(A h_sub), from the anchor);
//   2. a sub-step where a guard ends past zero, or reaches a maximum towards zero (its rate turns),
//      is expanded in the Taylor series of its propagator, z(s) = Σ_k (A^k/k!) z_i s^k to degree
//      kTaylor (‖A s‖ ≤ ~π/4: truncation below 1e-30), and its first crossing is found on that
//      series by bisection with Newton steps to an ulp of t; a maximum that only touches zero
//      (within the law's graze tolerance) is a graze;
//   3. the state at the event is the same series at the root; the law switches there (next_mode),
//      and guards of the new mode already past zero fire at once (settle, as ModeTracker does).
// Peaks (ExactOptions::locate_peaks): on the same sub-steps, a sign change of an element load's
// rate R_l·A·z between a sub-step's ends (or its end at an event) is refined on the load's Taylor
// series (Newton with bisection) and all loads there become an extra sample, as on the linear
// path; so are the loads just before and after every event, switch time and load breakpoint.
// Known switch times (frequency-phase stiffness) and load breakpoints are stops.
//
// Outputs through store_sample (the integrators' own output path): same columns and modes.
//
// Not installed. Instantiated for double and long double in exact_events.cpp.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "solvers/exact/exact_expm.hpp"
#include "solvers/exact/exact_grid.hpp"
#include "solvers/exact/exact_system.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/response.hpp"

namespace geardyn::detail {

/// Degree of the Taylor series used to locate events inside a sub-step.
constexpr int kTaylor = 30;

/// The piecewise-affine elements of a model: what the exact event-driven solver needs of them.
/// Throws InputError naming the first element it cannot represent.
struct EventLayout {
  EventLayout(const Model& m, const Coordinates& co);
  std::vector<std::size_t> elems;  ///< rows of co.elems whose laws have events
  std::vector<double> omegas;      ///< the distinct harmonic frequencies of their modes, rad/s
};

template <class S>
struct LinearState {
  LinearState(const Model& m, const Coordinates& co, const LoadSet& loads, double dt, const LawTerms& terms);
  /// exp(A·h) for h in s, with the structural zeros and ones restored.
  Mat<S> expm(S h) const;

  AugmentedSystem<S> sys;
  StructuralPattern<S> pattern;
  std::vector<Mat<S>> taylor;  ///< A^k / k!, k = 0 … kTaylor (A in scaled time)
  Mat<S> load_taylor;          ///< rows k·nl + l: R·A^k/k! (the element loads' series)
  double weff = 0.0;           ///< largest |eigenvalue| of A, rad/s
  // The regular step (length dt) and its sub-step, built on first use.
  bool has_regular = false;
  int reg_m = 1;
  Mat<S> reg_E, reg_sub;
  std::vector<Mat<S>> reg_pow;  ///< reg_sub^1 … reg_sub^reg_m
};

template <class S>
class EventPropagator {
 public:
  /// Fills r (make_response for the grid) from the modal state x0 = [q, q̇].
  EventPropagator(const Model& m, const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& grid,
                  const Eigen::VectorXd& x0, Response& r);
  void run();

 private:
  struct Guard {
    std::size_t k = 0;  ///< index into layout_.elems
    int i = 0;          ///< the law's guard number
    Vec<S> c, cA, cA2;  ///< g = c·z and its τ-derivatives
    S sigma = 1;        ///< +1 rising, −1 falling: it fires when σ·g turns positive
    double tol = 0.0;   ///< the law's graze tolerance (guard units)
  };
  struct Crossing {
    int kind = 0;  ///< 0 none, 1 crossing, 2 graze
    S s = 0;       ///< scaled time after the sub-step start
    std::size_t guard = 0;
    Vec<S> z;      ///< the state there
  };

  LinearState<S>& state();
  void build_guards();
  void segment(const SegmentLoad& sl, S t1, bool last, Index& k, std::size_t& sw, bool& at_sample);
  bool advance(const SegmentLoad& sl, S tb, bool regular);
  /// σ·g, its rate and second derivative (scaled time) at both ends of a sub-step.
  struct Ends {
    S h0, d0, a0, h1, d1, a1;
  };
  static bool suspicious(const Guard& g, const Ends& v, S htau);
  static Ends ends(const Guard& g, const Vec<S>& z, const Vec<S>& zn);
  Crossing look(const Vec<S>& z, S htau, S t0, const std::vector<char>& marked) const;
  Crossing scan(const Vec<S>& z, const Vec<S>& zn, S htau, S t0);
  void build_screen();
  bool regular_screened(const SegmentLoad& sl, S tb);
  bool step_outcome(const SegmentLoad& sl, const Crossing& c, S t0);
  Crossing first_crossing(const Guard& g, const std::vector<Vec<S>>& y, S htau, S t0) const;
  void switch_at(const SegmentLoad& sl, S t, const Crossing& c);
  bool settle(const SegmentLoad& sl, S t);
  void at_switch_time(const SegmentLoad& sl, S t);
  template <class ZOf>
  void peaks(const S* D0, const S* D1, ZOf&& z_of, S hh, S t0);
  void peaks(const Vec<S>& z, const Vec<S>& zend, S hh, S t0);
  void record(S t, std::size_t k, int from, int to, bool graze, int guard);
  /// The sensitivity across a switch by guard g at za_: the field before it (pre), then, in the
  /// new state, Φ ← (I + (f⁺ − f⁻) nᵀ / (nᵀ f⁻)) Φ (the saltation matrix; n = ∂g/∂x).
  struct PreSwitch {
    Vec<S> f, n;
    S rate = 0;  ///< dg/dτ before the switch
  };
  PreSwitch pre_switch(const Guard& g) const;
  void saltation(const PreSwitch& p);
  /// Φ ← E_xx Φ for a propagation from the anchor by E (or exp(A h)).
  void carry(const Mat<S>& E);
  void store(Index k);
  void extra();
  Eigen::VectorXd modal(const Vec<S>& z) const;
  SegmentLoad segment_load(double t0) const;

  const Model& m_;
  const Coordinates& co_;
  Response& r_;
  LoadSet loads_;
  EventLayout layout_;
  SampleGrid<S> grid_;
  double dt_;
  Eigen::VectorXd x0_;
  std::vector<double> switch_times_;  ///< the laws' known switch times, s, ascending
  std::vector<int> modes_;  ///< per row of co.elems
  std::vector<double> key_;  ///< scratch: the current linear state's key
  std::map<std::vector<double>, std::unique_ptr<LinearState<S>>> states_;
  LinearState<S>* cur_ = nullptr;
  std::vector<Guard> guards_;
  // The regular step's stacked screen of the current guards (build_screen) and scratch.
  Mat<S> screen_;
  bool screen_ok_ = false;
  int regular_since_switch_ = 0;
  Index scr_anchor_ = 0, scr_loads_ = 0, scr_d0_ = 0, scr_E_ = 0;  ///< row groups of screen_
  Vec<S> sv_, d0_, d1_, ly_, zsub_;  ///< screen values, load rates, the loads' Taylor coefficients
  Eigen::VectorXd xs_;               ///< store(): the modal state of a sample
  std::vector<double> loads_buf_;    ///< peaks(): the loads at an extremum
  std::vector<Ends> prev_;
  std::vector<char> marks_;
  Vec<S> za_;  ///< anchor state (augmented)
  S ta_ = 0;   ///< anchor time, s
  long steps_ = 0, exponentials_ = 0;
  bool peaks_ = false;  ///< locate extrema of the element loads between samples
  bool sens_ = false;   ///< track phi_ (ExactOptions::sensitivity)
  Mat<S> phi_;          ///< ∂x(ta_)/∂x(0), scaled states
  std::vector<Index> changed_;
};

extern template struct LinearState<double>;
extern template struct LinearState<long double>;
extern template class EventPropagator<double>;
extern template class EventPropagator<long double>;

}  // namespace geardyn::detail
