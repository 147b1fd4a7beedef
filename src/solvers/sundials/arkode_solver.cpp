// geardyn — ARKODE (ARKStep, implicit ESDIRK) driver: the ARKStep set-up and calls. The callbacks,
// load segments, outputs and extrema are shared with CVODE (solvers/sundials/modal_ivp.hpp); see
// include/geardyn/arkode_solver.hpp.
#include "geardyn/arkode_solver.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "geardyn/cvode_solver.hpp"  // cvode_absolute_tolerances(): the same tolerance convention
#include "solvers/sundials/modal_ivp.hpp"
#include "solvers/sundials/sundials_common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {
namespace {

using detail::LinSolPtr;
using detail::MatrixPtr;
using detail::ModalIvp;
using detail::ModalOde;
using detail::NVectorPtr;
using detail::num;

// RAII for the SUNDIALS handles (declaration order in run() = reverse destruction order).
struct ArkodeDeleter {
  void operator()(void* mem) const { ARKStepFree(&mem); }
};
using ArkodePtr = std::unique_ptr<void, ArkodeDeleter>;

std::string flag_name(int flag) {
  char* p = ARKStepGetReturnFlagName(flag);  // malloc'd by SUNDIALS
  std::string s = p ? p : ("flag " + std::to_string(flag));
  std::free(p);
  return s;
}

const char* hint_for(int flag) {
  switch (flag) {
    case ARK_TOO_MUCH_WORK:
      return "raise simulation.max_steps (steps allowed per output interval) or loosen rtol/atol";
    case ARK_TOO_MUCH_ACC:
      return "loosen rtol (or raise atol): the tolerances are below what double precision can reach";
    case ARK_ERR_FAILURE:
      return "repeated error-test failures: loosen rtol/atol or check the model for a singularity";
    case ARK_CONV_FAILURE:
      return "the implicit stage solve kept failing: loosen rtol/atol";
    case ARK_LSETUP_FAIL:
    case ARK_LSOLVE_FAIL:
      return "the dense linear solver failed (singular iteration matrix)";
    case ARK_RHSFUNC_FAIL:
    case ARK_FIRST_RHSFUNC_ERR:
    case ARK_REPTD_RHSFUNC_ERR:
    case ARK_UNREC_RHSFUNC_ERR:
      return "the right-hand side failed";
    case ARK_MEM_FAIL:
      return "out of memory";
    case ARK_ILL_INPUT:
      return "invalid input to ARKODE (tolerances, times or options)";
    default:
      return "see the ARKODE documentation for this flag";
  }
}

[[noreturn]] void fail(const char* function, int flag, double t, const ModalOde& d) {
  detail::throw_solver_error(function, flag_name(flag), t, d, hint_for(flag));
}


ARKODE_DIRKTableID table_id(ArkodeTable t) {
  switch (t) {
    case ArkodeTable::Esdirk436L2sa: return ARKODE_ESDIRK436L2SA_6_3_4;
    case ArkodeTable::Ark548L2sa: return ARKODE_ARK548L2SA_DIRK_8_4_5;
    case ArkodeTable::Esdirk547L2sa2: break;
  }
  return ARKODE_ESDIRK547L2SA2_7_4_5;
}


// The ARKStep calls the shared driver (solvers/sundials/modal_ivp.hpp) needs.
struct ArkodeIntegrator {
  void* mem;
  ModalOde& ode;
  static constexpr const char* evolve_name = "ARKStepEvolve";
  static constexpr const char* dky_name = "ARKStepGetDky";
  void check(int flag, const char* function, double t) const {
    if (flag < 0) fail(function, flag, t, ode);
  }
  int evolve(double tout, N_Vector y, double* t, bool one_step) {
    return ARKStepEvolve(mem, tout, y, t, one_step ? ARK_ONE_STEP : ARK_NORMAL);
  }
  static bool stopped(int flag) { return flag == ARK_TSTOP_RETURN; }
  int dky(double t, int k, N_Vector out) { return ARKStepGetDky(mem, t, k, out); }
  void set_stop_time(double t) { check(ARKStepSetStopTime(mem, t), "ARKStepSetStopTime", t); }
  void restart(double t, N_Vector y) {
    check(ARKStepReInit(mem, nullptr, geardyn_modal_ode_rhs, t, y), "ARKStepReInit", t);
  }
  int roots = 0;
  void root_init(int n) {
    roots = n;
    check(ARKStepRootInit(mem, n, n > 0 ? geardyn_modal_ode_roots : nullptr), "ARKStepRootInit", 0.0);
    if (n > 0) check(ARKStepSetNoInactiveRootWarn(mem), "ARKStepSetNoInactiveRootWarn", 0.0);
  }
  void set_root_directions(int* dir) {
    if (roots > 0) check(ARKStepSetRootDirection(mem, dir), "ARKStepSetRootDirection", ode.t0);
  }
  void root_info(int* found) { check(ARKStepGetRootInfo(mem, found), "ARKStepGetRootInfo", ode.t0); }
  static bool rooted(int flag) { return flag == ARK_ROOT_RETURN; }
  void last_step(double& lo, double& hi) {
    double tn = 0.0, h = 0.0;
    check(ARKStepGetCurrentTime(mem, &tn), "ARKStepGetCurrentTime", ode.t0);
    check(ARKStepGetLastStep(mem, &h), "ARKStepGetLastStep", ode.t0);
    lo = tn - h;
    hi = tn;
  }
  void add_stats(SolverStats& s) const {
    long v = 0, fe = 0, fi = 0;
    const double t = ode.t0;
    check(ARKStepGetNumSteps(mem, &v), "ARKStepGetNumSteps", t);
    s.steps += v;
    check(ARKStepGetNumRhsEvals(mem, &fe, &fi), "ARKStepGetNumRhsEvals", t);
    s.rhs_evals += fe + fi;
    check(ARKStepGetNumJacEvals(mem, &v), "ARKStepGetNumJacEvals", t);
    s.jac_evals += v;
    check(ARKStepGetNumLinSolvSetups(mem, &v), "ARKStepGetNumLinSolvSetups", t);
    s.lin_setups += v;
    check(ARKStepGetNumErrTestFails(mem, &v), "ARKStepGetNumErrTestFails", t);
    s.err_test_fails += v;
    check(ARKStepGetNumNonlinSolvIters(mem, &v), "ARKStepGetNumNonlinSolvIters", t);
    s.nonlin_iters += v;
    check(ARKStepGetNumNonlinSolvConvFails(mem, &v), "ARKStepGetNumNonlinSolvConvFails", t);
    s.nonlin_conv_fails += v;
    if (roots > 0) {
      check(ARKStepGetNumGEvals(mem, &v), "ARKStepGetNumGEvals", t);
      s.root_evals += v;
    }
  }
  static constexpr const char* too_much_work_flag = "ARK_TOO_MUCH_WORK";
  static const char* too_much_work_hint() { return hint_for(ARK_TOO_MUCH_WORK); }
  // ARKStep integrates no sensitivities (SolverCapabilities::sensitivity is false).
  static bool sensitive() { return false; }
  static void get_sensitivity(double, Eigen::MatrixXd&) {}
  static void set_sensitivity(const Eigen::MatrixXd&) {}
};

}  // namespace

