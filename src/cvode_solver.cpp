#include "geardyn/cvode_solver.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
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

#include "detail/sundials_common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {
namespace {

using detail::LinSolPtr;
using detail::MatrixPtr;
using detail::NVectorPtr;
using detail::num;

// ---------------------------------------------------------------------------------------------
// CVODE memory (the vector, matrix and linear-solver handles are in detail/sundials_common.hpp).
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

}  // namespace

// One SUNDIALS context with its CVODE memory, vectors, matrix and linear solver, kept between solves
// of the same size and method (CVodeReInit instead of CVodeCreate/CVodeInit). Member order =
// reverse destruction order: CVODE memory is freed first, the context last.
struct CvodeWorkspace::Impl {
  sundials::Context ctx;
  sunindextype n = 0;
  int lmm = -1;        // CV_BDF or CV_ADAMS
  int max_order = -1;  // CVODE cannot raise the maximum order of existing memory
  NVectorPtr y, tmp, abstol;
  MatrixPtr A;
  LinSolPtr LS;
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
// Everything the callbacks read: plain arrays, set up once per segment, no allocation in the hot path.
struct OdeData {
  int n = 0;                   // modes; the state has 2n entries
  std::vector<double> omega2;  // Λ diagonal, 1/s²
  std::vector<double> chat;    // Ĉ row-major n×n, 1/s
  // Forcing B·u(t) on the current segment: f0 + f1·(t − t0) + Σ_h coef_h · sin(Ω_h t + φ_h)
  double t0 = 0.0;
  std::vector<double> f0, f1;  // rad/s², rad/s³
  std::vector<double> h_omega, h_phase, h_coef;  // h_coef row h = B column of its rotor · amplitude
  std::string cvode_message;   // last message from CVODE's error handler
  std::string rhs_error;       // what an exception in the RHS said
};

extern "C" int rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  try {
    const OdeData& d = *static_cast<const OdeData*>(user_data);
    const double* x = N_VGetArrayPointer(y);
    double* f = N_VGetArrayPointer(ydot);
    const int n = d.n;
    const double* q = x;
    const double* v = x + n;
    const double* w2 = d.omega2.data();
    const double* c = d.chat.data();
    const double* f0 = d.f0.data();
    const double* f1 = d.f1.data();
    const double s = t - d.t0;
    for (int i = 0; i < n; ++i) f[i] = v[i];
    for (int i = 0; i < n; ++i) {
      double a = f0[i] + f1[i] * s - w2[i] * q[i];
      const double* ci = c + static_cast<std::ptrdiff_t>(i) * n;
      for (int j = 0; j < n; ++j) a -= ci[j] * v[j];
      f[n + i] = a;
    }
    const std::size_t nh = d.h_omega.size();
    for (std::size_t h = 0; h < nh; ++h) {
      const double sn = std::sin(d.h_omega[h] * t + d.h_phase[h]);
      const double* b = d.h_coef.data() + h * static_cast<std::size_t>(n);
      for (int i = 0; i < n; ++i) f[n + i] += b[i] * sn;
    }
    return 0;
  } catch (const std::exception& e) {
    try {
      static_cast<OdeData*>(user_data)->rhs_error = e.what();
    } catch (...) {
    }
    return -1;
  } catch (...) {
    return -1;
  }
}

// Constant Jacobian [[0, I], [−Λ, −Ĉ]]. CVODE zeroes J before the call.
extern "C" int jac_fn(sunrealtype, N_Vector, N_Vector, SUNMatrix J, void* user_data, N_Vector,
                      N_Vector, N_Vector) {
  try {
    const OdeData& d = *static_cast<const OdeData*>(user_data);
    const sunindextype n = d.n;
    for (sunindextype i = 0; i < n; ++i) {
      SM_ELEMENT_D(J, i, n + i) = 1.0;
      SM_ELEMENT_D(J, n + i, i) = -d.omega2[static_cast<std::size_t>(i)];
      for (sunindextype j = 0; j < n; ++j)
        SM_ELEMENT_D(J, n + i, n + j) = -d.chat[static_cast<std::size_t>(i * n + j)];
    }
    return 0;
  } catch (...) {
    return -1;
  }
}

