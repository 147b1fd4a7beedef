#include "geardyn/response.hpp"

#include <array>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>

#include "geardyn/columns.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/units.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {
namespace {

/// Dynamic factor undefined where the segment's quasi-static peak is below this share of the run's.
constexpr double kDynamicFactorFloor = 1e-3;

}  // namespace

Response make_response(const Model& m, const Coordinates& co, const std::string& solver, Eigen::Index samples) {
  Response r;
  r.solver = solver;
  for (const Rotor& x : m.rotors) r.rotors.push_back(x.name);
  for (const Shaft& x : m.shafts) r.shafts.push_back(x.name);
  for (const Mesh& x : m.meshes) r.meshes.push_back(x.name);
  for (const Ground& x : m.grounds) r.grounds.push_back(x.name);
  for (const LawColumn& c : law_output_columns(co)) {
    r.law_columns.push_back(c.name);
    r.law_column_elements.push_back(c.element);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(m.rotors.size());
  r.t.resize(samples);
  r.theta.resize(samples, n);
  r.omega.resize(samples, n);
  r.mesh_deflection.resize(samples, static_cast<Eigen::Index>(m.meshes.size()));
  r.mesh_force.resize(samples, static_cast<Eigen::Index>(m.meshes.size()));
  r.shaft_torque.resize(samples, static_cast<Eigen::Index>(m.shafts.size()));
  r.ground_torque.resize(samples, static_cast<Eigen::Index>(m.grounds.size()));
  r.law_outputs.resize(samples, static_cast<Eigen::Index>(r.law_columns.size()));
  return r;
}

void store_sample(const Coordinates& co, const Eigen::VectorXd& x, Eigen::Index i, Response& r, double t,
                  const int* modes) {
  auto mode = [&](std::size_t e) { return modes ? modes[e] : 0; };
  const Eigen::Index n = static_cast<Eigen::Index>(co.n);
  const auto q = x.head(n);
  const auto qd = x.tail(n);
  // Element by element: a product assigned to a row of a column-major matrix would go through a
  // heap temporary, once per sample (and sweep threads would contend on the allocator).
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto psi = co.Psi.row(j);
    r.theta(i, j) = psi.dot(q);
    r.omega(i, j) = psi.dot(qd);
  }
  for (std::size_t k = 0; k < co.shaft_rows.size(); ++k)
    r.shaft_torque(i, static_cast<Eigen::Index>(k)) = element_load(co, co.shaft_rows[k], t, x.data(), mode(co.shaft_rows[k]));
  for (std::size_t k = 0; k < co.mesh_rows.size(); ++k) {
    const std::size_t e = co.mesh_rows[k];
    const ElementState st = element_state(co, e, t, x.data(), mode(e));
    r.mesh_deflection(i, static_cast<Eigen::Index>(k)) = st.deflection;
    r.mesh_force(i, static_cast<Eigen::Index>(k)) = co.elems[e].law->load(st);
  }
  for (std::size_t k = 0; k < co.ground_rows.size(); ++k)
    r.ground_torque(i, static_cast<Eigen::Index>(k)) = element_load(co, co.ground_rows[k], t, x.data(), mode(co.ground_rows[k]));
  // Law columns: each element's run of columns (make_response laid them out), in one outputs() call.
  const std::size_t nl = r.law_column_elements.size();
  if (static_cast<std::size_t>(r.law_outputs.cols()) != nl) throw Error("store_sample: the response's law columns are not laid out");
  double buf[16];
  for (std::size_t c = 0; c < nl;) {
    const std::size_t e = r.law_column_elements[c];
    std::size_t nc = 0;
    while (c + nc < nl && r.law_column_elements[c + nc] == e) ++nc;
    if (nc > 16) throw Error(co.elems[e].label() + ": an element law may add at most 16 output columns");
    co.elems[e].law->outputs(element_state(co, e, t, x.data(), mode(e)), buf);
    for (std::size_t k = 0; k < nc; ++k) r.law_outputs(i, static_cast<Eigen::Index>(c + k)) = buf[k];
    c += nc;
  }
  if (i + 1 == r.theta.rows()) {  // the last sample: where a later solve may start from
    r.final_state = x;
    r.final_modes.assign(co.elems.size(), 0);
    for (std::size_t e = 0; e < co.elems.size(); ++e) r.final_modes[e] = mode(e);
  }
}

