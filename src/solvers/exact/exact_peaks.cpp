#include "solvers/exact/exact_peaks.hpp"

#include <cmath>
#include <limits>

namespace geardyn::detail {

/// Truncation target of the Taylor series used to refine a peak (relative to the largest term).
constexpr double kTaylorTail = 1e-22;
constexpr int kTaylorMaxTerms = 80;

template <class S>
PeakLocator<S>::PeakLocator(const AugmentedSystem<S>& sys, bool locate)
    : sys_(sys), nl_(sys.nl()), on_(locate && nl_ > 0) {
  if (on_) build_taylor();
}

template <class S>
void PeakLocator<S>::build_taylor() {
  // Taylor table rows j·nl + e: R·A^j/j!, enough terms for the largest sub-step.
  const Mat<S>& A = sys_.A();
  const double norm = static_cast<double>(A.cwiseAbs().rowwise().sum().maxCoeff());
  const double tau = kScanPhase * static_cast<double>(sys_.wref()) / sys_.weff() * 1.05 + 1e-300;
  int J = 1;
  double term = 1.0;
  while (J < kTaylorMaxTerms) {
    term *= norm * tau / J;
    if (term < kTaylorTail) break;
    ++J;
  }
  J_ = J + 1;
  Tay_ = Mat<S>(static_cast<Index>(J_ + 1) * nl_, sys_.nz());
  Mat<S> Rj = sys_.R();
  for (int j = 0; j <= J_; ++j) {
    Tay_.middleRows(static_cast<Index>(j) * nl_, nl_) = Rj;
    Rj = (Rj * A) / static_cast<S>(j + 1);
  }
}

template <class S>
void PeakLocator<S>::add_extra(S t, const Vec<S>& loads) {
  extra_.t.push_back(static_cast<double>(t));
  for (Index k = 0; k < loads.size(); ++k) extra_.loads.push_back(static_cast<double>(loads[k]));
}

/// The full state j regular steps and i sub-steps after the block start z0 (into a scratch
/// vector: this runs once per located extremum, and must not allocate).
template <class S>
template <class Z0>
const Vec<S>& PeakLocator<S>::state_at(const StepData<S>& d, Index j, Index i, const Z0& z0) {
  zstep_.noalias() = d.pow[static_cast<std::size_t>(j)] * z0;
  zsub_.noalias() = d.subpow[static_cast<std::size_t>(i)] * zstep_;
  return zsub_;
}

/// L'(τ) of element e from the Taylor coefficients in taylor_ (and L''(τ) into *d2).
template <class S>
S PeakLocator<S>::dload(Index e, S tau, S* d2) const {
  S v = 0, d = 0;
  for (int j = J_; j >= 1; --j) {
    d = d * tau + v;
    v = v * tau + static_cast<S>(j) * taylor_[static_cast<Index>(j) * nl_ + e];
  }
  *d2 = d;
  return v;
}

/// Root τ in (0, th) of L'_e (scaled time from the expansion point); false when the Taylor sum
/// and the scan disagree on the sign change (nothing to refine).
template <class S>
bool PeakLocator<S>::root(Index e, S th, S* root_tau) const {
  S dlo, dhi;
  S flo = dload(e, S(0), &dlo), fhi = dload(e, th, &dhi);
  if (!(flo * fhi < S(0))) return false;
  S lo = 0, hi = th, tau = th * flo / (flo - fhi);
  for (int it = 0; it < 100; ++it) {
    S dfv;
    const S fv = dload(e, tau, &dfv);
    if (fv == S(0)) break;
    if ((fv < S(0)) == (flo < S(0))) lo = tau; else hi = tau;
    S next = dfv != S(0) ? tau - fv / dfv : (lo + hi) / 2;
    if (!(next > lo && next < hi)) next = (lo + hi) / 2;
    using std::abs;
    const bool done = abs(next - tau) <= S(4) * std::numeric_limits<S>::epsilon() * th;
    tau = next;
    if (done || hi - lo <= S(4) * std::numeric_limits<S>::epsilon() * th) break;
  }
  *root_tau = tau;
  return true;
}

/// Root of d(load_e)/dt in (t_a, t_a + hsub) from the state z_a; appends every load there.
template <class S>
void PeakLocator<S>::refine(const Vec<S>& za, S ta, S hsub, const std::vector<Index>& elems) {
  taylor_.noalias() = Tay_ * za;  // rows j·nl + e
  const S th = hsub * sys_.wref();
  for (Index e : elems) {
    S tau;
    if (!root(e, th, &tau)) continue;
    extra_.t.push_back(static_cast<double>(ta + tau / sys_.wref()));
    for (Index k = 0; k < nl_; ++k) {
      S v = 0;
      for (int j = J_; j >= 0; --j) v = v * tau + taylor_[static_cast<Index>(j) * nl_ + k];
      extra_.loads.push_back(static_cast<double>(v));
    }
  }
}

/// Sign changes between the previous point and the current one (D_cur, z_cur recipe).
template <class S>
template <class ZofPrev>
void PeakLocator<S>::compare(const S* Dcur, ZofPrev&& zprev_of) {
  if (!prev_.valid) return;
  const S* Dprev = prev_.D.data();
  changed_.clear();
  for (Index e = 0; e < nl_; ++e)
    if ((Dprev[e] < S(0) && Dcur[e] > S(0)) || (Dprev[e] > S(0) && Dcur[e] < S(0))) changed_.push_back(e);
  if (changed_.empty()) return;
  refine(zprev_of(), prev_.t, prev_.hsub, changed_);
}

template <class S>
void PeakLocator<S>::set_prev(const S* D, const Vec<S>& z, S t, S hsub) {
  prev_.valid = true;
  prev_.D = Eigen::Map<const Vec<S>>(D, nl_);
  prev_.z = z;
  prev_.t = t;
  prev_.hsub = hsub;
}

template <class S>
void PeakLocator<S>::point(const Vec<S>& z, S t, S hsub) {
  if (!on_) return;
  const Vec<S> D = sys_.Rd() * z;
  compare(D.data(), [&]() -> const Vec<S>& { return prev_.z; });
  set_prev(D.data(), z, t, hsub);
}

// The derivatives of all points of the chunk come from one product; a state is materialised only
// where a sign change needs refining, and at the chunk's last point for the next comparison.
template <class S>
void PeakLocator<S>::scan(const StepData<S>& d, const Chunk<S>& ch, const SampleGrid<S>& grid) {
  const Index nl = nl_, nb = ch.Zs.cols(), b = ch.b;
  const Mat<S> Dall = d.Pd * ch.Zs;  // (b·m·nl) × nb
  const int m = d.m;
  for (Index c = 0; c < nb; ++c) {
    const Index r = ch.steps(c);
    const Index kc = ch.k0 + c * b;
    for (Index p = 0; p < r * m; ++p) {
      const S* D = Dall.col(c).data() + p * nl;
      const Index j = p / m, i = p % m;
      if (prev_.valid) {
        if (p > 0 || c > 0) {
          const Index pc = p > 0 ? c : c - 1;
          const Index pp = p > 0 ? p - 1 : static_cast<Index>(b) * m - 1;
          const Index pj = pp / m, pi = pp % m;
          compare(D, [&]() -> const Vec<S>& { return state_at(d, pj, pi, ch.Zs.col(pc)); });
          prev_.D = Eigen::Map<const Vec<S>>(D, nl);
          prev_.t = grid.tnom(kc + j) + static_cast<S>(i) * d.hsub;
          prev_.hsub = d.hsub;
        } else {
          compare(D, [&]() -> const Vec<S>& { return prev_.z; });
          prev_.D = Eigen::Map<const Vec<S>>(D, nl);
          prev_.t = grid.tnom(kc);
          prev_.hsub = d.hsub;
        }
      } else {
        prev_.valid = true;
        prev_.D = Eigen::Map<const Vec<S>>(D, nl);
        prev_.t = grid.tnom(kc + j) + static_cast<S>(i) * d.hsub;
        prev_.hsub = d.hsub;
      }
    }
  }
  // Materialise the chunk's last point for the next comparison.
  const Index c = nb - 1, r = ch.steps(c);
  const Index pj = r - 1, pi = m - 1;
  prev_.z = state_at(d, pj, pi, ch.Zs.col(c));
}

template class PeakLocator<double>;
template class PeakLocator<long double>;

}  // namespace geardyn::detail
