// geardyn — damping models (see damping.hpp).
#include "geardyn/damping.hpp"

#include <cmath>
#include <sstream>
#include <tuple>

#include "geardyn/error.hpp"
#include "geardyn/modal.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

using Eigen::Index;

std::string num6(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

template <class T>
std::string list(const std::vector<T>& v) {
  std::string out;
  for (const T& x : v) out += (out.empty() ? "" : ", ") + num6(static_cast<double>(x));
  return "[" + out + "]";
}

// The elastic modes' columns of Φ and their ω.
struct Elastic {
  Eigen::MatrixXd Phi;  ///< n × elastic
  Eigen::VectorXd omega;
};

Elastic elastic_part(const ModalBasis& b) {
  Elastic e;
  std::vector<Index> cols;
  for (std::size_t j = 0; j < b.rigid.size(); ++j)
    if (!b.rigid[j]) cols.push_back(static_cast<Index>(j));
  e.Phi.resize(b.Phi.rows(), static_cast<Index>(cols.size()));
  e.omega.resize(static_cast<Index>(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k) {
    e.Phi.col(static_cast<Index>(k)) = b.Phi.col(cols[k]);
    e.omega[static_cast<Index>(k)] = b.omega_rad_s[cols[k]];
  }
  return e;
}

// M Φ_e diag(d) Φ_eᵀ M: a damping matrix that is diagonal, d (1/s), on the elastic modes and zero on
// the rigid ones.
Eigen::MatrixXd on_elastic_modes(const Eigen::MatrixXd& M, const Elastic& e, const Eigen::VectorXd& d) {
  const Eigen::MatrixXd MP = M * e.Phi;
  const Eigen::MatrixXd C = MP * d.asDiagonal() * MP.transpose();
  return 0.5 * (C + C.transpose());
}

[[noreturn]] void fail(const DampingSpec& s, const std::string& key, const std::string& value, const std::string& what) {
  const auto it = s.key_source.find(key);
  throw InputError((it != s.key_source.end() ? it->second : s.source) + ": damping." + key + " = " + value + ": " + what);
}

// The spec with a fitted Rayleigh model's α, β solved on the model's own elements.
DampingSpec resolved(DampingSpec s, const Model& m) {
  const bool modal = s.kind == DampingKind::Modal;
  const bool rayleigh_default = s.kind == DampingKind::Rayleigh && s.fit_modes.empty() && !s.given_coefficients;
  if (!modal && (s.kind != DampingKind::Rayleigh || (s.fit_modes.empty() && !rayleigh_default))) return s;
  Model given = m;
  given.damping_model = nullptr;
  const Matrices mats = assemble(given);
  const ModalBasis b = undamped_modes(mats, s.source);
  const Index n = static_cast<Index>(b.rigid.size());
  std::vector<int> lowest;  // the two lowest elastic modes, 1-based
  for (Index j = 0; j < n && lowest.size() < 2; ++j)
    if (!b.rigid[static_cast<std::size_t>(j)]) lowest.push_back(static_cast<int>(j + 1));
  auto element_ratio = [&](int j) {
    const Eigen::VectorXd phi = b.Phi.col(j - 1);
    return phi.dot(mats.C * phi) / (2.0 * b.omega_rad_s[j - 1]);
  };
  if (modal) {
    const std::size_t ne = b.rigid.size() - b.rigid_count;
    if (s.ratios.empty()) {  // the mean of the element dampers' ratios of the two lowest elastic modes
      double sum = 0.0;
      for (int j : lowest) sum += element_ratio(j);
      s.ratios = {lowest.empty() ? 0.0 : sum / static_cast<double>(lowest.size())};
      s.defaulted = true;
    }
    if (s.ratios.size() != 1 && s.ratios.size() != ne)
      fail(s, "ratios", list(s.ratios), std::to_string(s.ratios.size()) + " ratios for " + std::to_string(ne) +
                                            " elastic modes (give one for all, or one per elastic mode)");
    return s;
  }
  if (rayleigh_default) {
    if (lowest.size() < 2)
      fail(s, "model", "\"rayleigh\"", "a Rayleigh fit needs two elastic modes (the model has " + std::to_string(lowest.size()) +
                                           "): give alpha and beta");
    s.fit_modes = lowest;
    s.defaulted = true;
  }
  const std::string modes = list(s.fit_modes);
  std::vector<double> omega, ratios;
  for (std::size_t i = 0; i < s.fit_modes.size(); ++i) {
    const int j = s.fit_modes[i];
    if (j < 1 || j > n) fail(s, "fit_modes", modes, "mode " + std::to_string(j) + " is not one of the model's modes 1.." + std::to_string(n));
    if (b.rigid[static_cast<std::size_t>(j - 1)]) fail(s, "fit_modes", modes, "mode " + std::to_string(j) + " is a rigid-body mode (no ratio to fit)");
    for (std::size_t k = 0; k < i; ++k)
      if (s.fit_modes[k] == j) fail(s, "fit_modes", modes, "mode " + std::to_string(j) + " is listed twice");
    omega.push_back(b.omega_rad_s[j - 1]);
  }
  if (s.ratios.empty()) {  // the element dampers' modal ratios of those modes
    for (int j : s.fit_modes) ratios.push_back(element_ratio(j));
  } else {
    if (s.ratios.size() != s.fit_modes.size())
      fail(s, "ratios", list(s.ratios), std::to_string(s.ratios.size()) + " ratios for " + std::to_string(s.fit_modes.size()) + " fit_modes");
    ratios = s.ratios;
  }
  std::tie(s.alpha, s.beta) = rayleigh_fit(omega, ratios, s.source + ": damping.fit_modes = " + modes);
  for (Index j = 0; j < n; ++j) {
    if (b.rigid[static_cast<std::size_t>(j)]) continue;
    const double w = b.omega_rad_s[j], z = s.alpha / (2.0 * w) + s.beta * w / 2.0;
    if (!(z >= 0.0))
      fail(s, s.defaulted ? "model" : "fit_modes", s.defaulted ? "\"rayleigh\"" : modes,
           std::string(s.defaulted ? "the default fit to the element dampers' ratios of modes " + modes : "the fit") + " (alpha = " +
               num6(s.alpha) + " 1/s, beta = " + num6(s.beta) + " s) gives mode " + std::to_string(j + 1) +
               " the negative damping ratio " + num6(z) + (s.defaulted ? "; give alpha and beta, or fit_modes" : ""));
  }
  return s;
}

class SpecDamping final : public DampingModel {
 public:
  explicit SpecDamping(DampingSpec s) : spec_(std::move(s)) {}
  const DampingSpec& spec() const { return spec_; }
  std::string name() const override { return damping_kind_name(spec_.kind); }
  std::string describe() const override;
  Eigen::MatrixXd damping_matrix(const Matrices& given) const override;
  double element_damping(double k, double c, const std::string& kind, const std::string& name) const override;
  double element_loss_factor(const std::string& kind, const std::string& name) const override;
  bool element_dampers_only() const override { return spec_.kind == DampingKind::Hysteretic; }
  bool damps_rigid_modes() const override { return false; }
  bool diagonal_in_modes() const override {
    return spec_.kind == DampingKind::Rayleigh || spec_.kind == DampingKind::Modal || spec_.kind == DampingKind::Classical;
  }
  std::string time_domain_problem() const override;

 private:
  DampingSpec spec_;
};

std::string SpecDamping::describe() const {
  const DampingSpec& s = spec_;
  switch (s.kind) {
    case DampingKind::Elements: return "elements: the element dampers";
    case DampingKind::Rayleigh: {
      std::string d = "rayleigh: alpha = " + num6(s.alpha) + " 1/s (on the elastic modes), beta = " + num6(s.beta) + " s";
      if (!s.fit_modes.empty())
        d += ", fitted to the " + (s.ratios.empty() ? std::string("element dampers' ratios") : "ratios " + list(s.ratios)) +
             " of modes " + list(s.fit_modes);
      return d;
    }
    case DampingKind::Modal:
      return "modal: damping ratio " + (s.ratios.size() == 1 ? num6(s.ratios[0]) + " on every elastic mode" : list(s.ratios) + " of the elastic modes") +
             (s.defaulted ? " (the mean of the element dampers' ratios of the two lowest elastic modes)" : "");
    case DampingKind::Classical: return "classical: the element dampers' modal damping with the modal coupling dropped";
    case DampingKind::Hysteretic: {
      std::string d = "hysteretic: loss factor " + num6(s.eta);
      for (const auto& [key, eta] : s.element_eta) d += ", " + key.first + " " + key.second + " " + num6(eta);
      d += s.equivalent_at_hz > 0.0 ? "; time domain: equivalent viscous dampers eta*k/omega at " + num6(s.equivalent_at_hz) + " Hz"
                                    : "; frequency domain only (no damping.equivalent_at)";
      return d;
    }
  }
  return name();
}

Eigen::MatrixXd SpecDamping::damping_matrix(const Matrices& given) const {
  const Eigen::MatrixXd &M = given.M, &K = given.K, &C_el = given.C;
  const Index n = M.rows();
  if (spec_.kind == DampingKind::Elements) return C_el;
  const ModalBasis b = undamped_modes(given, spec_.source);
  const Elastic e = elastic_part(b);
  const Index ne = e.omega.size();
  switch (spec_.kind) {
    case DampingKind::Rayleigh:
      return on_elastic_modes(M, e, Eigen::VectorXd::Constant(ne, spec_.alpha)) + spec_.beta * K;
    case DampingKind::Modal: {
      if (spec_.ratios.size() != 1 && spec_.ratios.size() != static_cast<std::size_t>(ne))
        fail(spec_, "ratios", list(spec_.ratios), std::to_string(spec_.ratios.size()) + " ratios for " + std::to_string(ne) + " elastic modes");
      Eigen::VectorXd d(ne);
      for (Index j = 0; j < ne; ++j) d[j] = 2.0 * spec_.ratios[spec_.ratios.size() == 1 ? 0 : static_cast<std::size_t>(j)] * e.omega[j];
      return on_elastic_modes(M, e, d);
    }
    case DampingKind::Classical: {
      Eigen::VectorXd d(n);
      for (Index j = 0; j < n; ++j) d[j] = b.Phi.col(j).dot(C_el * b.Phi.col(j));
      const Eigen::MatrixXd MP = M * b.Phi;
      const Eigen::MatrixXd C = MP * d.asDiagonal() * MP.transpose();
      return 0.5 * (C + C.transpose());
    }
    default: return C_el;  // hysteretic: assemble() sums the equivalent dampers (element_dampers_only)
  }
}

double SpecDamping::element_damping(double k, double c, const std::string& kind, const std::string& name) const {
  switch (spec_.kind) {
    case DampingKind::Elements:
    case DampingKind::Classical: return c;
    case DampingKind::Rayleigh: return spec_.beta * k;
    case DampingKind::Modal: return 0.0;
    case DampingKind::Hysteretic:
      return spec_.equivalent_at_hz > 0.0 ? element_loss_factor(kind, name) * k / (2.0 * kPi * spec_.equivalent_at_hz) : 0.0;
  }
  return c;
}

double SpecDamping::element_loss_factor(const std::string& kind, const std::string& name) const {
  if (spec_.kind != DampingKind::Hysteretic) return 0.0;
  const auto it = spec_.element_eta.find({kind, name});
  return it != spec_.element_eta.end() ? it->second : spec_.eta;
}

std::string SpecDamping::time_domain_problem() const {
  if (spec_.kind == DampingKind::Hysteretic && !(spec_.equivalent_at_hz > 0.0))
    return "damping.equivalent_at is missing: hysteretic damping runs in the time domain as the equivalent viscous "
           "dampers c = eta*k/omega at a stated frequency (e.g. --set damping.equivalent_at=\"8316 Hz\")";
  return "";
}

}  // namespace

const std::vector<std::pair<std::string, DampingKind>>& damping_kinds() {
  static const std::vector<std::pair<std::string, DampingKind>> kinds{
      {"elements", DampingKind::Elements}, {"rayleigh", DampingKind::Rayleigh},     {"modal", DampingKind::Modal},
      {"classical", DampingKind::Classical}, {"hysteretic", DampingKind::Hysteretic}};
  return kinds;
}

std::string damping_kind_name(DampingKind k) {
  for (const auto& [name, kind] : damping_kinds())
    if (kind == k) return name;
  return "?";
}

std::pair<double, double> rayleigh_fit(const std::vector<double>& omega, const std::vector<double>& ratios, const std::string& where) {
  if (omega.size() < 2 || omega.size() != ratios.size())
    throw InputError(where + ": a Rayleigh fit needs at least two modes with a ratio each");
  // ζ_j = α/(2ω_j) + β ω_j/2: rows [1/(2ω_j), ω_j/2]; two rows solve it, more are least squares.
  Eigen::MatrixXd A(static_cast<Index>(omega.size()), 2);
  Eigen::VectorXd z(A.rows());
  for (std::size_t j = 0; j < omega.size(); ++j) {
    A(static_cast<Index>(j), 0) = 1.0 / (2.0 * omega[j]);
    A(static_cast<Index>(j), 1) = omega[j] / 2.0;
    z[static_cast<Index>(j)] = ratios[j];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 2) throw InputError(where + ": the fit modes have the same frequency (alpha and beta cannot be told apart)");
  const Eigen::Vector2d ab = qr.solve(z);
  return {ab[0], ab[1]};
}

std::shared_ptr<const DampingModel> make_damping_model(const DampingSpec& spec, const Model& m) {
  if (spec.kind == DampingKind::Elements) return nullptr;
  for (double r : spec.ratios)
    if (!(std::isfinite(r) && r >= 0.0)) fail(spec, "ratios", list(spec.ratios), "ratios must be finite and >= 0");
  return std::make_shared<SpecDamping>(resolved(spec, m));
}

DampingSpec damping_spec(const Model& m) {
  if (const auto* s = dynamic_cast<const SpecDamping*>(m.damping_model.get())) return s->spec();
  return {};
}

Model with_equivalent_frequency(const Model& m, double f_hz) {
  DampingSpec s = damping_spec(m);
  if (s.kind != DampingKind::Hysteretic) return m;
  s.equivalent_at_hz = f_hz;
  Model out = m;
  out.damping_model = make_damping_model(s, m);
  return out;
}

void require_time_domain_damping(const Model& m) {
  if (!m.damping_model) return;
  const std::string why = m.damping_model->time_domain_problem();
  if (!why.empty()) throw InputError((m.source.empty() ? std::string("model") : m.source) + ": " + why);
}

}  // namespace geardyn