Eigen::VectorXd output_grid(double t_end, double dt, long max_samples) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return std::string(buf);
  };
  if (!(std::isfinite(t_end) && t_end > 0.0))
    throw InputError("simulation.t_end = " + num(t_end) + " s: must be finite and > 0");
  if (!(std::isfinite(dt) && dt > 0.0 && dt <= t_end))
    throw InputError("simulation.dt = " + num(dt) + " s: must be finite, > 0 and <= t_end = " + num(t_end) + " s");
  const double count = output_sample_count(t_end, dt);
  const double steps = std::floor(t_end / dt * (1.0 + 1e-12));
  const bool tail = count > steps + 1.0;
  // Compared (and printed) as doubles: t_end / dt may exceed every integer type.
  if (!(count <= static_cast<double>(max_samples)))
    throw InputError("simulation.dt = " + num(dt) + " s with t_end = " + num(t_end) + " s gives " + num(count) +
                     " output samples, more than simulation.max_samples = " + std::to_string(max_samples));
  Eigen::VectorXd t(static_cast<Eigen::Index>(count));
  for (Eigen::Index i = 0; i <= static_cast<Eigen::Index>(steps); ++i) t[i] = static_cast<double>(i) * dt;
  t[static_cast<Eigen::Index>(steps)] = std::min(t[static_cast<Eigen::Index>(steps)], t_end);
  if (tail) t[t.size() - 1] = t_end;
  return t;
}

