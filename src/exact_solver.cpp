// geardyn — exact LTI solver (see exact_solver.hpp for the method).
#include "geardyn/exact_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <unsupported/Eigen/MatrixFunctions>

#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {
namespace {

using Eigen::Index;
template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

constexpr int kDefaultBlock = 64;
/// Blocks of samples per matrix product (bounds the scratch memory of the peak scan).
constexpr Index kBlocksPerChunk = 64;
/// Largest phase advance ω_eff·h_sub of the highest frequency between two points of the peak scan, rad.
constexpr double kScanPhase = 0.7853981633974483;  // π/4
/// Truncation target of the Taylor series used to refine a peak (relative to the largest term).
constexpr double kTaylorTail = 1e-22;
constexpr int kTaylorMaxTerms = 80;

/// An output (or load) destination: one contiguous array over samples per row of the output map.
struct Sink {
  std::vector<double*> dest;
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

/// The load expression of one segment: u(t) = p0 + s·(t − t0) + Σ harmonics (loads.hpp).
struct SegmentLoad {
  double t0 = 0.0;
  Eigen::VectorXd p0, s;  ///< per rotor
};

template <class S>
class ExactRun {
 public:
  ExactRun(const Model& m, const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& grid,
           const Eigen::MatrixXd& Cy, Sink sink, bool peaks, const Eigen::VectorXd& x0)
      : co_(co), loads_(m), opt_(opt), grid_(grid), sink_(std::move(sink)), peaks_(peaks) {
    n_ = static_cast<Index>(co.n);
    nx_ = 2 * n_;
    b_ = opt.block > 0 ? opt.block : kDefaultBlock;
    dt_ = static_cast<S>(opt.dt);
    build(m, Cy);
    x_ = Vec<S>(nx_);
    for (Index i = 0; i < n_; ++i) {
      x_[i] = static_cast<S>(x0[i]);
      x_[n_ + i] = static_cast<S>(x0[n_ + i]) / wref_;
    }
  }

  void run(Response* r);
  long exponentials() const { return static_cast<long>(cache_.size()); }
  long steps() const { return steps_; }