#if SUNDIALS_VERSION_MAJOR < 7
extern "C" void err_handler(int, const char*, const char*, char* msg, void* user_data) {
  try {
    static_cast<OdeData*>(user_data)->cvode_message = msg ? msg : "";
  } catch (...) {
  }
}
#endif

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

[[noreturn]] void fail(const char* function, int flag, double t, const OdeData& d) {
  std::ostringstream os;
  os.precision(17);
  os << function << " failed with " << flag_name(flag) << " at t = " << t << " s";
  if (!d.cvode_message.empty()) os << ": " << d.cvode_message;
  if (!d.rhs_error.empty()) os << " (right-hand side: " << d.rhs_error << ")";
  os << "; hint: " << hint_for(flag);
  throw SolverError(os.str());
}

void check(int flag, const char* function, double t, const OdeData& d) {
  if (flag < 0) fail(function, flag, t, d);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("cvode options: " + what);
}


void validate_options(const CvodeOptions& o) {
  require(std::isfinite(o.t_end) && o.t_end > 0.0, "t_end = " + num(o.t_end) + " s must be > 0");
  require(std::isfinite(o.dt) && o.dt > 0.0 && o.dt <= o.t_end,
          "dt = " + num(o.dt) + " s must satisfy 0 < dt <= t_end = " + num(o.t_end));
  require(std::isfinite(o.rtol) && o.rtol > 0.0 && o.rtol < 1.0,
          "rtol = " + num(o.rtol) + " must satisfy 0 < rtol < 1");
  require(std::isfinite(o.atol) && o.atol > 0.0, "atol = " + num(o.atol) + " rad must be > 0");
  const int top = o.method == CvodeMethod::Bdf ? 5 : 12;
  require(o.max_order >= 0 && o.max_order <= top,
          "max_order = " + std::to_string(o.max_order) + " must be 0 (default) or 1.." +
              std::to_string(top) + (o.method == CvodeMethod::Bdf ? " for BDF" : " for Adams"));
  require(o.max_steps > 0, "max_steps = " + std::to_string(o.max_steps) + " must be > 0");
  require(std::isfinite(o.max_step), "max_step = " + num(o.max_step) + " s must be finite");
  require(std::isfinite(o.wall_budget_seconds) && o.wall_budget_seconds >= 0.0,
          "wall_budget_seconds = " + num(o.wall_budget_seconds) + " must be >= 0");
}

// Element loads as one dense (shafts + meshes) × 2n matrix acting on x = [q, q̇]:
// L = [k_e G_e, c_e G_e]. Applied to ẋ it gives d(load)/dt (the model is linear).
struct LoadMap {
  int rows = 0, cols = 0;
  std::vector<double> a;  // row-major
  void apply(const double* x, double* out) const {
    for (int r = 0; r < rows; ++r) {
      const double* ar = a.data() + static_cast<std::ptrdiff_t>(r) * cols;
      double s = 0.0;
      for (int j = 0; j < cols; ++j) s += ar[j] * x[j];
      out[r] = s;
    }
  }
};

LoadMap make_load_map(const Coordinates& co) {
  LoadMap L;
  const int n = static_cast<int>(co.n);
  std::vector<std::size_t> rows = co.shaft_rows;
  rows.insert(rows.end(), co.mesh_rows.begin(), co.mesh_rows.end());
  L.rows = static_cast<int>(rows.size());
  L.cols = 2 * n;
  L.a.assign(static_cast<std::size_t>(L.rows * L.cols), 0.0);
  for (int r = 0; r < L.rows; ++r) {
    const auto e = static_cast<Eigen::Index>(rows[static_cast<std::size_t>(r)]);
    for (int j = 0; j < n; ++j) {
      L.a[static_cast<std::size_t>(r * L.cols + j)] = co.k[e] * co.G(e, j);
      L.a[static_cast<std::size_t>(r * L.cols + n + j)] = co.c[e] * co.G(e, j);
    }
  }
  return L;
}

class Solver {
 public:
  Solver(const Model& m, const Coordinates& co, const CvodeOptions& opt)
      : m_(m), co_(co), opt_(opt), loads_(m), n_(static_cast<int>(co.n)), lmap_(make_load_map(co)) {}

  Response run(CvodeWorkspace::Impl& ws);

