// Private: the run of the exact solver — propagation of z = [x; w] over the output grid, segment
// by segment between load breakpoints, writing every output sample into a Sink.
//
// On each segment, samples on the lattice k·dt are reached by regular steps (the cached step
// exponential; whole blocks of outputs from the stacked powers), any other sample and the
// breakpoint itself by a partial step of its own length. Breakpoints are hit exactly; the
// exosystem state is re-initialised from the new segment's load there.
//
// Not installed. Instantiated for double and long double in exact_propagate.cpp.
#pragma once

#include <vector>

#include "solvers/exact/exact_expm.hpp"
#include "solvers/exact/exact_grid.hpp"
#include "solvers/exact/exact_peaks.hpp"
#include "solvers/exact/exact_system.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/loads.hpp"

namespace geardyn::detail {

/// An output (or load) destination: one contiguous array over samples per row of the output map.
struct Sink {
  std::vector<double*> dest;
};

template <class S>
class Propagator {
 public:
  /// Outputs Cy·x (Cy on x = [q, q̇]) at every time of `grid` into `sink`, from the modal state x0.
  /// `grid` must outlive the propagator.
  Propagator(const Model& m, const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& grid,
             const Eigen::MatrixXd& Cy, Sink sink, bool peaks, const Eigen::VectorXd& x0);

  void run();
  /// Propagation steps (samples plus partial steps).
  long steps() const { return steps_; }
  long total_exponentials() const { return cache_.total_exponentials(); }
  const std::vector<double>& stop_times() const { return stop_times_; }
  ExtraSamples take_extra() { return peaks_.take_extra(); }
  /// The modal state [q, q̇] at the last sample (after run()).
  Eigen::VectorXd final_state() const { return sys_.modal_state(x_); }
  /// ∂x(t)/∂x(0) of modal states at time t (s): exp(A_xx·t), one A for a linear model.
  Eigen::MatrixXd sensitivity(double t) const;

 private:
  /// Where the run is: sample k done, state x_ at time t; false at_sample = at a breakpoint.
  struct Cursor {
    Index k = 0;
    S t = 0;
    bool at_sample = true;
  };

  SegmentLoad segment_load(double t0) const;
  void segment(const SegmentLoad& sl, S t1, Cursor& cur);
  void breakpoint(const SegmentLoad& sl, S t1, Cursor& cur);
  Index regular_run(Index k, S t1) const;
  void partial_step(const SegmentLoad& sl, S t, S h);
  void regular_steps(const SegmentLoad& sl, Index k, Index R);
  void write_chunk(const StepData<S>& d, const Chunk<S>& ch);
  void write_sample(Index k, const Vec<S>& z);

  LoadSet loads_;
  AugmentedSystem<S> sys_;
  ExponentialCache<S> cache_;
  PeakLocator<S> peaks_;
  SampleGrid<S> grid_;
  Sink sink_;
  Vec<S> x_;  ///< scaled state at the cursor
  long steps_ = 0;
  std::vector<double> stop_times_;
};

extern template class Propagator<double>;
extern template class Propagator<long double>;

}  // namespace geardyn::detail
