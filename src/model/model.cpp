#include "geardyn/model.hpp"

#include <cmath>
#include <numeric>
#include <sstream>

#include "geardyn/error.hpp"
#include "geardyn/suggest.hpp"

namespace geardyn {
namespace {

Eigen::Index ix(std::size_t i) { return static_cast<Eigen::Index>(i); }

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Union-find over rotors plus one node for the frame.
struct Dsu {
  std::vector<std::size_t> p;
  explicit Dsu(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  std::size_t find(std::size_t a) { return p[a] == a ? a : p[a] = find(p[a]); }
  void join(std::size_t a, std::size_t b) { p[find(a)] = find(b); }
};

/// The linear part of an element as the model gives it (its law's, when it has one).
template <class E>
LinearPart linear_part(const E& e) {
  return e.law ? e.law->linear() : LinearPart{e.stiffness, e.damping};
}

}  // namespace

std::size_t Model::rotor_index(const std::string& n) const {
  for (std::size_t i = 0; i < rotors.size(); ++i)
    if (rotors[i].name == n) return i;
  std::vector<std::string> names;
  for (const Rotor& r : rotors) names.push_back(r.name);
  throw InputError("no rotor named '" + n + "'" + did_you_mean(n, names));
}

const char* Element::kind_name() const {
  switch (kind) {
    case Kind::Shaft: return "shaft";
    case Kind::Mesh: return "mesh";
    case Kind::Ground: return "ground";
  }
  return "element";
}

std::string Element::label() const { return std::string(kind_name()) + " '" + name + "'"; }

namespace {

Element make_element(Element::Kind kind, const std::string& name, std::size_t i, Eigen::Index n, double k, double c,
                     const LawPtr& law, std::size_t reference_rotor) {
  Element e;
  e.kind = kind;
  e.name = name;
  e.index = i;
  e.g = Eigen::VectorXd::Zero(n);
  e.law = law ? law : std::make_shared<LinearLaw>(k, c);
  const LinearPart lin = e.law->linear();
  e.stiffness = lin.stiffness;
  e.damping = lin.damping;
  e.reference_rotor = reference_rotor;
  return e;
}

}  // namespace

namespace {

// The elements with their own laws, as the file gives them.
std::vector<Element> given_elements(const Model& m) {
  const Eigen::Index n = ix(m.dofs());
  std::vector<Element> out;
  for (std::size_t i = 0; i < m.shafts.size(); ++i) {
    const Shaft& s = m.shafts[i];
    Element e = make_element(Element::Kind::Shaft, s.name, i, n, s.stiffness, s.damping, s.law, s.from);
    e.g[ix(s.from)] += 1.0;
    e.g[ix(s.to)] -= 1.0;
    out.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < m.meshes.size(); ++i) {
    const Mesh& g = m.meshes[i];
    Element e = make_element(Element::Kind::Mesh, g.name, i, n, g.stiffness, g.damping, g.law, g.pinion);
    e.g[ix(g.pinion)] += g.base_radius_pinion;
    e.g[ix(g.wheel)] -= g.base_radius_wheel;
    out.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < m.grounds.size(); ++i) {
    const Ground& g = m.grounds[i];
    Element e = make_element(Element::Kind::Ground, g.name, i, n, g.stiffness, g.damping, g.law, g.rotor);
    e.g[ix(g.rotor)] = 1.0;
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

std::vector<Element> elements(const Model& m) {
  std::vector<Element> out = given_elements(m);
  if (!m.damping_model) return out;
  // validate() refuses nonlinear laws under a model-level damping model: every law is linear here.
  for (Element& e : out) {
    e.damping = m.damping_model->element_damping(e.stiffness, e.damping, e.kind_name(), e.name);
    e.loss_factor = m.damping_model->element_loss_factor(e.kind_name(), e.name);
    e.law = std::make_shared<LinearLaw>(e.stiffness, e.damping);
  }
  return out;
}

Matrices assemble(const Model& m) {
  const Eigen::Index n = ix(m.dofs());
  Matrices r{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd()};
  for (std::size_t i = 0; i < m.rotors.size(); ++i) r.M(ix(i), ix(i)) = m.rotors[i].inertia;
  const std::vector<Element> given = given_elements(m);
  Eigen::Index stiff = 0;
  for (const Element& e : given) {
    r.K.noalias() += e.stiffness * e.g * e.g.transpose();
    r.C.noalias() += e.damping * e.g * e.g.transpose();
    stiff += e.stiffness > 0.0 ? 1 : 0;
  }
  r.Kf.resize(stiff, n);
  stiff = 0;
  for (const Element& e : given)
    if (e.stiffness > 0.0) r.Kf.row(stiff++) = std::sqrt(e.stiffness) * e.g.transpose();
  if (m.damping_model && m.damping_model->element_dampers_only()) {
    r.C.setZero();
    for (const Element& e : elements(m)) r.C.noalias() += e.damping * e.g * e.g.transpose();
  } else if (m.damping_model) {
    r.C = m.damping_model->damping_matrix(r);
    if (r.C.rows() != n || r.C.cols() != n || !r.C.allFinite())
      throw InputError("damping model '" + m.damping_model->name() + "' returned a " + std::to_string(r.C.rows()) + "x" +
                       std::to_string(r.C.cols()) + " or non-finite matrix for " + std::to_string(n) + " rotors");
  }
  return r;
}

void validate(const Model& m) {
  const std::size_t n = m.dofs();
  require(n > 0, "the model has no [[rotor]]");
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  for (const Rotor& r : m.rotors)
    require(finite_pos(r.inertia), "rotor '" + r.name + "': inertia = " + num(r.inertia) + " must be finite and > 0");
  for (const Shaft& s : m.shafts) {
    require(s.from < n && s.to < n, "shaft '" + s.name + "': rotor index out of range");
    require(s.from != s.to, "shaft '" + s.name + "' connects rotor '" + m.rotors[s.from].name + "' to itself");
    const LinearPart lin = linear_part(s);
    require(finite_pos(lin.stiffness), "shaft '" + s.name + "': stiffness = " + num(lin.stiffness) + " must be finite and > 0");
    require(finite_nonneg(lin.damping), "shaft '" + s.name + "': damping = " + num(lin.damping) + " must be finite and >= 0");
  }
  for (const Mesh& g : m.meshes) {
    require(g.pinion < n && g.wheel < n, "mesh '" + g.name + "': rotor index out of range");
    require(g.pinion != g.wheel, "mesh '" + g.name + "' meshes rotor '" + m.rotors[g.pinion].name + "' with itself");
    require(finite_pos(g.base_radius_pinion), "mesh '" + g.name + "': base_radius_pinion = " + num(g.base_radius_pinion) + " must be finite and > 0");
    require(finite_pos(g.base_radius_wheel), "mesh '" + g.name + "': base_radius_wheel = " + num(g.base_radius_wheel) + " must be finite and > 0");
    const LinearPart lin = linear_part(g);
    require(finite_pos(lin.stiffness), "mesh '" + g.name + "': stiffness = " + num(lin.stiffness) + " must be finite and > 0");
    require(finite_nonneg(lin.damping), "mesh '" + g.name + "': damping = " + num(lin.damping) + " must be finite and >= 0");
  }
  for (const Ground& g : m.grounds) {
    require(g.rotor < n, "ground '" + g.name + "': rotor index out of range");
    const LinearPart lin = linear_part(g);
    require(finite_nonneg(lin.stiffness), "ground '" + g.name + "': stiffness = " + num(lin.stiffness) + " must be finite and >= 0");
    require(finite_nonneg(lin.damping), "ground '" + g.name + "': damping = " + num(lin.damping) + " must be finite and >= 0");
    require(lin.stiffness > 0.0 || lin.damping > 0.0, "ground '" + g.name + "': stiffness and damping are both 0");
  }
  for (const TorqueLoad& t : m.torques) require(t.rotor < n, "torque: rotor index out of range");

  // Connectivity: rotors joined by shafts and meshes; grounded rotors joined through the frame.
  Dsu d(n + 1);
  for (const Shaft& s : m.shafts) d.join(s.from, s.to);
  for (const Mesh& g : m.meshes) d.join(g.pinion, g.wheel);
  for (const Ground& g : m.grounds) d.join(g.rotor, n);
  const std::size_t root = d.find(0);
  std::string lost;
  std::size_t lost_count = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (d.find(i) != root) {
      lost += (lost.empty() ? "'" : ", '") + m.rotors[i].name + "'";
      ++lost_count;
    }
  require(lost.empty(), std::string(lost_count == 1 ? "rotor " : "rotors ") + lost +
                            (lost_count == 1 ? " is" : " are") + " not connected to rotor '" + m.rotors[0].name +
                            "' by any shaft, mesh or ground");
  if (m.damping_model)
    for (const Element& e : given_elements(m))
      require(e.law->is_linear(), "damping.model = \"" + m.damping_model->name() + "\": " + e.label() + " has the law '" +
                                      e.law->name() + "'; nonlinear elements keep their element dampers (damping.model = \"elements\")");
}

double shaft_damping_from_ratio(double ratio, double k, double ja, double jb) {
  return 2.0 * ratio * std::sqrt(k / (1.0 / ja + 1.0 / jb));
}

double mesh_damping_from_ratio(double ratio, double k, double rbp, double jp, double rbw, double jw) {
  return 2.0 * ratio * std::sqrt(k / (rbp * rbp / jp + rbw * rbw / jw));
}

double acta2022_mesh_stiffness(double d1, double i, double at, double atp, double beta, double e1, double nu1,
                               double e2, double nu2) {
  // The paper's formula in its own units: d1 in mm, E in MPa (N/mm²) → N/mm.
  const double d1_mm = d1 * 1e3;
  const double e1_mpa = e1 * 1e-6, e2_mpa = e2 * 1e-6;
  const double root = std::sqrt(i * d1_mm * std::cos(at) * std::tan(atp) / (2.0 * (1.0 + i) * std::cos(beta)));
  const double ka_n_per_mm = 4.0 / 3.0 * root / ((1.0 - nu1 * nu1) / e1_mpa + (1.0 - nu2 * nu2) / e2_mpa);
  return ka_n_per_mm * 1e3;  // N/m
}

}  // namespace geardyn