 private:
  void setup_data();
  void set_segment(double t0);
  void process_step(void* mem, double t_prev, double t, const double* y);
  void locate_extrema(void* mem, double t_prev, double t);
  void emit_outputs(void* mem, double t, bool final_stop, const double* y);
  void add_stats(void* mem);
  void check_budget(double t);

  const Model& m_;
  const Coordinates& co_;
  const CvodeOptions& opt_;
  LoadSet loads_;
  int n_;
  LoadMap lmap_;
  OdeData d_;
  Response r_;
  Eigen::VectorXd grid_;
  Eigen::Index next_out_ = 0;
  long steps_since_output_ = 0;
  long step_count_ = 0;
  std::chrono::steady_clock::time_point start_;
  double next_progress_ = 0.0;
  // scratch (allocated once)
  N_Vector tmp_ = nullptr;  // dense-output vector (owned by run())
  Eigen::VectorXd xs_;
  std::vector<double> dl0_, dl1_, dlm_, lv_;
  std::vector<double> u0_, s0_;
};

void Solver::setup_data() {
  const auto n = static_cast<std::size_t>(n_);
  d_.n = n_;
  d_.omega2.resize(n);
  d_.chat.resize(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    d_.omega2[i] = co_.rigid[i] ? 0.0 : co_.omega2[static_cast<Eigen::Index>(i)];
    // Coordinates already zeroes Ĉ's rigid-body rows/columns when that is exact (no ground
    // damper); with a ground damper (road load) they carry real damping and must stay.
    for (std::size_t j = 0; j < n; ++j)
      d_.chat[i * n + j] = co_.Chat(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
  d_.f0.assign(n, 0.0);
  d_.f1.assign(n, 0.0);
  for (const Harmonic& h : loads_.harmonics()) {
    d_.h_omega.push_back(h.omega);
    d_.h_phase.push_back(h.phase);
    for (std::size_t i = 0; i < n; ++i)
      d_.h_coef.push_back(co_.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(h.rotor)) *
                          h.amplitude);
  }
  u0_.assign(n, 0.0);
  s0_.assign(n, 0.0);
}

// Forcing for the segment that starts at t0: u(t) = p + s·(t − t0) + harmonics.
void Solver::set_segment(double t0) {
  loads_.polynomial(t0, u0_.data(), s0_.data());
  d_.t0 = t0;
  for (int i = 0; i < n_; ++i) {
    double a = 0.0, b = 0.0;
    for (int j = 0; j < n_; ++j) {
      a += co_.B(i, j) * u0_[static_cast<std::size_t>(j)];
      b += co_.B(i, j) * s0_[static_cast<std::size_t>(j)];
    }
    d_.f0[static_cast<std::size_t>(i)] = a;
    d_.f1[static_cast<std::size_t>(i)] = b;
  }
}

void Solver::check_budget(double t) {
  if (opt_.wall_budget_seconds > 0.0) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (el > opt_.wall_budget_seconds)
      throw SolverError("CVode stopped at t = " + num(t) + " s: wall-clock budget of " +
                        num(opt_.wall_budget_seconds) + " s exceeded; hint: raise the budget or loosen rtol");
  }
  if (opt_.progress && t >= next_progress_) {
    opt_.progress(t, opt_.t_end);
    next_progress_ = t + 0.005 * opt_.t_end;
  }
}

// Output samples with times in (previous step, t]; at the final stop all remaining ones.
void Solver::emit_outputs(void* mem, double t, bool final_stop, const double* y) {
  const Eigen::Index N = grid_.size();
  double* tv = N_VGetArrayPointer(tmp_);
  while (next_out_ < N && (grid_[next_out_] <= t || final_stop)) {
    const double tq = std::min(grid_[next_out_], t);
    if (tq == t) {
      std::copy(y, y + 2 * n_, xs_.data());
    } else {
      check(CVodeGetDky(mem, tq, 0, tmp_), "CVodeGetDky", tq, d_);
      std::copy(tv, tv + 2 * n_, xs_.data());
    }
    store_sample(co_, xs_, next_out_, r_);
    ++next_out_;
    steps_since_output_ = 0;
  }
}

