// geardyn — frequency-response curves, sweeps and stability charts (frc.hpp).
#include "geardyn/frc.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <ostream>
#include <thread>

#include "analysis/continuation.hpp"
#include "analysis/frc_family.hpp"
#include "analysis/shooting.hpp"
#include "geardyn/damping.hpp"
#include "geardyn/error.hpp"
#include "geardyn/sweep.hpp"

namespace geardyn {
namespace {

constexpr int kSettleBlock = 50;    // periods per solve while settling
constexpr std::size_t kPoincare = 20;  // marks kept for an unsettled point
constexpr double kJumpShare = 0.1, kJumpMedian = 3.0;

// The loads and mesh deflections at each period mark of r (row 0 is the start: skipped).
void push_marks(const Response& r, std::deque<std::vector<double>>& marks, std::size_t keep) {
  for (Eigen::Index k = 1; k < r.t.size(); ++k) {
    std::vector<double> s;
    for (const Eigen::MatrixXd* m : {&r.mesh_force, &r.mesh_deflection, &r.shaft_torque})
      for (Eigen::Index j = 0; j < m->cols(); ++j) s.push_back((*m)(k, j));
    marks.push_back(std::move(s));
    if (marks.size() > keep) marks.pop_front();
  }
}

// The smallest m ≤ max_m whose last 2m marks each repeat the mark m before (to tol of each
// channel's size over the kept marks), else 0. Needs 3m marks.
int repeating(const std::deque<std::vector<double>>& marks, int max_m, double tol) {
  if (marks.empty()) return 0;
  std::vector<double> scale(marks.back().size(), 0.0);
  for (const auto& s : marks)
    for (std::size_t j = 0; j < s.size(); ++j) scale[j] = std::max(scale[j], std::abs(s[j]));
  for (int m = 1; m <= max_m; ++m) {
    const auto need = static_cast<std::size_t>(2 * m), mm = static_cast<std::size_t>(m);
    if (marks.size() < need + mm) break;
    bool same = true;
    for (std::size_t k = marks.size() - need; k < marks.size() && same; ++k)
      for (std::size_t j = 0; j < marks[k].size() && same; ++j) same = std::abs(marks[k][j] - marks[k - mm][j]) <= tol * scale[j];
    if (same) return m;
  }
  return 0;
}

// One sweep point: integrate from x (updated to the final state) until the marks repeat.
FrcPoint settle_point(detail::Family::Member& mem, Eigen::VectorXd& x, const FrcOptions& o, const char* kind) {
  std::unique_ptr<Solver> solver = make_solver(mem.map->kind());
  std::deque<std::vector<double>> marks;
  const std::size_t keep = std::max<std::size_t>(3 * static_cast<std::size_t>(o.max_subharmonic), kPoincare);
  int multiple = 0;
  for (int done = 0; done < o.max_settle_periods && multiple == 0; done += kSettleBlock) {
    SimulationSettings s = mem.model.simulation;
    s.dt = mem.period;
    s.t_end = mem.period * kSettleBlock;
    SolveRequest req = SolveRequest::make(mem.model, mem.co, s, x);
    req.outputs.step_loads = req.outputs.extrema = false;
    const Response r = solver->solve(mem.model, mem.co, req);
    x = r.final_state;
    push_marks(r, marks, keep);
    multiple = repeating(marks, o.max_subharmonic, o.settle_tolerance);
  }
  FrcPoint fp;
  fp.kind = kind;
  fp.params = {mem.lambda};
  fp.period_multiple = multiple;
  fp.settled = multiple > 0;
  PeriodicOrbit orb;
  orb.period_s = mem.period * std::max(multiple, 1);
  orb.x0 = x;
  orb.solver = mem.map->kind();
  orb.stability_tolerance = PeriodicOptions{}.stability_tolerance;
  if (fp.settled) {
    detail::ShootingMap map(mem.model, mem.co, orb.period_s, o.finite_differences);
    map.P(x, map.y_of(x), orb.monodromy);
  } else {
    orb.monodromy.resize(0, 0);
    for (std::size_t k = marks.size() > kPoincare ? marks.size() - kPoincare : 0; k < marks.size(); ++k) {
      const auto loads = static_cast<std::ptrdiff_t>(mem.co.mesh_rows.size());
      std::vector<double> l(marks[k].begin(), marks[k].begin() + loads);  // mesh forces
      l.insert(l.end(), marks[k].end() - static_cast<std::ptrdiff_t>(mem.co.shaft_rows.size()), marks[k].end());
      fp.poincare.push_back(std::move(l));
    }
  }
  describe_orbit(mem.model, mem.co, orb, o.samples);
  fp.stable = fp.settled && orb.stable;
  fp.max_abs_multiplier = fp.settled ? orb.max_abs_multiplier : std::numeric_limits<double>::quiet_NaN();
  fp.multipliers = orb.multipliers;
  fp.outputs = output_extents(mem.model, mem.co, orb.orbit);
  fp.regime = orb.regime;
  return fp;
}

std::vector<FrcPoint> sweep(detail::Family& fam, const FrcOptions& o, bool up) {
  const FrcParameter& p = fam.parameter();
  const char* kind = up ? "sweep_up" : "sweep_down";
  std::vector<FrcPoint> out;
  Eigen::VectorXd x;
  double prev = 0.0;
  for (int i = 0; i < p.points; ++i) {
    const int k = up ? i : p.points - 1 - i;
    const double lambda = k == p.points - 1 ? p.to : p.from + (p.to - p.from) * k / (p.points - 1);
    detail::Family::Member& mem = fam.at(lambda);
    x = i == 0 ? mem.co.initial_state(mem.model) : fam.transfer(x, prev, lambda);
    out.push_back(settle_point(mem, x, o, kind));
    prev = lambda;
    if (o.progress) o.progress(kind, static_cast<double>(i + 1) / p.points);
  }
  return out;
}

void find_jumps(const std::vector<FrcPoint>& pts, FrcResult& r) {
  if (pts.size() < 3 || pts[0].outputs.empty()) return;
  std::vector<double> a, d;
  for (const FrcPoint& p : pts) a.push_back(p.outputs.empty() ? std::nan("") : p.outputs[0].max);
  for (std::size_t i = 1; i < a.size(); ++i) d.push_back(std::abs(a[i] - a[i - 1]));
  std::vector<double> sorted;
  for (const double v : d)
    if (std::isfinite(v)) sorted.push_back(v);
  if (sorted.empty()) return;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double top = -HUGE_VAL, bottom = HUGE_VAL;
  for (const double v : a)
    if (std::isfinite(v)) top = std::max(top, v), bottom = std::min(bottom, v);
  const double range = top - bottom;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (std::isfinite(d[i]) && d[i] > kJumpShare * range && d[i] > kJumpMedian * median)
      r.jumps.push_back({pts[i].kind, pts[i].params[0], pts[i + 1].params[0], a[i], a[i + 1]});
}

// Branches from the orbits at both ends of the range (each after a transient from the model's
// initial state), the first followed up the range, the second down it.
void continuation(detail::Family& fam, const FrcOptions& o, FrcResult& r) {
  const FrcParameter& p = fam.parameter();
  PeriodicOptions po;
  po.transient_periods = o.transient_periods;
  po.finite_differences = o.finite_differences;
  std::vector<detail::Continuation::Start> starts;
  for (const double lambda : {p.from, p.to}) {
    detail::Family::Member& m = fam.at(lambda);
    PeriodicOrbit orb;
    try {
      orb = find_periodic(m.model, m.co, po);
    } catch (const SolverError& e) {
      if (lambda == p.from) throw;  // no curve without a first orbit
      r.notes.push_back(std::string("no branch from the range's end: ") + e.what());
      break;
    }
    r.monodromy_method = orb.monodromy_method;
    starts.push_back({fam.u_of(orb.x0, lambda), lambda, lambda == p.from ? p.to > p.from : p.to < p.from});
  }
  detail::Continuation c(fam, o, starts.front().u0);
  c.run(starts, r);
}

// The threads to use: FrcOptions::threads, 0 for all cores.
unsigned thread_count(unsigned threads) { return threads ? threads : std::max(1u, std::thread::hardware_concurrency()); }

// Started threads, all joined on destruction (also when starting one throws).
struct Threads {
  std::vector<std::thread> pool;
  ~Threads() {
    for (std::thread& th : pool)
      if (th.joinable()) th.join();
  }
};

// Runs work() on min(threads, jobs) threads, this one included.
template <class Work>
void run_workers(unsigned threads, unsigned jobs, Work& work) {
  const unsigned t = std::max(1u, std::min(thread_count(threads), jobs));
  Threads th;
  for (unsigned i = 1; i < t; ++i) th.pool.emplace_back(std::ref(work));
  work();
}

std::vector<FrcPoint> chart(const std::string& text, const std::string& path, const std::vector<FrcParameter>& ps,
                            const FrcOptions& o) {
  const int n0 = ps[0].points, n1 = ps[1].points;
  auto value = [](const FrcParameter& p, int k) { return k == p.points - 1 ? p.to : p.from + (p.to - p.from) * k / (p.points - 1); };
  std::vector<FrcPoint> cells(static_cast<std::size_t>(n0 * n1));
  std::atomic<int> next{0}, done{0};
  std::mutex err_mu;
  std::exception_ptr error;
  auto work = [&] {
    for (int c; (c = next++) < n0 * n1;) {
      try {
        const double a = value(ps[0], c / n1), b = value(ps[1], c % n1);
        std::vector<Override> ov = o.base_overrides;
        ov.emplace_back(ps[0].key, value_with_unit(a, ps[0].unit), "--param");
        ov.emplace_back(ps[1].key, value_with_unit(b, ps[1].unit), "--param");
        const Model m = load_model_string(text, path, ov);
        const Coordinates co = Coordinates::from_model(m);
        PeriodicOptions po;
        po.x0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * co.n));
        po.samples = o.samples;
        po.finite_differences = o.finite_differences;
        const PeriodicOrbit orb = find_periodic(m, co, po);
        FrcPoint& fp = cells[static_cast<std::size_t>(c)];
        fp.kind = "chart";
        fp.params = {a, b};
        fp.stable = orb.stable;
        fp.max_abs_multiplier = orb.max_abs_multiplier;
        fp.multipliers = orb.multipliers;
        fp.outputs = output_extents(m, co, orb.orbit);
        fp.regime = orb.regime;
        if (o.progress) o.progress("chart", static_cast<double>(++done) / (n0 * n1));
      } catch (...) {  // the first failure, with its type (an InputError stays one: exit 2)
        const std::lock_guard<std::mutex> lock(err_mu);
        if (!error) error = std::current_exception();
        next = n0 * n1;
      }
    }
  };
  run_workers(o.threads, static_cast<unsigned>(n0 * n1), work);
  if (error) std::rethrow_exception(error);
  return cells;
}

}  // namespace

