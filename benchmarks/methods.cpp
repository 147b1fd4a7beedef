#include "methods.hpp"

#include <algorithm>
#include <cstdio>

#include "geardyn/arkode_solver.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/solver.hpp"
#include "integrators.hpp"

namespace geardyn::bench {

std::string Method::label() const {
  if (rtol <= 0.0) return family;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0e", rtol);
  return family + "/rtol=" + buf;
}

std::vector<double> tolerance_levels() { return {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11}; }

namespace {

Response cvode(const Problem& p, double rtol, double atol, CvodeMethod method, bool record, bool sld = false,
               int max_order = 0) {
  CvodeOptions o = CvodeOptions::from_settings(p.model.simulation);
  o.rtol = rtol;
  o.atol = atol;
  o.method = method;
  o.record_steps = record;
  o.locate_extrema = record;
  o.stab_lim_det = sld;
  o.max_order = max_order;
  return solve_cvode(p.model, p.co, o);
}

// ARKODE on the output grid only (no step recording, no extrema), as the other integrators.
Response arkode(const Problem& p, double rtol, double atol) {
  ArkodeOptions o = ArkodeOptions::from_settings(p.model.simulation);
  o.rtol = rtol;
  o.atol = atol;
  o.record_steps = false;
  o.locate_extrema = false;
  return solve_arkode(p.model, p.co, o);
}

// A registered solver on the problem's own settings; `extrema`: peaks between samples.
Response registered(const Problem& p, const std::string& name, bool extrema) {
  SolveRequest req = SolveRequest::make(p.model, p.co, p.model.simulation);
  req.outputs.extrema = extrema;
  return make_solver(name)->solve(p.model, p.co, req);
}

}  // namespace

std::vector<Method> all_methods(const std::vector<std::string>& families) {
  std::vector<Method> all;
  // The geardyn solvers as `geardyn simulate` runs them, looked up in the registry by name.
  all.push_back({"exact", "geardyn", 0, 0, [](const Problem& p) { return registered(p, "exact", false); }});
  all.push_back({"exact_peaks", "geardyn", 0, 0, [](const Problem& p) { return registered(p, "exact", true); }});
  all.push_back({"modal", "geardyn", 0, 0, [](const Problem& p) { return registered(p, "modal", true); }});
  // CVODE and ARKODE at the default tolerances (rtol 1e-10, atol 1e-14 rad) with the default
  // output (every step recorded, extrema located).
  const SimulationSettings defaults;  // geardyn's default tolerances
  all.push_back({"cvode_bdf_record", "geardyn", defaults.rtol, defaults.atol,
                 [](const Problem& p) { return registered(p, "cvode", true); }});
  all.push_back({"arkode_record", "geardyn", defaults.rtol, defaults.atol,
                 [](const Problem& p) { return registered(p, "arkode", true); }});
  for (double tol : tolerance_levels()) {
    const double atol = tol / 100.0;
    all.push_back({"cvode_bdf", "geardyn", tol, atol,
                   [=](const Problem& p) { return cvode(p, tol, atol, CvodeMethod::Bdf, false); }});
    all.push_back({"cvode_bdf_sld", "geardyn", tol, atol,
                   [=](const Problem& p) { return cvode(p, tol, atol, CvodeMethod::Bdf, false, true); }});
    all.push_back({"cvode_bdf_q2", "geardyn", tol, atol,
                   [=](const Problem& p) { return cvode(p, tol, atol, CvodeMethod::Bdf, false, false, 2); }});
    all.push_back({"cvode_bdf_q3", "geardyn", tol, atol,
                   [=](const Problem& p) { return cvode(p, tol, atol, CvodeMethod::Bdf, false, false, 3); }});
    all.push_back({"cvode_adams", "geardyn", tol, atol,
                   [=](const Problem& p) { return cvode(p, tol, atol, CvodeMethod::Adams, false); }});
    all.push_back({"arkode", "geardyn", tol, atol, [=](const Problem& p) { return arkode(p, tol, atol); }});
    all.push_back({"rosenbrock4", "odeint", tol, atol, [=](const Problem& p) { return run_rosenbrock4(p, tol, atol); }});
    all.push_back({"dopri5", "odeint", tol, atol, [=](const Problem& p) { return run_dopri5(p, tol, atol); }});
  }
  // Half-decade points where ARKODE's curve crosses the 1e-6 mesh-force target (a denser curve,
  // so that "reaches 1e-6 in ..." is not decided by the decade grid).
  for (double tol : {3e-7, 3e-8}) {
    const double atol = tol / 100.0;
    all.push_back({"arkode", "geardyn", tol, atol, [=](const Problem& p) { return arkode(p, tol, atol); }});
  }
  if (families.empty()) return all;
  std::vector<Method> out;
  for (auto& m : all)
    if (std::find(families.begin(), families.end(), m.family) != families.end()) out.push_back(m);
  return out;
}

}  // namespace geardyn::bench