// Extrema of each element load inside the last step [t_prev, t]: sign changes of d(load)/dt on
// the step's dense output, refined by the Illinois variant of regula falsi.
void Solver::locate_extrema(void* mem, double t_prev, double t) {
  const int E = lmap_.rows;
  if (E == 0 || !(t > t_prev)) return;
  double* tv = N_VGetArrayPointer(tmp_);
  check(CVodeGetDky(mem, t_prev, 1, tmp_), "CVodeGetDky", t_prev, d_);
  lmap_.apply(tv, dl0_.data());
  check(CVodeGetDky(mem, t, 1, tmp_), "CVodeGetDky", t, d_);
  lmap_.apply(tv, dl1_.data());
  constexpr int kMaxIterations = 40;
  const double t_tol = 1e-9 * (t - t_prev) + 4.0 * std::numeric_limits<double>::epsilon() * std::abs(t);
  for (int e = 0; e < E; ++e) {
    double fa = dl0_[static_cast<std::size_t>(e)], fb = dl1_[static_cast<std::size_t>(e)];
    if (!(fa * fb < 0.0)) continue;
    double a = t_prev, b = t;
    int side = 0;
    double tr = 0.5 * (a + b);
    for (int it = 0; it < kMaxIterations && (b - a) > t_tol; ++it) {
      tr = (a * fb - b * fa) / (fb - fa);
      if (!(tr > a && tr < b)) tr = 0.5 * (a + b);
      check(CVodeGetDky(mem, tr, 1, tmp_), "CVodeGetDky", tr, d_);
      lmap_.apply(tv, dlm_.data());
      const double fr = dlm_[static_cast<std::size_t>(e)];
      if (fr == 0.0) break;
      if ((fr < 0.0) == (fa < 0.0)) {
        a = tr;
        fa = fr;
        if (side == -1) fb *= 0.5;
        side = -1;
      } else {
        b = tr;
        fb = fr;
        if (side == 1) fa *= 0.5;
        side = 1;
      }
    }
    check(CVodeGetDky(mem, tr, 0, tmp_), "CVodeGetDky", tr, d_);
    lmap_.apply(tv, lv_.data());
    r_.add_extra(tr, lv_.data());
  }
}

void Solver::process_step(void* mem, double t_prev, double t, const double* y) {
  if (opt_.locate_extrema) locate_extrema(mem, t_prev, t);
  const int E = lmap_.rows;
  if (E > 0) {
    lmap_.apply(y, lv_.data());
    r_.add_extra(t, lv_.data());
  }
}

void Solver::add_stats(void* mem) {
  long v = 0;
  SolverStats& s = r_.stats;
  const double t = d_.t0;
  check(CVodeGetNumSteps(mem, &v), "CVodeGetNumSteps", t, d_);
  s.steps += v;
  check(CVodeGetNumRhsEvals(mem, &v), "CVodeGetNumRhsEvals", t, d_);
  s.rhs_evals += v;
  check(CVodeGetNumJacEvals(mem, &v), "CVodeGetNumJacEvals", t, d_);
  s.jac_evals += v;
  check(CVodeGetNumLinSolvSetups(mem, &v), "CVodeGetNumLinSolvSetups", t, d_);
  s.lin_setups += v;
  check(CVodeGetNumErrTestFails(mem, &v), "CVodeGetNumErrTestFails", t, d_);
  s.err_test_fails += v;
  check(CVodeGetNumNonlinSolvIters(mem, &v), "CVodeGetNumNonlinSolvIters", t, d_);
  s.nonlin_iters += v;
  check(CVodeGetNumNonlinSolvConvFails(mem, &v), "CVodeGetNumNonlinSolvConvFails", t, d_);
  s.nonlin_conv_fails += v;
}

