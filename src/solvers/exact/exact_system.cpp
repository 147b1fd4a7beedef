#include "solvers/exact/exact_system.hpp"

#include "geardyn/element_loads.hpp"

#include <algorithm>
#include <cmath>

namespace geardyn::detail {

template <class S>
AugmentedSystem<S>::AugmentedSystem(const Model& m, const Coordinates& co, const LoadSet& loads,
                                    const Eigen::MatrixXd& Cy, double dt) {
  n_ = static_cast<Index>(co.n);
  nx_ = 2 * n_;
  layout(m, loads);
  scale(co, dt);
  assemble(co);
  output_maps(co, Cy);
}

template <class S>
AugmentedSystem<S>::AugmentedSystem(const Model& m, const Coordinates& co, const LoadSet& loads,
                                    const Eigen::MatrixXd& Cy, double dt, const LawTerms& law)
    : law_(&law) {
  n_ = static_cast<Index>(co.n);
  nx_ = 2 * n_;
  layout(m, loads);
  scale(co, dt);
  assemble(co);
  assemble_law(co);
  output_maps(co, Cy);
  law_ = nullptr;
}

template <class S>
void AugmentedSystem<S>::layout(const Model& m, const LoadSet& loads) {
  std::vector<bool> poly(static_cast<std::size_t>(n_), false), ramp(static_cast<std::size_t>(n_), false);
  for (const TorqueLoad& l : m.torques) {
    if (l.value != 0.0 || !l.schedule.empty() || !l.ramp.empty()) poly[l.rotor] = true;
    if (!l.ramp.empty()) ramp[l.rotor] = true;
  }
  for (Index r = 0; r < n_; ++r) {
    if (poly[static_cast<std::size_t>(r)]) w_.prot.push_back(r);
    if (ramp[static_cast<std::size_t>(r)]) w_.srot.push_back(r);
  }
  w_.harm = loads.harmonics();
  const Index np = static_cast<Index>(w_.prot.size()), ns = static_cast<Index>(w_.srot.size()),
              nh = static_cast<Index>(w_.harm.size());
  nz_ = nx_ + np + ns + 2 * nh;
  w_.p_off = nx_;
  w_.s_off = nx_ + np;
  w_.h_off = nx_ + np + ns;
  if (law_) {
    w_.u_off = nz_++;
    w_.law_omega = law_->omegas;
    w_.l_off = nz_;
    nz_ += 2 * static_cast<Index>(w_.law_omega.size());
  }
}

template <class S>
void AugmentedSystem<S>::scale(const Coordinates& co, double dt) {
  // Scales: time in 1/ω_ref, rates over ω_ref, torques over U so that B·U/ω_ref² is O(1).
  double wmax = 0.0;
  for (Index j = 0; j < n_; ++j) wmax = std::max(wmax, co.omega[j]);
  double weff = wmax;
  for (const Harmonic& h : w_.harm) weff = std::max(weff, std::abs(h.omega));
  for (const double w : w_.law_omega) weff = std::max(weff, std::abs(w));
  wref_ = static_cast<S>(wmax > 0.0 ? wmax : (weff > 0.0 ? weff : 1.0 / dt));
  weff_ = std::max(weff, static_cast<double>(wref_));
  const double bmax = co.B.cwiseAbs().maxCoeff();
  U_ = bmax > 0.0 ? wref_ * wref_ / static_cast<S>(bmax) : S(1);
}

template <class S>
void AugmentedSystem<S>::assemble(const Coordinates& co) {
  // Rigid-body rows/columns of Chat are exactly 0 unless a ground damper exists (coordinates.hpp).
  A_ = Mat<S>::Zero(nz_, nz_);
  for (Index j = 0; j < n_; ++j) {
    A_(j, n_ + j) = S(1);
    A_(n_ + j, j) = -static_cast<S>(co.omega2[j]) / (wref_ * wref_);
    for (Index i = 0; i < n_; ++i) {
      A_(n_ + j, n_ + i) = -static_cast<S>(co.Chat(j, i)) / wref_;
    }
  }
  const S bscale = U_ / (wref_ * wref_);
  const Index np = static_cast<Index>(w_.prot.size()), ns = static_cast<Index>(w_.srot.size()),
              nh = static_cast<Index>(w_.harm.size());
  for (Index a = 0; a < np; ++a)
    for (Index j = 0; j < n_; ++j) A_(n_ + j, w_.p_off + a) = static_cast<S>(co.B(j, w_.prot[a])) * bscale;
  for (Index a = 0; a < ns; ++a) {
    const Index pa = static_cast<Index>(std::find(w_.prot.begin(), w_.prot.end(), w_.srot[a]) - w_.prot.begin());
    A_(w_.p_off + pa, w_.s_off + a) = S(1);
  }
  for (Index h = 0; h < nh; ++h) {
    const Harmonic& hm = w_.harm[static_cast<std::size_t>(h)];
    const S om = static_cast<S>(hm.omega) / wref_;
    A_(w_.h_off + 2 * h, w_.h_off + 2 * h + 1) = om;
    A_(w_.h_off + 2 * h + 1, w_.h_off + 2 * h) = -om;
    for (Index j = 0; j < n_; ++j)
      A_(n_ + j, w_.h_off + 2 * h) = static_cast<S>(co.B(j, static_cast<Index>(hm.rotor))) * bscale;
  }
}

// The listed elements' mode loads replace their linear parts: q̈ −= b (F_mode − k δ − c δ̇),
// F_mode = k_m δ + c_m δ̇ + f0 + Σ (c_h cos ω_h t + s_h sin ω_h t), in the scaled state
// (δ = G q, δ̇ = ω_ref G ṽ; the unit state carries f0, the law pairs the harmonics).
template <class S>
void AugmentedSystem<S>::assemble_law(const Coordinates& co) {
  const S w2 = wref_ * wref_;
  for (std::size_t k = 0; k < law_->elems.size(); ++k) {
    const std::size_t e = law_->elems[k];
    const ModeAffine& a = law_->affine[k];
    const LinearPart lin = co.elems[e].law->linear();
    const Eigen::VectorXd b = law_force_map(co, e);
    const S dk = static_cast<S>(a.stiffness - lin.stiffness), dc = static_cast<S>(a.damping - lin.damping);
    for (Index j = 0; j < n_; ++j) {
      const S bj = static_cast<S>(b[j]);
      if (bj == S(0)) continue;
      for (Index i = 0; i < n_; ++i) {
        const S g = static_cast<S>(co.G(static_cast<Index>(e), i));
        A_(n_ + j, i) -= bj * dk * g / w2;
        A_(n_ + j, n_ + i) -= bj * dc * g / wref_;
      }
      A_(n_ + j, w_.u_off) -= bj * static_cast<S>(a.constant) / w2;
      for (const ModeAffine::Harmonic& h : a.harmonics) {
        const Index p = w_.l_off + 2 * static_cast<Index>(std::find(w_.law_omega.begin(), w_.law_omega.end(), h.omega) -
                                                          w_.law_omega.begin());
        A_(n_ + j, p) -= bj * static_cast<S>(h.sin) / w2;
        A_(n_ + j, p + 1) -= bj * static_cast<S>(h.cos) / w2;
      }
    }
  }
  for (std::size_t l = 0; l < w_.law_omega.size(); ++l) {
    const S om = static_cast<S>(w_.law_omega[l]) / wref_;
    const Index p = w_.l_off + 2 * static_cast<Index>(l);
    A_(p, p + 1) = om;
    A_(p + 1, p) = -om;
  }
}

template <class S>
void AugmentedSystem<S>::load_row(const Coordinates& co, std::size_t row, Index e) {
  const ModeAffine* a = nullptr;
  if (law_)
    for (std::size_t k = 0; k < law_->elems.size(); ++k)
      if (law_->elems[k] == row) a = &law_->affine[k];
  if (!a) {
    std::vector<double> lr(static_cast<std::size_t>(2 * n_));
    linear_load_row(co, row, lr.data());  // the law's linear map
    for (Index j = 0; j < n_; ++j) {
      R_(e, j) = static_cast<S>(lr[static_cast<std::size_t>(j)]);
      R_(e, n_ + j) = static_cast<S>(lr[static_cast<std::size_t>(n_ + j)]) * wref_;
    }
    return;
  }
  for (Index j = 0; j < n_; ++j) {
    const S g = static_cast<S>(co.G(static_cast<Index>(row), j));
    R_(e, j) = static_cast<S>(a->stiffness) * g;
    R_(e, n_ + j) = static_cast<S>(a->damping) * g * wref_;
  }
  R_(e, w_.u_off) = static_cast<S>(a->constant);
  for (const ModeAffine::Harmonic& h : a->harmonics) {
    const Index p = w_.l_off + 2 * static_cast<Index>(std::find(w_.law_omega.begin(), w_.law_omega.end(), h.omega) -
                                                      w_.law_omega.begin());
    R_(e, p) += static_cast<S>(h.sin);
    R_(e, p + 1) += static_cast<S>(h.cos);
  }
}

template <class S>
void AugmentedSystem<S>::output_maps(const Coordinates& co, const Eigen::MatrixXd& Cy) {
  // Output map in scaled state: x = [q, ω_ref·ṽ].
  ny_ = Cy.rows();
  Cy_ = Mat<S>::Zero(ny_, nz_);
  for (Index o = 0; o < ny_; ++o)
    for (Index j = 0; j < n_; ++j) {
      Cy_(o, j) = static_cast<S>(Cy(o, j));
      Cy_(o, n_ + j) = static_cast<S>(Cy(o, n_ + j)) * wref_;
    }

  // Element loads (shafts then meshes) and their τ-derivative.
  std::vector<std::size_t> rows(co.shaft_rows);
  rows.insert(rows.end(), co.mesh_rows.begin(), co.mesh_rows.end());
  nl_ = static_cast<Index>(rows.size());
  R_ = Mat<S>::Zero(nl_, nz_);
  for (Index e = 0; e < nl_; ++e) load_row(co, rows[static_cast<std::size_t>(e)], e);
  Rd_ = R_ * A_;
}

template <class S>
Vec<S> AugmentedSystem<S>::scaled_state(const Eigen::VectorXd& x0) const {
  Vec<S> x(nx_);
  for (Index i = 0; i < n_; ++i) {
    x[i] = static_cast<S>(x0[i]);
    x[n_ + i] = static_cast<S>(x0[n_ + i]) / wref_;
  }
  return x;
}

template <class S>
void AugmentedSystem<S>::exo(const SegmentLoad& sl, S t, S* z) const {
  for (std::size_t a = 0; a < w_.prot.size(); ++a) {
    const Index r = w_.prot[a];
    z[w_.p_off + static_cast<Index>(a)] =
        (static_cast<S>(sl.p0[r]) + static_cast<S>(sl.s[r]) * (t - static_cast<S>(sl.t0))) / U_;
  }
  for (std::size_t a = 0; a < w_.srot.size(); ++a)
    z[w_.s_off + static_cast<Index>(a)] = static_cast<S>(sl.s[w_.srot[a]]) / (U_ * wref_);
  for (std::size_t h = 0; h < w_.harm.size(); ++h) {
    const Harmonic& hm = w_.harm[h];
    using std::cos;
    using std::sin;
    const S ph = static_cast<S>(hm.omega) * t + static_cast<S>(hm.phase);
    z[w_.h_off + 2 * static_cast<Index>(h)] = static_cast<S>(hm.amplitude) * sin(ph) / U_;
    z[w_.h_off + 2 * static_cast<Index>(h) + 1] = static_cast<S>(hm.amplitude) * cos(ph) / U_;
  }
  if (w_.u_off >= 0) z[w_.u_off] = S(1);
  for (std::size_t l = 0; l < w_.law_omega.size(); ++l) {
    using std::cos;
    using std::sin;
    const S ph = static_cast<S>(w_.law_omega[l]) * t;
    z[w_.l_off + 2 * static_cast<Index>(l)] = sin(ph);
    z[w_.l_off + 2 * static_cast<Index>(l) + 1] = cos(ph);
  }
}

template <class S>
Vec<S> AugmentedSystem<S>::augment(const Vec<S>& x, const SegmentLoad& sl, S t) const {
  Vec<S> z(nz_);
  z.head(nx_) = x;
  exo(sl, t, z.data());
  return z;
}

template class AugmentedSystem<double>;
template class AugmentedSystem<long double>;

}  // namespace geardyn::detail