Summary summarize(const Model& m, const Coordinates& co, const Response& r) {
  const LoadSet loads(m);
  const Eigen::Index ns = r.t.size();
  const std::size_t n_sh = r.shafts.size(), n_me = r.meshes.size();
  // Segment bounds: 0, breakpoints, end.
  // Only breakpoints inside the run make segments (a run that ends before a breakpoint has no
  // empty segment after it).
  const double t_first = ns ? r.t[0] : 0.0, t_last = ns ? r.t[ns - 1] : 0.0;
  std::vector<double> bounds{t_first};
  for (double b : r.breakpoints)
    if (b > t_first && b < t_last) bounds.push_back(b);
  bounds.push_back(t_last);
  const std::size_t nseg = bounds.size() - 1;
  auto segment_of = [&](double t) {
    std::size_t s = static_cast<std::size_t>(std::upper_bound(bounds.begin() + 1, bounds.end() - 1, t) - (bounds.begin() + 1));
    return std::min(s, nseg - 1);
  };

  // Quasi-static loads on the output grid (shafts then meshes, as element_loads()). They are linear
  // in the torques, F_qs = Q u with Q = diag(k) G diag(1/ω²) B over elastic modes: build Q once.
  const std::size_t nl = n_sh + n_me;
  const Eigen::Index nr = static_cast<Eigen::Index>(co.n);
  Eigen::MatrixXd Q(static_cast<Eigen::Index>(nl), nr);
  {
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(nr);
    for (Eigen::Index j = 0; j < nr; ++j) {
      unit[j] = 1.0;
      const Eigen::VectorXd all = co.quasi_static_loads(unit);
      unit[j] = 0.0;
      for (std::size_t k = 0; k < n_sh; ++k) Q(static_cast<Eigen::Index>(k), j) = all[static_cast<Eigen::Index>(co.shaft_rows[k])];
      for (std::size_t k = 0; k < n_me; ++k) Q(static_cast<Eigen::Index>(n_sh + k), j) = all[static_cast<Eigen::Index>(co.mesh_rows[k])];
    }
  }
  Eigen::MatrixXd qs(ns, static_cast<Eigen::Index>(nl));
  Eigen::VectorXd u(nr), f(static_cast<Eigen::Index>(nl));
  for (Eigen::Index i = 0; i < ns; ++i) {
    loads.evaluate(r.t[i], u.data());
    f.noalias() = Q * u;  // into a preallocated vector: no temporary per sample
    qs.row(i) = f.transpose();
  }
  // Solvers append extra samples in time order, but allow for any order.
  std::vector<std::size_t> extra_order(r.extra_t.size());
  for (std::size_t i = 0; i < extra_order.size(); ++i) extra_order[i] = i;
  if (!std::is_sorted(r.extra_t.begin(), r.extra_t.end()))
    std::stable_sort(extra_order.begin(), extra_order.end(), [&](std::size_t a, std::size_t b) { return r.extra_t[a] < r.extra_t[b]; });

  auto signal = [&](std::size_t col, const std::string& name, const std::string& unit, bool mesh) {
    SignalSummary s;
    s.name = name;
    s.unit = unit;
    s.segments.resize(nseg);
    for (std::size_t g = 0; g < nseg; ++g) {
      s.segments[g].t0 = bounds[g];
      s.segments[g].t1 = bounds[g + 1];
      s.segments[g].max = -std::numeric_limits<double>::infinity();
      s.segments[g].min = std::numeric_limits<double>::infinity();
    }
    auto value = [&](Eigen::Index i) {
      return col < n_sh ? r.shaft_torque(i, static_cast<Eigen::Index>(col)) : r.mesh_force(i, static_cast<Eigen::Index>(col - n_sh));
    };
    // (t, F) over grid and extra samples, in time order (a merge of two sorted runs), for extrema
    // and sign changes.
    std::vector<std::pair<double, double>> seq;
    seq.reserve(static_cast<std::size_t>(ns) + r.extra_t.size());
    {
      Eigen::Index i = 0;
      std::size_t x = 0;
      while (i < ns || x < extra_order.size()) {
        if (x == extra_order.size() || (i < ns && r.t[i] <= r.extra_t[extra_order[x]])) {
          seq.emplace_back(r.t[i], value(i));
          ++i;
        } else {
          const std::size_t e = extra_order[x++];
          seq.emplace_back(r.extra_t[e], r.extra_load(e, col));
        }
      }
    }
    for (const auto& [t, f] : seq) {
      SignalSegmentStats& st = s.segments[segment_of(t)];
      if (f > st.max) { st.max = f; st.t_max = t; }
      if (f < st.min) { st.min = f; st.t_min = t; }
    }
    // Time averages on the output grid (trapezoid), per segment.
    std::vector<double> integral(nseg, 0.0), integral2(nseg, 0.0), span(nseg, 0.0);
    for (Eigen::Index i = 0; i + 1 < ns; ++i) {
      const std::size_t g = segment_of(0.5 * (r.t[i] + r.t[i + 1]));
      const double h = r.t[i + 1] - r.t[i], a = value(i), b = value(i + 1);
      integral[g] += 0.5 * h * (a + b);
      integral2[g] += 0.5 * h * (a * a + b * b);
      span[g] += h;
    }
    double qs_run_max = 0.0;
    for (Eigen::Index i = 0; i < ns; ++i) qs_run_max = std::max(qs_run_max, std::abs(qs(i, static_cast<Eigen::Index>(col))));
    std::vector<double> qs_seg_max(nseg, 0.0);
    for (Eigen::Index i = 0; i < ns; ++i) {
      const std::size_t g = segment_of(r.t[i]);
      qs_seg_max[g] = std::max(qs_seg_max[g], std::abs(qs(i, static_cast<Eigen::Index>(col))));
    }
    for (std::size_t g = 0; g < nseg; ++g) {
      SignalSegmentStats& st = s.segments[g];
      st.mean = span[g] > 0 ? integral[g] / span[g] : kNaN;
      st.rms = span[g] > 0 ? std::sqrt(integral2[g] / span[g]) : kNaN;
      st.quasi_static_max_abs = qs_seg_max[g];
      const double peak = std::max(std::abs(st.max), std::abs(st.min));
      st.dynamic_factor = (qs_run_max > 0 && qs_seg_max[g] >= kDynamicFactorFloor * qs_run_max) ? peak / qs_seg_max[g] : kNaN;
      if (!std::isfinite(st.max)) st.max = st.min = st.t_max = st.t_min = kNaN;
    }
    s.first_sign_change = kNaN;
    if (mesh) {
      int last = 0;
      double t_last = 0.0, f_last = 0.0;
      for (const auto& [t, f] : seq) {
        const int sg = f > 0 ? 1 : (f < 0 ? -1 : 0);
        if (sg != 0 && last != 0 && sg != last) {
          ++s.sign_changes;
          if (s.sign_changes == 1) s.first_sign_change = t_last + (t - t_last) * f_last / (f_last - f);
        }
        if (sg != 0) { last = sg; t_last = t; f_last = f; }
      }
    }
    return s;
  };

  Summary out;
  for (std::size_t k = 0; k < n_sh; ++k) out.shafts.push_back(signal(k, column_name(kShaftTorqueColumn, r.shafts[k]), kShaftTorqueColumn.unit, false));
  for (std::size_t k = 0; k < n_me; ++k) {
    SignalSummary s = signal(n_sh + k, column_name(kMeshForceColumn, r.meshes[k]), kMeshForceColumn.unit, true);
    const std::size_t e = co.mesh_rows[k];
    if (co.elems[e].law->has_contact() && !r.initial_modes.empty() && nseg > 0) {
      s.has_contact = true;
      for (std::size_t g = 0; g < nseg; ++g)
        s.segments[g].contact = contact_stats(co, r, e, bounds[g], bounds[g + 1], g + 1 == nseg);
      s.contact = contact_stats(co, r, e, bounds.front(), bounds.back(), true);
    }
    out.meshes.push_back(std::move(s));
  }
  return out;
}

