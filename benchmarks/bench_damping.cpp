// geardyn benchmarks — the damping workbench on the bundled paper model (data/paper2022.toml):
// `geardyn damping`'s report (4 assumptions: modal ratios, FRF peaks of 3 outputs x 3 modes, FRF
// curves of 1200 points, and the 8 s scenario by the exact solver with extrema located), with and
// without the time scenario. Counters: the numbers the report is about, so a faster run that
// changed them would show.
#include <benchmark/benchmark.h>

#include <string>

#include "geardyn/damping_report.hpp"
#include "geardyn/model_file.hpp"

using namespace geardyn;

namespace {

const std::string kPaper = std::string(GEARDYN_BENCH_DATA_DIR) + "/paper2022.toml";

void report(benchmark::State& st, bool time_domain) {
  const std::string text = read_model_text(kPaper);
  DampingReportOptions o;
  o.time_domain = time_domain;
  DampingReport r;
  for (auto _ : st) {
    r = damping_report(text, kPaper, {}, o);
    benchmark::DoNotOptimize(r.assumptions.data());
  }
  const DampingAssumption &ref = r.assumptions[0], &modal = r.assumptions[3];
  st.counters["modal_mode4_peak_error"] = relative_error(modal.peaks[0][2].amplitude, ref.peaks[0][2].amplitude);
  if (time_domain) st.counters["modal_peak_mesh_force_error"] = relative_error(modal.peak_load[0], ref.peak_load[0]);
}

}  // namespace

BENCHMARK_CAPTURE(report, full, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(report, no_time, false)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
