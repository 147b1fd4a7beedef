// geardyn benchmarks — the work–precision harness.
//
//   work_precision [--out FILE.csv] [--families a,b,...] [--min-time S] [--max-repeats N]
//                  [--budget S] [--sweep FILE.csv] [--sweep-repeats N] [--export-peer DIR]
//
// For every method and tolerance (methods.hpp): one untimed run gives the errors against the exact
// reference and the statistics; then timed repeats (at least 3, until --min-time seconds are spent
// or --max-repeats runs) give the median wall time. A family whose run takes longer than --budget
// seconds skips its tighter tolerances (recorded as skipped). With --sweep the 100-point damping
// sweep is timed with 1 and 2 threads, alternating, --sweep-repeats times each (default 7).
// --export-peer writes what the external peers need (the matrices, coordinates, loads and the exact
// reference) and exits.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <malloc.h>

#include "geardyn/cvode_solver.hpp"
#include "geardyn/io.hpp"
#include "geardyn/loads.hpp"
#include "geardyn/sweep.hpp"
#include "methods.hpp"
#include "problem.hpp"

using namespace geardyn;
using namespace geardyn::bench;

namespace {

// Output arrays of one response are ~8 MB. By default glibc returns such blocks to the kernel on
// free, so every repeat pays first-touch page faults (~30 ms on this VM, more than the exact solve
// itself). Keeping freed memory in the heap measures the solver, as a sweep worker or a long-lived
// process sees it; --cold-heap measures the cold case (first run in a fresh process).
void keep_heap_warm() {
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A comma-separated option value; empty items are skipped.
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out = split_csv_line(s);
  out.erase(std::remove(out.begin(), out.end(), std::string()), out.end());
  return out;
}

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string json_matrix(const Eigen::MatrixXd& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += i ? ",[" : "[";
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (j ? "," : "") + g17(m(i, j));
    s += "]";
  }
  return s + "]";
}

std::string json_vector(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? "," : "") + g17(v[i]);
  return s + "]";
}

