#include "integrators.hpp"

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
      store_sample(p.co, xs, row, r, p.grid[row]);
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
