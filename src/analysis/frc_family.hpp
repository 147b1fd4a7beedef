// Private: a model family over one value λ (frc.hpp) — the model, its coordinates and shooting map
// at each λ, and the continuation residual F(u, λ) = Q⁻¹ P_λ(Q u) − u on one fixed basis.
//
// u is the periodic state (shooting.hpp) in the modal basis of the model at the range's start A.
// At λ the modes may differ (an inertia or a stiffness moves them): x_λ = R x_A with
// R = diag(Ψ_λ⁻¹ Ψ_A, Ψ_λ⁻¹ Ψ_A) (the same rotor angles and rates), and on the periodic
// coordinates Q = Sel_λ R Ext_A. Rigid-body angles never enter (the dynamics do not see them), so
// the rigid part of R does not matter. For a frequency, an amplitude or a clearance Ψ does not
// change and Q = I exactly.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "geardyn/coordinates.hpp"
#include "geardyn/frc.hpp"
#include "geardyn/model.hpp"
#include "analysis/shooting.hpp"

namespace geardyn::detail {

class Family {
 public:
  struct Member {
    double lambda = 0.0;
    Model model;
    Coordinates co;
    double period = 0.0;                 ///< s, the excitation period at λ
    std::unique_ptr<ShootingMap> map;
    Eigen::MatrixXd Q;                   ///< u → y_λ (empty: the identity)
    Eigen::PartialPivLU<Eigen::MatrixXd> Qlu;
  };

  /// Checks the excitation stays commensurate over [A, B] (frc.hpp); InputError otherwise.
  Family(std::string text, std::string path, std::vector<Override> base, FrcParameter p, bool differences);
  const FrcParameter& parameter() const { return p_; }
  /// The model at λ (kept: the last few are cached). Throws InputError from the model file.
  Member& at(double lambda);
  /// The number of periodic coordinates.
  Eigen::Index size() const { return static_cast<Eigen::Index>(ref_->map->idx().size()); }
  /// True for the entries of u that are rates (the rest are angles).
  bool is_rate(Eigen::Index i) const;

  /// F(u, λ) = Q⁻¹ P_λ(Q u) − u; with Fu, its derivative Q⁻¹ M Q − I; with M, the monodromy M_λ.
  Eigen::VectorXd F(const Eigen::VectorXd& u, double lambda, Eigen::MatrixXd* Fu = nullptr, Eigen::MatrixXd* M = nullptr);
  /// ∂F/∂λ by central differences (step 1e-6 of the range).
  Eigen::VectorXd F_lambda(const Eigen::VectorXd& u, double lambda);
  /// The full modal state at λ of u (rigid angles and non-periodic rigid rates 0).
  Eigen::VectorXd state(const Eigen::VectorXd& u, double lambda);
  /// u of a full modal state at λ.
  Eigen::VectorXd u_of(const Eigen::VectorXd& x, double lambda);
  /// A full modal state at λ1 as one at λ2 (the same rotor angles and rates).
  Eigen::VectorXd transfer(const Eigen::VectorXd& x, double from, double to);

 private:
  std::unique_ptr<Member> build(double lambda) const;
  void check_commensurate();
  std::string text_, path_;
  std::vector<Override> base_;
  FrcParameter p_;
  bool differences_;
  std::unique_ptr<Member> ref_;          // at A
  std::deque<std::unique_ptr<Member>> cache_;
};

}  // namespace geardyn::detail
