// An independent oracle for gear trains with stiff meshes: the same train with rigid gears, reduced
// by hand from the model's inputs (never from geardyn's modal analysis or coordinates).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "geardyn/model.hpp"

namespace geardyn::oracle {

// The rigid-gear reduction of a train of shafts and meshes, built here from the model's inputs alone:
// each mesh's pinion angle follows its wheel's, θ_p = (rb_w/rb_p) θ_w (rb_p θ_p = rb_w θ_w), so
// θ = T q over the rotors that are no mesh's pinion; M_r = TᵀMT, K_r = TᵀK_sT, C_r = TᵀC_gT with
// K_s the shafts' stiffness and C_g the ground dampers. Exact for infinitely stiff meshes.
struct RigidGearTrain {
  Eigen::MatrixXd T, M, K, C;
};
inline RigidGearTrain rigid_gear_train(const Model& m) {
  const Eigen::Index n = static_cast<Eigen::Index>(m.rotors.size());
  std::vector<Eigen::Index> column(static_cast<std::size_t>(n), -1);
  Eigen::Index q = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    bool pinion = false;
    for (const Mesh& g : m.meshes) pinion = pinion || static_cast<Eigen::Index>(g.pinion) == i;
    if (!pinion) column[static_cast<std::size_t>(i)] = q++;
  }
  RigidGearTrain r;
  r.T = Eigen::MatrixXd::Zero(n, q);
  for (Eigen::Index i = 0; i < n; ++i)
    if (column[static_cast<std::size_t>(i)] >= 0) r.T(i, column[static_cast<std::size_t>(i)]) = 1.0;
  for (const Mesh& g : m.meshes)  // in this train every wheel is a free coordinate
    r.T.row(static_cast<Eigen::Index>(g.pinion)) = (g.base_radius_wheel / g.base_radius_pinion) * r.T.row(static_cast<Eigen::Index>(g.wheel));
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n), K = M, C = M;
  for (Eigen::Index i = 0; i < n; ++i) M(i, i) = m.rotors[static_cast<std::size_t>(i)].inertia;
  for (const Shaft& s : m.shafts) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    g[static_cast<Eigen::Index>(s.from)] = 1.0;
    g[static_cast<Eigen::Index>(s.to)] = -1.0;
    K += s.stiffness * g * g.transpose();
  }
  for (const Ground& gr : m.grounds) C(static_cast<Eigen::Index>(gr.rotor), static_cast<Eigen::Index>(gr.rotor)) += gr.damping;
  r.M = r.T.transpose() * M * r.T;
  r.K = r.T.transpose() * K * r.T;
  r.C = r.T.transpose() * C * r.T;
  return r;
}

/// ω of the reduced train (rad/s, ascending; the rigid mode 0).
inline Eigen::VectorXd rigid_gear_omegas(const RigidGearTrain& r) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(r.K, r.M);
  return es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace geardyn::oracle
