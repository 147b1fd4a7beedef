// geardyn benchmarks — the event work–precision harness (problems: backlash_problem.hpp).
//
//   backlash_precision [--problem backlash|mesh_stiffness] [--t-end S] [--reference-rtol R]
//                      [--out FILE.csv] [--families cvode_bdf,arkode,arkode_ark548,arkode_esdirk436,rosenbrock4_deadzone]
//                      [--tols 1e-5,...] [--min-time S] [--max-repeats N] [--budget S]
//                      [--export-peer DIR] [--events DIR]
//
// Every method at every rtol (atol = geardyn's default, 1e-14 rad, on every modal coordinate):
// one untimed run gives the errors against the CVODE reference and the statistics; then timed
// repeats (at least 3, until --min-time seconds are spent or --max-repeats runs) give the median
// wall time; a run slower than --repeat-below seconds (default: the budget) is timed once. A family
// whose run takes longer than --budget seconds skips its tighter tolerances.
// The reference itself is one row (family cvode_bdf_reference, timed once, as built). Per run the
// CSV also gives the stiffness switches, the phase boundaries the pinion's angle crossed (an
// independent count; backlash_problem.hpp) and the events per second of simulated time.
// --export-peer writes what the scipy peer needs (problem.json, reference.bin) and exits.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <malloc.h>

#include "backlash_problem.hpp"
#include "geardyn/mesh_law.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/io.hpp"
#include "geardyn/loads.hpp"

using namespace geardyn;
using namespace geardyn::bench;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string json_vector(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? "," : "") + g17(v[i]);
  return s + "]";
}
std::string json_vector(const std::vector<double>& v) {
  return json_vector(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
}
std::string json_matrix(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? "," : "") + json_vector(Eigen::VectorXd(m.row(i).transpose()));
  return s + "]";
}

// Contact events before t (s): before the first separation at 2.0017 s every one is spurious.
long events_before(const Response& r, double t) {
  long k = 0;
  for (const ModeEvent& e : r.events)
    if (e.t < t && !e.graze) ++k;
  return k;
}

double first_event_time(const Response& r) { return r.events.empty() ? -1.0 : r.events.front().t; }

// Events that changed the mesh's stiffness state (rectangular stiffness; 0 otherwise).
long switches(const BacklashProblem& bp, const Response& r) {
  if (!bp.rectangular) return 0;
  long k = 0;
  for (const ModeEvent& e : r.events)
    if (!e.graze && bp.law->stiffness_state(e.from) != bp.law->stiffness_state(e.to)) ++k;
  return k;
}

