#include "problem.hpp"

#include <chrono>

#include "geardyn/cvode_solver.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/loads.hpp"

#ifndef GEARDYN_BENCH_DATA_DIR
#error "GEARDYN_BENCH_DATA_DIR must name the bundled data folder"
#endif

namespace geardyn::bench {

std::string default_model_path() { return std::string(GEARDYN_BENCH_DATA_DIR) + "/paper2022.toml"; }

std::string default_model_text() { return read_model_text(default_model_path()); }

Problem make_problem(const std::vector<Override>& overrides) {
  Problem p;
  p.model = load_model_file(default_model_path(), overrides);
  p.co = Coordinates::from_model(p.model);
  p.x0 = p.co.initial_state(p.model);
  const SimulationSettings& s = p.model.simulation;
  p.grid = output_grid(s.t_end, s.dt, s.max_samples);
  p.bounds.push_back(0.0);
  for (double b : LoadSet(p.model).breakpoints(s.t_end)) p.bounds.push_back(b);
  p.bounds.push_back(s.t_end);
  ExactOptions eo = ExactOptions::from_settings(s);
  eo.locate_peaks = false;
  const auto t0 = std::chrono::steady_clock::now();
  p.reference = solve_exact(p.model, p.co, eo);
  p.exact_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

const Problem& default_problem() {
  static const Problem p = make_problem({});
  return p;
}

Accuracy accuracy(const Problem& p, const Response& r) {
  const ResponseErrors e = compare_responses(r, p.reference);
  return {e.mesh_force.relative(), e.omega.relative()};
}

LinearOde::LinearOde(const Problem& p) : p_(p), n_(static_cast<int>(p.co.n)) {
  const auto n = static_cast<std::size_t>(n_);
  omega2_.resize(n);
  chat_.resize(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    omega2_[i] = p.co.rigid[i] ? 0.0 : p.co.omega2[ii];
    for (std::size_t j = 0; j < n; ++j) chat_[i * n + j] = p.co.Chat(ii, static_cast<Eigen::Index>(j));
  }
  f0_.assign(n, 0.0);
  f1_.assign(n, 0.0);
  const LoadSet loads(p.model);
  for (const Harmonic& h : loads.harmonics()) {
    h_omega_.push_back(h.omega);
    h_phase_.push_back(h.phase);
    for (std::size_t i = 0; i < n; ++i)
      h_coef_.push_back(p.co.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(h.rotor)) * h.amplitude);
  }
  set_segment(0.0);
}

void LinearOde::set_segment(double t0) {
  const LoadSet loads(p_.model);
  const auto n = static_cast<std::size_t>(n_);
  std::vector<double> u(n), s(n);
  loads.polynomial(t0, u.data(), s.data());
  t0_ = t0;
  for (std::size_t i = 0; i < n; ++i) {
    double a = 0.0, b = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double bij = p_.co.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      a += bij * u[j];
      b += bij * s[j];
    }
    f0_[i] = a;
    f1_[i] = b;
  }
}

void LinearOde::rhs(double t, const double* x, double* f) const {
  const int n = n_;
  const double* q = x;
  const double* v = x + n;
  const double s = t - t0_;
  for (int i = 0; i < n; ++i) f[i] = v[i];
  for (int i = 0; i < n; ++i) {
    double a = f0_[static_cast<std::size_t>(i)] + f1_[static_cast<std::size_t>(i)] * s -
               omega2_[static_cast<std::size_t>(i)] * q[i];
    const double* ci = chat_.data() + static_cast<std::ptrdiff_t>(i) * n;
    for (int j = 0; j < n; ++j) a -= ci[j] * v[j];
    f[n + i] = a;
  }
  for (std::size_t h = 0; h < h_omega_.size(); ++h) {
    const double sn = std::sin(h_omega_[h] * t + h_phase_[h]);
    const double* b = h_coef_.data() + h * static_cast<std::size_t>(n);
    for (int i = 0; i < n; ++i) f[n + i] += b[i] * sn;
  }
}

void LinearOde::dfdt(double t, double* df) const {
  const int n = n_;
  for (int i = 0; i < n; ++i) {
    df[i] = 0.0;
    df[n + i] = f1_[static_cast<std::size_t>(i)];
  }
  for (std::size_t h = 0; h < h_omega_.size(); ++h) {
    const double c = h_omega_[h] * std::cos(h_omega_[h] * t + h_phase_[h]);
    const double* b = h_coef_.data() + h * static_cast<std::size_t>(n);
    for (int i = 0; i < n; ++i) df[n + i] += b[i] * c;
  }
}

void LinearOde::jacobian_colmajor(double* J) const {
  const int n = n_, N = 2 * n_;
  for (int k = 0; k < N * N; ++k) J[k] = 0.0;
  for (int i = 0; i < n; ++i) {
    J[(n + i) * N + i] = 1.0;                                          // ∂q̇_i/∂v_i
    J[i * N + n + i] = -omega2_[static_cast<std::size_t>(i)];          // ∂v̇_i/∂q_i
    for (int j = 0; j < n; ++j) J[(n + j) * N + n + i] = -chat_[static_cast<std::size_t>(i * n + j)];
  }
}

std::vector<double> LinearOde::absolute_tolerances(double atol) const {
  return cvode_absolute_tolerances(p_.co, atol);
}

Response make_grid_response(const Problem& p, const std::string& solver) {
  Response r = make_response(p.model, p.co, solver, p.grid.size());
  r.t = p.grid;
  return r;
}

SweepGrid damping_grid_100() {
  return SweepGrid::cartesian({parse_sweep_parameter("shaft.*.damping_ratio=0.005:0.007:10"),
                               parse_sweep_parameter("mesh.main.damping_ratio=0.03:0.17:10")});
}

}  // namespace geardyn::bench
