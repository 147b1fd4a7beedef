#include "solvers/exact/exact_expm.hpp"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace geardyn::detail {

template <class S>
StructuralPattern<S>::StructuralPattern(const Mat<S>& A) : nz_(A.rows()) {
  // Structural pattern of exp(A): entry (i, j) can be non-zero only if j reaches i in A's graph.
  reach_.assign(static_cast<std::size_t>(nz_ * nz_), false);
  for (Index j = 0; j < nz_; ++j) {
    std::vector<Index> stack{j};
    reach_[static_cast<std::size_t>(j * nz_ + j)] = true;
    while (!stack.empty()) {
      const Index c = stack.back();
      stack.pop_back();
      for (Index i = 0; i < nz_; ++i)
        if (A(i, c) != S(0) && !reach_[static_cast<std::size_t>(j * nz_ + i)]) {
          reach_[static_cast<std::size_t>(j * nz_ + i)] = true;
          stack.push_back(i);
        }
    }
  }
  // A state on no cycle of A's graph has (A^k)_jj = 0 for k ≥ 1, so exp(A h)_jj = 1 exactly (a
  // rigid-body coordinate, its rate, the polynomial load states). Restoring the exact 1 matters:
  // one ulp below 1 on a rigid-body rate compounds into a relative error growing like N·eps.
  acyclic_.assign(static_cast<std::size_t>(nz_), true);
  for (Index j = 0; j < nz_; ++j)
    for (Index c = 0; c < nz_; ++c)
      if (A(c, j) != S(0) && reach_[static_cast<std::size_t>(c * nz_ + j)]) acyclic_[static_cast<std::size_t>(j)] = false;
}

template <class S>
void StructuralPattern<S>::apply(Mat<S>& E) const {
  for (Index j = 0; j < nz_; ++j)
    for (Index i = 0; i < nz_; ++i)
      if (!reach_[static_cast<std::size_t>(j * nz_ + i)]) E(i, j) = S(0);
  for (Index j = 0; j < nz_; ++j)
    if (acyclic_[static_cast<std::size_t>(j)]) E(j, j) = S(1);
}

template <class S>
ExponentialCache<S>::ExponentialCache(const AugmentedSystem<S>& sys, int block, bool peaks)
    : sys_(sys), pattern_(sys.A()), b_(block), peaks_(peaks) {}

template <class S>
Mat<S> ExponentialCache<S>::expm(S h) const {
  Mat<S> Ah = sys_.A() * (h * sys_.wref());
  Mat<S> E = Ah.exp();
  pattern_.apply(E);
  return E;
}

template <class S>
int ExponentialCache<S>::substeps(S h) const {
  const double ph = sys_.weff() * static_cast<double>(h);
  return std::max(1, static_cast<int>(std::ceil(ph / kScanPhase)));
}

template <class S>
const StepData<S>& ExponentialCache<S>::get(S h, bool regular) {
  auto it = cache_.find(h);
  if (it != cache_.end() && (!regular || !it->second.pow.empty())) return it->second;
  StepData<S>& d = cache_[h];
  if (d.E.size() == 0) d.E = expm(h);
  if (peaks_ && d.subpow.empty()) add_subgrid(d, h);
  if (regular) add_powers(d);
  return d;
}

/// The peak scan's sub-grid of a step: m sub-steps with ω_eff·h_sub ≤ π/4, and Esub^0 … Esub^(m−1).
template <class S>
void ExponentialCache<S>::add_subgrid(StepData<S>& d, S h) {
  const Index nz = sys_.nz();
  d.m = substeps(h);
  d.hsub = h / static_cast<S>(d.m);
  const Mat<S> Es = d.m == 1 ? d.E : expm(d.hsub);
  d.subpow.resize(static_cast<std::size_t>(d.m));
  d.subpow[0] = Mat<S>::Identity(nz, nz);
  for (int i = 1; i < d.m; ++i) d.subpow[static_cast<std::size_t>(i)] = d.subpow[static_cast<std::size_t>(i - 1)] * Es;
  if (d.m > 1) ++sub_exponentials_;
}

/// Outputs are linear in z, so a block of b samples comes from one product with the stacked powers
/// [Cy·E, Cy·E², …, Cy·E^b] (and the scan's load derivatives from [Rd·Esub^i·E^j]).
template <class S>
void ExponentialCache<S>::add_powers(StepData<S>& d) const {
  const Index nz = sys_.nz(), ny = sys_.ny(), nl = sys_.nl();
  d.pow.resize(static_cast<std::size_t>(b_ + 1));
  d.pow[0] = Mat<S>::Identity(nz, nz);
  for (int j = 1; j <= b_; ++j) d.pow[static_cast<std::size_t>(j)] = d.pow[static_cast<std::size_t>(j - 1)] * d.E;
  d.P = Mat<S>(static_cast<Index>(b_) * ny, nz);
  for (int j = 0; j < b_; ++j) {
    const Mat<S> CE = sys_.Cy() * d.pow[static_cast<std::size_t>(j + 1)];
    for (Index o = 0; o < ny; ++o) d.P.row(o * b_ + j) = CE.row(o);
  }
  if (peaks_ && nl > 0) {
    d.Pd = Mat<S>(static_cast<Index>(b_) * d.m * nl, nz);
    for (int j = 0; j < b_; ++j)
      for (int i = 0; i < d.m; ++i)
        d.Pd.middleRows((static_cast<Index>(j) * d.m + i) * nl, nl) =
            sys_.Rd() * d.subpow[static_cast<std::size_t>(i)] * d.pow[static_cast<std::size_t>(j)];
  }
}

template class StructuralPattern<double>;
template class StructuralPattern<long double>;
template class ExponentialCache<double>;
template class ExponentialCache<long double>;

}  // namespace geardyn::detail
