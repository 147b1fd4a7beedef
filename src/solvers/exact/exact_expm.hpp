// Private: the step exponentials of the exact solver, one per distinct step length, cached.
//
//   StructuralPattern<S>  which entries of exp(A_aug·τ) are exactly 0 or exactly 1 by A's structure;
//   StepData<S>           the exponential of one step length with what propagation and the peak scan
//                         need of it (stacked output powers, sub-step powers);
//   ExponentialCache<S>   builds StepData on first use, keyed by the step length.
//
// Not installed. Instantiated for double and long double in exact_expm.cpp.
#pragma once

#include <map>
#include <vector>

#include "solvers/exact/exact_system.hpp"

namespace geardyn::detail {

constexpr int kDefaultBlock = 64;
/// Largest phase advance ω_eff·h_sub of the highest frequency between two points of the peak scan, rad.
constexpr double kScanPhase = 0.7853981633974483;  // π/4

/// After the Padé exponential, entries that are zero by the structure of A (no path in A's graph)
/// are set to exactly 0, and the diagonal of every state on no cycle of A to exactly 1, so the
/// ~1e4 rad rigid-body angle never leaks into an elastic coordinate and the rigid-body rate does
/// not drift by an ulp per step.
template <class S>
class StructuralPattern {
 public:
  explicit StructuralPattern(const Mat<S>& A);
  /// Restores the exact zeros and ones of an exponential of A·τ (τ > 0).
  void apply(Mat<S>& E) const;

 private:
  Index nz_ = 0;
  std::vector<bool> reach_;    ///< (j·nz + i): j reaches i in A's graph
  std::vector<bool> acyclic_;  ///< per state: on no cycle of A's graph
};

template <class S>
struct StepData {
  Mat<S> E;                 ///< exp(A_s·τ), τ = h·ω_ref
  std::vector<Mat<S>> pow;  ///< E^0 … E^b (regular step only)
  Mat<S> P;                 ///< rows o·b + j: Cy·E^(j+1) (regular step only)
  Mat<S> Pd;                ///< rows (j·m + i)·nl + e: Rd·Esub^i·E^j (regular step, peaks only)
  int m = 1;                ///< sub-steps of the peak scan
  std::vector<Mat<S>> subpow;  ///< Esub^0 … Esub^(m−1)
  S hsub = 0;               ///< s
};

template <class S>
class ExponentialCache {
 public:
  /// `block` samples per stacked-power product (> 0); `peaks` adds the peak scan's sub-grid.
  ExponentialCache(const AugmentedSystem<S>& sys, int block, bool peaks);

  /// Exponential data for a step of length h (s); `regular` adds the stacked powers. The reference
  /// stays valid for the cache's lifetime.
  const StepData<S>& get(S h, bool regular);
  int block() const { return b_; }
  /// Distinct step lengths exponentiated.
  long exponentials() const { return static_cast<long>(cache_.size()); }
  /// Those plus the sub-step exponentials of the peak scan.
  long total_exponentials() const { return exponentials() + sub_exponentials_; }

 private:
  Mat<S> expm(S h) const;
  int substeps(S h) const;
  void add_subgrid(StepData<S>& d, S h);
  void add_powers(StepData<S>& d) const;

  const AugmentedSystem<S>& sys_;
  StructuralPattern<S> pattern_;
  int b_ = kDefaultBlock;
  bool peaks_ = false;
  std::map<S, StepData<S>> cache_;
  long sub_exponentials_ = 0;
};

extern template class StructuralPattern<double>;
extern template class StructuralPattern<long double>;
extern template class ExponentialCache<double>;
extern template class ExponentialCache<long double>;

}  // namespace geardyn::detail