ContactStats contact_stats(const Coordinates& co, const Response& r, std::size_t element, double t0, double t1, bool last) {
  ContactStats c;
  if (element >= r.initial_modes.size() || !(t1 > t0)) return c;
  const ElementLaw& law = *co.elems[element].law;
  int mode = r.initial_modes[element];
  double t_prev = t0, apart = 0.0;
  for (const ModeEvent& e : r.events) {
    if (e.element != element) continue;
    if (e.t < t0) {
      mode = e.to;
      continue;
    }
    if (e.t > t1 || (e.t == t1 && !last)) break;
    if (law.contact_of(mode) == 0) apart += e.t - t_prev;
    t_prev = e.t;
    if (e.graze) {
      ++c.grazes;
      continue;
    }
    ++c.events;
    const int from = law.contact_of(e.from), to = law.contact_of(e.to);
    if (from == to) ++c.stiffness_switches;
    if (from != 0 && to == 0) ++c.separations;
    if (from == 0 && to != 0) {
      ++c.impacts;
      if (to == -1) ++c.back_side_impacts;
      c.max_impact_speed_m_s = std::max(c.max_impact_speed_m_s, std::abs(e.rate));
    }
    mode = e.to;
  }
  if (law.contact_of(mode) == 0) apart += t1 - t_prev;
  c.time_fraction_apart = apart / (t1 - t0);
  return c;
}

double ErrorMetric::relative() const { return max_ref > 0.0 ? max_abs / max_ref : kNaN; }

namespace {

ErrorMetric error_of(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref, const Eigen::VectorXd& t, Eigen::Index col0,
                     Eigen::Index cols) {
  ErrorMetric e;
  for (Eigen::Index j = col0; j < col0 + cols; ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double d = std::abs(a(i, j) - ref(i, j));
      if (d > e.max_abs || std::isnan(d)) {
        e.max_abs = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
        e.t_at_max = t[i];
      }
      e.max_ref = std::max(e.max_ref, std::abs(ref(i, j)));
    }
  return e;
}

}  // namespace

ResponseErrors compare_responses(const Response& r, const Response& ref) {
  if (r.t.size() != ref.t.size() || (r.t - ref.t).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, ref.t.cwiseAbs().maxCoeff()))
    throw Error("compare_responses: the responses are on different output grids");
  if (r.rotors != ref.rotors || r.meshes != ref.meshes || r.shafts != ref.shafts)
    throw Error("compare_responses: the responses are of different models");
  ResponseErrors e;
  e.theta = error_of(r.theta, ref.theta, ref.t, 0, r.theta.cols());
  e.omega = error_of(r.omega, ref.omega, ref.t, 0, r.omega.cols());
  e.mesh_deflection = error_of(r.mesh_deflection, ref.mesh_deflection, ref.t, 0, r.mesh_deflection.cols());
  e.mesh_force = error_of(r.mesh_force, ref.mesh_force, ref.t, 0, r.mesh_force.cols());
  e.shaft_torque = error_of(r.shaft_torque, ref.shaft_torque, ref.t, 0, r.shaft_torque.cols());
  for (Eigen::Index j = 0; j < r.mesh_force.cols(); ++j) e.mesh_force_each.push_back(error_of(r.mesh_force, ref.mesh_force, ref.t, j, 1));
  for (Eigen::Index j = 0; j < r.shaft_torque.cols(); ++j)
    e.shaft_torque_each.push_back(error_of(r.shaft_torque, ref.shaft_torque, ref.t, j, 1));
  return e;
}