std::string json_vector(const std::vector<double>& v) {
  return json_vector(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
}

// The peer's input: problem.json (matrices in both formulations, loads per segment, initial state,
// grid) and reference.bin (float64, row-major samples × [t, mesh forces…, rotor speeds…]).
int export_peer(const std::string& dir) {
  const Problem& p = default_problem();
  const Model& m = p.model;
  const Coordinates& co = p.co;
  const Matrices mats = assemble(m);
  const LoadSet loads(m);
  if (!loads.harmonics().empty()) {
    std::cerr << "export-peer: harmonic loads are not exported\n";
    return 2;
  }
  const auto n = static_cast<Eigen::Index>(co.n);
  std::ofstream js(dir + "/problem.json");
  js << "{\n\"model\": \"" << m.name << "\",\n\"n\": " << n << ",\n";
  js << "\"t_end\": " << g17(m.simulation.t_end) << ",\n\"dt\": " << g17(m.simulation.dt) << ",\n";
  js << "\"samples\": " << p.grid.size() << ",\n";
  js << "\"M\": " << json_matrix(mats.M) << ",\n\"C\": " << json_matrix(mats.C) << ",\n\"K\": "
     << json_matrix(mats.K) << ",\n";
  js << "\"Psi\": " << json_matrix(co.Psi) << ",\n\"omega2\": " << json_vector(co.omega2) << ",\n";
  Eigen::VectorXd w2 = co.omega2;
  for (Eigen::Index j = 0; j < n; ++j)
    if (co.rigid[static_cast<std::size_t>(j)]) w2[j] = 0.0;
  js << "\"Lambda\": " << json_vector(w2) << ",\n\"Chat\": " << json_matrix(co.Chat) << ",\n\"B\": "
     << json_matrix(co.B) << ",\n";
  // Mesh rows: absolute (g, length n on θ) and modal (G, on q), stiffness and damping.
  js << "\"meshes\": [";
  for (std::size_t k = 0; k < co.mesh_rows.size(); ++k) {
    const auto e = static_cast<Eigen::Index>(co.mesh_rows[k]);
    js << (k ? "," : "") << "{\"g\": " << json_vector(co.elems[static_cast<std::size_t>(e)].g)
       << ", \"G\": " << json_vector(Eigen::VectorXd(co.G.row(e).transpose())) << ", \"k\": " << g17(co.elems[static_cast<std::size_t>(e)].stiffness)
       << ", \"c\": " << g17(co.elems[static_cast<std::size_t>(e)].damping) << "}";
  }
  js << "],\n";
  js << "\"bounds\": " << json_vector(p.bounds) << ",\n\"segments\": [";
  for (std::size_t s = 0; s + 1 < p.bounds.size(); ++s) {
    Eigen::VectorXd u(n), du(n);
    loads.polynomial(p.bounds[s], u.data(), du.data());
    js << (s ? "," : "") << "{\"t0\": " << g17(p.bounds[s]) << ", \"u\": " << json_vector(u)
       << ", \"du\": " << json_vector(du) << "}";
  }
  js << "],\n\"x0_modal\": " << json_vector(p.x0) << ",\n";
  js << "\"atol_weights_modal\": " << json_vector(cvode_absolute_tolerances(co, 1.0)) << ",\n";
  js << "\"exact_seconds\": " << g17(p.exact_seconds) << "\n}\n";
  std::ofstream bin(dir + "/reference.bin", std::ios::binary);
  const Response& r = p.reference;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    std::vector<double> row{r.t[i]};
    for (Eigen::Index k = 0; k < r.mesh_force.cols(); ++k) row.push_back(r.mesh_force(i, k));
    for (Eigen::Index k = 0; k < r.omega.cols(); ++k) row.push_back(r.omega(i, k));
    bin.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(row.size() * sizeof(double)));
  }
  std::cout << "export-peer: wrote " << dir << "/problem.json and reference.bin (" << r.t.size() << " samples)\n";
  return js && bin ? 0 : 1;
}

