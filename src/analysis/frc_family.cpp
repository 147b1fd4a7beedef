// The model family of a frequency-response curve (analysis/frc_family.hpp).
#include "analysis/frc_family.hpp"

#include <cmath>

#include "geardyn/error.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/periodic.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn::detail {
namespace {

constexpr std::size_t kCached = 8;

// R = diag(Ψ_to⁻¹ Ψ_from) on both halves of x; empty when the bases are equal.
Eigen::MatrixXd basis_change(const Coordinates& from, const Coordinates& to) {
  if (from.Psi.rows() == to.Psi.rows() && from.Psi == to.Psi) return {};
  const Eigen::MatrixXd r = Eigen::PartialPivLU<Eigen::MatrixXd>(to.Psi).solve(from.Psi);
  const Eigen::Index n = r.rows();
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  R.topLeftCorner(n, n) = r;
  R.bottomRightCorner(n, n) = r;
  return R;
}

}  // namespace

Family::Family(std::string text, std::string path, std::vector<Override> base, FrcParameter p, bool differences)
    : text_(std::move(text)), path_(std::move(path)), base_(std::move(base)), p_(std::move(p)), differences_(differences) {
  ref_ = build(p_.from);
  check_commensurate();
}

std::unique_ptr<Family::Member> Family::build(double lambda) const {
  auto m = std::make_unique<Member>();
  m->lambda = lambda;
  std::vector<Override> o = base_;
  o.emplace_back(p_.key, value_with_unit(lambda, p_.unit), "--param");
  m->model = hysteretic_at_excitation(load_model_string(text_, path_, o));
  m->co = Coordinates::from_model(m->model);
  m->period = excitation_period(m->model, m->co);
  m->map = std::make_unique<ShootingMap>(m->model, m->co, m->period, differences_);
  if (ref_) {
    if (m->map->idx() != ref_->map->idx())
      throw InputError("frc: " + p_.key + " = " + value_with_unit(lambda, p_.unit) +
                       " changes the network's rigid-body modes: a curve needs the same periodic state throughout");
    const Eigen::MatrixXd R = basis_change(ref_->co, m->co);
    if (R.size()) {
      const auto& idx = m->map->idx();
      const auto N = static_cast<Eigen::Index>(idx.size());
      m->Q.resize(N, N);
      for (Eigen::Index i = 0; i < N; ++i)
        for (Eigen::Index j = 0; j < N; ++j) m->Q(i, j) = R(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(j)]);
      m->Qlu.compute(m->Q);
    }
  }
  return m;
}

// Every excitation part's period must scale alike between two values of λ.
void Family::check_commensurate() {
  const double mid = p_.from + 0.3819660112501051 * (p_.to - p_.from);  // not a rational point
  std::vector<Override> o = base_;
  o.emplace_back(p_.key, value_with_unit(mid, p_.unit), "--param");
  auto other = std::make_unique<Member>();
  other->model = load_model_string(text_, path_, o);
  other->co = Coordinates::from_model(other->model);
  const std::vector<ExcitationPart> a = excitation_parts(ref_->model, ref_->co), b = excitation_parts(other->model, other->co);
  if (a.size() != b.size())
    throw InputError("frc: " + p_.key + " changes which parts of the excitation repeat; the curve needs the same excitation throughout");
  for (std::size_t i = 1; i < a.size(); ++i) {
    const double r0 = b[0].period / a[0].period, ri = b[i].period / a[i].period;
    if (std::abs(ri - r0) > 1e-9 * r0) {
      const bool first_moves = std::abs(r0 - 1.0) > 1e-12;
      const ExcitationPart& moving = first_moves ? a[0] : a[i];
      const ExcitationPart& fixed = first_moves ? a[i] : a[0];
      throw InputError("frc: sweeping " + p_.key + " moves " + moving.what + " but not " + fixed.what +
                       ": the excitation would not stay commensurate; sweep a value both follow (e.g. the mesh_frequency of a "
                       "frequency-phase law with its transmission error) or remove one");
    }
  }
}

Family::Member& Family::at(double lambda) {
  if (lambda == ref_->lambda) return *ref_;
  for (auto& m : cache_)
    if (m->lambda == lambda) return *m;
  cache_.push_front(build(lambda));
  if (cache_.size() > kCached) cache_.pop_back();
  return *cache_.front();
}

bool Family::is_rate(Eigen::Index i) const {
  return ref_->map->idx()[static_cast<std::size_t>(i)] >= static_cast<Eigen::Index>(ref_->co.n);
}

Eigen::VectorXd Family::state(const Eigen::VectorXd& u, double lambda) {
  Member& m = at(lambda);
  const Eigen::VectorXd y = m.Q.size() ? Eigen::VectorXd(m.Q * u) : u;
  return m.map->state(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * m.co.n)), y);
}

Eigen::VectorXd Family::u_of(const Eigen::VectorXd& x, double lambda) {
  Member& m = at(lambda);
  const Eigen::VectorXd y = m.map->y_of(x);
  return m.Q.size() ? Eigen::VectorXd(m.Qlu.solve(y)) : y;
}

Eigen::VectorXd Family::transfer(const Eigen::VectorXd& x, double from, double to) {
  const Coordinates a = at(from).co;  // a copy: looking up `to` may evict `from` from the cache
  const Eigen::MatrixXd R = basis_change(a, at(to).co);
  return R.size() ? Eigen::VectorXd(R * x) : x;
}

Eigen::VectorXd Family::F(const Eigen::VectorXd& u, double lambda, Eigen::MatrixXd* Fu, Eigen::MatrixXd* M) {
  Member& m = at(lambda);
  const Eigen::VectorXd y = m.Q.size() ? Eigen::VectorXd(m.Q * u) : u;
  const Eigen::VectorXd base = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * m.co.n));
  Eigen::VectorXd Py;
  if (Fu || M) {
    Eigen::MatrixXd Mm;
    Py = m.map->P(base, y, Mm);
    if (Fu) {
      *Fu = m.Q.size() ? Eigen::MatrixXd(m.Qlu.solve(Mm * m.Q)) : Mm;
      Fu->diagonal().array() -= 1.0;
    }
    if (M) *M = Mm;
  } else {
    Py = m.map->P(base, y);
  }
  return (m.Q.size() ? Eigen::VectorXd(m.Qlu.solve(Py)) : Py) - u;
}

Eigen::VectorXd Family::F_lambda(const Eigen::VectorXd& u, double lambda) {
  // Central, or one-sided at a bound of the range (which may be a limit of the model's values:
  // a damping of 0, a contact ratio of 2).
  const double h = 1e-6 * std::abs(p_.to - p_.from);
  const double lo = std::min(p_.from, p_.to), hi = std::max(p_.from, p_.to);
  if (lambda + h > hi) return (F(u, lambda) - F(u, lambda - h)) / h;
  if (lambda - h < lo) return (F(u, lambda + h) - F(u, lambda)) / h;
  return (F(u, lambda + h) - F(u, lambda - h)) / (2.0 * h);
}

}  // namespace geardyn::detail
