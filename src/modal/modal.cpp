#include "geardyn/modal.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "geardyn/error.hpp"
#include "geardyn/units.hpp"

namespace geardyn {

namespace {

// The dimension of the null space of the deflection matrix D (rows g_e/|g_e| of the elements that
// carry stiffness), by a singular value decomposition (rank-revealing): K = Kfᵀ Kf has the same null
// space, but K's eigenvalues span the stiffness ratio squared, D's singular values only the gear
// geometry. Its null space's basis, n × nullity, in `null`.
Eigen::Index deflection_nullity(const Eigen::MatrixXd& Kf, Eigen::MatrixXd* null) {
  const Eigen::Index n = Kf.cols();
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(std::max<Eigen::Index>(Kf.rows(), n), n);  // padded: a full V
  for (Eigen::Index e = 0; e < Kf.rows(); ++e) D.row(e) = Kf.row(e) / Kf.row(e).norm();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();  // descending
  Eigen::Index rank = 0;
  while (rank < sigma.size() && sigma[rank] > kDeflectionRankTolerance * sigma[0]) ++rank;
  if (null) *null = svd.matrixV().rightCols(n - rank);
  return n - rank;
}

// The modes when the eigenvalue test miscounts the rigid-body modes (its threshold lies above a real
// elastic eigenvalue, or a rigid one's round-off lies above it): the rigid modes are D's null space N,
// mass-normalised; the elastic ones the singular values and right singular vectors of the factor
// Kf L⁻ᵀ restricted to the mass-weighted complement of N. A singular value carries an absolute error
// of ~eps·ω_max, not eps·ω_max² as an eigenvalue of L⁻¹KL⁻ᵀ does.
ModalBasis projected_modes(const Eigen::MatrixXd& L, const Eigen::MatrixXd& Kf, const Eigen::MatrixXd& N) {
  const Eigen::Index n = L.rows(), r = N.cols();
  // y = Lᵀθ: the rigid subspace Lᵀ N, an orthonormal basis of it and of its complement from one QR.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd(L.transpose() * N));
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd Qe = Q.rightCols(n - r);
  // W = Kf L⁻ᵀ Qe: Wᵀ W = Qeᵀ L⁻¹ K L⁻ᵀ Qe.
  const Eigen::MatrixXd LinvT_Qe = L.transpose().triangularView<Eigen::Upper>().solve(Qe);
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(std::max(Kf.rows(), n - r), n - r);  // padded: n − r singular values
  W.topRows(Kf.rows()) = Kf * LinvT_Qe;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W, Eigen::ComputeFullV);
  ModalBasis b;
  b.omega_rad_s = Eigen::VectorXd::Zero(n);
  b.rigid.assign(static_cast<std::size_t>(n), false);
  b.rigid_count = static_cast<std::size_t>(r);
  b.Phi.resize(n, n);
  b.Phi.leftCols(r) = L.transpose().triangularView<Eigen::Upper>().solve(Q.leftCols(r));
  for (Eigen::Index j = 0; j < r; ++j) b.rigid[static_cast<std::size_t>(j)] = true;
  for (Eigen::Index j = 0; j < n - r; ++j) {  // ascending: the singular values come descending
    const Eigen::Index s = n - r - 1 - j;
    b.omega_rad_s[r + j] = svd.singularValues()[s];
    b.Phi.col(r + j) = LinvT_Qe * svd.matrixV().col(s);
  }
  return b;
}

}  // namespace

