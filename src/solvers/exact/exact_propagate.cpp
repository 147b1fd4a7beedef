#include "solvers/exact/exact_propagate.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace geardyn::detail {

/// Blocks of samples per matrix product (bounds the scratch memory of the peak scan).
constexpr Index kBlocksPerChunk = 64;

template <class S>
Propagator<S>::Propagator(const Model& m, const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& grid,
                          const Eigen::MatrixXd& Cy, Sink sink, bool peaks, const Eigen::VectorXd& x0)
    : loads_(m),
      sys_(m, co, loads_, Cy, opt.dt),
      cache_(sys_, opt.block > 0 ? opt.block : kDefaultBlock, peaks),
      peaks_(sys_, peaks),
      grid_(grid, opt.dt),
      sink_(std::move(sink)),
      x_(sys_.scaled_state(x0)) {}

template <class S>
SegmentLoad Propagator<S>::segment_load(double t0) const {
  SegmentLoad s;
  s.t0 = t0;
  s.p0.resize(sys_.n());
  s.s.resize(sys_.n());
  loads_.polynomial(t0, s.p0.data(), s.s.data());
  return s;
}

template <class S>
void Propagator<S>::run() {
  const std::vector<double> bps = loads_.breakpoints(grid_.back());
  const S inf = std::numeric_limits<S>::infinity();
  {
    const SegmentLoad sl0 = segment_load(0.0);
    write_sample(0, sys_.augment(x_, sl0, S(0)));
  }
  Cursor cur;
  for (std::size_t seg = 0; seg <= bps.size(); ++seg) {
    const double t0d = seg == 0 ? 0.0 : bps[seg - 1];
    const S t1 = seg < bps.size() ? static_cast<S>(bps[seg]) : inf;
    const SegmentLoad sl = segment_load(t0d);
    peaks_.restart();
    segment(sl, t1, cur);
    if (t1 == inf) {
      // The scan compares sub-step starts: close its last sub-step at the end of the run.
      if (peaks_.scanning()) peaks_.point(sys_.augment(x_, sl, cur.t), cur.t, S(0));
      break;
    }
    breakpoint(sl, t1, cur);
  }
}

/// Every sample of the segment that ends at t1 (s; infinity for the last segment).
template <class S>
void Propagator<S>::segment(const SegmentLoad& sl, S t1, Cursor& cur) {
  const Index K = grid_.size();
  while (cur.k + 1 < K) {
    const S tn = grid_.tnom(cur.k + 1);
    if (tn > t1 + grid_.tol(t1)) break;
    if (cur.at_sample && grid_.lattice(cur.k) && grid_.lattice(cur.k + 1)) {
      const Index R = regular_run(cur.k, t1);
      if (R > 0) {
        regular_steps(sl, cur.k, R);
        cur.k += R;
        cur.t = grid_.tnom(cur.k);
        continue;
      }
    }
    partial_step(sl, cur.t, tn - cur.t);
    ++cur.k;
    cur.t = tn;
    cur.at_sample = true;
    write_sample(cur.k, sys_.augment(x_, sl, cur.t));
  }
}

/// Stops exactly on the breakpoint t1 (s); a breakpoint between samples is an extra sample.
template <class S>
void Propagator<S>::breakpoint(const SegmentLoad& sl, S t1, Cursor& cur) {
  using std::abs;
  stop_times_.push_back(static_cast<double>(t1));
  if (abs(t1 - cur.t) > grid_.tol(t1)) {
    partial_step(sl, cur.t, t1 - cur.t);
    cur.t = t1;
    cur.at_sample = false;
    const Vec<S> z = sys_.augment(x_, sl, t1);
    peaks_.add_extra(t1, Vec<S>(sys_.R() * z));
    peaks_.point(z, t1, S(0));
  } else if (peaks_.scanning()) {
    peaks_.point(sys_.augment(x_, sl, cur.t), cur.t, S(0));
  }
}

/// Count the consecutive regular steps from lattice sample k inside the segment ending at t1.
template <class S>
Index Propagator<S>::regular_run(Index k, S t1) const {
  const Index K = grid_.size();
  Index kmax = K - 1;
  if (t1 < std::numeric_limits<S>::infinity()) {
    kmax = std::min<Index>(K - 1, static_cast<Index>(std::floor(static_cast<double>(t1) / grid_.dt_seconds())) + 2);
    while (kmax > k && (!grid_.lattice(kmax) || grid_.tnom(kmax) > t1 + grid_.tol(t1))) --kmax;
  } else {
    while (kmax > k && !grid_.lattice(kmax)) --kmax;
  }
  return kmax - k;
}

