// geardyn — exact LTI solver (see exact_solver.hpp for the method).
//
// The parts, in src/solvers/exact/: exact_system (the scaled augmented system), exact_expm (the cached
// step exponentials), exact_peaks (extrema between samples), exact_propagate (the run over the
// grid). This file holds the public entry points: options, output maps and precision dispatch.
#include "geardyn/exact_solver.hpp"

#include <chrono>

#include "solvers/exact/exact_events.hpp"
#include "solvers/exact/exact_propagate.hpp"
#include "geardyn/element_loads.hpp"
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
    r->final_state = run.final_state();
    if (opt.sensitivity) r->final_sensitivity = run.sensitivity(grid[grid.size() - 1]);
    r->final_modes.assign(co.elems.size(), 0);  // linear: one mode each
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

// The response of a request: output map Cy on x = [q, q̇] (theta, omega, mesh deflection, mesh
// force, shaft torque, ground torque; loads from linear_load_row) and its sinks.
Response exact_response(const Model& m, const Coordinates& co, const SolveRequest& req, const ExactTuning& tuning) {
  ExactOptions opt;
  static_cast<SimulationSettings&>(opt) = req.settings;
  static_cast<ExactTuning&>(opt) = tuning;
  opt.locate_peaks = req.outputs.extrema;
  opt.sensitivity = req.outputs.sensitivity;
  check_options(co, opt, req.x0);
  const Eigen::VectorXd& grid = req.grid;
  Response r = make_response(m, co, "exact", grid.size());
  const auto start = std::chrono::steady_clock::now();
  r.t = grid;
  if (first_nonlinear_element(co)) {  // piecewise affine (check_supports): one system per linear state
    dispatch(opt.precision, [&](auto s) {
      using S = decltype(s);
      detail::EventPropagator<S>(m, co, opt, grid, req.x0, r).run();
    });
    r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
  }
  const Index n = static_cast<Index>(co.n);
  const Index nm = static_cast<Index>(co.mesh_rows.size()), ns = static_cast<Index>(co.shaft_rows.size()),
              ng = static_cast<Index>(co.ground_rows.size());
  Eigen::MatrixXd Cy = Eigen::MatrixXd::Zero(2 * n + 2 * nm + ns + ng, 2 * n);
  Sink sink;
  Cy.block(0, 0, n, n) = co.Psi;
  Cy.block(n, n, n, n) = co.Psi;
  for (Index j = 0; j < n; ++j) sink.dest.push_back(r.theta.col(j).data());
  for (Index j = 0; j < n; ++j) sink.dest.push_back(r.omega.col(j).data());
  Index row = 2 * n;
  for (Index k = 0; k < nm; ++k, ++row) {
    Cy.block(row, 0, 1, n) = co.G.row(static_cast<Index>(co.mesh_rows[static_cast<std::size_t>(k)]));
    sink.dest.push_back(r.mesh_deflection.col(k).data());
  }
  Eigen::RowVectorXd load_row(2 * n);
  auto loads = [&](const std::vector<std::size_t>& rows, Eigen::MatrixXd& dest) {
    for (std::size_t k = 0; k < rows.size(); ++k, ++row) {
      linear_load_row(co, rows[k], load_row.data());
      Cy.row(row) = load_row;
      sink.dest.push_back(dest.col(static_cast<Index>(k)).data());
    }
  };
  loads(co.mesh_rows, r.mesh_force);
  loads(co.shaft_rows, r.shaft_torque);
  loads(co.ground_rows, r.ground_torque);
  dispatch(opt.precision, [&](auto s) {
    using S = decltype(s);
    run_exact<S>(m, co, opt, grid, Cy, sink, opt.locate_peaks, req.x0, &r);
  });
  r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

Response ExactSolver::run(const Model& m, const Coordinates& co, const SolveRequest& req) {
  return exact_response(m, co, req, tuning_);
}

namespace {

SolveRequest request_of(const ExactOptions& opt, SolveRequest req) {
  req.outputs.extrema = opt.locate_peaks;
  return req;
}

}  // namespace

Response solve_exact(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt) {
  ExactSolver s(opt);
  return s.solve(m, co, request_of(opt, SolveRequest::make(m, co, opt, x0)));
}

Response solve_exact(const Model& m, const Coordinates& co, const ExactOptions& opt) {
  ExactSolver s(opt);
  return s.solve(m, co, request_of(opt, SolveRequest::make(m, co, opt)));
}

Response solve_exact(const Model& m, const Coordinates& co) {
  return solve_exact(m, co, ExactOptions::from_settings(m.simulation));
}

Eigen::MatrixXd exact_states(const Model& m, const Coordinates& co, const Eigen::VectorXd& x0, const ExactOptions& opt) {
  const SolveRequest req = SolveRequest::make(m, co, opt, x0);
  check_solver_supports(SolverKind::Exact, co, req);
  if (const Element* e = first_nonlinear_element(co))
    throw InputError("exact_states: " + e->label() + " has a '" + e->law->name() +
                     "' law; the state matrix of a linear model only (use ExactSolver for piecewise-affine laws)");
  check_options(co, opt, x0);
  const Eigen::VectorXd& grid = req.grid;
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