// problem.json: the modal system of backlash_problem.hpp (Λ, Ĉ, B, the mesh row G, b = B gᵀ, the
// law's k, c, b), loads per segment, initial state and contact, atol weights, the reference's
// statistics; reference.bin: float64 rows [t, F_ref].
int export_peer(const BacklashProblem& bp, const std::string& dir) {
  const Problem& p = bp.base;
  const Coordinates& co = p.co;
  const LoadSet loads(p.model);
  if (!loads.harmonics().empty()) {
    std::cerr << "export-peer: harmonic loads are not exported\n";
    return 2;
  }
  const auto n = static_cast<Eigen::Index>(co.n);
  Eigen::VectorXd lam = co.omega2;
  for (Eigen::Index j = 0; j < n; ++j)
    if (co.rigid[static_cast<std::size_t>(j)]) lam[j] = 0.0;
  const Response& ref = p.reference;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::ofstream js(dir + "/problem.json");
  if (!js) {
    std::cerr << "export-peer: cannot write " << dir << "/problem.json\n";
    return 1;
  }
  js << "{\n\"model\": \"" << p.model.name << "\",\n\"n\": " << n << ",\n\"t_end\": " << g17(p.model.simulation.t_end)
     << ",\n\"dt\": " << g17(p.model.simulation.dt) << ",\n\"samples\": " << p.grid.size() << ",\n";
  js << "\"Lambda\": " << json_vector(lam) << ",\n\"Chat\": " << json_matrix(co.Chat) << ",\n\"B\": " << json_matrix(co.B)
     << ",\n\"Psi\": " << json_matrix(co.Psi) << ",\n";
  js << "\"mesh\": {\"G\": " << json_vector(bp.G) << ", \"b_force\": " << json_vector(bp.b_force) << ", \"k\": " << g17(bp.k)
     << ", \"c\": " << g17(bp.c) << ", \"half_backlash\": " << g17(bp.half_backlash)
     << ", \"damping_in_clearance\": " << (bp.damping_in_clearance ? "true" : "false") << "},\n";
  js << "\"bounds\": " << json_vector(p.bounds) << ",\n\"segments\": [";
  for (std::size_t s = 0; s + 1 < p.bounds.size(); ++s) {
    Eigen::VectorXd u(n), du(n);
    loads.polynomial(p.bounds[s], u.data(), du.data());
    js << (s ? "," : "") << "{\"t0\": " << g17(p.bounds[s]) << ", \"u\": " << json_vector(u) << ", \"du\": " << json_vector(du)
       << "}";
  }
  js << "],\n\"x0_modal\": " << json_vector(p.x0) << ",\n";
  const int mode0 = ref.initial_modes.at(bp.mesh);
  js << "\"initial_contact\": " << GearMeshLaw::contact(mode0) << ",\n";
  if (bp.rectangular) {
    js << "\"stiffness\": {\"k_double\": " << g17(bp.k_double) << ", \"k_single\": " << g17(bp.k_single)
       << ", \"split\": " << g17(bp.split) << ", \"teeth\": " << g17(bp.teeth) << ", \"phase_offset\": "
       << g17(bp.phase_offset) << ", \"phase_row\": " << json_vector(bp.phase_row)
       << ", \"initial_state\": " << bp.law->stiffness_state(mode0) << ", \"initial_cycle\": " << bp.law->cycle(mode0)
       << ", \"double\": " << GearMeshLaw::kDouble << ", \"single\": " << GearMeshLaw::kSingle << "},\n";
  } else {
    js << "\"stiffness\": null,\n";
  }
  js << "\"atol_weights_modal\": " << json_vector(cvode_absolute_tolerances(co, 1.0)) << ",\n";
  js << "\"atol\": " << g17(SimulationSettings().atol) << ",\n";
  js << "\"pre_window_end\": " << g17(bp.pre_window_end) << ",\n\"pre_rows\": " << bp.pre_rows << ",\n";
  js << "\"diverge_share\": " << g17(kDivergeShare) << ",\n";
  js << "\"max_ref_full\": " << g17(bp.max_ref_full) << ",\n\"max_ref_pre\": " << g17(bp.max_ref_pre) << ",\n";
  js << "\"reference\": {\"solver\": \"cvode\", \"rtol\": " << g17(bp.reference_rtol) << ", \"events\": " << ref.stats.events
     << ", \"first_event_t\": " << g17(first_event_time(ref)) << ", \"seconds\": " << g17(p.exact_seconds) << "}\n}\n";
  std::ofstream bin(dir + "/reference.bin", std::ios::binary);
  for (Eigen::Index i = 0; i < ref.t.size(); ++i) {
    const double row[2] = {ref.t[i], ref.mesh_force(i, 0)};
    bin.write(reinterpret_cast<const char*>(row), sizeof row);
  }
  if (!js || !bin) {
    std::cerr << "export-peer: writing " << dir << " failed\n";
    return 1;
  }
  std::cout << "export-peer: wrote " << dir << "/problem.json and reference.bin (" << ref.t.size() << " samples)\n";
  return 0;
}

void write_events(const std::string& dir, const std::string& label, const Coordinates& co, const Response& r) {
  if (dir.empty() || r.events.empty()) return;
  std::string name = label;
  std::replace(name.begin(), name.end(), '/', '_');
  std::ofstream f(dir + "/" + name + ".csv");
  write_events_csv(f, co, r);
}

