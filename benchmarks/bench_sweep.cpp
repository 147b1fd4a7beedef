// geardyn benchmarks — the sweep on a fixed 100-point damping grid (10 shaft × 10 mesh damping
// ratios, exact + modal solvers per point, as `geardyn sweep` runs by default) with 1 and 2
// threads, in real (wall) time. The speed-up is the ratio of the two times.
#include <benchmark/benchmark.h>

#include "geardyn/sweep.hpp"
#include "problem.hpp"

using namespace geardyn;
using namespace geardyn::bench;

static void BM_Sweep100(benchmark::State& st) {
  const std::string text = default_model_text();
  const std::string path = default_model_path();
  const SweepGrid grid = damping_grid_100();
  SweepOptions o;
  o.threads = static_cast<unsigned>(st.range(0));
  std::size_t failures = 0;
  for (auto _ : st) {
    SweepResult r = run_sweep(text, path, grid, o);
    failures += r.failures;
    benchmark::DoNotOptimize(r.rows.data());
  }
  if (failures) st.SkipWithError("sweep points failed");
  st.counters["points"] = static_cast<double>(grid.size());
  st.counters["ms_per_point"] = benchmark::Counter(static_cast<double>(grid.size()) * 1e-3,
                                                   benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}
BENCHMARK(BM_Sweep100)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()->Unit(benchmark::kMillisecond);

// The library leaves the allocator alone (run_sweep has no process-wide side effects); like the
// CLI, this program tunes it at entry so the ~10 MB responses of every point are reused from the
// heap instead of being mapped and unmapped per point (2.6x slower otherwise).
int main(int argc, char** argv) {
  tune_heap_for_sweeps();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