void time_sweep(const std::string& out, int repeats) {
  const std::string text = default_model_text(), path = default_model_path();
  const SweepGrid grid = damping_grid_100();
  tune_heap_for_sweeps();  // as geardyn sweep does at entry (also with --cold-heap: sweeps run warm)
  // 1 and 2 threads alternate, repeat by repeat, so a change in background load during the run
  // hits both alike; the speed-up is the ratio of the medians.
  const std::vector<unsigned> thread_counts{1u, 2u};
  std::vector<std::vector<double>> times(thread_counts.size()), cpu(thread_counts.size());
  std::vector<std::size_t> failures(thread_counts.size(), 0);
  for (unsigned th : thread_counts) {  // warm-up: heap, page cache, CPU frequency
    SweepOptions o;
    o.threads = th;
    run_sweep(text, path, grid, o);
  }
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t k = 0; k < thread_counts.size(); ++k) {
      SweepOptions o;
      o.threads = thread_counts[k];
      const double t0 = now();
      const std::clock_t c0 = std::clock();  // CPU time of the whole process, all threads
      failures[k] += run_sweep(text, path, grid, o).failures;
      cpu[k].push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      times[k].push_back(now() - t0);
    }
  }
  std::ofstream f(out);
  f << "threads,points,median_s,min_s,repeats,failures,median_cpu_s\n";
  for (std::size_t k = 0; k < thread_counts.size(); ++k) {
    f << thread_counts[k] << "," << grid.size() << "," << g17(median(times[k])) << ","
      << g17(*std::min_element(times[k].begin(), times[k].end())) << "," << times[k].size() << "," << failures[k] << ","
      << g17(median(cpu[k])) << "\n";
    std::fprintf(stderr, "sweep %u thread(s): median %.3f s over %zu runs\n", thread_counts[k], median(times[k]),
                 times[k].size());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "work_precision.csv", sweep_out, export_dir;
  std::vector<std::string> families;
  double min_time = 1.0, budget = 4.0;
  int max_repeats = 15, sweep_repeats = 7;
  bool warm_heap = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "work_precision: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--families") families = split_list(next());
    else if (a == "--min-time") min_time = std::stod(next());
    else if (a == "--sweep-repeats") sweep_repeats = std::max(1, std::stoi(next()));
    else if (a == "--max-repeats") max_repeats = std::stoi(next());
    else if (a == "--budget") budget = std::stod(next());
    else if (a == "--sweep") sweep_out = next();
    else if (a == "--export-peer") export_dir = next();
    else if (a == "--cold-heap") warm_heap = false;
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: work_precision [--out FILE.csv] [--families a,b,...] [--min-time S] [--max-repeats N]\n"
                   "                      [--budget S] [--sweep FILE.csv] [--sweep-repeats N] [--export-peer DIR] [--cold-heap]\n";
      return 0;
    } else {
      std::cerr << "work_precision: unknown option " << a << "\n";
      return 2;
    }
  }
  if (warm_heap) keep_heap_warm();
  try {
    if (!export_dir.empty()) return export_peer(export_dir);
    const Problem& p = default_problem();
    std::fprintf(stderr, "reference: exact solver, %ld samples, %.2f ms (first, cold)\n",
                 static_cast<long>(p.grid.size()), p.exact_seconds * 1e3);
    std::ofstream f(out);
    f << "method,family,owner,rtol,atol,median_s,min_s,repeats,err_mesh_force,err_omega,steps,rhs_evals,jac_evals,"
         "lin_setups,us_per_step,status\n";
    std::set<std::string> over_budget;
    for (const Method& m : all_methods(families)) {
      auto row = [&](const std::string& status, double med, double mn, std::size_t reps, const Accuracy& acc,
                     const SolverStats& s) {
        f << m.label() << "," << m.family << "," << m.owner << "," << g17(m.rtol) << "," << g17(m.atol) << ","
          << g17(med) << "," << g17(mn) << "," << reps << "," << g17(acc.mesh_force) << "," << g17(acc.omega) << ","
          << s.steps << "," << s.rhs_evals << "," << s.jac_evals << "," << s.lin_setups << ","
          << (s.steps > 0 ? g17(med / static_cast<double>(s.steps) * 1e6) : "") << "," << status << "\n";
        f.flush();
      };
      if (over_budget.count(m.family)) {
        row("skipped_budget", 0, 0, 0, {}, {});
        continue;
      }
      Response r;
      const double w0 = now();
      try {
        r = m.run(p);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%-28s failed: %s\n", m.label().c_str(), e.what());
        row("failed", 0, 0, 0, {}, {});
        continue;
      }
      const double first = now() - w0;
      const Accuracy acc = accuracy(p, r);
      std::vector<double> times;
      const double start = now();
      const int reps_cap = first > budget / 2 ? 1 : max_repeats;  // very slow runs: one timed repeat
      while (static_cast<int>(times.size()) < reps_cap && (times.size() < 3 || now() - start < min_time)) {
        const double t0 = now();
        Response x = m.run(p);
        times.push_back(now() - t0);
        if (x.t.size() != r.t.size()) return 1;
      }
      const double med = median(times);
      std::fprintf(stderr, "%-28s %10.3f ms  err F %.2e  err w %.2e  steps %9ld  rhs %9ld  (%zu runs)\n",
                   m.label().c_str(), med * 1e3, acc.mesh_force, acc.omega, r.stats.steps, r.stats.rhs_evals,
                   times.size());
      row("ok", med, *std::min_element(times.begin(), times.end()), times.size(), acc, r.stats);
      if (med > budget) over_budget.insert(m.family);
    }
    if (!sweep_out.empty()) time_sweep(sweep_out, sweep_repeats);
  } catch (const std::exception& e) {
    std::cerr << "work_precision: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