struct Method {
  std::string family, owner;
  double rtol;
  std::function<Response(const BacklashProblem&)> run;
  std::string label() const {
    if (family.rfind("exact", 0) == 0) return family;  // no tolerance
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0e", rtol);
    return family + "/rtol=" + buf;
  }
};

std::string sci0(double v) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0e", v);
  return b;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  for (const std::string& x : split_csv_line(s))
    if (!x.empty()) v.push_back(std::stod(x));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "backlash.csv", export_dir, events_dir;
  EventProblemOptions popt;
  std::vector<std::string> families{"cvode_bdf", "arkode", "arkode_ark548", "rosenbrock4_deadzone"};
  std::vector<double> tols{1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11};
  double min_time = 1.0, budget = 8.0, repeat_below = -1.0;
  int max_repeats = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "backlash_precision: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--problem") {
      const std::string v = next();
      if (v == "backlash") popt.model = EventModel::Backlash;
      else if (v == "mesh_stiffness") popt.model = EventModel::MeshStiffness;
      else {
        std::cerr << "backlash_precision: --problem = " << v << ": backlash or mesh_stiffness\n";
        return 2;
      }
    } else if (a == "--t-end") popt.t_end = std::stod(next());
    else if (a == "--reference-rtol") popt.reference_rtol = std::stod(next());
    else if (a == "--reference") {
      const std::string v = next();
      if (v != "exact" && v != "cvode") {
        std::cerr << "backlash_precision: --reference = " << v << ": exact or cvode\n";
        return 2;
      }
      popt.exact_reference = v == "exact";
    }
    else if (a == "--families") {
      families = split_csv_line(next());
      families.erase(std::remove(families.begin(), families.end(), std::string()), families.end());
    } else if (a == "--tols") tols = parse_list(next());
    else if (a == "--min-time") min_time = std::stod(next());
    else if (a == "--max-repeats") max_repeats = std::max(3, std::stoi(next()));
    else if (a == "--budget") budget = std::stod(next());
    else if (a == "--repeat-below") repeat_below = std::stod(next());
    else if (a == "--export-peer") export_dir = next();
    else if (a == "--events") events_dir = next();
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: backlash_precision [--problem backlash|mesh_stiffness] [--t-end S] [--reference exact|cvode]\n"
                   "                          [--reference-rtol R]\n"
                   "                          [--out FILE.csv] [--families a,b,...] [--tols 1e-5,...] [--min-time S]\n"
                   "                          [--max-repeats N] [--budget S] [--repeat-below S] [--export-peer DIR] [--events DIR]\n"
                   "--budget S: a family whose run takes longer skips its tighter tolerances\n"
                   "--repeat-below S: runs slower than this are timed once (default: the budget)\n"
                   "--t-end S: the model's run shortened to S seconds (the reference too)\n"
                   "--reference: CVODE at --reference-rtol (default) or exact in long double\n"
                   "families: exact, exact_peaks (extrema between samples too), exact_linear and exact_linear_peaks\n"
                   "  (the linear counterpart paper2022.toml on the same grid: the fixed cost; no error),\n"
                   "  cvode_bdf, arkode, arkode_ark548, arkode_esdirk436, rosenbrock4_deadzone\n"
                   "--events DIR: the event log of every geardyn run (and the reference) as DIR/<family>_<rtol>.csv\n";
      return 0;
    } else {
      std::cerr << "backlash_precision: unknown option " << a << "\n";
      return 2;
    }
  }
  // As work_precision: freed output arrays stay in the heap (see BENCHMARKS.md).
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  try {
    const BacklashProblem bp = event_problem(popt);
    const Response& ref = bp.base.reference;
    const std::string ref_name = bp.exact_reference ? "exact (long double)" : "cvode rtol " + sci0(bp.reference_rtol);
    std::fprintf(stderr, "%s, %g s: reference %s, atol %.0e, %.2f s, %ld steps, %ld events, first at %.6f s, "
                 "pre-separation window to %.4f s\n",
                 bp.model_file.c_str(), bp.base.model.simulation.t_end, ref_name.c_str(), SimulationSettings().atol,
                 bp.base.exact_seconds, ref.stats.steps, ref.stats.events, first_event_time(ref), bp.pre_window_end);
    if (!export_dir.empty()) return export_peer(bp, export_dir);
    const double atol = SimulationSettings().atol;
    std::vector<Method> methods;
    for (const std::string& f : families) {
      for (double tol : tols) {
        if (f == "exact_linear" || f == "exact_linear_peaks") {  // the fixed cost: no tolerance, no error
          if (tol != tols.front()) continue;
          const bool peaks = f == "exact_linear_peaks";
          methods.push_back({f, "geardyn", tol, [=](const BacklashProblem& p) { return run_linear_counterpart_exact(p, peaks); }});
        } else if (f == "exact" || f == "exact_peaks") {  // no tolerance: one row (the first rtol labels it)
          if (tol != tols.front()) continue;
          const bool peaks = f == "exact_peaks";  // with the extrema between samples located
          methods.push_back({f, "geardyn", tol, [=](const BacklashProblem& p) {
                               return run_backlash_geardyn(p, SolverKind::Exact, tol, atol, peaks);
                             }});
        } else if (f == "cvode_bdf")
          methods.push_back({f, "geardyn", tol, [=](const BacklashProblem& p) {
                               return run_backlash_geardyn(p, SolverKind::Cvode, tol, atol);
                             }});
        else if (f == "arkode")
          methods.push_back({f, "geardyn", tol, [=](const BacklashProblem& p) {
                               return run_backlash_geardyn(p, SolverKind::Arkode, tol, atol);
                             }});
        else if (f == "arkode_esdirk436" || f == "arkode_ark548")
          methods.push_back({f, "geardyn", tol, [=](const BacklashProblem& p) {
                               return run_backlash_arkode(p, f == "arkode_ark548" ? ArkodeTable::Ark548L2sa : ArkodeTable::Esdirk436L2sa,
                                                          tol, atol);
                             }});
        else if (f == "rosenbrock4_deadzone")
          methods.push_back({f, "odeint", tol, [=](const BacklashProblem& p) {
                               return run_backlash_rosenbrock4(p, tol, atol);
                             }});
        else {
          std::cerr << "backlash_precision: unknown family " << f << (bp.rectangular ? " (for this problem)" : "") << "\n";
          return 2;
        }
      }
    }
    const double t_end = bp.base.model.simulation.t_end;
    const std::string problem = popt.model == EventModel::Backlash ? "backlash" : "mesh_stiffness";
    std::ofstream fcsv(out);
    fcsv << "method,family,owner,rtol,atol,median_s,min_s,repeats,err_F_full,err_F_pre,t_diverge_s,events,grazes,"
            "root_returns,root_evals,steps,rhs_evals,jac_evals,lin_setups,err_test_fails,first_event_s,"
            "us_per_event,us_per_step,status,events_pre,rejected_events,stiffness_switches,phase_boundaries,events_per_sim_s,"
            "t_end_s,problem\n";
    auto row = [&](const std::string& label, const std::string& family, const std::string& owner, double rtol,
                   const std::string& status, double med, double mn, std::size_t reps, const BacklashAccuracy& acc,
                   const Response* r) {
      const SolverStats s = r ? r->stats : SolverStats{};
      fcsv << label << "," << family << "," << owner << "," << g17(rtol) << "," << g17(atol) << ","
           << (reps ? g17(med) : "") << "," << (reps ? g17(mn) : "") << "," << reps << ","
           << (r ? g17(acc.err_full) : "") << "," << (r ? g17(acc.err_pre) : "") << ","
           << (r ? g17(acc.t_diverge) : "") << "," << s.events << "," << s.grazes << "," << s.root_returns << ","
           << s.root_evals << "," << s.steps << "," << s.rhs_evals << "," << s.jac_evals << "," << s.lin_setups << ","
           << s.err_test_fails << "," << (r ? g17(first_event_time(*r)) : "") << ","
           << (reps && s.events > 0 ? g17(med / static_cast<double>(s.events) * 1e6) : "") << ","
           << (reps && s.steps > 0 ? g17(med / static_cast<double>(s.steps) * 1e6) : "") << "," << status << ","
           << (r ? std::to_string(events_before(*r, bp.pre_window_end)) : "") << ",," << (r ? std::to_string(switches(bp, *r)) : "")
           << "," << (r ? std::to_string(phase_boundaries_crossed(bp, *r)) : "") << ","
           << (r ? g17(static_cast<double>(s.events) / t_end) : "") << "," << g17(t_end) << "," << problem << "\n";
      fcsv.flush();
    };
    {
      char lab[48];
      std::snprintf(lab, sizeof lab, "cvode_bdf_reference/rtol=%.0e", bp.reference_rtol);
      const std::string family = bp.exact_reference ? "exact_long_double_reference" : "cvode_bdf_reference";
      row(bp.exact_reference ? family : std::string(lab), family, "geardyn", bp.exact_reference ? 0.0 : bp.reference_rtol,
          "ok", bp.base.exact_seconds, bp.base.exact_seconds, 1, BacklashAccuracy{}, &ref);
      write_events(events_dir, lab, bp.base.co, ref);
    }
    std::set<std::string> over_budget;
    for (const Method& m : methods) {
      if (over_budget.count(m.family)) {
        row(m.label(), m.family, m.owner, m.rtol, "skipped_budget", 0, 0, 0, {}, nullptr);
        std::fprintf(stderr, "%-34s skipped (a looser run took over %.0f s)\n", m.label().c_str(), budget);
        continue;
      }
      Response r;
      const double w0 = now();
      try {
        r = m.run(bp);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%-34s failed: %s\n", m.label().c_str(), e.what());
        row(m.label(), m.family, m.owner, m.rtol, "failed", 0, 0, 0, {}, nullptr);
        continue;
      }
      const double first = now() - w0;
      write_events(events_dir, m.label(), bp.base.co, r);
      const bool linear = m.family.rfind("exact_linear", 0) == 0;  // another model: no error
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const BacklashAccuracy acc = linear ? BacklashAccuracy{nan, nan, -1.0} : backlash_accuracy(bp, r);
      std::vector<double> times;
      if (first > (repeat_below >= 0.0 ? repeat_below : budget)) {
        times.push_back(first);  // too slow to repeat: the first run is the timing
      } else {
        const double start = now();
        while (static_cast<int>(times.size()) < max_repeats && (times.size() < 3 || now() - start < min_time)) {
          const double t0 = now();
          Response x = m.run(bp);
          times.push_back(now() - t0);
          if (x.stats.events != r.stats.events) {
            std::fprintf(stderr, "%s: events differ between repeats (%ld vs %ld)\n", m.label().c_str(),
                         x.stats.events, r.stats.events);
            return 1;
          }
        }
      }
      const double med = median(times);
      std::fprintf(stderr,
                   "%-34s %9.1f ms  err F full %.2e  pre %.2e  diverge %.4f s  events %5ld  roots %5ld  steps %8ld  "
                   "(%zu runs)\n",
                   m.label().c_str(), med * 1e3, acc.err_full, acc.err_pre, acc.t_diverge, r.stats.events,
                   r.stats.root_returns, r.stats.steps, times.size());
      row(m.label(), m.family, m.owner, m.rtol, "ok", med, *std::min_element(times.begin(), times.end()), times.size(),
          acc, &r);
      if (med > budget) over_budget.insert(m.family);
    }
  } catch (const std::exception& e) {
    std::cerr << "backlash_precision: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