FrcParameter parse_frc_parameter(const std::string& spec) {
  const SweepRange r = parse_sweep_range(spec);
  if (r.log) throw InputError("--param " + spec + ": a curve's range is linear (START:STOP:N)");
  if (r.count < 2) throw InputError("--param " + spec + ": N must be at least 2");
  if (!(r.stop != r.start)) throw InputError("--param " + spec + ": START and STOP must differ");
  return {r.key, r.unit, r.start, r.stop, static_cast<int>(r.count)};
}

std::vector<FrcParameter> parse_frc_parameters(const std::vector<std::string>& specs) {
  if (specs.empty()) throw InputError("nothing to follow: give --param KEY=A:B:N");
  std::vector<FrcParameter> out;
  for (const auto& s : specs) out.push_back(parse_frc_parameter(s));
  return out;
}

FrcMethod parse_frc_method(const std::string& name) {
  if (name == "continuation") return FrcMethod::Continuation;
  if (name == "sweep-up") return FrcMethod::SweepUp;
  if (name == "sweep-down") return FrcMethod::SweepDown;
  if (name == "all") return FrcMethod::All;
  throw InputError("--method = " + name + ": one of continuation, sweep-up, sweep-down, all");
}

bool parse_frc_monodromy(const std::string& name) {
  if (name != "solver" && name != "differences") throw InputError("--monodromy = " + name + ": must be 'solver' or 'differences'");
  return name == "differences";
}

