// geardyn benchmarks — Google Benchmark driver: one benchmark per method and tolerance on the shared
// default problem. Counters (from one untimed run before the timed loop): relative mesh-force and
// speed errors against the exact reference, steps, RHS evaluations, and µs per step.
//
//   bench_solvers --benchmark_filter='cvode_bdf/' --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <iostream>

#include "methods.hpp"
#include "problem.hpp"

using namespace geardyn;
using namespace geardyn::bench;

int main(int argc, char** argv) {
  // Keep freed output arrays (~8 MB per response) in the heap between iterations: measures the
  // solver, not first-touch page faults (see work_precision --cold-heap).
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const Problem& p = default_problem();  // the reference is computed here, outside every timed loop
  for (const Method& m : all_methods()) {
    benchmark::RegisterBenchmark(m.label().c_str(), [m, &p](benchmark::State& st) {
      Response r;
      try {
        r = m.run(p);  // untimed: errors and statistics
      } catch (const std::exception& e) {
        st.SkipWithError(e.what());
        return;
      }
      const Accuracy a = accuracy(p, r);
      for (auto _ : st) {
        Response x = m.run(p);
        benchmark::DoNotOptimize(x.mesh_force.data());
      }
      st.counters["err_mesh_force"] = a.mesh_force;
      st.counters["err_omega"] = a.omega;
      st.counters["steps"] = static_cast<double>(r.stats.steps);
      st.counters["rhs_evals"] = static_cast<double>(r.stats.rhs_evals);
      if (r.stats.steps > 0)
        st.counters["us_per_step"] = benchmark::Counter(static_cast<double>(r.stats.steps) * 1e-6,
                                                        benchmark::Counter::kIsIterationInvariantRate |
                                                            benchmark::Counter::kInvert);
    })->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
