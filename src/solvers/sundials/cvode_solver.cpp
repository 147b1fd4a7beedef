#include "geardyn/cvode_solver.hpp"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Eigenvalues>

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

// ---------------------------------------------------------------------------------------------
// CVODE memory (the vector, matrix and linear-solver handles are in solvers/sundials/sundials_common.hpp).
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

// An owned N_Vector array (forward sensitivities and their tolerances).
struct VectorArray {
  N_Vector* v = nullptr;
  int count = 0;
  VectorArray() = default;
  VectorArray(const VectorArray&) = delete;
  VectorArray& operator=(const VectorArray&) = delete;
  ~VectorArray() { reset(); }
  void reset() {
    if (v) N_VDestroyVectorArray(v, count);
    v = nullptr;
    count = 0;
  }
  void make(N_Vector like, int n) {
    reset();
    v = N_VCloneVectorArray(n, like);
    if (!v) throw SolverError("N_VCloneVectorArray failed: out of memory");
    count = n;
  }
};

}  // namespace

// One SUNDIALS context with its CVODE memory, vectors, matrix and linear solver, kept between solves
// of the same size and method (CVodeReInit instead of CVodeCreate/CVodeInit). Member order =
// reverse destruction order: CVODE memory is freed first, the context last.
struct CvodeWorkspace::Impl {
  sundials::Context ctx;
  int lmm = -1;        // CV_BDF or CV_ADAMS
  int max_order = -1;  // CVODE cannot raise the maximum order of existing memory
  detail::DenseHandles h;
  VectorArray yS, abstolS;  // forward sensitivities ∂x/∂x0 (one vector per column) and their atol
  bool sens_init = false;   // CVodeSensInit was called on mem
  CvodePtr mem;
  long solves = 0;
};

CvodeWorkspace::CvodeWorkspace() : impl_(std::make_unique<Impl>()) {}
CvodeWorkspace::~CvodeWorkspace() = default;
CvodeWorkspace::CvodeWorkspace(CvodeWorkspace&&) noexcept = default;
CvodeWorkspace& CvodeWorkspace::operator=(CvodeWorkspace&&) noexcept = default;
long CvodeWorkspace::solves() const { return impl_->solves; }

namespace {

// ---------------------------------------------------------------------------------------------
std::string flag_name(int flag) {
  char* p = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
  std::string s = p ? p : ("flag " + std::to_string(flag));
  std::free(p);
  return s;
}

const char* hint_for(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return "raise simulation.max_steps (steps allowed per output interval) or loosen rtol/atol";
    case CV_TOO_MUCH_ACC:
      return "loosen rtol (or raise atol): the tolerances are below what double precision can reach";
    case CV_ERR_FAILURE:
      return "repeated error-test failures: loosen rtol/atol or check the model for a singularity";
    case CV_CONV_FAILURE:
      return "Newton iteration kept failing: loosen rtol/atol or use method = bdf";
    case CV_LSETUP_FAIL:
    case CV_LSOLVE_FAIL:
      return "the dense linear solver failed (singular iteration matrix)";
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
      return "the right-hand side failed";
    case CV_MEM_FAIL:
      return "out of memory";
    case CV_ILL_INPUT:
      return "invalid input to CVODE (tolerances, times or options)";
    default:
      return "see the CVODE documentation for this flag";
  }
}

[[noreturn]] void fail(const char* function, int flag, double t, const ModalOde& d) {
  detail::throw_solver_error(function, flag_name(flag), t, d, hint_for(flag));
}