FrcResult run_frc(const std::string& text, const std::string& path, const std::vector<FrcParameter>& params,
                  const FrcOptions& o) {
  if (params.empty() || params.size() > 2) throw InputError("frc: give one --param (a curve) or two (a stability chart)");
  if (!(o.tolerance > 0.0) || o.max_corrector_iterations < 1 || o.max_points_per_branch < 1 || o.max_branches < 1 ||
      !(o.bifurcation_tolerance > 0.0) || !(o.settle_tolerance > 0.0) || o.max_settle_periods < 1 || o.max_subharmonic < 1 ||
      o.max_subharmonic > 64 || o.transient_periods < 0 || o.samples < 2)
    throw InputError("frc: bad options (tolerances > 0, counts >= 1, max_subharmonic 1..64, samples >= 2)");
  FrcResult r;
  r.parameters = params;
  {
    const Model m = load_model_string(text, path, o.base_overrides);
    for (const Mesh& me : m.meshes) r.meshes.push_back(me.name);
    if (damping_spec(m).kind == DampingKind::Hysteretic)
      r.notes.push_back("hysteretic damping: each orbit takes the equivalent viscous dampers eta*k/omega at its own excitation frequency");
  }
  if (params.size() == 2) {
    if (params[0].key == params[1].key) throw InputError("frc: --param " + params[0].key + " is given twice");
    r.points = chart(text, path, params, o);
    if (!r.points.empty() && !r.points[0].outputs.empty()) r.output = r.points[0].outputs[0].name;
    return r;
  }
  const bool cont = o.method == FrcMethod::Continuation || o.method == FrcMethod::All;
  const bool up = o.method == FrcMethod::SweepUp || o.method == FrcMethod::All;
  const bool down = o.method == FrcMethod::SweepDown || o.method == FrcMethod::All;
  detail::Family fam(text, path, o.base_overrides, params[0], o.finite_differences);
  // The sweeps run beside the continuation when threads allow, each with its own family.
  std::vector<FrcPoint> ups, downs;
  std::exception_ptr error;
  std::mutex mu;
  auto run_sweep = [&](bool dir, std::vector<FrcPoint>& out) {
    try {
      detail::Family own(text, path, o.base_overrides, params[0], o.finite_differences);
      out = sweep(own, o, dir);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
    }
  };
  const unsigned t = thread_count(o.threads);
  {
    Threads th;
    if (t > 1 && up) th.pool.emplace_back(run_sweep, true, std::ref(ups));
    if (t > 2 && down) th.pool.emplace_back(run_sweep, false, std::ref(downs));
    if (cont) continuation(fam, o, r);
    if (t <= 1 && up) run_sweep(true, ups);
    if (t <= 2 && down) run_sweep(false, downs);
  }
  if (error) std::rethrow_exception(error);
  for (auto* s : {&ups, &downs}) {
    find_jumps(*s, r);
    r.points.insert(r.points.end(), s->begin(), s->end());
  }
  if (!r.points.empty() && !r.points[0].outputs.empty()) r.output = r.points[0].outputs[0].name;
  return r;
}

