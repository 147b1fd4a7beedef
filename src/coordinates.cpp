#include "geardyn/coordinates.hpp"

#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {

Coordinates Coordinates::from_model(const Model& m) {
  const Matrices mats = assemble(m);
  return from(m, mats, analyze_modes(m, mats));
}

Coordinates Coordinates::from(const Model& m, const Matrices& mats, const ModalAnalysis& modes) {
  Coordinates co;
  const Eigen::Index n = static_cast<Eigen::Index>(m.dofs());
  co.n = m.dofs();
  const Eigen::MatrixXd& Phi = modes.shapes_mass_normalized;
  Eigen::VectorXd s(n);
  for (Eigen::Index j = 0; j < n; ++j) s[j] = Phi.col(j).cwiseAbs().maxCoeff();
  co.Psi = Phi * s.cwiseInverse().asDiagonal();
  co.omega = modes.omega_rad_s;
  co.omega2 = modes.omega_rad_s.cwiseProduct(modes.omega_rad_s);
  co.rigid = modes.rigid;
  co.Chat = s.asDiagonal() * (Phi.transpose() * mats.C * Phi) * s.cwiseInverse().asDiagonal();
  // A rigid-body mode phi_r deflects no element with stiffness (phi_r' K phi_r = sum k (g.phi_r)^2 = 0),
  // and every shaft and mesh has k > 0; so C phi_r = 0 exactly unless a ground damper acts on the
  // frame. What the product above leaves there is eigenvector round-off (~1e-15 of C-hat):
  // multiplied by a 1e4 rad/s rigid-body rate it would feed the elastic modes, and a diagonal entry
  // would make the free rotation decay. Remove it.
  co.elems = elements(m);
  bool frame_damper = false;
  for (const Element& e : co.elems) frame_damper = frame_damper || (e.kind == Element::Kind::Ground && e.damping != 0.0);
  // A model-level damping model (model.hpp) may damp the rigid-body mode (e.g. mass-proportional
  // damping): its C is used as it is.
  if (!frame_damper && !m.damping_model)
    for (Eigen::Index r = 0; r < n; ++r)
      if (modes.rigid[static_cast<std::size_t>(r)]) {
        co.Chat.row(r).setZero();
        co.Chat.col(r).setZero();
      }
  co.B = s.asDiagonal() * Phi.transpose();
  const Eigen::Index ne = static_cast<Eigen::Index>(co.elems.size());
  co.G.resize(ne, n);
  for (Eigen::Index e = 0; e < ne; ++e) {
    const Element& el = co.elems[static_cast<std::size_t>(e)];
    // Rigid columns are exactly 0 for shafts and meshes (see element_loads.hpp); a ground keeps them.
    for (Eigen::Index j = 0; j < n; ++j)
      co.G(e, j) = co.rigid[static_cast<std::size_t>(j)] && el.internal() ? 0.0 : el.g.dot(co.Psi.col(j));
    (el.kind == Element::Kind::Shaft ? co.shaft_rows : el.kind == Element::Kind::Mesh ? co.mesh_rows : co.ground_rows)
        .push_back(static_cast<std::size_t>(e));
  }
  return co;
}

Eigen::VectorXd Coordinates::initial_state(const Model& m, const SimulationSettings& settings) const {
  const Eigen::Index nn = static_cast<Eigen::Index>(n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * nn);
  const auto& speeds = settings.initial_speed;
  if (!speeds.empty()) {
    std::vector<Eigen::Index> rigid_cols;
    for (Eigen::Index j = 0; j < nn; ++j)
      if (rigid[static_cast<std::size_t>(j)]) rigid_cols.push_back(j);
    if (rigid_cols.empty())
      throw InputError(m.source + ": simulation.initial_speed is given, but the model has no rigid-body mode to spin");
    // Least-squares rigid-body motion: Ψ_r(listed rows) a ≈ listed speeds.
    Eigen::MatrixXd A(static_cast<Eigen::Index>(speeds.size()), static_cast<Eigen::Index>(rigid_cols.size()));
    Eigen::VectorXd b(A.rows());
    Eigen::Index row = 0;
    for (const auto& [name, w] : speeds) {
      const Eigen::Index r = static_cast<Eigen::Index>(m.rotor_index(name));
      for (std::size_t c = 0; c < rigid_cols.size(); ++c) A(row, static_cast<Eigen::Index>(c)) = Psi(r, rigid_cols[c]);
      b[row++] = w;
    }
    const Eigen::VectorXd a = A.completeOrthogonalDecomposition().solve(b);
    for (std::size_t c = 0; c < rigid_cols.size(); ++c) x[nn + rigid_cols[c]] = a[static_cast<Eigen::Index>(c)];
  }
  if (settings.initial_state == InitialState::QuasiStatic) {
    const LoadSet loads(m);
    const Eigen::VectorXd u0 = loads.evaluate(0.0);
    Eigen::VectorXd du0(nn);
    loads.derivative(0.0, du0.data());
    const Eigen::VectorXd f = B * u0, df = B * du0;
    for (Eigen::Index j = 0; j < nn; ++j) {
      if (rigid[static_cast<std::size_t>(j)]) continue;
      x[j] = f[j] / omega2[j];
      x[nn + j] += df[j] / omega2[j];
    }
  }
  return x;
}

Eigen::VectorXd Coordinates::quasi_static_loads(const Eigen::VectorXd& u) const {
  Eigen::VectorXd q = B * u;
  for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = rigid[static_cast<std::size_t>(j)] ? 0.0 : q[j] / omega2[j];
  Eigen::VectorXd f = G * q;  // static deflections; their loads through each law's linear stiffness
  for (Eigen::Index e = 0; e < f.size(); ++e) f[e] *= elems[static_cast<std::size_t>(e)].stiffness;
  return f;
}

}  // namespace geardyn
