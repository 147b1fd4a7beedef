// geardyn benchmarks — the shooting problem (shooting_problem.hpp).
#include "shooting_problem.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "geardyn/exact_solver.hpp"
#include "geardyn/model_file.hpp"

namespace geardyn::bench {
namespace {

std::string pair_text(bool fourier) {
  std::string t = read_model_text(std::string(GEARDYN_BENCH_DATA_DIR) + "/gear_pair_backlash.toml");
  if (!fourier) return t;
  const std::string key = "damping_ratio = 0.05";
  t.replace(t.find(key), key.size(), key + "\nmesh_phase = \"frequency\"\nmesh_frequency = \"1500 Hz\"");
  return t + "\n[mesh.stiffness_variation]\nkind = \"fourier\"\nharmonics = [[1, 0.1, 0], [2, 0.03, 1.0]]\n";
}

SolveRequest period_request(const ShootingCase& c, double rtol, const Eigen::VectorXd& x0, bool sensitivity) {
  SimulationSettings s = c.model.simulation;
  s.t_end = s.dt = c.orbit.period_s;
  if (rtol > 0.0) s.rtol = rtol;  // exact: the model's (unused)
  SolveRequest r = SolveRequest::make(c.model, c.co, s, x0);
  r.outputs.step_loads = r.outputs.extrema = false;
  r.outputs.sensitivity = sensitivity;
  return r;
}

Eigen::MatrixXd restrict(const ShootingCase& c, const Eigen::MatrixXd& full) {
  const auto& idx = c.orbit.coordinates;
  const auto N = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd M(N, N);
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < N; ++j) M(i, j) = full(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(j)]);
  return M;
}

std::unique_ptr<ShootingCase> build(const std::string& name) {
  const auto& names = shooting_case_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) throw std::invalid_argument("unknown shooting case " + name);
  auto c = std::make_unique<ShootingCase>();
  c->name = name;
  std::vector<Override> o;
  if (name != "single")
    o = {{"torque.0.amplitude", "90 N*m"}, {"torque.0.frequency", "1500 Hz"}, {"mesh.main.damping_in_clearance", "false"}};
  o.push_back({"simulation.rtol", "1e-11"});
  c->model = load_model_string(pair_text(name == "fourier"), name + ".toml", o);
  c->co = Coordinates::from_model(c->model);
  PeriodicOptions po;
  po.transient_periods = 100;
  c->orbit = find_periodic(c->model, c->co, po);
  if (name == "fourier") {
    c->reference = newton_iteration(*c, SolverKind::Cvode, 1e-13, false);
  } else {
    ExactTuning ld;
    ld.precision = ExactPrecision::LongDouble;
    c->reference = restrict(*c, ExactSolver(ld).solve(c->model, c->co, period_request(*c, 0.0, c->orbit.x0, true)).final_sensitivity);
  }
  return c;
}

}  // namespace

const std::vector<std::string>& shooting_case_names() {
  static const std::vector<std::string> names{"single", "double", "fourier"};
  return names;
}

const ShootingCase& shooting_case(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<ShootingCase>> cases;
  const std::lock_guard<std::mutex> lock(mu);
  auto& slot = cases[name];
  if (!slot) slot = build(name);
  return *slot;
}

Eigen::MatrixXd newton_iteration(const ShootingCase& c, SolverKind kind, double rtol, bool differences, long* steps,
                                 long* events) {
  std::unique_ptr<Solver> solver = make_solver(kind);
  const Eigen::VectorXd& x = c.orbit.x0;
  long st = 0;
  if (!differences) {
    const Response r = solver->solve(c.model, c.co, period_request(c, rtol, x, true));
    if (steps) *steps = r.stats.steps;
    if (events) *events = r.stats.events;
    return restrict(c, r.final_sensitivity);
  }
  const Response r0 = solver->solve(c.model, c.co, period_request(c, rtol, x, false));  // P itself
  st += r0.stats.steps;
  const auto& idx = c.orbit.coordinates;
  const auto N = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd M(N, N);
  for (Eigen::Index j = 0; j < N; ++j) {
    const Eigen::Index cj = idx[static_cast<std::size_t>(j)];
    const double h = 1e-6 * std::abs(x[cj]);  // as find_periodic's fallback: the orbit's size
    Eigen::VectorXd xp = x, xm = x;
    xp[cj] += h;
    xm[cj] -= h;
    const Response rp = solver->solve(c.model, c.co, period_request(c, rtol, xp, false));
    const Response rm = solver->solve(c.model, c.co, period_request(c, rtol, xm, false));
    st += rp.stats.steps + rm.stats.steps;
    for (Eigen::Index i = 0; i < N; ++i)
      M(i, j) = (rp.final_state[idx[static_cast<std::size_t>(i)]] - rm.final_state[idx[static_cast<std::size_t>(i)]]) / (2 * h);
  }
  if (steps) *steps = st;
  if (events) *events = r0.stats.events;
  return M;
}

double monodromy_error(const ShootingCase& c, const Eigen::MatrixXd& M) {
  return (M - c.reference).cwiseAbs().maxCoeff() / c.reference.cwiseAbs().maxCoeff();
}

}  // namespace geardyn::bench
