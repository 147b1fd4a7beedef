// geardyn benchmarks — the damping workbench on the bundled paper model (data/paper2022.toml):
// `geardyn damping`'s report (4 assumptions: modal ratios, FRF peaks of 3 outputs x 3 modes, FRF
// curves of 1200 points, and the 8 s scenario by the exact solver with extrema located), with and
// without the time scenario. Counters: the numbers the report is about, so a faster run that
// changed them would show.
#include <benchmark/benchmark.h>

#include <string>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geardyn/damping_report.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/fit.hpp"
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

// The paper model's own 8 s response in the three columns, as geardyn simulate --out writes them.
Measurement paper_response() {
  const Model m = load_model_file(kPaper);
  ExactOptions eo = ExactOptions::from_settings(m.simulation);
  eo.locate_peaks = false;
  const Response r = solve_exact(m, Coordinates::from_model(m), eo);
  std::ostringstream csv;
  csv.precision(17);
  csv << "t_s,mesh_force_main_N,shaft_torque_I_Nm,shaft_torque_II_Nm\n";
  for (Eigen::Index i = 0; i < r.t.size(); ++i)
    csv << r.t[i] << ',' << r.mesh_force(i, 0) << ',' << r.shaft_torque(i, 0) << ',' << r.shaft_torque(i, 1) << '\n';
  return parse_measurement(csv.str(), "paper_response.csv");
}

void fit_ratios(benchmark::State& st) {
  const std::string text = read_model_text(kPaper);
  const Measurement data = paper_response();
  FitOptions o;
  o.parameters = {parse_fit_parameter("shaft.I.damping_ratio=0.012"), parse_fit_parameter("shaft.II.damping_ratio=0.003"),
                  parse_fit_parameter("mesh.main.damping_ratio=0.2")};
  FitResult r;
  for (auto _ : st) {
    r = fit(text, kPaper, data, o);
    benchmark::DoNotOptimize(r.parameters.data());
  }
  const double truth[3] = {0.006, 0.006, 0.10};
  double worst = 0.0;
  for (std::size_t k = 0; k < 3; ++k) worst = std::max(worst, std::abs(r.parameters[k].value / truth[k] - 1.0));
  st.counters["max_rel_error"] = worst;
  st.counters["model_solves"] = static_cast<double>(r.model_solves);
  st.counters["samples"] = static_cast<double>(data.rows());
}

}  // namespace

BENCHMARK(fit_ratios)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(report, full, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(report, no_time, false)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