/// One step of arbitrary length from (x_, t) to t + h under segment `sl`.
template <class S>
void Propagator<S>::partial_step(const SegmentLoad& sl, S t, S h) {
  const StepData<S>& d = cache_.get(h, false);
  const Vec<S> z = sys_.augment(x_, sl, t);
  if (peaks_.scanning()) {
    for (int i = 0; i < d.m; ++i)
      peaks_.point(d.subpow[static_cast<std::size_t>(i)] * z, t + static_cast<S>(i) * d.hsub, d.hsub);
  }
  x_ = (d.E * z).head(sys_.nx());
  ++steps_;
}

/// R regular steps (length dt) from sample k (x_ is the state at sample k).
template <class S>
void Propagator<S>::regular_steps(const SegmentLoad& sl, Index k, Index R) {
  const StepData<S>& d = cache_.get(grid_.dt(), true);
  const Index b = cache_.block(), nx = sys_.nx();
  Index done = 0;
  while (done < R) {
    const Index left = R - done;
    const Index nb = std::min<Index>(kBlocksPerChunk, (left + b - 1) / b);
    Mat<S> Zs(sys_.nz(), nb);
    Index last_r = b;
    for (Index c = 0; c < nb; ++c) {
      const Index kc = k + done + c * b;
      Zs.col(c).head(nx) = x_;
      sys_.exo(sl, grid_.tnom(kc), Zs.col(c).data());
      const Index r = std::min<Index>(b, left - c * b);
      last_r = r;
      x_.noalias() = d.pow[static_cast<std::size_t>(r)].topRows(nx) * Zs.col(c);  // Zs holds a copy of x_
    }
    const Chunk<S> ch{Zs, k + done, b, last_r == b ? nb : nb - 1, last_r};
    write_chunk(d, ch);
    if (peaks_.scanning()) peaks_.scan(d, ch, grid_);
    done += std::min<Index>(left, nb * b);
    steps_ += std::min<Index>(left, nb * b);
  }
}

/// The outputs of a chunk's samples k0 + 1 … from the stacked powers: one product per output.
template <class S>
void Propagator<S>::write_chunk(const StepData<S>& d, const Chunk<S>& ch) {
  const Index b = ch.b, nb = ch.Zs.cols(), full = ch.full, last_r = ch.last_r;
  const Index k0 = ch.k0 + 1;  // first sample written by this chunk
  for (Index o = 0; o < sys_.ny(); ++o) {
    double* out = sink_.dest[static_cast<std::size_t>(o)] + k0;
    const auto Po = d.P.middleRows(o * b, b);
    if (full > 0) {
      Eigen::Map<Eigen::MatrixXd> Y(out, b, full);
      if constexpr (std::is_same_v<S, double>) {
        Y.noalias() = Po * ch.Zs.leftCols(full);
      } else {
        Y = (Po * ch.Zs.leftCols(full)).template cast<double>();
      }
    }
    if (full < nb) {
      Eigen::Map<Eigen::VectorXd> Y(out + full * b, last_r);
      if constexpr (std::is_same_v<S, double>) {
        Y.noalias() = Po.topRows(last_r) * ch.Zs.col(full);
      } else {
        Y = (Po.topRows(last_r) * ch.Zs.col(full)).template cast<double>();
      }
    }
  }
}

template <class S>
void Propagator<S>::write_sample(Index k, const Vec<S>& z) {
  const Vec<S> y = sys_.Cy() * z;
  for (Index o = 0; o < sys_.ny(); ++o) sink_.dest[static_cast<std::size_t>(o)][k] = static_cast<double>(y[o]);
}

template <class S>
Eigen::MatrixXd Propagator<S>::sensitivity(double t) const {
  const Index nx = sys_.nx();
  const Mat<S> Axx = sys_.A().topLeftCorner(nx, nx) * (static_cast<S>(t) * sys_.wref());
  return sys_.modal_sensitivity(Mat<S>(Axx.exp()));
}

template class Propagator<double>;
template class Propagator<long double>;

}  // namespace geardyn::detail
