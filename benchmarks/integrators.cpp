#include "integrators.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/ublas/matrix.hpp>
#include <boost/numeric/ublas/vector.hpp>

#include <algorithm>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "geardyn/error.hpp"

namespace geardyn::bench {
namespace {

// ---------------------------------------------------------------------------------------------
// Output bookkeeping shared by the drivers: per segment, the times to report (segment start, the
// grid times inside, segment end) and which grid row each one fills.
struct SegmentTimes {
  std::vector<double> t;
  std::vector<Eigen::Index> row;  // -1: not a grid time (a segment bound only)
};

SegmentTimes segment_times(const Problem& p, std::size_t s, Eigen::Index& next_row) {
  const double ta = p.bounds[s], tb = p.bounds[s + 1];
  const bool last = s + 2 == p.bounds.size();
  SegmentTimes st;
  st.t.push_back(ta);
  st.row.push_back(-1);
  if (next_row < p.grid.size() && p.grid[next_row] <= ta) {  // the grid time at the segment start
    st.row.back() = next_row++;
  }
  while (next_row < p.grid.size() && (p.grid[next_row] < tb || (last && p.grid[next_row] <= tb))) {
    if (p.grid[next_row] > ta) {
      st.t.push_back(p.grid[next_row]);
      st.row.push_back(next_row);
    }
    ++next_row;
  }
  if (st.t.back() < tb) {
    st.t.push_back(tb);
    st.row.push_back(-1);
  }
  return st;
}

// ---------------------------------------------------------------------------------------------
// ARKODE
struct NVDel {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatDel {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct LSDel {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct ArkDel {
  void operator()(void* m) const { ARKStepFree(&m); }
};
using NVPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVDel>;
using MatPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatDel>;
using LSPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LSDel>;
using ArkPtr = std::unique_ptr<void, ArkDel>;

struct ArkData {
  LinearOde* ode = nullptr;
  std::vector<double> J;  // column-major
};

extern "C" int ark_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) {
  try {
    static_cast<ArkData*>(ud)->ode->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  } catch (...) {
    return -1;
  }
}

extern "C" int ark_jac(sunrealtype, N_Vector, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  const ArkData& d = *static_cast<ArkData*>(ud);
  const sunindextype N = SM_COLUMNS_D(J);
  std::copy(d.J.begin(), d.J.end(), SM_DATA_D(J));
  (void)N;
  return 0;
}

void ark_check(int flag, const char* fn, double t) {
  if (flag < 0) {
    char* name = ARKStepGetReturnFlagName(flag);
    const std::string s = name ? name : std::to_string(flag);
    free(name);
    throw SolverError(std::string(fn) + " failed with " + s + " at t = " + std::to_string(t) + " s");
  }
}

void ark_add_stats(void* mem, SolverStats& s) {
  long v = 0, fe = 0, fi = 0;
  ark_check(ARKStepGetNumSteps(mem, &v), "ARKStepGetNumSteps", 0);
  s.steps += v;
  ark_check(ARKStepGetNumRhsEvals(mem, &fe, &fi), "ARKStepGetNumRhsEvals", 0);
  s.rhs_evals += fe + fi;
  ark_check(ARKStepGetNumLinSolvSetups(mem, &v), "ARKStepGetNumLinSolvSetups", 0);
  s.lin_setups += v;
  ark_check(ARKStepGetNumJacEvals(mem, &v), "ARKStepGetNumJacEvals", 0);
  s.jac_evals += v;
  ark_check(ARKStepGetNumErrTestFails(mem, &v), "ARKStepGetNumErrTestFails", 0);
  s.err_test_fails += v;
  ark_check(ARKStepGetNumNonlinSolvIters(mem, &v), "ARKStepGetNumNonlinSolvIters", 0);
  s.nonlin_iters += v;
}

// ---------------------------------------------------------------------------------------------
// Odeint: the scaled state y = W⁻¹ x.
using uvec = boost::numeric::ublas::vector<double>;
using umat = boost::numeric::ublas::matrix<double>;

struct Scaled {
  LinearOde& ode;
  std::vector<double> w;  // x = w ∘ y
  mutable std::vector<double> x, f;
  long* rhs_count;
  long* jac_count;
  Scaled(LinearOde& o, double atol, long* rc, long* jc) : ode(o), rhs_count(rc), jac_count(jc) {
    const auto a = o.absolute_tolerances(atol);
    for (double ai : a) w.push_back(ai / atol);
    x.resize(w.size());
    f.resize(w.size());
  }
  template <class V>
  void eval(const V& y, V& dy, double t) const {
    const std::size_t N = w.size();
    for (std::size_t i = 0; i < N; ++i) x[i] = w[i] * y[i];
    ode.rhs(t, x.data(), f.data());
    for (std::size_t i = 0; i < N; ++i) dy[i] = f[i] / w[i];
    ++*rhs_count;
  }
};

template <class Stepper, class State, class System>
Response odeint_run(const Problem& p, const std::string& name, Stepper stepper, System sys, Scaled& sc, State y,
                    long& rhs_count, long& jac_count, LinearOde& ode) {
  namespace odeint = boost::numeric::odeint;
  Response r = make_grid_response(p, name);
  const std::size_t N = sc.w.size();
  for (std::size_t i = 0; i < N; ++i) y[i] = p.x0[static_cast<Eigen::Index>(i)] / sc.w[i];
  Eigen::VectorXd xs(static_cast<Eigen::Index>(N));
  Eigen::Index next_row = 0;
  long steps = 0;
  for (std::size_t s = 0; s + 1 < p.bounds.size(); ++s) {
    ode.set_segment(p.bounds[s]);
    const SegmentTimes st = segment_times(p, s, next_row);
    std::size_t k = 0;
    auto observer = [&](const State& yy, double) {
      const Eigen::Index row = st.row[k++];
      if (row < 0) return;
      for (std::size_t i = 0; i < N; ++i) xs[static_cast<Eigen::Index>(i)] = sc.w[i] * yy[i];
      store_sample(p.co, xs, row, r);
    };
    const double dt0 = 1e-6;
    stepper.initialize(y, st.t.front(), dt0);  // restart: no history across the breakpoint
    steps += static_cast<long>(odeint::integrate_times(stepper, sys, y, st.t.begin(), st.t.end(), dt0, observer));
    if (s > 0) ++r.stats.restarts;
    if (s + 2 < p.bounds.size()) r.stats.stop_times.push_back(p.bounds[s + 1]);
  }
  r.stats.steps = steps;
  r.stats.rhs_evals = rhs_count;
  r.stats.jac_evals = jac_count;
  return r;
}

}  // namespace

std::string arkode_table_name(int table) {
  switch (table < 0 ? ARKODE_ESDIRK547L2SA2_7_4_5 : table) {
    case ARKODE_SDIRK_5_3_4: return "SDIRK_5_3_4";
    case ARKODE_ARK548L2SA_DIRK_8_4_5: return "ARK548L2SA_DIRK_8_4_5";
    case ARKODE_ARK548L2SAb_DIRK_8_4_5: return "ARK548L2SAb_DIRK_8_4_5";
    case ARKODE_ESDIRK436L2SA_6_3_4: return "ESDIRK436L2SA_6_3_4";
    case ARKODE_ESDIRK437L2SA_7_3_4: return "ESDIRK437L2SA_7_3_4";
    case ARKODE_ESDIRK547L2SA_7_4_5: return "ESDIRK547L2SA_7_4_5";
    case ARKODE_ESDIRK547L2SA2_7_4_5: return "ESDIRK547L2SA2_7_4_5";
    default: return "DIRK table " + std::to_string(table);
  }
}

Response run_arkode(const Problem& p, const ArkodeOptions& o) {
  LinearOde ode(p);
  ArkData d;
  d.ode = &ode;
  const int N = ode.size();
  d.J.resize(static_cast<std::size_t>(N * N));
  ode.jacobian_colmajor(d.J.data());

  Response r = make_grid_response(p, "arkode");
  sundials::Context ctx;
  NVPtr y(N_VNew_Serial(N, ctx)), abstol(N_VNew_Serial(N, ctx));
  double* yv = N_VGetArrayPointer(y.get());
  std::copy(p.x0.data(), p.x0.data() + N, yv);
  const auto atol = ode.absolute_tolerances(o.atol);
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(abstol.get()));
  MatPtr A(SUNDenseMatrix(N, N, ctx));
  LSPtr LS(SUNLinSol_Dense(y.get(), A.get(), ctx));
  ArkPtr mem(ARKStepCreate(nullptr, ark_rhs, 0.0, y.get(), ctx));
  if (!y || !abstol || !A || !LS || !mem) throw SolverError("ARKODE setup failed: out of memory");
  void* ark = mem.get();
  ark_check(ARKStepSetUserData(ark, &d), "ARKStepSetUserData", 0);
  ark_check(ARKStepSVtolerances(ark, o.rtol, abstol.get()), "ARKStepSVtolerances", 0);
  ark_check(ARKStepSetLinearSolver(ark, LS.get(), A.get()), "ARKStepSetLinearSolver", 0);
  ark_check(ARKStepSetJacFn(ark, ark_jac), "ARKStepSetJacFn", 0);
  const int table = o.table < 0 ? ARKODE_ESDIRK547L2SA2_7_4_5 : o.table;
  ark_check(ARKStepSetTableNum(ark, static_cast<ARKODE_DIRKTableID>(table), ARKODE_ERK_NONE), "ARKStepSetTableNum", 0);
  ark_check(ARKStepSetLinear(ark, 0), "ARKStepSetLinear", 0);  // linear, time-independent Jacobian
  ark_check(ARKStepSetMaxNumSteps(ark, o.max_steps), "ARKStepSetMaxNumSteps", 0);

