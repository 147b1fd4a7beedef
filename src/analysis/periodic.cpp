// geardyn — periodic orbits by shooting (see periodic.hpp for the method).
#include "geardyn/periodic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "geardyn/damping.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/units.hpp"

#include "analysis/shooting.hpp"

namespace geardyn {
namespace {

/// The common period is searched among the first kMaxCycles multiples of the slowest period.
constexpr int kMaxCycles = 10000;
/// A ratio within this (relative) of an integer counts as one.
constexpr double kCommensurate = 1e-9;

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

std::vector<ExcitationPart> excitation_parts(const Model& m, const Coordinates& co) {
  const LoadSet loads(m);
  const std::vector<double> bps = loads.breakpoints(std::numeric_limits<double>::max());
  if (!bps.empty())
    throw InputError("periodic: the torque schedule changes at t = " + g(bps.front()) +
                     " s: a steady state needs a periodic excitation (constant and harmonic torques only)");
  Eigen::VectorXd value(static_cast<Eigen::Index>(m.rotors.size())), slope(value.size());
  loads.polynomial(0.0, value.data(), slope.data());
  for (Eigen::Index r = 0; r < slope.size(); ++r)
    if (slope[r] != 0.0)
      throw InputError("periodic: the torque on " + m.rotors[static_cast<std::size_t>(r)].name + " ramps (" +
                       g(slope[r]) + " N*m/s): a steady state needs a periodic excitation");
  std::vector<ExcitationPart> parts;
  for (const Harmonic& h : loads.harmonics())
    if (h.omega > 0.0 && h.amplitude != 0.0)
      parts.push_back({"the harmonic torque on " + m.rotors[h.rotor].name + " (" + g(h.omega / kTwoPi) + " Hz)",
                       kTwoPi / h.omega});
  for (const Element& e : co.elems) {
    const double T = e.law->time_period();
    if (T < 0.0)
      throw InputError("periodic: " + e.label() + " is phased by a rotor angle (mesh_phase = \"angle\"): its period " +
                       "is not a time; use mesh_phase = \"frequency\" with mesh_frequency");
    if (T > 0.0) parts.push_back({e.label() + " (" + g(1.0 / T) + " Hz)", T});
  }
  return parts;
}

namespace {

bool whole_multiple(double T, double Ti) {
  const double r = T / Ti;
  return std::abs(r - std::round(r)) <= kCommensurate * r && std::round(r) >= 1.0;
}

}  // namespace

const char* regime_name(ImpactRegime r) {
  switch (r) {
    case ImpactRegime::None: return "none";
    case ImpactRegime::SingleSided: return "single_sided";
    case ImpactRegime::DoubleSided: return "double_sided";
  }
  return "?";
}

double excitation_period(const Model& m, const Coordinates& co) {
  const std::vector<ExcitationPart> parts = excitation_parts(m, co);
  if (parts.empty())
    throw InputError("periodic: nothing in the model is periodic in time (no harmonic torque, no frequency-phase mesh "
                     "law): there is no period to look for");
  double slowest = 0.0;
  for (const ExcitationPart& p : parts) slowest = std::max(slowest, p.period);
  for (int k = 1; k <= kMaxCycles; ++k) {
    const double T = slowest * k;
    if (std::all_of(parts.begin(), parts.end(), [&](const ExcitationPart& p) { return whole_multiple(T, p.period); }))
      return T;
  }
  std::string list;
  for (const ExcitationPart& p : parts) list += (list.empty() ? "" : ", ") + p.what;
  throw InputError("periodic: the excitation has no common period within " + std::to_string(kMaxCycles) +
                   " cycles of the slowest (" + list + "): give --period");
}

void check_period(const Model& m, const Coordinates& co, double period) {
  if (!(period > 0.0) || !std::isfinite(period))
    throw InputError("periodic: --period = " + g(period) + ": must be a positive time");
  for (const ExcitationPart& p : excitation_parts(m, co))
    if (!whole_multiple(period, p.period))
      throw InputError("periodic: --period = " + g(period) + " s is not a whole multiple of the period of " + p.what +
                       " (" + g(p.period) + " s)");
}

Eigen::VectorXd start_from_response(const Model& m, const Coordinates& co, const Response& r, double period,
                                    double* row_time) {
  if (r.rotors.size() != m.rotors.size())
    throw InputError("periodic: the start state has " + std::to_string(r.rotors.size()) + " rotors, the model " +
                     std::to_string(m.rotors.size()));
  for (std::size_t j = 0; j < m.rotors.size(); ++j)
    if (r.rotors[j] != m.rotors[j].name)
      throw InputError("periodic: the start state's rotor " + std::to_string(j + 1) + " is '" + r.rotors[j] +
                       "', the model's '" + m.rotors[j].name + "'");
  Eigen::Index best = -1;
  double off_best = 0.1;  // of a period
  for (Eigen::Index i = r.t.size() - 1; i >= 0; --i) {
    const double c = r.t[i] / period, off = std::abs(c - std::round(c));
    if (off < off_best - 1e-12) {
      best = i;
      off_best = off;
    }
    if (off_best < 1e-9 || r.t[i] < r.t[r.t.size() - 1] - 2.0 * period) break;  // the latest period is enough
  }
  if (best < 0)
    throw InputError("periodic: no row of the start state lies within a tenth of a period (" + g(period) +
                     " s) of a whole multiple of it");
  if (row_time) *row_time = r.t[best];
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(co.Psi);
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  Eigen::VectorXd x(2 * n);
  x.head(n) = lu.solve(Eigen::VectorXd(r.theta.row(best).transpose()));
  x.tail(n) = lu.solve(Eigen::VectorXd(r.omega.row(best).transpose()));
  return x;
}

Model hysteretic_at_excitation(const Model& m) {
  if (damping_spec(m).kind != DampingKind::Hysteretic) return m;
  return with_equivalent_frequency(m, 1.0 / excitation_period(m, Coordinates::from_model(m)));
}

double parse_periodic_period(const std::string& text) {
  try {
    return parse_quantity(text, Quantity::Time);
  } catch (const InputError& e) {
    throw InputError("--period = " + text + ": " + e.what());
  }
}

bool parse_periodic_monodromy(const std::string& name) {
  if (name != "solver" && name != "differences") throw InputError("--monodromy = " + name + ": must be 'solver' or 'differences'");
  return name == "differences";
}

PeriodicOrbit find_periodic(const Model& m, const Coordinates& co, const PeriodicOptions& o) {
  const DampingSpec spec = damping_spec(m);
  if (spec.kind == DampingKind::Hysteretic) {
    const double f = 1.0 / excitation_period(m, co);
    if (spec.equivalent_at_hz != f) {
      const Model h = with_equivalent_frequency(m, f);
      return find_periodic(h, Coordinates::from_model(h), o);
    }
  }
  if (o.subharmonic < 1) throw InputError("periodic: --subharmonic = " + std::to_string(o.subharmonic) + ": must be >= 1");
  if (o.max_iterations < 1 || !(o.tolerance > 0.0) || !(o.stability_tolerance >= 0.0) || o.samples < 2)
    throw InputError("periodic: bad shooting options (iterations >= 1, tolerance > 0, samples >= 2)");
  double T = o.period;
  if (T > 0.0) check_period(m, co, T);
  else T = excitation_period(m, co);
  T *= o.subharmonic;
  PeriodicOrbit orb;
  orb.period_s = T;
  orb.stability_tolerance = o.stability_tolerance;
  detail::ShootingMap map(m, co, T, o.finite_differences);
  orb.coordinates = map.idx();
  orb.solver = map.kind();
  orb.monodromy_method = map.monodromy_method();
  Eigen::VectorXd base = o.x0.size() ? o.x0 : co.initial_state(m);
  if (base.size() != static_cast<Eigen::Index>(2 * co.n)) throw InputError("periodic: the start state has the wrong length");
  if (!o.x0.size()) base = map.after(base, o.transient_periods);  // settle first
  Eigen::VectorXd y = map.y_of(base);
  // A floor for the residual's scale: the start's own size.
  const double floor = std::max(y.cwiseAbs().maxCoeff(), 1e-300);
  for (int it = 0;; ++it) {
    const double scale = std::max(y.cwiseAbs().maxCoeff(), floor);
    const Eigen::VectorXd r = map.P(base, y, orb.monodromy) - y;
    orb.residual = r.cwiseAbs().maxCoeff();
    if (orb.residual <= o.tolerance * scale) {
      orb.newton_iterations = it;
      break;
    }
    if (it == o.max_iterations)
      throw SolverError("periodic: Newton did not converge in " + std::to_string(it) + " iterations: residual " +
                        g(orb.residual) + " against " + g(o.tolerance * scale) + " (max |P(y) - y|)");
    const Eigen::MatrixXd J = orb.monodromy - Eigen::MatrixXd::Identity(y.size(), y.size());
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    if (!lu.isInvertible())
      throw SolverError("periodic: M - I is singular at iteration " + std::to_string(it) +
                        " (a multiplier at +1: a fold or a free motion); residual " + g(orb.residual));
    y -= lu.solve(r);
  }
  orb.x0 = map.state(base, y);
  describe_orbit(m, co, orb, o.samples);
  return orb;
}

void describe_orbit(const Model& m, const Coordinates& co, PeriodicOrbit& orb, int samples) {
  orb.multipliers.resize(0);
  if (orb.monodromy.size()) orb.multipliers = Eigen::EigenSolver<Eigen::MatrixXd>(orb.monodromy, false).eigenvalues();
  std::sort(orb.multipliers.data(), orb.multipliers.data() + orb.multipliers.size(),
            [](const std::complex<double>& a, const std::complex<double>& b) { return std::abs(a) > std::abs(b); });
  orb.max_abs_multiplier = orb.multipliers.size() ? std::abs(orb.multipliers[0]) : 0.0;
  orb.stable = orb.monodromy.size() && orb.max_abs_multiplier < 1.0 - orb.stability_tolerance;
  // The orbit's samples and peaks, from x0 over one orbit period.
  SimulationSettings s = m.simulation;
  s.t_end = orb.period_s;
  s.dt = orb.period_s / samples;
  const SolveRequest req = SolveRequest::make(m, co, s, orb.x0);
  orb.orbit = make_solver(orb.solver)->solve(m, co, req);
  orb.regime = detail::impact_regimes(co, orb.orbit);
}

std::vector<OutputExtent> output_extents(const Model& m, const Coordinates& co, const Response& r) {
  std::vector<OutputExtent> out;
  const Summary s = summarize(m, co, r);
  for (const auto* list : {&s.meshes, &s.shafts})
    for (const SignalSummary& sig : *list) {
      const SignalSegmentStats& seg = sig.segments.front();  // one segment: an orbit has no breakpoint
      out.push_back({sig.name, sig.unit, seg.max, seg.min, seg.rms});
    }
  return out;
}

}  // namespace geardyn