// The CVODE calls the shared driver (solvers/sundials/modal_ivp.hpp) needs.
struct CvodeIntegrator {
  void* mem;
  ModalOde& ode;
  static constexpr const char* evolve_name = "CVode";
  static constexpr const char* dky_name = "CVodeGetDky";
  void check(int flag, const char* function, double t) const {
    if (flag < 0) fail(function, flag, t, ode);
  }
  int evolve(double tout, N_Vector y, double* t, bool one_step) {
    return CVode(mem, tout, y, t, one_step ? CV_ONE_STEP : CV_NORMAL);
  }
  static bool stopped(int flag) { return flag == CV_TSTOP_RETURN; }
  int dky(double t, int k, N_Vector out) { return CVodeGetDky(mem, t, k, out); }
  void set_stop_time(double t) { check(CVodeSetStopTime(mem, t), "CVodeSetStopTime", t); }
  void restart(double t, N_Vector y) {
    check(CVodeReInit(mem, t, y), "CVodeReInit", t);
    if (ns > 0) check(CVodeSensReInit(mem, CV_STAGGERED, yS), "CVodeSensReInit", t);
  }
  // Forward sensitivities (CVODES): ns columns of ∂x/∂x0 in yS.
  N_Vector* yS = nullptr;
  int ns = 0;
  bool sensitive() const { return ns > 0; }
  void get_sensitivity(double t, Eigen::MatrixXd& S) {
    check(CVodeGetSensDky(mem, t, 0, yS), "CVodeGetSensDky", t);
    const auto N = static_cast<Eigen::Index>(2 * ode.n);
    S.resize(N, ns);
    for (int j = 0; j < ns; ++j) S.col(j) = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(yS[j]), N);
  }
  void set_sensitivity(const Eigen::MatrixXd& S) {
    for (int j = 0; j < ns; ++j) Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(yS[j]), S.rows()) = S.col(j);
  }
  int roots = 0;
  void root_init(int n) {
    roots = n;
    check(CVodeRootInit(mem, n, n > 0 ? geardyn_modal_ode_roots : nullptr), "CVodeRootInit", 0.0);
    if (n > 0) check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn", 0.0);
  }
  void set_root_directions(int* dir) {
    if (roots > 0) check(CVodeSetRootDirection(mem, dir), "CVodeSetRootDirection", ode.t0);
  }
  void root_info(int* found) { check(CVodeGetRootInfo(mem, found), "CVodeGetRootInfo", ode.t0); }
  static bool rooted(int flag) { return flag == CV_ROOT_RETURN; }
  void last_step(double& lo, double& hi) {
    double tn = 0.0, h = 0.0;
    check(CVodeGetCurrentTime(mem, &tn), "CVodeGetCurrentTime", ode.t0);
    check(CVodeGetLastStep(mem, &h), "CVodeGetLastStep", ode.t0);
    lo = tn - h;
    hi = tn;
  }
  void add_stats(SolverStats& s) const {
    long v = 0;
    const double t = ode.t0;
    check(CVodeGetNumSteps(mem, &v), "CVodeGetNumSteps", t);
    s.steps += v;
    check(CVodeGetNumRhsEvals(mem, &v), "CVodeGetNumRhsEvals", t);
    s.rhs_evals += v;
    check(CVodeGetNumJacEvals(mem, &v), "CVodeGetNumJacEvals", t);
    s.jac_evals += v;
    check(CVodeGetNumLinSolvSetups(mem, &v), "CVodeGetNumLinSolvSetups", t);
    s.lin_setups += v;
    check(CVodeGetNumErrTestFails(mem, &v), "CVodeGetNumErrTestFails", t);
    s.err_test_fails += v;
    check(CVodeGetNumNonlinSolvIters(mem, &v), "CVodeGetNumNonlinSolvIters", t);
    s.nonlin_iters += v;
    check(CVodeGetNumNonlinSolvConvFails(mem, &v), "CVodeGetNumNonlinSolvConvFails", t);
    s.nonlin_conv_fails += v;
    if (roots > 0) {
      check(CVodeGetNumGEvals(mem, &v), "CVodeGetNumGEvals", t);
      s.root_evals += v;
    }
  }
  static constexpr const char* too_much_work_flag = "CV_TOO_MUCH_WORK";
  static const char* too_much_work_hint() { return hint_for(CV_TOO_MUCH_WORK); }
};

}  // namespace