void write_frc_csv(std::ostream& os, const FrcResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? value_with_unit(v, "") : std::string(); };
  os << "kind";
  for (const FrcParameter& p : r.parameters) os << ',' << p.key << " (" << p.unit << ')';
  os << ",branch,type,stable,max_abs_multiplier,period_multiple,settled";
  const std::vector<OutputExtent>* names = r.points.empty() ? nullptr : &r.points[0].outputs;
  if (names)
    for (const OutputExtent& e : *names) os << ',' << e.name << "_max," << e.name << "_min," << e.name << "_rms";
  for (const std::string& m : r.meshes) os << ",regime_" << m;
  os << '\n';
  for (const FrcPoint& p : r.points) {
    os << p.kind;
    for (double v : p.params) os << ',' << num(v);
    os << ',' << (p.branch >= 0 ? std::to_string(p.branch) : "") << ',' << p.type << ',' << (p.stable ? 1 : 0) << ','
       << num(p.max_abs_multiplier) << ',' << p.period_multiple << ',' << (p.settled ? 1 : 0);
    for (std::size_t k = 0; k < (names ? names->size() : 0); ++k) {  // the header's outputs, empty where missing
      if (k < p.outputs.size()) os << ',' << num(p.outputs[k].max) << ',' << num(p.outputs[k].min) << ',' << num(p.outputs[k].rms);
      else os << ",,,";
    }
    for (std::size_t k = 0; k < r.meshes.size(); ++k) os << ',' << (k < p.regime.size() ? regime_name(p.regime[k]) : "");
    os << '\n';
  }
}

}  // namespace geardyn