// One SUNDIALS context with its ARKStep memory, vectors, matrix and linear solver, kept between
// solves of the same size (ARKStepReInit). Member order = reverse destruction order.
struct ArkodeWorkspace::Impl {
  sundials::Context ctx;
  detail::DenseHandles h;
  ArkodePtr mem;
  long solves = 0;
};

ArkodeWorkspace::ArkodeWorkspace() : impl_(std::make_unique<Impl>()) {}
ArkodeWorkspace::~ArkodeWorkspace() = default;
ArkodeWorkspace::ArkodeWorkspace(ArkodeWorkspace&&) noexcept = default;
ArkodeWorkspace& ArkodeWorkspace::operator=(ArkodeWorkspace&&) noexcept = default;
long ArkodeWorkspace::solves() const { return impl_->solves; }

Response run_arkode(const Model& m, const Coordinates& co, const SolveRequest& req, ArkodeTable table,
                    ArkodeWorkspace& wsp) {
  ArkodeWorkspace::Impl& ws = wsp.impl();
  const SimulationSettings& opt = req.settings;
  ModalIvp<ArkodeIntegrator> ivp(m, co, req, "arkode");
  ModalOde& d = ivp.ode();
  const sunindextype N = 2 * d.n;
  const bool fresh = !ws.mem || ws.h.n != N;
  if (fresh) {
    ws.mem.reset();
    ws.h.create(ws.ctx, N);
  }
  ++ws.solves;
  N_Vector y = ws.h.y.get();
  std::copy(ivp.x0().data(), ivp.x0().data() + N, N_VGetArrayPointer(y));
  const std::vector<double> atol = cvode_absolute_tolerances(co, opt.atol);
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(ws.h.abstol.get()));
  if (fresh) {
    ws.mem.reset(ARKStepCreate(nullptr, geardyn_modal_ode_rhs, 0.0, y, ws.ctx));
    if (!ws.mem) throw SolverError("ARKStepCreate failed: out of memory or invalid input");
  }
  void* ark = ws.mem.get();
  ArkodeIntegrator integ{ark, d, 0};
  if (fresh) {
    integ.check(ARKStepSetLinearSolver(ark, ws.h.LS.get(), ws.h.A.get()), "ARKStepSetLinearSolver", 0.0);
    integ.check(ARKStepSetJacFn(ark, geardyn_modal_ode_jac), "ARKStepSetJacFn", 0.0);
  } else {
    integ.check(ARKStepReInit(ark, nullptr, geardyn_modal_ode_rhs, 0.0, y), "ARKStepReInit", 0.0);
  }
  // Every per-run setting is set again: a reused workspace must not inherit the previous run's.