namespace {

// ∂x/∂x0 from the identity, by the staggered corrector with the analytic right-hand side
// Ṡ = J S (geardyn_modal_ode_sens), in the error test. Column j's absolute tolerance is the state's
// scaled by rtol / atol_j: in balanced units ([q, q̇/ω], where the state's atol is uniform) an
// entry of S of order one is held to rtol and a small one to rtol absolute.
void start_sensitivities(CvodeWorkspace::Impl& ws, CvodeIntegrator& integ, int N, double rtol,
                         const std::vector<double>& atol) {
  void* cv = integ.mem;
  if (ws.yS.count != N) {
    ws.yS.make(ws.h.y.get(), N);
    ws.abstolS.make(ws.h.y.get(), N);
  }
  for (int j = 0; j < N; ++j) {
    double* s = N_VGetArrayPointer(ws.yS.v[j]);
    double* a = N_VGetArrayPointer(ws.abstolS.v[j]);
    for (int i = 0; i < N; ++i) {
      s[i] = i == j ? 1.0 : 0.0;
      a[i] = rtol * atol[static_cast<std::size_t>(i)] / atol[static_cast<std::size_t>(j)];
    }
  }
  // CVodeSensInit takes the sensitivity right-hand side's user data from CVodeSetUserData at that
  // moment and CVodeSensReInit keeps it (SUNDIALS 6.4 cvodes.c: cv_fS_data): on a reused memory it
  // would still point at the previous solve's ModalOde. So the sensitivities are set up afresh.
  if (ws.sens_init) CVodeSensFree(cv);
  ws.sens_init = false;
  integ.check(CVodeSensInit(cv, N, CV_STAGGERED, geardyn_modal_ode_sens, ws.yS.v), "CVodeSensInit", 0.0);
  ws.sens_init = true;
  integ.check(CVodeSensSVtolerances(cv, rtol, ws.abstolS.v), "CVodeSensSVtolerances", 0.0);
  integ.check(CVodeSetSensErrCon(cv, SUNTRUE), "CVodeSetSensErrCon", 0.0);
  integ.yS = ws.yS.v;
  integ.ns = N;
}

}  // namespace

Response run_cvode(const Model& m, const Coordinates& co, const SolveRequest& req, CvodeWorkspace& wsp) {
  CvodeWorkspace::Impl& ws = wsp.impl();
  const SimulationSettings& opt = req.settings;
  ModalIvp<CvodeIntegrator> ivp(m, co, req, "cvode");
  ModalOde& d = ivp.ode();
  const sunindextype N = 2 * d.n;

  const int lmm = opt.method == CvodeMethod::Bdf ? CV_BDF : CV_ADAMS;
  const bool fresh = !ws.mem || ws.h.n != N || ws.lmm != lmm || ws.max_order != opt.max_order;
  if (fresh) {
    ws.mem.reset();
    ws.h.create(ws.ctx, N);
    ws.mem.reset(CVodeCreate(lmm, ws.ctx));
    if (!ws.mem) throw SolverError("CVodeCreate failed: out of memory");
    ws.lmm = lmm;
    ws.max_order = opt.max_order;
    ws.sens_init = false;
  }
  ++ws.solves;
  N_Vector y = ws.h.y.get();
  std::copy(ivp.x0().data(), ivp.x0().data() + N, N_VGetArrayPointer(y));
  const std::vector<double> atol = cvode_absolute_tolerances(co, opt.atol);
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(ws.h.abstol.get()));
  void* cv = ws.mem.get();
  CvodeIntegrator integ{cv, d};

#if SUNDIALS_VERSION_MAJOR < 7
  integ.check(CVodeSetErrHandlerFn(cv, geardyn_modal_ode_err_handler, &d), "CVodeSetErrHandlerFn", 0.0);
