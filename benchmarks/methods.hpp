// geardyn benchmarks — the list of methods and tolerances, shared by the Google Benchmark
// executable (bench_solvers) and the work–precision harness (work_precision).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "geardyn/response.hpp"
#include "problem.hpp"

namespace geardyn::bench {

struct Method {
  std::string family;  ///< e.g. "cvode_bdf", "rosenbrock4"
  std::string owner;   ///< "geardyn" (library solver) or "odeint" / "sundials-bench" (benchmark-only)
  double rtol = 0.0;   ///< 0 for the non-adaptive solvers (exact, modal)
  double atol = 0.0;   ///< rad; rtol / 100 in the tolerance sweeps, geardyn's defaults in the *_record rows
  std::function<Response(const Problem&)> run;
  std::string label() const;  ///< family, or family/rtol=1e-8
};

/// Tolerance levels 1e-4 … 1e-11 (one per decade).
std::vector<double> tolerance_levels();

/// Every method × tolerance. `families` empty = all; otherwise only those named.
std::vector<Method> all_methods(const std::vector<std::string>& families = {});

}  // namespace geardyn::bench
