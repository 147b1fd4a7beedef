// geardyn — ARKODE (ARKStep, implicit ESDIRK) driver. Structure, callbacks, outputs and error
// handling mirror src/cvode_solver.cpp; see include/geardyn/arkode_solver.hpp.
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
#include "detail/sundials_common.hpp"
#include "geardyn/error.hpp"
#include "geardyn/loads.hpp"

namespace geardyn {
namespace {

using detail::LinSolPtr;
using detail::MatrixPtr;
using detail::NVectorPtr;
using detail::num;

// RAII for the SUNDIALS handles (declaration order in run() = reverse destruction order).
struct ArkodeDeleter {
  void operator()(void* mem) const { ARKStepFree(&mem); }
};
using ArkodePtr = std::unique_ptr<void, ArkodeDeleter>;

// Everything the callbacks read: plain arrays, no allocation in the hot path.
struct OdeData {
  int n = 0;
  std::vector<double> omega2;  // Λ diagonal, 1/s²
  std::vector<double> chat;    // Ĉ row-major n×n, 1/s
  std::vector<double> jac;     // the constant Jacobian, column-major 2n×2n
  double t0 = 0.0;
  std::vector<double> f0, f1;  // B·u on the segment: f0 + f1·(t − t0)
  std::vector<double> h_omega, h_phase, h_coef;
  std::string ark_message;
  std::string rhs_error;
};

extern "C" int ark_rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  try {
    const OdeData& d = *static_cast<const OdeData*>(user_data);
    const double* x = N_VGetArrayPointer(y);
    double* f = N_VGetArrayPointer(ydot);
    const int n = d.n;
    const double* q = x;
    const double* v = x + n;
    const double s = t - d.t0;
    for (int i = 0; i < n; ++i) f[i] = v[i];
    for (int i = 0; i < n; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      double a = d.f0[iu] + d.f1[iu] * s - d.omega2[iu] * q[i];
      const double* ci = d.chat.data() + static_cast<std::ptrdiff_t>(i) * n;
      for (int j = 0; j < n; ++j) a -= ci[j] * v[j];
      f[n + i] = a;
    }
    for (std::size_t h = 0; h < d.h_omega.size(); ++h) {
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

extern "C" int ark_jac_fn(sunrealtype, N_Vector, N_Vector, SUNMatrix J, void* user_data, N_Vector, N_Vector,
                          N_Vector) {
  const OdeData& d = *static_cast<const OdeData*>(user_data);
  std::copy(d.jac.begin(), d.jac.end(), SM_DATA_D(J));
  return 0;
}

#if SUNDIALS_VERSION_MAJOR < 7
extern "C" void ark_err_handler(int, const char*, const char*, char* msg, void* user_data) {
  try {
    static_cast<OdeData*>(user_data)->ark_message = msg ? msg : "";
  } catch (...) {
  }
}
#endif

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

[[noreturn]] void fail(const char* function, int flag, double t, const OdeData& d) {
  std::ostringstream os;
  os.precision(17);
  os << function << " failed with " << flag_name(flag) << " at t = " << t << " s";
  if (!d.ark_message.empty()) os << ": " << d.ark_message;
  if (!d.rhs_error.empty()) os << " (right-hand side: " << d.rhs_error << ")";
  os << "; hint: " << hint_for(flag);
  throw SolverError(os.str());
}

void check(int flag, const char* function, double t, const OdeData& d) {
  if (flag < 0) fail(function, flag, t, d);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("arkode options: " + what);
}


void validate_options(const ArkodeOptions& o) {
  require(std::isfinite(o.t_end) && o.t_end > 0.0, "t_end = " + num(o.t_end) + " s must be > 0");
  require(std::isfinite(o.dt) && o.dt > 0.0 && o.dt <= o.t_end,
          "dt = " + num(o.dt) + " s must satisfy 0 < dt <= t_end = " + num(o.t_end));
  require(std::isfinite(o.rtol) && o.rtol > 0.0 && o.rtol < 1.0, "rtol = " + num(o.rtol) + " must satisfy 0 < rtol < 1");
  require(std::isfinite(o.atol) && o.atol > 0.0, "atol = " + num(o.atol) + " rad must be > 0");
  require(o.max_steps > 0, "max_steps = " + std::to_string(o.max_steps) + " must be > 0");
  require(std::isfinite(o.wall_budget_seconds) && o.wall_budget_seconds >= 0.0,
          "wall_budget_seconds = " + num(o.wall_budget_seconds) + " must be >= 0");
}

ARKODE_DIRKTableID table_id(ArkodeTable t) {
  switch (t) {
    case ArkodeTable::Esdirk436L2sa: return ARKODE_ESDIRK436L2SA_6_3_4;
    case ArkodeTable::Ark548L2sa: return ARKODE_ARK548L2SA_DIRK_8_4_5;
    case ArkodeTable::Esdirk547L2sa2: break;
  }
  return ARKODE_ESDIRK547L2SA2_7_4_5;
}

// Element loads (shafts then meshes) as a dense rows × 2n map on x = [q, q̇]; applied to ẋ it gives
// d(load)/dt (the model is linear).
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
  Solver(const Model& m, const Coordinates& co, const ArkodeOptions& opt)
      : m_(m), co_(co), opt_(opt), loads_(m), n_(static_cast<int>(co.n)), lmap_(make_load_map(co)) {}
  Response run();

 private:
  void setup_data();
  void set_segment(double t0);
  void record_step(void* mem, double t_prev, double t, const double* y);
  void emit_outputs(void* mem, double t, bool final_stop, const double* y);
  void add_stats(void* mem);
  void check_budget(double t);
  void push_loads(double t, const double* x);

  const Model& m_;
  const Coordinates& co_;
  const ArkodeOptions& opt_;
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
  N_Vector tmp_ = nullptr;  // dense-output scratch (owned by run())
  Eigen::VectorXd xs_;
  std::vector<double> dl0_, dl1_, dlm_, lv_, u0_, s0_;
};

void Solver::setup_data() {
  const auto n = static_cast<std::size_t>(n_);
  d_.n = n_;
  d_.omega2.resize(n);
  d_.chat.resize(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    d_.omega2[i] = co_.rigid[i] ? 0.0 : co_.omega2[static_cast<Eigen::Index>(i)];
    for (std::size_t j = 0; j < n; ++j)  // rigid rows/columns of Ĉ: see cvode_solver.cpp
      d_.chat[i * n + j] = (co_.rigid[i] || co_.rigid[j]) ? 0.0 : co_.Chat(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  }
  const std::size_t N = 2 * n;
  d_.jac.assign(N * N, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    d_.jac[(n + i) * N + i] = 1.0;             // column n+i, row i
    d_.jac[i * N + n + i] = -d_.omega2[i];     // column i, row n+i
    for (std::size_t j = 0; j < n; ++j) d_.jac[(n + j) * N + n + i] = -d_.chat[i * n + j];
  }
  d_.f0.assign(n, 0.0);
  d_.f1.assign(n, 0.0);
  for (const Harmonic& h : loads_.harmonics()) {
    d_.h_omega.push_back(h.omega);
    d_.h_phase.push_back(h.phase);
    for (std::size_t i = 0; i < n; ++i)
      d_.h_coef.push_back(co_.B(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(h.rotor)) * h.amplitude);
  }
  u0_.assign(n, 0.0);
  s0_.assign(n, 0.0);
}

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
      throw SolverError("ARKStepEvolve stopped at t = " + num(t) + " s: wall-clock budget of " +
                        num(opt_.wall_budget_seconds) + " s exceeded; hint: raise the budget or loosen rtol");
  }
  if (opt_.progress && t >= next_progress_) {
    opt_.progress(t, opt_.t_end);
    next_progress_ = t + 0.005 * opt_.t_end;
  }
}

void Solver::push_loads(double t, const double* x) {
  if (lmap_.rows == 0) return;
  lmap_.apply(x, lv_.data());
  r_.add_extra(t, lv_.data());
}

void Solver::emit_outputs(void* mem, double t, bool final_stop, const double* y) {
  const Eigen::Index N = grid_.size();
  double* tv = N_VGetArrayPointer(tmp_);
  while (next_out_ < N && (grid_[next_out_] <= t || final_stop)) {
    const double tq = std::min(grid_[next_out_], t);
    if (tq == t) {
      std::copy(y, y + 2 * n_, xs_.data());
    } else {
      check(ARKStepGetDky(mem, tq, 0, tmp_), "ARKStepGetDky", tq, d_);
      std::copy(tv, tv + 2 * n_, xs_.data());
    }
    store_sample(co_, xs_, next_out_, r_);
    ++next_out_;
    steps_since_output_ = 0;
  }
}

// Loads at the step end and extrema inside [t_prev, t]: sign changes of d(load)/dt on the step's
// dense output, refined by the Illinois variant of regula falsi (as cvode_solver.cpp).
void Solver::record_step(void* mem, double t_prev, double t, const double* y) {
  const int E = lmap_.rows;
  if (opt_.locate_extrema && E > 0 && t > t_prev) {
    double* tv = N_VGetArrayPointer(tmp_);
    check(ARKStepGetDky(mem, t_prev, 1, tmp_), "ARKStepGetDky", t_prev, d_);
    lmap_.apply(tv, dl0_.data());
    check(ARKStepGetDky(mem, t, 1, tmp_), "ARKStepGetDky", t, d_);
    lmap_.apply(tv, dl1_.data());
    constexpr int kMaxIterations = 40;
    const double t_tol = 1e-9 * (t - t_prev) + 4.0 * std::numeric_limits<double>::epsilon() * std::abs(t);
    for (int e = 0; e < E; ++e) {
      double fa = dl0_[static_cast<std::size_t>(e)], fb = dl1_[static_cast<std::size_t>(e)];
      if (!(fa * fb < 0.0)) continue;
      double a = t_prev, b = t, tr = 0.5 * (a + b);
      int side = 0;
      for (int it = 0; it < kMaxIterations && (b - a) > t_tol; ++it) {
        tr = (a * fb - b * fa) / (fb - fa);
        if (!(tr > a && tr < b)) tr = 0.5 * (a + b);
        check(ARKStepGetDky(mem, tr, 1, tmp_), "ARKStepGetDky", tr, d_);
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
      check(ARKStepGetDky(mem, tr, 0, tmp_), "ARKStepGetDky", tr, d_);
      push_loads(tr, tv);
    }
  }
  push_loads(t, y);
}

void Solver::add_stats(void* mem) {
  long v = 0, fe = 0, fi = 0;
  SolverStats& s = r_.stats;
  const double t = d_.t0;
  check(ARKStepGetNumSteps(mem, &v), "ARKStepGetNumSteps", t, d_);
  s.steps += v;
  check(ARKStepGetNumRhsEvals(mem, &fe, &fi), "ARKStepGetNumRhsEvals", t, d_);
  s.rhs_evals += fe + fi;
  check(ARKStepGetNumJacEvals(mem, &v), "ARKStepGetNumJacEvals", t, d_);
  s.jac_evals += v;
  check(ARKStepGetNumLinSolvSetups(mem, &v), "ARKStepGetNumLinSolvSetups", t, d_);
  s.lin_setups += v;
  check(ARKStepGetNumErrTestFails(mem, &v), "ARKStepGetNumErrTestFails", t, d_);
  s.err_test_fails += v;
  check(ARKStepGetNumNonlinSolvIters(mem, &v), "ARKStepGetNumNonlinSolvIters", t, d_);
  s.nonlin_iters += v;
  check(ARKStepGetNumNonlinSolvConvFails(mem, &v), "ARKStepGetNumNonlinSolvConvFails", t, d_);
  s.nonlin_conv_fails += v;
}

Response Solver::run() {
  validate_options(opt_);
  start_ = std::chrono::steady_clock::now();
  grid_ = output_grid(opt_.t_end, opt_.dt, opt_.max_samples);
  r_ = make_response(m_, "arkode", grid_.size());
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

  sundials::Context ctx;
  NVectorPtr y(N_VNew_Serial(N, ctx));
  NVectorPtr tmp(N_VNew_Serial(N, ctx));
  NVectorPtr abstol(N_VNew_Serial(N, ctx));
  if (!y || !tmp || !abstol) throw SolverError("N_VNew_Serial failed: out of memory");
  tmp_ = tmp.get();
  double* yv = N_VGetArrayPointer(y.get());
  std::copy(x0.data(), x0.data() + N, yv);
  const std::vector<double> atol = cvode_absolute_tolerances(co_, opt_.atol);
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(abstol.get()));

  MatrixPtr A(SUNDenseMatrix(N, N, ctx));
  if (!A) throw SolverError("SUNDenseMatrix failed: out of memory");
  LinSolPtr LS(SUNLinSol_Dense(y.get(), A.get(), ctx));
  if (!LS) throw SolverError("SUNLinSol_Dense failed");
  set_segment(0.0);
  ArkodePtr mem(ARKStepCreate(nullptr, ark_rhs_fn, 0.0, y.get(), ctx));
  if (!mem) throw SolverError("ARKStepCreate failed: out of memory or invalid input");
  void* ark = mem.get();
#if SUNDIALS_VERSION_MAJOR < 7
  check(ARKStepSetErrHandlerFn(ark, ark_err_handler, &d_), "ARKStepSetErrHandlerFn", 0.0, d_);
#endif
  check(ARKStepSetUserData(ark, &d_), "ARKStepSetUserData", 0.0, d_);
  check(ARKStepSVtolerances(ark, opt_.rtol, abstol.get()), "ARKStepSVtolerances", 0.0, d_);
  check(ARKStepSetLinearSolver(ark, LS.get(), A.get()), "ARKStepSetLinearSolver", 0.0, d_);
  check(ARKStepSetJacFn(ark, ark_jac_fn), "ARKStepSetJacFn", 0.0, d_);
  check(ARKStepSetTableNum(ark, table_id(opt_.table), ARKODE_ERK_NONE), "ARKStepSetTableNum", 0.0, d_);
  check(ARKStepSetLinear(ark, 0), "ARKStepSetLinear", 0.0, d_);  // linear in x, constant Jacobian
  // Each stage solve is exact for a linear system, so f at the stage follows from the solve
  // instead of another RHS call: 30–40 % fewer RHS evaluations (benchmarks/, same errors).
  check(ARKStepSetDeduceImplicitRhs(ark, SUNTRUE), "ARKStepSetDeduceImplicitRhs", 0.0, d_);
  check(ARKStepSetMaxNumSteps(ark, opt_.max_steps), "ARKStepSetMaxNumSteps", 0.0, d_);

  next_out_ = 0;
  while (next_out_ < grid_.size() && grid_[next_out_] <= 0.0) {
    store_sample(co_, x0, next_out_, r_);
    ++next_out_;
  }
  push_loads(0.0, x0.data());

  double t = 0.0;
  const std::size_t segments = bounds.size() - 1;
  for (std::size_t s = 0; s < segments; ++s) {
    const double ta = bounds[s], tb = bounds[s + 1];
    if (s > 0) {
      add_stats(ark);  // ARKStepReInit resets the counters
      set_segment(ta);
      check(ARKStepReInit(ark, nullptr, ark_rhs_fn, ta, y.get()), "ARKStepReInit", ta, d_);
      ++r_.stats.restarts;
    }
    check(ARKStepSetStopTime(ark, tb), "ARKStepSetStopTime", ta, d_);
    const bool last = s + 1 == segments;
    if (opt_.record_steps) {
      double t_prev = ta;
      for (;;) {
        const int flag = ARKStepEvolve(ark, tb, y.get(), &t, ARK_ONE_STEP);
        check(flag, "ARKStepEvolve", t_prev, d_);
        if (++steps_since_output_ > opt_.max_steps) {
          std::ostringstream os;
          os.precision(17);
          os << "ARKStepEvolve failed with ARK_TOO_MUCH_WORK at t = " << t << " s: more than max_steps = "
             << opt_.max_steps << " steps since the last output time; hint: " << hint_for(ARK_TOO_MUCH_WORK);
          throw SolverError(os.str());
        }
        const bool at_stop = flag == ARK_TSTOP_RETURN;
        if (at_stop) t = tb;
        record_step(ark, t_prev, t, yv);
        emit_outputs(ark, t, at_stop && last, yv);
        if (++step_count_ % 256 == 0) check_budget(t);
        t_prev = t;
        if (at_stop) break;
      }
    } else {
      for (;;) {
        const bool has_out = next_out_ < grid_.size() && grid_[next_out_] <= tb;
        const double tout = has_out ? grid_[next_out_] : tb;
        const int flag = ARKStepEvolve(ark, tout, y.get(), &t, ARK_NORMAL);
        check(flag, "ARKStepEvolve", t, d_);
        // When an output time equals the stop time, ARKODE 6.4 may return it as an ordinary output
        // (ARK_SUCCESS, state interpolated at tb) and later calls with tout = tb return at once
        // without ARK_TSTOP_RETURN: reaching tb is the stop either way.
        const bool at_stop = flag == ARK_TSTOP_RETURN || t >= tb;
        if (at_stop) t = tb;
        if (has_out) {
          std::copy(yv, yv + N, xs_.data());
          store_sample(co_, xs_, next_out_, r_);
          ++next_out_;
        }
        if (at_stop && last) emit_outputs(ark, t, true, yv);
        check_budget(t);
        if (at_stop) break;
      }
    }
    if (!last) r_.stats.stop_times.push_back(t);
  }
  add_stats(ark);
  if (opt_.progress) opt_.progress(opt_.t_end, opt_.t_end);
  r_.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  tmp_ = nullptr;
  return std::move(r_);
}

}  // namespace

ArkodeTable parse_arkode_table(const std::string& name) {
  if (name == "esdirk547") return ArkodeTable::Esdirk547L2sa2;
  if (name == "esdirk436") return ArkodeTable::Esdirk436L2sa;
  if (name == "ark548") return ArkodeTable::Ark548L2sa;
  throw InputError("arkode table = '" + name + "': expected 'esdirk547', 'esdirk436' or 'ark548'");
}

ArkodeOptions ArkodeOptions::from_settings(const SimulationSettings& s) {
  ArkodeOptions o;
  o.t_end = s.t_end;
  o.dt = s.dt;
  o.max_samples = s.max_samples;
  o.rtol = s.rtol;
  o.atol = s.atol;
  o.max_steps = s.max_steps;
  return o;
}

Response solve_arkode(const Model& m, const Coordinates& co, const ArkodeOptions& opt) {
  Solver s(m, co, opt);
  return s.run();
}

Response solve_arkode(const Model& m, const Coordinates& co) {
  return solve_arkode(m, co, ArkodeOptions::from_settings(m.simulation));
}

}  // namespace geardyn
