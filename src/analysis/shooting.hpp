// Private: the shooting map shared by periodic orbits (periodic.cpp) and frequency-response
// curves (frc.cpp).
//
//   ShootingMap   P: the modal state one period T after x (rigid angles reset to 0), by the exact
//                 solver where it represents every law, else CVODE; with the monodromy ∂P/∂y on
//                 the periodic coordinates from the solver's sensitivities or central differences.
//   periodic_coordinates, impact_regimes   which entries of x = [q, q̇] repeat; which contact
//                 states each mesh visits on a response.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "geardyn/coordinates.hpp"
#include "geardyn/model.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/response.hpp"
#include "geardyn/solver.hpp"

namespace geardyn::detail {

/// The periodic state: elastic q and q̇, and rigid q̇ where a ground damper sees it.
std::vector<Eigen::Index> periodic_coordinates(const Coordinates& co);

/// The contact states each mesh's law visits on r (its initial mode and every event), per mesh.
std::vector<ImpactRegime> impact_regimes(const Coordinates& co, const Response& r);

class ShootingMap {
 public:
  /// P over T (s) for m; `differences`: the monodromy by central differences even where the
  /// solver has sensitivities. m and co must outlive the map.
  ShootingMap(const Model& m, const Coordinates& co, double T, bool differences);
  SolverKind kind() const { return kind_; }
  /// "exact_propagator", "cvodes_sensitivities" or "finite_differences".
  const char* monodromy_method() const;
  /// Indices into x = [q, q̇] of the periodic state y (periodic_coordinates).
  const std::vector<Eigen::Index>& idx() const { return idx_; }

  /// The full modal state of y on the base state (rigid angles 0).
  Eigen::VectorXd state(const Eigen::VectorXd& base, const Eigen::VectorXd& y) const;
  Eigen::VectorXd y_of(const Eigen::VectorXd& x) const;
  /// The modal state `periods` periods after x.
  Eigen::VectorXd after(const Eigen::VectorXd& x, int periods);
  /// P(y) on the base state.
  Eigen::VectorXd P(const Eigen::VectorXd& base, const Eigen::VectorXd& y);
  /// P(y) and the monodromy M = ∂P/∂y by the map's method.
  Eigen::VectorXd P(const Eigen::VectorXd& base, const Eigen::VectorXd& y, Eigen::MatrixXd& M);

 private:
  Eigen::VectorXd P_sensitivity(const Eigen::VectorXd& base, const Eigen::VectorXd& y, Eigen::MatrixXd& M);
  Eigen::MatrixXd M_differences(const Eigen::VectorXd& base, const Eigen::VectorXd& y);
  const Model& m_;
  const Coordinates& co_;
  double T_;
  std::vector<Eigen::Index> idx_;
  SolveRequest req_;
  SolverKind kind_;
  std::unique_ptr<Solver> solver_;
  bool solver_monodromy_ = false;
  double fd_floor_[2] = {0.0, 0.0};  // differencing floors: angles, rates
};

}  // namespace geardyn::detail
