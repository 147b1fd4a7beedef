// geardyn — element states and loads from the integration coordinates (element_loads.hpp).
#include "geardyn/element_loads.hpp"

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

using Eigen::Index;
using CMap = Eigen::Map<const Eigen::VectorXd>;

Index ix(std::size_t i) { return static_cast<Index>(i); }

}  // namespace

ElementState element_state(const Coordinates& co, std::size_t e, double t, const double* x, int mode) {
  const Index n = ix(co.n);
  const CMap q(x, n), qd(x + n, n);
  const Element& el = co.elems[e];
  ElementState s;
  s.deflection = co.G.row(ix(e)).dot(q);
  s.rate = co.G.row(ix(e)).dot(qd);
  s.t = t;
  s.phase = co.Psi.row(ix(el.reference_rotor)).dot(q);
  s.phase_rate = co.Psi.row(ix(el.reference_rotor)).dot(qd);
  s.mode = mode;
  s.x = x;
  s.dofs = co.n;
  return s;
}

double element_load(const Coordinates& co, std::size_t e, double t, const double* x, int mode) {
  return co.elems[e].law->load(element_state(co, e, t, x, mode));
}

double element_load_rate(const Coordinates& co, std::size_t e, double t, const double* x, const double* xdot, int mode) {
  const Index n = ix(co.n);
  const ElementState s = element_state(co, e, t, x, mode);
  const Tangent d = co.elems[e].law->tangent(s);
  const CMap qdd(xdot + n, n);
  const double accel = co.G.row(ix(e)).dot(qdd);                                       // δ̈
  const double phase_accel = co.Psi.row(ix(co.elems[e].reference_rotor)).dot(qdd);    // θ̈_ref
  return d.d_deflection * s.rate + d.d_rate * accel + d.d_time + d.d_phase * s.phase_rate + d.d_phase_rate * phase_accel;
}

void linear_load_row(const Coordinates& co, std::size_t e, double* row) {
  const Element& el = co.elems[e];
  if (!el.law->is_linear())
    throw InputError(el.label() + ": element law '" + el.law->name() + "' is not linear; it has no linear load map");
  const LinearPart lin = el.law->linear();
  const Index n = ix(co.n);
  for (Index j = 0; j < n; ++j) {
    row[j] = lin.stiffness * co.G(ix(e), j);
    row[n + j] = lin.damping * co.G(ix(e), j);
  }
}

const Element* first_nonlinear_element(const Coordinates& co) {
  for (const Element& el : co.elems)
    if (!el.law->is_linear()) return &el;
  return nullptr;
}

const Element* first_element_with_events(const Coordinates& co) {
  for (const Element& el : co.elems)
    if (el.law->has_events()) return &el;
  return nullptr;
}

std::vector<LawColumn> law_output_columns(const Coordinates& co) {
  std::vector<LawColumn> out;
  for (std::size_t e = 0; e < co.elems.size(); ++e) {
    const Element& el = co.elems[e];
    const std::vector<ElementLaw::OutputColumn> cols = el.law->output_columns();
    for (std::size_t c = 0; c < cols.size(); ++c)
      out.push_back({e, c, (cols[c].kind_prefix ? std::string(el.kind_name()) + "_" : std::string()) + cols[c].quantity + "_" +
                               el.name + (cols[c].unit.empty() ? "" : "_" + cols[c].unit)});
  }
  return out;
}

Eigen::VectorXd law_force_map(const Coordinates& co, std::size_t e) {
  const Element& el = co.elems[e];
  Eigen::VectorXd b = co.B * el.g;  // B gᵀ: rotor torques of a unit element load → q̈
  // A rigid-body mode does no work on an element joining two rotors (g·φ_r = 0 exactly); what
  // the product leaves there is round-off and must not accelerate the free rotation.
  for (Index j = 0; j < ix(co.n); ++j)
    if (el.internal() && co.rigid[static_cast<std::size_t>(j)]) b[j] = 0.0;
  return b;
}

LawForcing::LawForcing(const Coordinates& co) {
  for (std::size_t e = 0; e < co.elems.size(); ++e) {
    if (co.elems[e].law->is_linear()) continue;
    rows_.push_back(e);
    const Eigen::VectorXd b = law_force_map(co, e);
    b_.insert(b_.end(), b.data(), b.data() + b.size());
  }
}

void LawForcing::add(const Coordinates& co, double t, const double* x, double* qdd, const int* modes) const {
  const std::size_t n = co.n;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const Element& el = co.elems[rows_[r]];
    const ElementState s = element_state(co, rows_[r], t, x, modes ? modes[rows_[r]] : 0);
    const LinearPart lin = el.law->linear();
    const double excess = el.law->load(s) - LinearLaw::load(lin, s.deflection, s.rate);
    const double* b = b_.data() + r * n;
    for (std::size_t i = 0; i < n; ++i) qdd[i] -= b[i] * excess;
  }
}

void LawForcing::add_jacobian(const Coordinates& co, double t, const double* x, double* J, const int* modes) const {
  const std::size_t n = co.n, N = 2 * n;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const Element& el = co.elems[rows_[r]];
    const ElementState s = element_state(co, rows_[r], t, x, modes ? modes[rows_[r]] : 0);
    const Tangent d = el.law->tangent(s);
    const LinearPart lin = el.law->linear();
    const double kx = d.d_deflection - lin.stiffness, cx = d.d_rate - lin.damping;
    const double* b = b_.data() + r * n;
    // ∂F/∂q_j = kx·G_ej + ∂F/∂phase·Ψ_ref,j (a phase-dependent law sees the absolute angle), and
    // the same for the rates.
    const bool phase = d.d_phase != 0.0 || d.d_phase_rate != 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double g = co.G(ix(rows_[r]), ix(j));
      const double psi = phase ? co.Psi(ix(el.reference_rotor), ix(j)) : 0.0;
      const double dq = kx * g + d.d_phase * psi, dv = cx * g + d.d_phase_rate * psi;
      if (dq == 0.0 && dv == 0.0) continue;
      for (std::size_t i = 0; i < n; ++i) {
        J[j * N + n + i] -= b[i] * dq;        // ∂q̈_i/∂q_j
        J[(n + j) * N + n + i] -= b[i] * dv;  // ∂q̈_i/∂q̇_j
      }
    }
  }
}

}  // namespace geardyn
