#include "geardyn/loads.hpp"

#include <algorithm>
#include <cmath>

#include "geardyn/units.hpp"

namespace geardyn {
namespace {


// Index of the last point with time ≤ t, or -1 if t is before the first point.
long last_at_or_before(const TimeSeries& p, double t) {
  auto it = std::upper_bound(p.begin(), p.end(), t,
                             [](double x, const std::pair<double, double>& q) { return x < q.first; });
  return static_cast<long>(it - p.begin()) - 1;
}

}  // namespace

LoadSet::LoadSet(const Model& m) : n_(m.dofs()), constant_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.dofs()))) {
  for (const TorqueLoad& l : m.torques) {
    constant_[static_cast<Eigen::Index>(l.rotor)] += l.value;
    if (!l.schedule.empty()) piecewise_.push_back({l.rotor, false, l.schedule});
    if (!l.ramp.empty()) piecewise_.push_back({l.rotor, true, l.ramp});
    if (l.amplitude != 0.0) harmonics_.push_back({l.rotor, l.amplitude, kTwoPi * l.frequency_hz, l.phase});
  }
}

void LoadSet::polynomial(double t, double* value, double* slope) const {
  for (std::size_t i = 0; i < n_; ++i) {
    value[i] = constant_[static_cast<Eigen::Index>(i)];
    slope[i] = 0.0;
  }
  for (const Piecewise& p : piecewise_) {
    const long k = last_at_or_before(p.points, t);
    if (k < 0) continue;
    const auto& a = p.points[static_cast<std::size_t>(k)];
    if (!p.linear || static_cast<std::size_t>(k) + 1 == p.points.size()) {
      value[p.rotor] += a.second;
      continue;
    }
    const auto& b = p.points[static_cast<std::size_t>(k) + 1];
    const double s = (b.second - a.second) / (b.first - a.first);
    value[p.rotor] += a.second + s * (t - a.first);
    slope[p.rotor] += s;
  }
}

void LoadSet::evaluate(double t, double* u) const {
  for (std::size_t i = 0; i < n_; ++i) u[i] = constant_[static_cast<Eigen::Index>(i)];
  for (const Piecewise& p : piecewise_) {
    const long k = last_at_or_before(p.points, t);
    if (k < 0) continue;
    const auto& a = p.points[static_cast<std::size_t>(k)];
    if (!p.linear || static_cast<std::size_t>(k) + 1 == p.points.size()) {
      u[p.rotor] += a.second;
    } else {
      const auto& b = p.points[static_cast<std::size_t>(k) + 1];
      u[p.rotor] += a.second + (b.second - a.second) * (t - a.first) / (b.first - a.first);
    }
  }
  for (const Harmonic& h : harmonics_) u[h.rotor] += h.amplitude * std::sin(h.omega * t + h.phase);
}

Eigen::VectorXd LoadSet::evaluate(double t) const {
  Eigen::VectorXd u(static_cast<Eigen::Index>(n_));
  evaluate(t, u.data());
  return u;
}

void LoadSet::derivative(double t, double* du) const {
  // The slopes of polynomial() without its values (no scratch: this runs once per output sample).
  for (std::size_t i = 0; i < n_; ++i) du[i] = 0.0;
  for (const Piecewise& p : piecewise_) {
    if (!p.linear) continue;  // a schedule is piecewise constant
    const long k = last_at_or_before(p.points, t);
    if (k < 0 || static_cast<std::size_t>(k) + 1 == p.points.size()) continue;
    const auto& a = p.points[static_cast<std::size_t>(k)];
    const auto& b = p.points[static_cast<std::size_t>(k) + 1];
    du[p.rotor] += (b.second - a.second) / (b.first - a.first);
  }
  for (const Harmonic& h : harmonics_) du[h.rotor] += h.amplitude * h.omega * std::cos(h.omega * t + h.phase);
}

std::vector<double> LoadSet::breakpoints(double t_end) const {
  std::vector<double> b;
  for (const Piecewise& p : piecewise_) {
    for (std::size_t k = 0; k < p.points.size(); ++k) {
      const double t = p.points[k].first;
      if (!(t > 0.0 && t < t_end)) continue;
      if (!p.linear) {
        const double before = k == 0 ? 0.0 : p.points[k - 1].second;
        if (p.points[k].second != before) b.push_back(t);
      } else {
        b.push_back(t);  // a ramp's slope (or value, at the first point) changes here
      }
    }
  }
  std::sort(b.begin(), b.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return b;
}

}  // namespace geardyn