Response Solver::run(CvodeWorkspace::Impl& ws) {
  validate_options(opt_);
  start_ = std::chrono::steady_clock::now();
  grid_ = output_grid(opt_.t_end, opt_.dt, opt_.max_samples);
  r_ = make_response(m_, "cvode", grid_.size());
  r_.t = grid_;
  r_.breakpoints = loads_.breakpoints(opt_.t_end);
  std::vector<double> bounds{0.0};
  bounds.insert(bounds.end(), r_.breakpoints.begin(), r_.breakpoints.end());
  bounds.push_back(opt_.t_end);

  const Eigen::VectorXd x0 = co_.initial_state(m_);
  const sunindextype N = 2 * n_;
  setup_data();
  const auto E = static_cast<std::size_t>(lmap_.rows);
  dl0_.assign(E, 0.0);
  dl1_.assign(E, 0.0);
  dlm_.assign(E, 0.0);
  lv_.assign(E, 0.0);
  xs_.resize(N);

  const int lmm = opt_.method == CvodeMethod::Bdf ? CV_BDF : CV_ADAMS;
  const bool fresh = !ws.mem || ws.n != N || ws.lmm != lmm || ws.max_order != opt_.max_order;
  if (fresh) {
    ws.mem.reset();
    ws.LS.reset();
    ws.A.reset();
    ws.y.reset(N_VNew_Serial(N, ws.ctx));
    ws.tmp.reset(N_VNew_Serial(N, ws.ctx));
    ws.abstol.reset(N_VNew_Serial(N, ws.ctx));
    if (!ws.y || !ws.tmp || !ws.abstol) throw SolverError("N_VNew_Serial failed: out of memory");
    ws.A.reset(SUNDenseMatrix(N, N, ws.ctx));
    if (!ws.A) throw SolverError("SUNDenseMatrix failed: out of memory");
    ws.LS.reset(SUNLinSol_Dense(ws.y.get(), ws.A.get(), ws.ctx));
    if (!ws.LS) throw SolverError("SUNLinSol_Dense failed");
    ws.mem.reset(CVodeCreate(lmm, ws.ctx));
    if (!ws.mem) throw SolverError("CVodeCreate failed: out of memory");
    ws.n = N;
    ws.lmm = lmm;
    ws.max_order = opt_.max_order;
  }
  ++ws.solves;
  N_Vector y = ws.y.get();
  tmp_ = ws.tmp.get();
  double* yv = N_VGetArrayPointer(y);
  std::copy(x0.data(), x0.data() + N, yv);
  const std::vector<double> atol = cvode_absolute_tolerances(co_, opt_.atol);
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(ws.abstol.get()));
  void* cv = ws.mem.get();

#if SUNDIALS_VERSION_MAJOR < 7
  check(CVodeSetErrHandlerFn(cv, err_handler, &d_), "CVodeSetErrHandlerFn", 0.0, d_);
