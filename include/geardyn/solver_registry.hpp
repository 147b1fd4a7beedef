// geardyn — the registry of time-domain solvers: their names, summaries and capabilities, the one
// list of solver names (solver.hpp: the interface and the constructors, make_solver).
//
// The registry is data and depends on no solver: it sits with the settings that choose a solver
// (settings.hpp: SolverKind), below the solvers it describes, so that the model-file reader (and
// the fuzzers) name solvers through it without the solver interface.
#pragma once

#include <string>
#include <vector>

#include "geardyn/settings.hpp"

namespace geardyn {

struct SolverCapabilities {
  bool nonlinear_laws = false;          ///< smooth element laws that are not linear
  bool events = false;                  ///< laws with discrete modes (guards, crossings, jumps)
  bool explicit_initial_state = false;  ///< any initial state, not only the settings'
  bool adaptive = false;                ///< an integrator: rtol/atol apply, step statistics
  /// Non-linear laws only when piecewise affine (piecewise_affine_reason(): exact propagation per mode).
  bool piecewise_affine = false;
  /// Computes ∂x(t_end)/∂x(0) on request (OutputRequest::sensitivity), through every event.
  bool sensitivity = false;
};

struct SolverInfo {
  SolverKind kind;
  const char* name;         ///< "cvode", "exact", "modal", "arkode"
  const char* summary;      ///< one line for --help and the manual's command pages
  SolverCapabilities capabilities;
};

/// Every solver, in the order names are listed: cvode, exact, modal, arkode.
const std::vector<SolverInfo>& solver_registry();
const SolverInfo& solver_info(SolverKind kind);
/// The solver called `name`; throws InputError "unknown solver 'NAME' (known: cvode, exact, modal, arkode)".
const SolverInfo& find_solver(const std::string& name);
/// "cvode, exact, modal, arkode" (with `sep` between names).
std::string solver_names(const std::string& sep = ", ");

}  // namespace geardyn
