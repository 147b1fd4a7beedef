// geardyn — exact LTI solver (see exact_solver.hpp for the method).
//
// The parts, in src/detail/: exact_system (the scaled augmented system), exact_expm (the cached
// step exponentials), exact_peaks (extrema between samples), exact_propagate (the run over the
// grid). This file holds the public entry points: options, output maps and precision dispatch.
#include "geardyn/exact_solver.hpp"

#include <chrono>

#include "detail/exact_propagate.hpp"
#include "geardyn/error.hpp"

namespace geardyn {
namespace {

using Eigen::Index;
using detail::Sink;

template <class S>
void run_exact(const Model& m, const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& grid,
               const Eigen::MatrixXd& Cy, Sink sink, bool peaks, const Eigen::VectorXd& x0, Response* r) {
  detail::Propagator<S> run(m, co, opt, grid, Cy, std::move(sink), peaks, x0);
  run.run();
  if (r) {
    detail::ExtraSamples extra = run.take_extra();
    r->extra_t = std::move(extra.t);
    r->extra_loads = std::move(extra.loads);
    r->stats.steps = run.steps();
    r->stats.matrix_exponentials = run.total_exponentials();
    r->stats.stop_times = run.stop_times();
    r->stats.restarts = static_cast<long>(run.stop_times().size());
  }
}

void check_options(const Coordinates& co, const ExactOptions& opt, const Eigen::VectorXd& x0) {
  if (opt.block < 0) throw InputError("exact solver: block must be >= 0, got " + std::to_string(opt.block));
  if (x0.size() != static_cast<Index>(2 * co.n))
    throw InputError("exact solver: initial state has length " + std::to_string(x0.size()) + ", expected " +
                     std::to_string(2 * co.n));
  if (!x0.allFinite()) throw InputError("exact solver: initial state is not finite");
}

template <class F>
void dispatch(ExactPrecision p, F&& f) {
  if (p == ExactPrecision::LongDouble) f(static_cast<long double>(0));
  else f(0.0);
}

}  // namespace

ExactOptions ExactOptions::from_settings(const SimulationSettings& s) {
  ExactOptions o;
  o.t_end = s.t_end;
  o.dt = s.dt;
  o.max_samples = s.max_samples;
  return o;
}

Response solve_exact(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt) {
  check_options(co, opt, x0);
  const Eigen::VectorXd grid = output_grid(opt.t_end, opt.dt, opt.max_samples);
  Response r = make_response(m, "exact", grid.size());
  const auto start = std::chrono::steady_clock::now();
  r.t = grid;
  // Output map on x = [q, q̇]: theta, omega, mesh deflection, mesh force, shaft torque.
  const Index n = static_cast<Index>(co.n);
  const Index nm = static_cast<Index>(co.mesh_rows.size()), ns = static_cast<Index>(co.shaft_rows.size());
  Eigen::MatrixXd Cy = Eigen::MatrixXd::Zero(2 * n + 2 * nm + ns, 2 * n);
  Sink sink;
  Cy.block(0, 0, n, n) = co.Psi;
  Cy.block(n, n, n, n) = co.Psi;
  for (Index j = 0; j < n; ++j) sink.dest.push_back(r.theta.col(j).data());
  for (Index j = 0; j < n; ++j) sink.dest.push_back(r.omega.col(j).data());
  Index row = 2 * n;
  for (Index k = 0; k < nm; ++k, ++row) {
    const Index e = static_cast<Index>(co.mesh_rows[static_cast<std::size_t>(k)]);
    Cy.block(row, 0, 1, n) = co.G.row(e);
    sink.dest.push_back(r.mesh_deflection.col(k).data());
  }
  for (Index k = 0; k < nm; ++k, ++row) {
    const Index e = static_cast<Index>(co.mesh_rows[static_cast<std::size_t>(k)]);
    Cy.block(row, 0, 1, n) = co.k[e] * co.G.row(e);
    Cy.block(row, n, 1, n) = co.c[e] * co.G.row(e);
    sink.dest.push_back(r.mesh_force.col(k).data());
  }
  for (Index k = 0; k < ns; ++k, ++row) {
    const Index e = static_cast<Index>(co.shaft_rows[static_cast<std::size_t>(k)]);
    Cy.block(row, 0, 1, n) = co.k[e] * co.G.row(e);
    Cy.block(row, n, 1, n) = co.c[e] * co.G.row(e);
    sink.dest.push_back(r.shaft_torque.col(k).data());
  }
  dispatch(opt.precision, [&](auto s) {
    using S = decltype(s);
    run_exact<S>(m, co, opt, grid, Cy, sink, opt.locate_peaks, x0, &r);
  });
  r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Response solve_exact(const Model& m, const Coordinates& co, const ExactOptions& opt) {
  return solve_exact(m, co, co.initial_state(m), opt);
}

Response solve_exact(const Model& m, const Coordinates& co) {
  return solve_exact(m, co, ExactOptions::from_settings(m.simulation));
}

Eigen::MatrixXd exact_states(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt) {
  check_options(co, opt, x0);
  const Eigen::VectorXd grid = output_grid(opt.t_end, opt.dt, opt.max_samples);
  const Index nx = static_cast<Index>(2 * co.n);
  Eigen::MatrixXd X(grid.size(), nx);
  Sink sink;
  for (Index j = 0; j < nx; ++j) sink.dest.push_back(X.col(j).data());
  const Eigen::MatrixXd Cy = Eigen::MatrixXd::Identity(nx, nx);
  dispatch(opt.precision, [&](auto s) {
    using S = decltype(s);
    run_exact<S>(m, co, opt, grid, Cy, sink, false, x0, nullptr);
  });
  return X.transpose();
}

}  // namespace geardyn