std::vector<std::string> csv_columns(const Response& r) {
  std::vector<std::string> c{"t_s"};
  for (const auto& n : r.rotors) c.push_back(column_name(kThetaColumn, n));
  for (const auto& n : r.rotors) c.push_back(column_name(kOmegaColumn, n));
  for (const auto& n : r.meshes) c.push_back(column_name(kMeshDeflectionColumn, n));
  for (const auto& n : r.meshes) c.push_back(column_name(kMeshForceColumn, n));
  for (const auto& n : r.shafts) c.push_back(column_name(kShaftTorqueColumn, n));
  for (const auto& n : r.grounds) c.push_back(column_name(kGroundTorqueColumn, n));
  for (const auto& n : r.law_columns) c.push_back(n);
  return c;
}

namespace {

// The blocks of a CSV row after t, in column order.
std::array<const Eigen::MatrixXd*, 7> csv_blocks(const Response& r) {
  return {&r.theta, &r.omega, &r.mesh_deflection, &r.mesh_force, &r.shaft_torque, &r.ground_torque, &r.law_outputs};
}

}  // namespace

Eigen::MatrixXd csv_table(const Response& r) {
  Eigen::MatrixXd out(r.t.size(), static_cast<Eigen::Index>(csv_columns(r).size()));
  out.col(0) = r.t;
  Eigen::Index c = 1;
  for (const Eigen::MatrixXd* m : csv_blocks(r)) {
    if (m->cols() > 0) out.middleCols(c, m->cols()) = *m;
    c += m->cols();
  }
  return out;
}

void write_csv(std::ostream& os, const Response& r) {
  const std::vector<std::string> names = csv_columns(r);
  for (std::size_t k = 0; k < names.size(); ++k) os << (k ? "," : "") << names[k];
  os << '\n';
  std::string line;
  char buf[32];
  auto put = [&](double v) {
    // Shortest representation that round-trips exactly (lossless).
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    line.append(buf, res.ptr);
  };
  const auto blocks = csv_blocks(r);
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    line.clear();
    put(r.t[i]);
    for (const Eigen::MatrixXd* m : blocks)
      for (Eigen::Index j = 0; j < m->cols(); ++j) {
        line += ',';
        put((*m)(i, j));
      }
    line += '\n';
    os << line;
  }
}

EventTable event_table(const Coordinates& co, const Response& r) {
  // from/to: contact values (+1 drive, 0 apart, −1 back). A model with a rectangular stiffness adds
  // the whole states (e.g. drive/double): its switches keep the contact value.
  EventTable t;
  for (const Element& el : co.elems)
    t.has_states = t.has_states || el.law->has_stiffness_states();
  for (const ModeEvent& e : r.events) {
    const Element& el = co.elems[e.element];
    EventRow row;
    row.t_s = e.t;
    row.element = el.kind_name() + std::string("_") + el.name;
    row.from = el.law->contact_of(e.from);
    row.to = el.law->contact_of(e.to);
    row.x = e.deflection;
    row.xdot = e.rate;
    row.graze = e.graze;
    if (t.has_states) {
      row.from_state = el.law->mode_label(e.from);
      row.to_state = el.law->mode_label(e.to);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

void write_events_csv(std::ostream& os, const Coordinates& co, const Response& r) {
  const EventTable t = event_table(co, r);
  os << "t_s,element,from,to,x_m,xdot_m_s,graze" << (t.has_states ? ",from_state,to_state" : "") << "\n";
  char buf[32];
  auto num = [&](double v) {
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
  };
  for (const EventRow& e : t.rows) {
    os << num(e.t_s) << ',' << e.element << ',' << e.from << ',' << e.to << ',' << num(e.x) << ',' << num(e.xdot) << ','
       << (e.graze ? 1 : 0);
    if (t.has_states) os << ',' << e.from_state << ',' << e.to_state;
    os << '\n';
  }
}

}  // namespace geardyn
