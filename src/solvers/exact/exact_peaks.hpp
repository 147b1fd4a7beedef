// Private: extrema of the element loads between output samples (ExactOptions::locate_peaks).
//
// Each step is scanned on the sub-grid of its StepData (ω_max·h_sub ≤ π/4) for sign changes of
// d(load)/dτ = Rd·z of every shaft torque and mesh force; each root is refined on the exact Taylor
// expansion of the load about the sub-grid point before it (Newton, safeguarded by bisection), and
// the loads of all shafts and meshes there become an extra sample (Response::extra_t / extra_loads,
// columns shafts then meshes). The states at breakpoints between output times are extra samples too.
//
// Not installed. Instantiated for double and long double in exact_peaks.cpp.
#pragma once

#include <utility>
#include <vector>

#include "solvers/exact/exact_expm.hpp"
#include "solvers/exact/exact_grid.hpp"
#include "solvers/exact/exact_system.hpp"

namespace geardyn::detail {

/// Extra samples in Response's layout: a time each and, flat, nl loads per time.
struct ExtraSamples {
  std::vector<double> t;      ///< s
  std::vector<double> loads;  ///< N·m (shafts), N (meshes); row i at i·nl
};

/// A chunk of regular steps: column c of Zs is the state z at sample k0 + c·b, the start of a
/// block of steps(c) steps of the StepData's length.
template <class S>
struct Chunk {
  const Mat<S>& Zs;
  Index k0;      ///< sample at column 0
  Index b;       ///< steps of a full block
  Index full;    ///< leading full blocks
  Index last_r;  ///< steps of the last block
  Index steps(Index c) const { return c < full ? b : last_r; }
};

template <class S>
class PeakLocator {
 public:
  /// `locate` = ExactOptions::locate_peaks; the scan is off when there are no element loads.
  PeakLocator(const AugmentedSystem<S>& sys, bool locate);

  bool scanning() const { return on_; }
  /// Starts a new load segment: no sign change is looked for across a breakpoint.
  void restart() { prev_.valid = false; }
  /// A point of the scan at time t (s) with its state z materialised; hsub (s) is the sub-step
  /// that follows it.
  void point(const Vec<S>& z, S t, S hsub);
  /// Every sub-grid point of a chunk of regular steps of `d` (d.Pd holds the derivative maps).
  void scan(const StepData<S>& d, const Chunk<S>& ch, const SampleGrid<S>& grid);
  /// Appends a sample at time t (s) of the element loads (scaled, nl of them).
  void add_extra(S t, const Vec<S>& loads);
  ExtraSamples take_extra() { return std::move(extra_); }

 private:
  /// The previous point of the scan.
  struct Prev {
    bool valid = false;
    Vec<S> D;
    Vec<S> z;  ///< state at the point (materialised)
    S t = 0, hsub = 0;
  };

  void build_taylor();
  template <class Z0>
  const Vec<S>& state_at(const StepData<S>& d, Index j, Index i, const Z0& z0);
  template <class ZofPrev>
  void compare(const S* Dcur, ZofPrev&& zprev_of);
  void set_prev(const S* D, const Vec<S>& z, S t, S hsub);
  void refine(const Vec<S>& za, S ta, S hsub, const std::vector<Index>& elems);
  bool root(Index e, S th, S* tau) const;
  S dload(Index e, S tau, S* d2) const;

  const AugmentedSystem<S>& sys_;
  Index nl_ = 0;  ///< element loads (a copy: read at every scan point)
  bool on_ = false;
  int J_ = 0;  ///< highest Taylor order
  Mat<S> Tay_;  ///< rows j·nl + e: R·A^j/j!
  Prev prev_;
  std::vector<Index> changed_;
  Vec<S> zstep_, zsub_, taylor_;  ///< scratch of state_at() and refine()
  ExtraSamples extra_;
};

extern template class PeakLocator<double>;
extern template class PeakLocator<long double>;

}  // namespace geardyn::detail