#endif
  if (fresh) {
    integ.check(CVodeInit(cv, geardyn_modal_ode_rhs, 0.0, y), "CVodeInit", 0.0);
    integ.check(CVodeSetLinearSolver(cv, ws.h.LS.get(), ws.h.A.get()), "CVodeSetLinearSolver", 0.0);
    integ.check(CVodeSetJacFn(cv, geardyn_modal_ode_jac), "CVodeSetJacFn", 0.0);
    if (opt.max_order > 0) integ.check(CVodeSetMaxOrd(cv, opt.max_order), "CVodeSetMaxOrd", 0.0);
  } else {
    // Same size and method: keep the memory, restart at t = 0 (order 1, counters reset).
    integ.check(CVodeReInit(cv, 0.0, y), "CVodeReInit", 0.0);
  }
  // Every per-run setting is set again: a reused workspace must not inherit the previous run's.
  integ.check(CVodeSetUserData(cv, &d), "CVodeSetUserData", 0.0);
  integ.check(CVodeSVtolerances(cv, opt.rtol, ws.h.abstol.get()), "CVodeSVtolerances", 0.0);
  integ.check(CVodeSetMaxNumSteps(cv, opt.max_steps), "CVodeSetMaxNumSteps", 0.0);
  if (req.outputs.sensitivity) start_sensitivities(ws, integ, static_cast<int>(N), opt.rtol, atol);
  else if (ws.sens_init) {
    CVodeSensFree(cv);
    ws.sens_init = false;
  }
  double h_max = opt.max_step;
  if (h_max < 0.0) h_max = opt.method == CvodeMethod::Bdf ? cvode_auto_max_step(co, opt.max_order) : 0.0;
  integ.check(CVodeSetMaxStep(cv, h_max > 0.0 ? h_max : 0.0), "CVodeSetMaxStep", 0.0);  // 0 = no limit
  if (opt.method == CvodeMethod::Bdf)
    integ.check(CVodeSetStabLimDet(cv, opt.stab_lim_det ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet", 0.0);
  return ivp.run(integ, y, ws.h.tmp.get());
}

namespace {

// Smallest r > 0 at which BDF of order k (1..5) becomes unstable for hλ = r·dir (|dir| = 1): some
// root of  Σ_{j=1..k} (1/j)(ζ−1)^j ζ^{k−j} − hλ ζ^k  leaves the unit disc. +inf if none up to kRMax.
double bdf_instability_onset(int k, std::complex<double> dir) {
  using C = std::complex<double>;
  auto unstable = [&](double r) {
    // Coefficients c[0..k] of the polynomial in ζ (c[k] the leading one).
    std::vector<C> c(static_cast<std::size_t>(k + 1), C(0.0));
    for (int j = 1; j <= k; ++j) {
      // (ζ − 1)^j ζ^{k−j}: binomial expansion
      double binom = 1.0;
      for (int i = 0; i <= j; ++i) {
        const double term = binom * (((j - i) % 2) ? -1.0 : 1.0);  // coefficient of ζ^i in (ζ−1)^j
        c[static_cast<std::size_t>(i + k - j)] += term / j;
        binom = binom * (j - i) / (i + 1);
      }
    }
    c[static_cast<std::size_t>(k)] -= r * dir;
    Eigen::MatrixXcd comp = Eigen::MatrixXcd::Zero(k, k);  // companion matrix
    for (int i = 0; i < k; ++i) comp(0, i) = -c[static_cast<std::size_t>(k - 1 - i)] / c[static_cast<std::size_t>(k)];
    for (int i = 1; i < k; ++i) comp(i, i - 1) = 1.0;
    const Eigen::VectorXcd z = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(comp, false).eigenvalues();
    return z.cwiseAbs().maxCoeff() > 1.0 + 1e-10;
  };
  constexpr double kRMin = 1e-3, kRMax = 50.0, kGrowth = 1.005;
  double lo = 0.0;
  for (double r = kRMin; r <= kRMax; r *= kGrowth) {
    if (unstable(r)) {
      double a = lo, b = r;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (a + b);
        (unstable(mid) ? b : a) = mid;
      }
      return a;
    }
    lo = r;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

double cvode_auto_max_step(const Coordinates& co, int max_order) {
  constexpr double kSafety = 0.9;  // fraction of the onset of instability
  const int q = max_order <= 0 ? 5 : std::min(max_order, 5);
  if (q <= 2) return 0.0;
  std::vector<Eigen::Index> el;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(co.n); ++j)
    if (!co.rigid[static_cast<std::size_t>(j)] && co.omega[j] > 0.0) el.push_back(j);
  const auto ne = static_cast<Eigen::Index>(el.size());
  if (ne == 0) return 0.0;
  // Elastic block of the Jacobian in [q, q̇/ω] (balanced) coordinates.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * ne, 2 * ne);
  for (Eigen::Index a = 0; a < ne; ++a) {
    const double wa = co.omega[el[static_cast<std::size_t>(a)]];
    A(a, ne + a) = wa;
    A(ne + a, a) = -co.omega2[el[static_cast<std::size_t>(a)]] / wa;
    for (Eigen::Index b = 0; b < ne; ++b)
      A(ne + a, ne + b) = -co.Chat(el[static_cast<std::size_t>(a)], el[static_cast<std::size_t>(b)]) *
                          co.omega[el[static_cast<std::size_t>(b)]] / wa;
  }
  const Eigen::VectorXcd lam = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  double h = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < lam.size(); ++i) {
    const std::complex<double> l = lam[i];
    if (!(l.imag() > 0.0) || !(l.real() < 0.0)) continue;  // one of each conjugate pair; decaying
    const double mag = std::abs(l);
    for (int k = 3; k <= q; ++k) h = std::min(h, kSafety * bdf_instability_onset(k, l / mag) / mag);
  }
  return std::isfinite(h) ? h : 0.0;
}

std::vector<double> cvode_absolute_tolerances(const Coordinates& co, double atol) {
  const auto n = static_cast<Eigen::Index>(co.n);
  double omega_min = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < n; ++j)
    if (!co.rigid[static_cast<std::size_t>(j)] && co.omega[j] > 0.0) omega_min = std::min(omega_min, co.omega[j]);
  if (!std::isfinite(omega_min)) omega_min = 1.0;
  std::vector<double> a(static_cast<std::size_t>(2 * n));
  for (Eigen::Index j = 0; j < n; ++j) {
    const bool rigid = co.rigid[static_cast<std::size_t>(j)] || !(co.omega[j] > 0.0);
    a[static_cast<std::size_t>(j)] = atol;
    a[static_cast<std::size_t>(n + j)] = atol * (rigid ? omega_min : co.omega[j]);
  }
  return a;
}

Response CvodeSolver::run(const Model& m, const Coordinates& co, const SolveRequest& req) {
  return run_cvode(m, co, req, ws_);
}

namespace {

SolveRequest request_of(const Model& m, const Coordinates& co, const CvodeOptions& opt) {
  SolveRequest req = SolveRequest::make(m, co, opt);
  req.outputs = {opt.record_steps, opt.locate_extrema};
  req.progress = opt.progress;
  return req;
}

}  // namespace

Response solve_cvode(const Model& m, const Coordinates& co, const CvodeOptions& opt, CvodeWorkspace& ws) {
  const SolveRequest req = request_of(m, co, opt);
  check_solver_supports(SolverKind::Cvode, co, req);
  return run_cvode(m, co, req, ws);
}

Response solve_cvode(const Model& m, const Coordinates& co, const CvodeOptions& opt) {
  CvodeSolver s;
  return s.solve(m, co, request_of(m, co, opt));
}

Response solve_cvode(const Model& m, const Coordinates& co) {
  return solve_cvode(m, co, CvodeOptions::from_settings(m.simulation));
}

}  // namespace geardyn
