// geardyn — the one list of solvers: names, summaries, capabilities (solver_registry.hpp). Depends on no
// solver, so that the model-file reader (and the fuzzers) can name solvers without linking them.
#include "geardyn/error.hpp"
#include "geardyn/solver_registry.hpp"

namespace geardyn {
namespace {

// The one list of solvers. Order = the order names are listed in messages and help.
const std::vector<SolverInfo> kRegistry = {
    {SolverKind::Cvode, "cvode", "SUNDIALS CVODES (BDF or Adams, Newton, dense direct solver), restarts at load breakpoints, root finding at contact events, forward sensitivities with saltation at switches",
     {true, true, true, true, false, true}},
    {SolverKind::Exact, "exact", "matrix exponential of the augmented (load-generating) linear system per contact/stiffness state, events located on the exact flow: the reference",
     {false, true, true, false, true, true}},
    {SolverKind::Modal, "modal", "modal superposition with classical (diagonal) modal damping, closed form per segment",
     {false, false, true, false}},
    {SolverKind::Arkode, "arkode", "SUNDIALS ARKODE ARKStep, L-stable ESDIRK547L2SA2 (order 4), root finding at contact events",
     {true, true, true, true}},
};

}  // namespace

const std::vector<SolverInfo>& solver_registry() { return kRegistry; }

const SolverInfo& solver_info(SolverKind kind) {
  for (const SolverInfo& s : kRegistry)
    if (s.kind == kind) return s;
  throw Error("solver_info: unregistered solver kind");
}

std::string solver_names(const std::string& sep) {
  std::string out;
  for (const SolverInfo& s : kRegistry) out += (out.empty() ? "" : sep) + s.name;
  return out;
}

const SolverInfo& find_solver(const std::string& name) {
  for (const SolverInfo& s : kRegistry)
    if (name == s.name) return s;
  throw InputError("unknown solver '" + name + "' (known: " + solver_names() + ")");
}


}  // namespace geardyn
