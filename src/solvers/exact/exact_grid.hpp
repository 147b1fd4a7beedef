// Private: the output grid of the exact solver as the propagation sees it. Samples on the lattice
// k·dt are regular steps (one cached exponential); their nominal time is k·dt in the scalar S, not
// the rounded double of the grid. Not installed.
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "solvers/exact/exact_system.hpp"

namespace geardyn::detail {

template <class S>
class SampleGrid {
 public:
  /// `grid` = output_grid(t_end, dt, …) (s); it must outlive this object.
  SampleGrid(const Eigen::VectorXd& grid, double dt)
      : t_(grid.data()), size_(grid.size()), dt_seconds_(dt), dt_(static_cast<S>(dt)) {}

  Index size() const { return size_; }
  double back() const { return t_[size_ - 1]; }
  double dt_seconds() const { return dt_seconds_; }
  S dt() const { return dt_; }
  /// Sample k lies on the lattice k·dt.
  bool lattice(Index k) const {
    assert(k >= 0 && k < size_);
    return t_[k] == static_cast<double>(k) * dt_seconds_;
  }
  /// Time of sample k (s).
  S tnom(Index k) const { return lattice(k) ? static_cast<S>(k) * dt_ : static_cast<S>(t_[k]); }
  /// Two times closer than this are the same time (s).
  S tol(S t) const {
    using std::abs;
    return S(4) * std::numeric_limits<S>::epsilon() * std::max(abs(t), dt_);
  }

 private:
  const double* t_;  ///< the grid's times, s
  Index size_;
  double dt_seconds_;
  S dt_;
};

}  // namespace geardyn::detail