#if SUNDIALS_VERSION_MAJOR < 7
  integ.check(ARKStepSetErrHandlerFn(ark, geardyn_modal_ode_err_handler, &d), "ARKStepSetErrHandlerFn", 0.0);
#endif
  integ.check(ARKStepSetUserData(ark, &d), "ARKStepSetUserData", 0.0);
  integ.check(ARKStepSVtolerances(ark, opt.rtol, ws.h.abstol.get()), "ARKStepSVtolerances", 0.0);
  integ.check(ARKStepSetTableNum(ark, table_id(table), ARKODE_ERK_NONE), "ARKStepSetTableNum", 0.0);
  if (d.linear_within_modes()) {
    // Linear in x with a constant Jacobian, or so between events (piecewise-linear laws such as
    // backlash): every event restarts ARKODE, whose first step after a restart builds a fresh
    // Jacobian and Newton matrix, so the shortcuts below hold within each contact state.
    integ.check(ARKStepSetLinear(ark, 0), "ARKStepSetLinear", 0.0);
    integ.check(ARKStepSetLSetupFrequency(ark, 0), "ARKStepSetLSetupFrequency", 0.0);  // ARKODE's default
    // Each stage solve is exact for a linear system, so f at the stage follows from the solve
    // instead of another RHS call: 30–40 % fewer RHS evaluations (benchmarks/, same errors).
    integ.check(ARKStepSetDeduceImplicitRhs(ark, SUNTRUE), "ARKStepSetDeduceImplicitRhs", 0.0);
  } else {
    integ.check(ARKStepSetNonlinear(ark), "ARKStepSetNonlinear", 0.0);
    // Rebuild the Newton matrix every step. With ARKODE's default (every 20 steps, or when γ moves
    // by 20 %) the lagged matrix leaves the stiff mesh mode's stages under-resolved: measured on the
    // paper model through the non-linear path (2.5 s, rtol 1e-10), mesh force 6.7e-4 from exact with
    // 3009 convergence failures; rebuilt every step 8.9e-11 and none, for 2.7x the time.
    integ.check(ARKStepSetLSetupFrequency(ark, 1), "ARKStepSetLSetupFrequency", 0.0);
    integ.check(ARKStepSetDeduceImplicitRhs(ark, SUNFALSE), "ARKStepSetDeduceImplicitRhs", 0.0);
  }
  integ.check(ARKStepSetMaxNumSteps(ark, opt.max_steps), "ARKStepSetMaxNumSteps", 0.0);
  return ivp.run(integ, y, ws.h.tmp.get());
}

ArkodeTable parse_arkode_table(const std::string& name) {
  if (name == "esdirk547") return ArkodeTable::Esdirk547L2sa2;
  if (name == "esdirk436") return ArkodeTable::Esdirk436L2sa;
  if (name == "ark548") return ArkodeTable::Ark548L2sa;
  throw InputError("arkode table = '" + name + "': expected 'esdirk547', 'esdirk436' or 'ark548'");
}

Response ArkodeSolver::run(const Model& m, const Coordinates& co, const SolveRequest& req) {
  return run_arkode(m, co, req, table_, ws_);
}

Response solve_arkode(const Model& m, const Coordinates& co, const ArkodeOptions& opt) {
  SolveRequest req = SolveRequest::make(m, co, opt);
  req.outputs = {opt.record_steps, opt.locate_extrema};
  req.progress = opt.progress;
  ArkodeSolver s(opt.table);
  return s.solve(m, co, req);
}

Response solve_arkode(const Model& m, const Coordinates& co) {
  return solve_arkode(m, co, ArkodeOptions::from_settings(m.simulation));
}

}  // namespace geardyn
