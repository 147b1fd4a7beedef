// geardyn — the solver interface, the request, capability checks and the constructors (solver.hpp).
// The names and capabilities: solver_registry.cpp.
#include "geardyn/solver.hpp"

#include "geardyn/damping.hpp"

#include "geardyn/arkode_solver.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/modal_solver.hpp"

namespace geardyn {

std::unique_ptr<Solver> make_solver(SolverKind kind) {
  switch (kind) {  // one case per registry entry (solver_registry.cpp); -Wswitch names a missing one
    case SolverKind::Cvode: return std::make_unique<CvodeSolver>();
    case SolverKind::Exact: return std::make_unique<ExactSolver>();
    case SolverKind::Modal: return std::make_unique<ModalSolver>();
    case SolverKind::Arkode: return std::make_unique<ArkodeSolver>();
  }
  throw Error("make_solver: unregistered solver kind");
}

std::string Solver::name() const { return solver_info(kind()).name; }
SolverCapabilities Solver::capabilities() const { return solver_info(kind()).capabilities; }

std::string solver_refusal(SolverKind kind, const Coordinates& co) {
  const SolverInfo& info = solver_info(kind);
  const SolverCapabilities& c = info.capabilities;
  auto refusal = [&](const Element& e, const std::string& why) {
    return std::string(info.name) + " cannot solve " + e.label() + ": its element law '" + e.law->name() + "' " + why;
  };
  if (!c.events)
    if (const Element* e = first_element_with_events(co))
      return refusal(*e, "switches between discrete states (contact or stiffness: events), and the " + std::string(info.name) +
                             " solver locates no events");
  if (!c.nonlinear_laws && c.piecewise_affine) {
    for (const Element& e : co.elems)
      if (!e.law->is_linear())
        if (const std::string why = piecewise_affine_reason(*e.law); !why.empty())
          return refusal(e, why + ", and the " + std::string(info.name) + " solver propagates affine modes only");
  } else if (!c.nonlinear_laws) {
    if (const Element* e = first_nonlinear_element(co))
      return refusal(*e, "is not linear, and the " + std::string(info.name) + " solver represents linear laws only");
  }
  return "";
}

namespace {

// check_solver_supports, each refusal prefixed with `where` (+ ": ") unless it is empty.
void check_supports_at(SolverKind kind, const Coordinates& co, const SolveRequest& req, const std::string& where) {
  const SolverInfo& info = solver_info(kind);
  const SolverCapabilities& c = info.capabilities;
  const std::string at = where.empty() ? "" : where + ": ";
  if (const std::string why = solver_refusal(kind, co); !why.empty()) throw InputError(at + why);
  if (req.explicit_initial_state && !c.explicit_initial_state)
    throw InputError(at + info.name + " cannot start from an explicit initial state");
  if (req.outputs.sensitivity && !c.sensitivity)
    throw InputError(at + info.name + " does not compute the sensitivity of its final state to the initial state");
}

}  // namespace

void check_solver_supports(SolverKind kind, const Coordinates& co, const SolveRequest& req) {
  check_supports_at(kind, co, req, "");
}

void check_settings_solver(const Coordinates& co, const SolveRequest& req) {
  check_supports_at(req.settings.solver, co, req, req.settings.solver_source);
}

void Solver::check_supports(const Coordinates& co, const SolveRequest& req) const {
  check_solver_supports(kind(), co, req);
}

Response Solver::solve(const Model& m, const Coordinates& co, const SolveRequest& req) {
  require_time_domain_damping(m);
  check_supports(co, req);
  Response r = run(m, co, req);
  r.breakpoints = req.breakpoints;
  return r;
}

namespace {

// Everything but the initial state.
SolveRequest request_base(const Model& m, const SimulationSettings& s) {
  validate_settings(s, "simulation");
  SolveRequest r;
  r.settings = s;
  r.grid = output_grid(s.t_end, s.dt, s.max_samples);
  r.t_end = r.grid[r.grid.size() - 1];
  r.breakpoints = LoadSet(m).breakpoints(r.t_end);
  return r;
}

}  // namespace

SolveRequest SolveRequest::make(const Model& m, const Coordinates& co, const SimulationSettings& s) {
  SolveRequest r = request_base(m, s);
  r.x0 = co.initial_state(m, s);
  return r;
}

SolveRequest SolveRequest::make(const Model& m, const Coordinates& co, const SimulationSettings& s,
                                const Eigen::VectorXd& x0) {
  if (x0.size() != static_cast<Eigen::Index>(2 * co.n))
    throw InputError("initial state has length " + std::to_string(x0.size()) + ", expected " + std::to_string(2 * co.n));
  if (!x0.allFinite()) throw InputError("initial state is not finite");
  SolveRequest r = request_base(m, s);
  r.x0 = x0;
  r.explicit_initial_state = true;
  return r;
}

Response solve(const Model& m, const Coordinates& co, SolverKind kind) {
  return make_solver(kind)->solve(m, co, SolveRequest::make(m, co, m.simulation));
}

}  // namespace geardyn