ModalBasis undamped_modes(const Matrices& mats, const std::string& where) {
  const Eigen::MatrixXd& M = mats.M;
  const Eigen::MatrixXd& K = mats.K;
  const Eigen::Index n = M.rows();
  if (n == 0) throw InputError(where + ": the model has no rotors");
  if (!M.allFinite() || !K.allFinite()) throw InputError(where + ": the assembled matrices contain non-finite values");
  // Eigen 3.4's GeneralizedSelfAdjointEigenSolver does not check M > 0: factorise it ourselves.
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success)
    throw InputError(where + ": the mass matrix is not positive definite (check every rotor inertia)");
  const Eigen::MatrixXd L = llt.matrixL();
  // A = L⁻¹ K L⁻ᵀ: symmetric, same eigenvalues as M⁻¹K.
  Eigen::MatrixXd A = L.triangularView<Eigen::Lower>().solve(K);
  A = L.triangularView<Eigen::Lower>().solve(A.transpose()).transpose();
  A = 0.5 * (A + A.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  if (es.info() != Eigen::Success) throw SolverError(where + ": eigenvalue solver did not converge");
  const Eigen::VectorXd lambda = es.eigenvalues();  // ascending
  const double lmax = lambda.cwiseAbs().maxCoeff();
  const double thresh = kRigidTolerance * lmax;
  if (lambda[0] < -thresh) {
    std::ostringstream s;
    s << where << ": the stiffness matrix is indefinite (eigenvalue " << lambda[0] << " 1/s^2)";
    throw InputError(s.str());
  }
  ModalBasis b;
  b.omega_rad_s.resize(n);
  b.rigid.assign(static_cast<std::size_t>(n), false);
  for (Eigen::Index j = 0; j < n; ++j) {
    const bool rigid = lmax == 0.0 || lambda[j] <= thresh;
    b.rigid[static_cast<std::size_t>(j)] = rigid;
    b.rigid_count += rigid ? 1 : 0;
    b.omega_rad_s[j] = rigid ? 0.0 : std::sqrt(lambda[j]);
  }
  Eigen::MatrixXd null;
  if (mats.Kf.cols() == n && static_cast<std::size_t>(deflection_nullity(mats.Kf, &null)) != b.rigid_count) {
    b = projected_modes(L, mats.Kf, null);
  } else {
    // Φ = L⁻ᵀ V: ΦᵀMΦ = VᵀV = I.
    b.Phi = L.transpose().triangularView<Eigen::Upper>().solve(es.eigenvectors());
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::Index imax = 0;
    b.Phi.col(j).cwiseAbs().maxCoeff(&imax);
    if (b.Phi(imax, j) < 0.0) b.Phi.col(j) = -b.Phi.col(j);
  }
  return b;
}

ModalAnalysis analyze_modes(const Model& model, const Matrices& mats) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (mats.M.rows() > 0 && !mats.C.allFinite())
    throw InputError(model.source + ": the assembled matrices contain non-finite values");
  ModalBasis basis = undamped_modes(mats, model.source);
  const Eigen::Index n = mats.M.rows();

  ModalAnalysis r;
  for (const Rotor& ro : model.rotors) r.dofs.push_back(ro.name);
  const std::vector<Element> elems = elements(model);
  for (const Element& e : elems) r.element_names.push_back(std::string(e.kind_name()) + " " + e.name);

  r.omega_rad_s = basis.omega_rad_s;
  r.frequency_hz = r.omega_rad_s / (2.0 * kPi);
  r.rigid = basis.rigid;
  r.rigid_count = basis.rigid_count;
  const Eigen::MatrixXd Phi = std::move(basis.Phi);
  r.shapes_mass_normalized = Phi;
  r.shapes = Phi;
  for (Eigen::Index j = 0; j < n; ++j) r.shapes.col(j).normalize();

  r.modal_damping = Phi.transpose() * mats.C * Phi;
  r.damping_ratio = Eigen::VectorXd::Constant(n, nan);
  for (Eigen::Index j = 0; j < n; ++j)
    if (!r.rigid[static_cast<std::size_t>(j)]) r.damping_ratio[j] = r.modal_damping(j, j) / (2.0 * r.omega_rad_s[j]);

  r.coupling = Eigen::MatrixXd::Constant(n, n, nan);
  r.non_proportionality_index = nan;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (r.rigid[static_cast<std::size_t>(i)] || r.rigid[static_cast<std::size_t>(j)]) continue;
      const double cii = r.modal_damping(i, i), cjj = r.modal_damping(j, j);
      if (!(cii > 0.0 && cjj > 0.0)) continue;
      r.coupling(i, j) = std::abs(r.modal_damping(i, j)) / std::sqrt(cii * cjj);
      if (i != j && (std::isnan(r.non_proportionality_index) || r.coupling(i, j) > r.non_proportionality_index))
        r.non_proportionality_index = r.coupling(i, j);
    }
  }

  const Eigen::Index ne = static_cast<Eigen::Index>(elems.size());
  r.strain_energy_share = Eigen::MatrixXd::Constant(ne, n, nan);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (r.rigid[static_cast<std::size_t>(j)]) continue;
    double total = 0.0;
    Eigen::VectorXd en(ne);
    for (Eigen::Index e = 0; e < ne; ++e) {
      const Element& el = elems[static_cast<std::size_t>(e)];
      const double d = el.g.dot(Phi.col(j));
      en[e] = 0.5 * el.stiffness * d * d;
      total += en[e];
    }
    if (total > 0.0) r.strain_energy_share.col(j) = en / total;
  }
  return r;
}

}  // namespace geardyn
