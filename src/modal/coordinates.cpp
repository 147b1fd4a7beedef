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
  // damping on every mode): its C is then used as it is. The ones of damping.hpp are built on the
  // elastic modes (or are element dampers), so what they leave there is round-off too.
  if (m.damping_model && m.damping_model->diagonal_in_modes()) co.Chat = Eigen::MatrixXd(co.Chat.diagonal().asDiagonal());
  if (!frame_damper && !(m.damping_model && m.damping_model->damps_rigid_modes()))
    for (Eigen::Index r = 0; r < n; ++r)
      if (modes.rigid[static_cast<std::size_t>(r)]) {
        co.Chat.row(r).setZero();
        co.Chat.col(r).setZero();
      }
  bool hysteretic = false;
  for (const Element& e : co.elems) hysteretic = hysteretic || e.loss_factor != 0.0;
  if (hysteretic) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (const Element& e : co.elems) H.noalias() += e.loss_factor * e.stiffness * e.g * e.g.transpose();
    co.Hhat = s.asDiagonal() * (Phi.transpose() * H * Phi) * s.cwiseInverse().asDiagonal();
    for (Eigen::Index r = 0; r < n; ++r)  // H = Σ η k gᵀg vanishes on rigid modes, as K does
      if (modes.rigid[static_cast<std::size_t>(r)]) {
        co.Hhat.row(r).setZero();
        co.Hhat.col(r).setZero();
      }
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
  const Eigen::Index ne = static_cast<Eigen::Index>(elems.size());
  if (settings.initial_state == InitialState::Deflections) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(ne), v = Eigen::VectorXd::Zero(ne);
    for (Eigen::Index e = 0; e < ne; ++e) {
      const Element& el = elems[static_cast<std::size_t>(e)];
      const std::string key = std::string(el.kind_name()) + "." + el.name;
      if (auto it = settings.initial_deflection.find(key); it != settings.initial_deflection.end()) d[e] = it->second;
      if (auto it = settings.initial_deflection_rate.find(key); it != settings.initial_deflection_rate.end()) v[e] = it->second;
    }
    for (const auto& [key, value] : settings.initial_deflection)
      if (!has_element(key)) throw InputError(m.source + ": simulation.initial_deflection." + key + ": no such element");
    for (const auto& [key, value] : settings.initial_deflection_rate)
      if (!has_element(key)) throw InputError(m.source + ": simulation.initial_deflection_rate." + key + ": no such element");
    x.head(nn) = from_deflections(m, d, "simulation.initial_deflection");
    x.tail(nn) += from_deflections(m, v, "simulation.initial_deflection_rate");
    return x;
  }
  // Laws with a clearance (backlash) start where their contact begins (contact_deflection): on
  // the drive side at rest; quasi-static, on the side that carries the t = 0 load (below).
  // A transmission error on an angle-phase mesh moves the edge with the pinion's angle, which the
  // placement moves in turn: a fixed point, contracting by ~z·e'/r ≪ 1 per pass.
  const auto place = [&](const Eigen::VectorXd& base, const Eigen::VectorXd& load, const char* what) {
    Eigen::VectorXd q = x.head(nn), d = base;
    for (int pass = 0; pass < 8; ++pass) {
      for (Eigen::Index e = 0; e < ne; ++e) {
        const Element& el = elems[static_cast<std::size_t>(e)];
        d[e] = base[e] + el.law->contact_deflection(load[e], Psi.row(static_cast<Eigen::Index>(el.reference_rotor)).dot(q));
      }
      const Eigen::VectorXd next = from_deflections(m, d, what);
      const bool settled = (next - q).cwiseAbs().maxCoeff() <= 1e-15 * std::max(1.0, next.cwiseAbs().maxCoeff());
      q = next;
      if (settled) break;
    }
    x.head(nn) = q;
  };
  bool offsets = false;  // linear models keep their states bit for bit
  for (const Element& el : elems) offsets = offsets || !el.law->is_linear();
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
    if (offsets) {
      const Eigen::VectorXd F = quasi_static_loads(u0);  // the flank carrying a negative load is the back one
      place(G * x.head(nn), F, "initial_state = quasi-static");
    }
  } else if (offsets) {
    place(Eigen::VectorXd::Zero(ne), Eigen::VectorXd::Ones(ne), "initial_state = rest");
  }
  return x;
}

bool Coordinates::has_element(const std::string& key) const {
  for (const Element& el : elems)
    if (std::string(el.kind_name()) + "." + el.name == key) return true;
  return false;
}

Eigen::VectorXd Coordinates::from_deflections(const Model& m, const Eigen::VectorXd& d, const std::string& what) const {
  // G q = d, minimum norm: the rigid-body coordinates (columns of G that are 0 for internal
  // elements) stay 0. A closed loop of elements constrains the deflections: a residual is refused.
  const Eigen::VectorXd q = G.completeOrthogonalDecomposition().solve(d);
  const Eigen::VectorXd res = G * q - d;
  for (Eigen::Index e = 0; e < d.size(); ++e) {
    const double scale = std::max(std::abs(d[e]), d.cwiseAbs().maxCoeff());
    if (std::abs(res[e]) > 1e-9 * scale) {
      const Element& el = elems[static_cast<std::size_t>(e)];
      throw InputError(m.source + ": " + what + ": the deflections cannot all hold at once (a closed loop of elements; " +
                       el.label() + " would be off by " + std::to_string(res[e]) + ")");
    }
  }
  return q;
}

Eigen::VectorXd Coordinates::quasi_static_loads(const Eigen::VectorXd& u) const {
  Eigen::VectorXd q = B * u;
  for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = rigid[static_cast<std::size_t>(j)] ? 0.0 : q[j] / omega2[j];
  Eigen::VectorXd f = G * q;  // static deflections; their loads through each law's linear stiffness
  for (Eigen::Index e = 0; e < f.size(); ++e) f[e] *= elems[static_cast<std::size_t>(e)].stiffness;
  return f;
}

}  // namespace geardyn
