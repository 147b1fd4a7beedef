// geardyn benchmarks — the cost of one Newton iteration of shooting (P and its monodromy over one
// period) on the Kahraman–Singh pair, by every way geardyn has to get the monodromy: the exact
// propagator, CVODES forward sensitivities, and central differences (shooting_problem.hpp). Each
// row reports its monodromy error against the reference next to its time, and the solver's steps.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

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

void register_all() {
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