 private:
  // ---- setup ---------------------------------------------------------------------------------
  void build(const Model& m, const Eigen::MatrixXd& Cy) {
    // Exosystem layout.
    std::vector<bool> poly(static_cast<std::size_t>(n_), false), ramp(static_cast<std::size_t>(n_), false);
    for (const TorqueLoad& l : m.torques) {
      if (l.value != 0.0 || !l.schedule.empty() || !l.ramp.empty()) poly[l.rotor] = true;
      if (!l.ramp.empty()) ramp[l.rotor] = true;
    }
    for (Index r = 0; r < n_; ++r) {
      if (poly[static_cast<std::size_t>(r)]) prot_.push_back(r);
      if (ramp[static_cast<std::size_t>(r)]) srot_.push_back(r);
    }
    harm_ = loads_.harmonics();
    const Index np = static_cast<Index>(prot_.size()), ns = static_cast<Index>(srot_.size()),
                nh = static_cast<Index>(harm_.size());
    nz_ = nx_ + np + ns + 2 * nh;
    p_off_ = nx_;
    s_off_ = nx_ + np;
    h_off_ = nx_ + np + ns;

    // Scales: time in 1/ω_ref, rates over ω_ref, torques over U so that B·U/ω_ref² is O(1).
    double wmax = 0.0;
    for (Index j = 0; j < n_; ++j) wmax = std::max(wmax, co_.omega[j]);
    double weff = wmax;
    for (const Harmonic& h : harm_) weff = std::max(weff, std::abs(h.omega));
    wref_ = static_cast<S>(wmax > 0.0 ? wmax : (weff > 0.0 ? weff : 1.0 / opt_.dt));
    weff_ = std::max(weff, static_cast<double>(wref_));
    const double bmax = co_.B.cwiseAbs().maxCoeff();
    U_ = bmax > 0.0 ? wref_ * wref_ / static_cast<S>(bmax) : S(1);

    // Rigid-body rows/columns of Chat are exactly 0 unless a ground damper exists (coordinates.hpp).
    A_ = Mat<S>::Zero(nz_, nz_);
    for (Index j = 0; j < n_; ++j) {
      A_(j, n_ + j) = S(1);
      A_(n_ + j, j) = -static_cast<S>(co_.omega2[j]) / (wref_ * wref_);
      for (Index i = 0; i < n_; ++i) {
        A_(n_ + j, n_ + i) = -static_cast<S>(co_.Chat(j, i)) / wref_;
      }
    }
    const S bscale = U_ / (wref_ * wref_);
    for (Index a = 0; a < np; ++a)
      for (Index j = 0; j < n_; ++j) A_(n_ + j, p_off_ + a) = static_cast<S>(co_.B(j, prot_[a])) * bscale;
    for (Index a = 0; a < ns; ++a) {
      const Index pa = static_cast<Index>(std::find(prot_.begin(), prot_.end(), srot_[a]) - prot_.begin());
      A_(p_off_ + pa, s_off_ + a) = S(1);
    }
    for (Index h = 0; h < nh; ++h) {
      const Harmonic& hm = harm_[static_cast<std::size_t>(h)];
      const S om = static_cast<S>(hm.omega) / wref_;
      A_(h_off_ + 2 * h, h_off_ + 2 * h + 1) = om;
      A_(h_off_ + 2 * h + 1, h_off_ + 2 * h) = -om;
      for (Index j = 0; j < n_; ++j) A_(n_ + j, h_off_ + 2 * h) = static_cast<S>(co_.B(j, static_cast<Index>(hm.rotor))) * bscale;
    }

    // Structural pattern of exp(A): entry (i, j) can be non-zero only if j reaches i in A's graph.
    reach_.assign(static_cast<std::size_t>(nz_ * nz_), false);
    for (Index j = 0; j < nz_; ++j) {
      std::vector<Index> stack{j};
      reach_[static_cast<std::size_t>(j * nz_ + j)] = true;
      while (!stack.empty()) {
        const Index c = stack.back();
        stack.pop_back();
        for (Index i = 0; i < nz_; ++i)
          if (A_(i, c) != S(0) && !reach_[static_cast<std::size_t>(j * nz_ + i)]) {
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
        if (A_(c, j) != S(0) && reach_[static_cast<std::size_t>(c * nz_ + j)]) acyclic_[static_cast<std::size_t>(j)] = false;

    // Output map in scaled state: x = [q, ω_ref·ṽ].
    ny_ = Cy.rows();
    Cy_ = Mat<S>::Zero(ny_, nz_);
    for (Index o = 0; o < ny_; ++o)
      for (Index j = 0; j < n_; ++j) {
        Cy_(o, j) = static_cast<S>(Cy(o, j));
        Cy_(o, n_ + j) = static_cast<S>(Cy(o, n_ + j)) * wref_;
      }

    // Element loads (shafts then meshes) and their τ-derivative.
    std::vector<std::size_t> rows(co_.shaft_rows);
    rows.insert(rows.end(), co_.mesh_rows.begin(), co_.mesh_rows.end());
    nl_ = static_cast<Index>(rows.size());
    R_ = Mat<S>::Zero(nl_, nz_);
    for (Index e = 0; e < nl_; ++e) {
      const Index row = static_cast<Index>(rows[static_cast<std::size_t>(e)]);
      for (Index j = 0; j < n_; ++j) {
        R_(e, j) = static_cast<S>(co_.k[row] * co_.G(row, j));
        R_(e, n_ + j) = static_cast<S>(co_.c[row] * co_.G(row, j)) * wref_;
      }
    }
    Rd_ = R_ * A_;
    if (peaks_ && nl_ > 0) {
      // Taylor table rows j·nl + e: R·A^j/j!, enough terms for the largest sub-step.
      const double norm = static_cast<double>(A_.cwiseAbs().rowwise().sum().maxCoeff());
      const double tau = kScanPhase * static_cast<double>(wref_) / weff_ * 1.05 + 1e-300;
      int J = 1;
      double term = 1.0;
      while (J < kTaylorMaxTerms) {
        term *= norm * tau / J;
        if (term < kTaylorTail) break;
        ++J;
      }
      J_ = J + 1;
      Tay_ = Mat<S>(static_cast<Index>(J_ + 1) * nl_, nz_);
      Mat<S> Rj = R_;
      for (int j = 0; j <= J_; ++j) {
        Tay_.middleRows(static_cast<Index>(j) * nl_, nl_) = Rj;
        Rj = (Rj * A_) / static_cast<S>(j + 1);
      }
    }
  }

  Mat<S> expm(S h) const {
    Mat<S> Ah = A_ * (h * wref_);
    Mat<S> E = Ah.exp();
    for (Index j = 0; j < nz_; ++j)
      for (Index i = 0; i < nz_; ++i)
        if (!reach_[static_cast<std::size_t>(j * nz_ + i)]) E(i, j) = S(0);
    for (Index j = 0; j < nz_; ++j)
      if (acyclic_[static_cast<std::size_t>(j)]) E(j, j) = S(1);
    return E;
  }

  int substeps(S h) const {
    const double ph = weff_ * static_cast<double>(h);
    return std::max(1, static_cast<int>(std::ceil(ph / kScanPhase)));
  }

  /// Exponential data for a step of length h; `regular` adds the stacked powers.
  const StepData<S>& step_data(S h, bool regular) {
    auto it = cache_.find(h);
    if (it != cache_.end() && (!regular || !it->second.pow.empty())) return it->second;
    StepData<S>& d = cache_[h];
    if (d.E.size() == 0) d.E = expm(h);
    if (peaks_ && d.subpow.empty()) {
      d.m = substeps(h);
      d.hsub = h / static_cast<S>(d.m);
      const Mat<S> Es = d.m == 1 ? d.E : expm(d.hsub);
      d.subpow.resize(static_cast<std::size_t>(d.m));
      d.subpow[0] = Mat<S>::Identity(nz_, nz_);
      for (int i = 1; i < d.m; ++i) d.subpow[static_cast<std::size_t>(i)] = d.subpow[static_cast<std::size_t>(i - 1)] * Es;
      if (d.m > 1) ++sub_exponentials_;
    }
    if (regular) {
      d.pow.resize(static_cast<std::size_t>(b_ + 1));
      d.pow[0] = Mat<S>::Identity(nz_, nz_);
      for (int j = 1; j <= b_; ++j) d.pow[static_cast<std::size_t>(j)] = d.pow[static_cast<std::size_t>(j - 1)] * d.E;
      d.P = Mat<S>(static_cast<Index>(b_) * ny_, nz_);
      for (int j = 0; j < b_; ++j) {
        const Mat<S> CE = Cy_ * d.pow[static_cast<std::size_t>(j + 1)];
        for (Index o = 0; o < ny_; ++o) d.P.row(o * b_ + j) = CE.row(o);
      }
      if (peaks_ && nl_ > 0) {
        d.Pd = Mat<S>(static_cast<Index>(b_) * d.m * nl_, nz_);
        for (int j = 0; j < b_; ++j)
          for (int i = 0; i < d.m; ++i)
            d.Pd.middleRows((static_cast<Index>(j) * d.m + i) * nl_, nl_) =
                Rd_ * d.subpow[static_cast<std::size_t>(i)] * d.pow[static_cast<std::size_t>(j)];
      }
    }
    return d;
  }

  // ---- loads ---------------------------------------------------------------------------------
  SegmentLoad segment_load(double t0) const {
    SegmentLoad s;
    s.t0 = t0;
    s.p0.resize(n_);
    s.s.resize(n_);
    loads_.polynomial(t0, s.p0.data(), s.s.data());
    return s;
  }

  /// Fills the exosystem part of z for time t on segment `sl`.
  void exo(const SegmentLoad& sl, S t, S* z) const {
    for (std::size_t a = 0; a < prot_.size(); ++a) {
      const Index r = prot_[a];
      z[p_off_ + static_cast<Index>(a)] =
          (static_cast<S>(sl.p0[r]) + static_cast<S>(sl.s[r]) * (t - static_cast<S>(sl.t0))) / U_;
    }
    for (std::size_t a = 0; a < srot_.size(); ++a)
      z[s_off_ + static_cast<Index>(a)] = static_cast<S>(sl.s[srot_[a]]) / (U_ * wref_);
    for (std::size_t h = 0; h < harm_.size(); ++h) {
      const Harmonic& hm = harm_[h];
      using std::cos;
      using std::sin;
      const S ph = static_cast<S>(hm.omega) * t + static_cast<S>(hm.phase);
      z[h_off_ + 2 * static_cast<Index>(h)] = static_cast<S>(hm.amplitude) * sin(ph) / U_;
      z[h_off_ + 2 * static_cast<Index>(h) + 1] = static_cast<S>(hm.amplitude) * cos(ph) / U_;
    }
  }

  Vec<S> zfull(const SegmentLoad& sl, S t) const {
    Vec<S> z(nz_);
    z.head(nx_) = x_;
    exo(sl, t, z.data());
    return z;
  }

  // ---- grid ----------------------------------------------------------------------------------
  bool lattice(Index k) const { return grid_[k] == static_cast<double>(k) * opt_.dt; }
  S tnom(Index k) const { return lattice(k) ? static_cast<S>(k) * dt_ : static_cast<S>(grid_[k]); }
  S tol(S t) const {
    using std::abs;
    return S(4) * std::numeric_limits<S>::epsilon() * std::max(abs(t), dt_);
  }

  void write_sample(Index k, const Vec<S>& z) {
    const Vec<S> y = Cy_ * z;
    for (Index o = 0; o < ny_; ++o) sink_.dest[static_cast<std::size_t>(o)][k] = static_cast<double>(y[o]);
  }

  // ---- peaks ---------------------------------------------------------------------------------
  struct Prev {
    bool valid = false;
    Vec<S> D;
    Vec<S> z;  ///< state at the point (materialised)
    S t = 0, hsub = 0;
  };

  void add_extra(S t, const Vec<S>& loads) {
    extra_t_.push_back(static_cast<double>(t));
    for (Index k = 0; k < loads.size(); ++k) extra_loads_.push_back(static_cast<double>(loads[k]));
  }

  /// The full state j regular steps and i sub-steps after the block start z0 (into a scratch
  /// vector: this runs once per located extremum, and must not allocate).
  template <class Z0>
  const Vec<S>& state_at(const StepData<S>& d, Index j, Index i, const Z0& z0) {
    zstep_.noalias() = d.pow[static_cast<std::size_t>(j)] * z0;
    zsub_.noalias() = d.subpow[static_cast<std::size_t>(i)] * zstep_;
    return zsub_;
  }

  /// Root of d(load_e)/dt in (t_a, t_a + hsub) from the state z_a; appends every load there.
  void refine(const Vec<S>& za, S ta, S hsub, const std::vector<Index>& elems) {
    taylor_.noalias() = Tay_ * za;  // rows j·nl + e
    const Vec<S>& c = taylor_;
    const S th = hsub * wref_;
    auto coef = [&](int j, Index e) { return c[static_cast<Index>(j) * nl_ + e]; };
    for (Index e : elems) {
      auto f = [&](S tau, S* df) {  // L'(τ), L''(τ)
        S v = 0, d = 0;
        for (int j = J_; j >= 1; --j) {
          d = d * tau + v;
          v = v * tau + static_cast<S>(j) * coef(j, e);
        }
        *df = d;
        return v;
      };
      S dlo, dhi;
      S flo = f(S(0), &dlo), fhi = f(th, &dhi);
      if (!(flo * fhi < S(0))) continue;  // Taylor sum and scan disagree on the sign: nothing to refine
      S lo = 0, hi = th, tau = th * flo / (flo - fhi);
      for (int it = 0; it < 100; ++it) {
        S dfv;
        const S fv = f(tau, &dfv);
        if (fv == S(0)) break;
        if ((fv < S(0)) == (flo < S(0))) lo = tau; else hi = tau;
        S next = dfv != S(0) ? tau - fv / dfv : (lo + hi) / 2;
        if (!(next > lo && next < hi)) next = (lo + hi) / 2;
        using std::abs;
        const bool done = abs(next - tau) <= S(4) * std::numeric_limits<S>::epsilon() * th;
        tau = next;
        if (done || hi - lo <= S(4) * std::numeric_limits<S>::epsilon() * th) break;
      }
      extra_t_.push_back(static_cast<double>(ta + tau / wref_));
      for (Index k = 0; k < nl_; ++k) {
        S v = 0;
        for (int j = J_; j >= 0; --j) v = v * tau + coef(j, k);
        extra_loads_.push_back(static_cast<double>(v));
      }
    }
  }

  /// Sign changes between the previous point and the current one (D_cur, z_cur recipe).
  template <class ZofPrev>
  void compare(const S* Dcur, ZofPrev&& zprev_of) {
    if (!prev_.valid) return;
    changed_.clear();
    for (Index e = 0; e < nl_; ++e)
      if ((prev_.D[e] < S(0) && Dcur[e] > S(0)) || (prev_.D[e] > S(0) && Dcur[e] < S(0))) changed_.push_back(e);
    if (changed_.empty()) return;
    refine(zprev_of(), prev_.t, prev_.hsub, changed_);
  }

  void set_prev(const S* D, const Vec<S>& z, S t, S hsub) {
    prev_.valid = true;
    prev_.D = Eigen::Map<const Vec<S>>(D, nl_);
    prev_.z = z;
    prev_.t = t;
    prev_.hsub = hsub;
  }

  /// A point of the scan with its state materialised.
  void point(const Vec<S>& z, S t, S hsub) {
    if (!peaks_ || nl_ == 0) return;
    const Vec<S> D = Rd_ * z;
    compare(D.data(), [&]() -> const Vec<S>& { return prev_.z; });
    set_prev(D.data(), z, t, hsub);
  }

  // ---- propagation ---------------------------------------------------------------------------
  /// One step of arbitrary length from (x_, t) to t + h under segment `sl`.
  void partial_step(const SegmentLoad& sl, S t, S h) {
    const StepData<S>& d = step_data(h, false);
    const Vec<S> z = zfull(sl, t);
    if (peaks_ && nl_ > 0) {
      for (int i = 0; i < d.m; ++i) point(d.subpow[static_cast<std::size_t>(i)] * z, t + static_cast<S>(i) * d.hsub, d.hsub);
    }
    x_ = (d.E * z).head(nx_);
    ++steps_;
  }

  /// R regular steps (length dt) from sample k (x_ is the state at sample k).
  void regular_steps(const SegmentLoad& sl, Index k, Index R) {
    const StepData<S>& d = step_data(dt_, true);
    const Index b = b_;
    const bool scan = peaks_ && nl_ > 0;
    Index done = 0;
    while (done < R) {
      const Index left = R - done;
      const Index nb = std::min<Index>(kBlocksPerChunk, (left + b - 1) / b);
      Mat<S> Zs(nz_, nb);
      Index last_r = b;
      for (Index c = 0; c < nb; ++c) {
        const Index kc = k + done + c * b;
        Zs.col(c).head(nx_) = x_;
        exo(sl, tnom(kc), Zs.col(c).data());
        const Index r = std::min<Index>(b, left - c * b);
        last_r = r;
        x_.noalias() = d.pow[static_cast<std::size_t>(r)].topRows(nx_) * Zs.col(c);  // Zs holds a copy of x_
      }
      const Index full = last_r == b ? nb : nb - 1;
      const Index k0 = k + done + 1;  // first sample written by this chunk
      for (Index o = 0; o < ny_; ++o) {
        double* out = sink_.dest[static_cast<std::size_t>(o)] + k0;
        const auto Po = d.P.middleRows(o * b, b);
        if (full > 0) {
          Eigen::Map<Eigen::MatrixXd> Y(out, b, full);
          if constexpr (std::is_same_v<S, double>) {
            Y.noalias() = Po * Zs.leftCols(full);
          } else {
            Y = (Po * Zs.leftCols(full)).template cast<double>();
          }
        }
        if (full < nb) {
          Eigen::Map<Eigen::VectorXd> Y(out + full * b, last_r);
          if constexpr (std::is_same_v<S, double>) {
            Y.noalias() = Po.topRows(last_r) * Zs.col(full);
          } else {
            Y = (Po.topRows(last_r) * Zs.col(full)).template cast<double>();
          }
        }
      }
      if (scan) {
        const Mat<S> Dall = d.Pd * Zs;  // (b·m·nl) × nb
        const int m = d.m;
        for (Index c = 0; c < nb; ++c) {
          const Index r = c < full ? b : last_r;
          const Index kc = k + done + c * b;
          for (Index p = 0; p < r * m; ++p) {
            const S* D = Dall.col(c).data() + p * nl_;
            const Index j = p / m, i = p % m;
            if (prev_.valid) {
              if (p > 0 || c > 0) {
                const Index pc = p > 0 ? c : c - 1;
                const Index pp = p > 0 ? p - 1 : static_cast<Index>(b) * m - 1;
                const Index pj = pp / m, pi = pp % m;
                compare(D, [&]() -> const Vec<S>& {
                  return state_at(d, pj, pi, Zs.col(pc));
                });
                prev_.D = Eigen::Map<const Vec<S>>(D, nl_);
                prev_.t = tnom(kc + j) + static_cast<S>(i) * d.hsub;
                prev_.hsub = d.hsub;
              } else {
                compare(D, [&]() -> const Vec<S>& { return prev_.z; });
                prev_.D = Eigen::Map<const Vec<S>>(D, nl_);
                prev_.t = tnom(kc);
                prev_.hsub = d.hsub;
              }
            } else {
              prev_.valid = true;
              prev_.D = Eigen::Map<const Vec<S>>(D, nl_);
              prev_.t = tnom(kc + j) + static_cast<S>(i) * d.hsub;
              prev_.hsub = d.hsub;
            }
          }
        }
        // Materialise the chunk's last point for the next comparison.
        const Index c = nb - 1, r = c < full ? b : last_r;
        const Index pj = r - 1, pi = m - 1;
        prev_.z = state_at(d, pj, pi, Zs.col(c));
      }
      done += std::min<Index>(left, nb * b);
      steps_ += std::min<Index>(left, nb * b);
    }
  }

  const Coordinates& co_;
  LoadSet loads_;
  const ExactOptions& opt_;
  const Eigen::VectorXd& grid_;
  Sink sink_;
  bool peaks_;
  Index n_ = 0, nx_ = 0, nz_ = 0, ny_ = 0, nl_ = 0;
  Index p_off_ = 0, s_off_ = 0, h_off_ = 0;
  int b_ = kDefaultBlock;
  int J_ = 0;
  S dt_ = 0, wref_ = 1, U_ = 1;
  double weff_ = 1.0;
  std::vector<Index> prot_, srot_;
  std::vector<Harmonic> harm_;
  Mat<S> A_, Cy_, R_, Rd_, Tay_;
  std::vector<bool> reach_, acyclic_;
  std::map<S, StepData<S>> cache_;
  long sub_exponentials_ = 0;
  Vec<S> x_;
  long steps_ = 0;
  Prev prev_;
  std::vector<Index> changed_;
  Vec<S> zstep_, zsub_, taylor_;  ///< scratch of state_at() and refine()

 public:
  std::vector<double> extra_t_;
  std::vector<double> extra_loads_;  ///< flat, nl_ per extra sample (Response::extra_loads)
  std::vector<double> stop_times_;
  long total_exponentials() const { return exponentials() + sub_exponentials_; }
};

template <class S>
void ExactRun<S>::run(Response*) {
  const Index K = grid_.size();
  const std::vector<double> bps = loads_.breakpoints(grid_[K - 1]);
  const S inf = std::numeric_limits<S>::infinity();
  {
    const SegmentLoad sl0 = segment_load(0.0);
    write_sample(0, zfull(sl0, S(0)));
  }
  Index k = 0;
  S tcur = 0;
  bool at_sample = true;
  for (std::size_t seg = 0; seg <= bps.size(); ++seg) {
    const double t0d = seg == 0 ? 0.0 : bps[seg - 1];
    const S t1 = seg < bps.size() ? static_cast<S>(bps[seg]) : inf;
    const SegmentLoad sl = segment_load(t0d);
    prev_.valid = false;
    while (k + 1 < K) {
      const S tn = tnom(k + 1);
      if (tn > t1 + tol(t1)) break;
      if (at_sample && lattice(k) && lattice(k + 1)) {
        // Count the consecutive regular steps inside this segment.
        Index kmax = K - 1;
        if (t1 < inf) {
          kmax = std::min<Index>(K - 1, static_cast<Index>(std::floor(static_cast<double>(t1) / opt_.dt)) + 2);
          while (kmax > k && (!lattice(kmax) || tnom(kmax) > t1 + tol(t1))) --kmax;
        } else {
          while (kmax > k && !lattice(kmax)) --kmax;
        }
        const Index R = kmax - k;
        if (R > 0) {
          regular_steps(sl, k, R);
          k += R;
          tcur = tnom(k);
          continue;
        }
      }
      partial_step(sl, tcur, tn - tcur);
      ++k;
      tcur = tn;
      at_sample = true;
      write_sample(k, zfull(sl, tcur));
    }
    if (t1 == inf) break;
    using std::abs;
    stop_times_.push_back(static_cast<double>(t1));
    if (abs(t1 - tcur) > tol(t1)) {
      partial_step(sl, tcur, t1 - tcur);
      tcur = t1;
      at_sample = false;
      const Vec<S> z = zfull(sl, t1);
      add_extra(t1, Vec<S>(R_ * z));
      point(z, t1, S(0));
    } else if (peaks_ && nl_ > 0) {
      point(zfull(sl, tcur), tcur, S(0));
    }
  }
}

template <class S>
void run_exact(const Model& m, const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& grid,
               const Eigen::MatrixXd& Cy, Sink sink, bool peaks, const Eigen::VectorXd& x0, Response* r) {
  ExactRun<S> run(m, co, opt, grid, Cy, std::move(sink), peaks, x0);
  run.run(r);
  if (r) {
    r->extra_t = std::move(run.extra_t_);
    r->extra_loads = std::move(run.extra_loads_);
    r->stats.steps = run.steps();
    r->stats.matrix_exponentials = run.total_exponentials();
    r->stats.stop_times = run.stop_times_;
    r->stats.restarts = static_cast<long>(run.stop_times_.size());
  }
}

void check_options(const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& x0) {
  if (opt.block < 0) throw InputError("exact solver: block must be >= 0, got " + std::to_string(opt.block));
  if (x0.size() != static_cast<Index>(2 * co.n))
    throw InputError("exact solver: initial state has length " + std::to_string(x0.size()) + ", expected " +
                     std::to_string(2 * co.n));
  if (!x0.allFinite()) throw InputError("exact solver: initial state is not finite");
}

template <class F>
void dispatch(ExactPrecision p, F&& f) {
  if (p == ExactPrecision::LongDouble) f(static_cast<long double>(0));
  else f(0.0);
}

// The response of a request: output map Cy on x = [q, q̇] (theta, omega, mesh deflection, mesh
// force, shaft torque, ground torque; loads from linear_load_row) and its sinks.
Response exact_response(const Model& m, const Coordinates& co, const SolveRequest& req, const ExactTuning& tuning) {
  ExactOptions opt;
  static_cast<SimulationSettings&>(opt) = req.settings;
  static_cast<ExactTuning&>(opt) = tuning;
  opt.locate_peaks = req.outputs.extrema;
  check_options(co, opt, req.x0);
  const Eigen::VectorXd& grid = req.grid;
  Response r = make_response(m, co, "exact", grid.size());
  const auto start = std::chrono::steady_clock::now();
  r.t = grid;
  const Index n = static_cast<Index>(co.n);
  const Index nm = static_cast<Index>(co.mesh_rows.size()), ns = static_cast<Index>(co.shaft_rows.size()),
              ng = static_cast<Index>(co.ground_rows.size());
  Eigen::MatrixXd Cy = Eigen::MatrixXd::Zero(2 * n + 2 * nm + ns + ng, 2 * n);
  Sink sink;
  Cy.block(0, 0, n, n) = co.Psi;
  Cy.block(n, n, n, n) = co.Psi;
  for (Index j = 0; j < n; ++j) sink.dest.push_back(r.theta.col(j).data());
  for (Index j = 0; j < n; ++j) sink.dest.push_back(r.omega.col(j).data());
  Index row = 2 * n;
  for (Index k = 0; k < nm; ++k, ++row) {
    Cy.block(row, 0, 1, n) = co.G.row(static_cast<Index>(co.mesh_rows[static_cast<std::size_t>(k)]));
    sink.dest.push_back(r.mesh_deflection.col(k).data());
  }
  Eigen::RowVectorXd load_row(2 * n);
  auto loads = [&](const std::vector<std::size_t>& rows, Eigen::MatrixXd& dest) {
    for (std::size_t k = 0; k < rows.size(); ++k, ++row) {
      linear_load_row(co, rows[k], load_row.data());
      Cy.row(row) = load_row;
      sink.dest.push_back(dest.col(static_cast<Index>(k)).data());
    }
  };
  loads(co.mesh_rows, r.mesh_force);
  loads(co.shaft_rows, r.shaft_torque);
  loads(co.ground_rows, r.ground_torque);
  dispatch(opt.precision, [&](auto s) {
    using S = decltype(s);
    run_exact<S>(m, co, opt, grid, Cy, sink, opt.locate_peaks, req.x0, &r);
  });
  r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

Response ExactSolver::run(const Model& m, const Coordinates& co, const SolveRequest& req) {
  return exact_response(m, co, req, tuning_);
}

namespace {

SolveRequest request_of(const ExactOptions& opt, SolveRequest req) {
  req.outputs.extrema = opt.locate_peaks;
  return req;
}

}  // namespace

Response solve_exact(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt) {
  ExactSolver s(opt);
  return s.solve(m, co, request_of(opt, SolveRequest::make(m, co, opt, x0)));
}

Response solve_exact(const Model& m, const Coordinates& co, const ExactOptions& opt) {
  ExactSolver s(opt);
  return s.solve(m, co, request_of(opt, SolveRequest::make(m, co, opt)));
}

Response solve_exact(const Model& m, const Coordinates& co) {
  return solve_exact(m, co, ExactOptions::from_settings(m.simulation));
}

Eigen::MatrixXd exact_states(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt) {
  const SolveRequest req = SolveRequest::make(m, co, opt, x0);
  check_solver_supports(SolverKind::Exact, co, req);
  check_options(co, opt, x0);
  const Eigen::VectorXd& grid = req.grid;
  const Index nx = static_cast<Index>(2 * co.n);
  Eigen::MatrixXd X(grid.size(), nx);
  Sink sink;
  for (Index j = 0; j < nx; ++j) sink.dest.push_back(X.col(j).data());
  const Eigen::MatrixXd Cy = Eigen::MatrixXd::Identity(nx, nx);
  dispatch(opt.precision, [&](auto s) {
    using S = decltype(s);
    run_exact<S>(m, co, opt, grid, Cy, sink, false, x0, nullptr);
  });
  return X.transpose();
}

}  // namespace geardyn