  Eigen::VectorXd xs(N);
  Eigen::Index next_row = 0;
  double t = 0.0;
  for (std::size_t s = 0; s + 1 < p.bounds.size(); ++s) {
    const double ta = p.bounds[s], tb = p.bounds[s + 1];
    ode.set_segment(ta);
    if (s > 0) {
      ark_add_stats(ark, r.stats);
      ark_check(ARKStepReInit(ark, nullptr, ark_rhs, ta, y.get()), "ARKStepReInit", ta);
      ++r.stats.restarts;
    }
    ark_check(ARKStepSetStopTime(ark, tb), "ARKStepSetStopTime", ta);
    const SegmentTimes st = segment_times(p, s, next_row);
    for (std::size_t k = 0; k < st.t.size(); ++k) {
      if (st.t[k] > ta) ark_check(ARKStepEvolve(ark, st.t[k], y.get(), &t, ARK_NORMAL), "ARKStepEvolve", t);
      if (st.row[k] >= 0) {
        std::copy(yv, yv + N, xs.data());
        store_sample(p.co, xs, st.row[k], r);
      }
    }
    if (s + 2 < p.bounds.size()) r.stats.stop_times.push_back(tb);
  }
  ark_add_stats(ark, r.stats);
  return r;
}

Response run_rosenbrock4(const Problem& p, double rtol, double atol) {
  namespace odeint = boost::numeric::odeint;
  LinearOde ode(p);
  long rc = 0, jc = 0;
  Scaled sc(ode, atol, &rc, &jc);
  const std::size_t N = sc.w.size();
  // J_y = W⁻¹ J W (constant), ∂f_y/∂t = W⁻¹ ∂f/∂t.
  std::vector<double> J(N * N);
  ode.jacobian_colmajor(J.data());
  umat Jy(N, N);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j) Jy(i, j) = J[j * N + i] * sc.w[j] / sc.w[i];
  std::vector<double> df(N);
  auto deriv = [&](const uvec& y, uvec& dy, double t) { sc.eval(y, dy, t); };
  auto jacobi = [&](const uvec&, umat& Jout, const double& t, uvec& dfdt) {
    Jout = Jy;
    ode.dfdt(t, df.data());
    for (std::size_t i = 0; i < N; ++i) dfdt[i] = df[i] / sc.w[i];
    ++jc;
  };
  auto stepper = odeint::make_dense_output(atol, rtol, odeint::rosenbrock4<double>());
  return odeint_run(p, "rosenbrock4", stepper, std::make_pair(deriv, jacobi), sc, uvec(N), rc, jc, ode);
}

Response run_dopri5(const Problem& p, double rtol, double atol) {
  namespace odeint = boost::numeric::odeint;
  using state = std::vector<double>;
  LinearOde ode(p);
  long rc = 0, jc = 0;
  Scaled sc(ode, atol, &rc, &jc);
  auto sys = [&](const state& y, state& dy, double t) { sc.eval(y, dy, t); };
  auto stepper = odeint::make_dense_output(atol, rtol, odeint::runge_kutta_dopri5<state>());
  return odeint_run(p, "dopri5", stepper, sys, sc, state(sc.w.size()), rc, jc, ode);
}

}  // namespace geardyn::bench