#endif
  set_segment(0.0);
  if (fresh) {
    check(CVodeInit(cv, rhs_fn, 0.0, y), "CVodeInit", 0.0, d_);
    check(CVodeSetLinearSolver(cv, ws.LS.get(), ws.A.get()), "CVodeSetLinearSolver", 0.0, d_);
    check(CVodeSetJacFn(cv, jac_fn), "CVodeSetJacFn", 0.0, d_);
    if (opt_.max_order > 0) check(CVodeSetMaxOrd(cv, opt_.max_order), "CVodeSetMaxOrd", 0.0, d_);
  } else {
    // Same size and method: keep the memory, restart at t = 0 (order 1, counters reset).
    check(CVodeReInit(cv, 0.0, y), "CVodeReInit", 0.0, d_);
  }
  // Every per-run setting is set again: a reused workspace must not inherit the previous run's.
  check(CVodeSetUserData(cv, &d_), "CVodeSetUserData", 0.0, d_);
  check(CVodeSVtolerances(cv, opt_.rtol, ws.abstol.get()), "CVodeSVtolerances", 0.0, d_);
  check(CVodeSetMaxNumSteps(cv, opt_.max_steps), "CVodeSetMaxNumSteps", 0.0, d_);
  double h_max = opt_.max_step;
  if (h_max < 0.0) h_max = opt_.method == CvodeMethod::Bdf ? cvode_auto_max_step(co_, opt_.max_order) : 0.0;
  check(CVodeSetMaxStep(cv, h_max > 0.0 ? h_max : 0.0), "CVodeSetMaxStep", 0.0, d_);  // 0 = no limit
  if (opt_.method == CvodeMethod::Bdf)
    check(CVodeSetStabLimDet(cv, opt_.stab_lim_det ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet", 0.0, d_);

  // Sample at t = 0 straight from the initial state.
  next_out_ = 0;
  while (next_out_ < grid_.size() && grid_[next_out_] <= 0.0) {
    store_sample(co_, x0, next_out_, r_);
    ++next_out_;
  }
  if (lmap_.rows > 0) {
    lmap_.apply(x0.data(), lv_.data());
    r_.add_extra(0.0, lv_.data());
  }

  double t = 0.0;
  const std::size_t segments = bounds.size() - 1;
  for (std::size_t s = 0; s < segments; ++s) {
    const double ta = bounds[s], tb = bounds[s + 1];
    if (s > 0) {
      add_stats(cv);  // CVodeReInit resets the counters
      set_segment(ta);
      check(CVodeReInit(cv, ta, y), "CVodeReInit", ta, d_);
      ++r_.stats.restarts;
    }
    check(CVodeSetStopTime(cv, tb), "CVodeSetStopTime", ta, d_);
    const bool last = s + 1 == segments;
    if (opt_.record_steps) {
      double t_prev = ta;
      for (;;) {
        const int flag = CVode(cv, tb, y, &t, CV_ONE_STEP);
        check(flag, "CVode", t_prev, d_);
        if (++steps_since_output_ > opt_.max_steps) {
          std::ostringstream os;
          os.precision(17);
          os << "CVode failed with CV_TOO_MUCH_WORK at t = " << t << " s: more than max_steps = "
             << opt_.max_steps << " steps since the last output time; hint: " << hint_for(CV_TOO_MUCH_WORK);
          throw SolverError(os.str());
        }
        const bool at_stop = flag == CV_TSTOP_RETURN || t >= tb;
        if (at_stop) t = tb;  // the returned value is tb itself (interpolated in 6.4.1)
        process_step(cv, t_prev, t, yv);
        emit_outputs(cv, t, at_stop && last, yv);
        if (++step_count_ % 256 == 0) check_budget(t);
        t_prev = t;
        if (at_stop) break;
      }
    } else {
      // CV_NORMAL: one call per output time in (ta, tb], then on to tb.
      for (;;) {
        const bool has_out = next_out_ < grid_.size() && grid_[next_out_] <= tb;
        const double tout = has_out ? grid_[next_out_] : tb;
        const int flag = CVode(cv, tout, y, &t, CV_NORMAL);
        check(flag, "CVode", t, d_);
        // CVODE may report reaching tout == tb as CV_SUCCESS rather than CV_TSTOP_RETURN.
        const bool at_stop = flag == CV_TSTOP_RETURN || t >= tb;
        if (at_stop) t = tb;
        if (has_out) {
          std::copy(yv, yv + N, xs_.data());
          store_sample(co_, xs_, next_out_, r_);
          ++next_out_;
        }
        if (at_stop && last) emit_outputs(cv, t, true, yv);
        check_budget(t);
        if (at_stop) break;
      }
    }
    if (!last) r_.stats.stop_times.push_back(t);
  }
  add_stats(cv);
  if (opt_.progress) opt_.progress(opt_.t_end, opt_.t_end);
  r_.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  tmp_ = nullptr;
  return std::move(r_);
}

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

CvodeMethod parse_cvode_method(const std::string& name) {
  if (name == "bdf") return CvodeMethod::Bdf;
  if (name == "adams") return CvodeMethod::Adams;
  throw InputError("method = '" + name + "': expected 'bdf' or 'adams'");
}

CvodeOptions CvodeOptions::from_settings(const SimulationSettings& s) {
  CvodeOptions o;
  o.t_end = s.t_end;
  o.dt = s.dt;
  o.max_samples = s.max_samples;
  o.rtol = s.rtol;
  o.atol = s.atol;
  o.method = parse_cvode_method(s.method);
  o.max_order = s.max_order;
  o.max_steps = s.max_steps;
  o.stab_lim_det = s.stab_lim_det;
  o.wall_budget_seconds = s.wall_budget;
  return o;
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

Response solve_cvode(const Model& m, const Coordinates& co, const CvodeOptions& opt, CvodeWorkspace& ws) {
  Solver s(m, co, opt);
  return s.run(*ws.impl_);
}

Response solve_cvode(const Model& m, const Coordinates& co, const CvodeOptions& opt) {
  CvodeWorkspace ws;
  return solve_cvode(m, co, opt, ws);
}

Response solve_cvode(const Model& m, const Coordinates& co) {
  return solve_cvode(m, co, CvodeOptions::from_settings(m.simulation));
}

}  // namespace geardyn
