// geardyn benchmarks — the cost of one Newton iteration of shooting (P and its monodromy over one
// period) on the Kahraman–Singh pair, by every way geardyn has to get the monodromy: the exact
// propagator, CVODES forward sensitivities, and central differences (shooting_problem.hpp). Each
// row reports its monodromy error against the reference next to its time, and the solver's steps.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "geardyn/frc.hpp"
#include "geardyn/model_file.hpp"
#include "shooting_problem.hpp"

using namespace geardyn;
using namespace geardyn::bench;

namespace {

void iteration(benchmark::State& st, const std::string& name, SolverKind kind, double rtol, bool differences) {
  const ShootingCase& c = shooting_case(name);
  long steps = 0, events = 0;
  const double err = monodromy_error(c, newton_iteration(c, kind, rtol, differences, &steps, &events));
  for (auto _ : st) benchmark::DoNotOptimize(newton_iteration(c, kind, rtol, differences).data());
  st.counters["monodromy_error"] = err;
  st.counters["steps"] = static_cast<double>(steps);
  st.counters["events"] = static_cast<double>(events);
  st.counters["max_abs_mu"] = c.orbit.max_abs_multiplier;
}

std::string sci(double v) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0e", v);
  return b;
}

// The frequency-response curve of the pair over Ω/ω_n = 0.5 … 1.5 (1067.6 … 3203 Hz) by continuation
// alone, one thread, N = 50: the issue-17 target (≤ 2 s, folds to 1e-8). Counters: points, folds
// and the largest fold refinement relative to its frequency.
void frc_curve(benchmark::State& st, const std::string& amplitude) {
  const std::string path = std::string(GEARDYN_BENCH_DATA_DIR) + "/gear_pair_backlash.toml";
  const std::string text = read_model_text(path);
  FrcOptions o;
  o.base_overrides = {{"torque.0.amplitude", amplitude}};
  const std::vector<FrcParameter> p{parse_frc_parameter("torque.0.frequency=1067.6 Hz:3203 Hz:50")};
  FrcResult r;
  for (auto _ : st) r = run_frc(text, path, p, o);
  double points = 0, folds = 0, worst = 0;
  for (const FrcPoint& q : r.points) {
    points += q.kind == "continuation";
    if (q.type == "fold") {
      ++folds;
      worst = std::max(worst, q.refinement / q.params[0]);
    }
  }
  st.counters["points"] = points;
  st.counters["branches"] = r.branches;
  st.counters["folds"] = folds;
  st.counters["fold_refinement_rel"] = worst;
}

void register_all() {
  for (const char* a : {"10 N*m", "35 N*m", "60 N*m"})
    benchmark::RegisterBenchmark((std::string("frc_continuation/amplitude=") + a).c_str(), frc_curve, std::string(a))
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  for (const std::string& name : shooting_case_names()) {
    const bool piecewise = name != "fourier";
    if (piecewise) {
      benchmark::RegisterBenchmark((name + "/exact").c_str(), iteration, name, SolverKind::Exact, 0.0, false);
      benchmark::RegisterBenchmark((name + "/exact_fd").c_str(), iteration, name, SolverKind::Exact, 0.0, true);
    }
    for (const double rtol : {1e-6, 1e-8, 1e-10, 1e-12}) {
      benchmark::RegisterBenchmark((name + "/cvodes/rtol=" + sci(rtol)).c_str(), iteration, name, SolverKind::Cvode, rtol, false);
      benchmark::RegisterBenchmark((name + "/cvode_fd/rtol=" + sci(rtol)).c_str(), iteration, name, SolverKind::Cvode, rtol, true);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
