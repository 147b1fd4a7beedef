#!/usr/bin/env bash
# geardyn benchmarks, one command: installs what is missing, builds Release with the benchmarks into
# its own build directory, runs every harness and writes benchmarks/results/<date>.md, its plot, and
# the results block of BENCHMARKS.md.
#
#   bash benchmarks/run.sh            # everything (about 35 minutes on 2 cores)
#   GEARDYN_BENCH_QUICK=1 bash benchmarks/run.sh   # smoke test: few tolerances, short budgets
#
# Environment: GEARDYN_BENCH_BUILD (build dir, default <repo>/build-bench), GEARDYN_BENCH_JOBS (make
# jobs, default nproc), GEARDYN_BENCH_DATE (results name, default today), GEARDYN_BENCH_QUICK.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build="${GEARDYN_BENCH_BUILD:-$root/build-bench}"
jobs="${GEARDYN_BENCH_JOBS:-$(nproc)}"
date="${GEARDYN_BENCH_DATE:-$(date +%Y-%m-%d)}"
quick="${GEARDYN_BENCH_QUICK:-0}"
results="$here/results"
raw="$results/$date"            # what is published: CSV, JSON, machine description
work="$build/bench-work"         # logs, peer input, plot data (not published)
mkdir -p "$raw" "$work"
t_start=$(date +%s)
log() { printf '[run.sh %4ss] %s\n' "$(( $(date +%s) - t_start ))" "$*" >&2; }

# --- 1. packages -------------------------------------------------------------------------------
need=(cmake g++ make libeigen3-dev libsundials-dev libboost-dev libboost-program-options-dev
      libtomlplusplus-dev nlohmann-json3-dev libbenchmark-dev gnuplot-nox python3 python3-scipy python3-numpy)
missing=()
for p in "${need[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if ((${#missing[@]})); then
  log "installing: ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq || log "apt-get update failed"
  # python3-scipy is optional: without it the scipy peer is skipped (and the results say so).
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null ||
    log "apt-get install failed for some of: ${missing[*]}"
fi

# --- 2. build ----------------------------------------------------------------------------------
log "configure + build (Release) in $build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DGEARDYN_BUILD_BENCHMARKS=ON \
      -DGEARDYN_BUILD_TESTS=OFF >"$work/cmake.log" 2>&1 || { cat "$work/cmake.log"; exit 1; }
cmake --build "$build" -j "$jobs" --target work_precision backlash_precision bench_solvers bench_sweep bench_periodic bench_damping geardyn_cli >"$work/build.log" 2>&1 ||
  { tail -50 "$work/build.log"; exit 1; }
bin="$build/benchmarks"

# --- 3. machine --------------------------------------------------------------------------------
cxx="$(grep -E '^CMAKE_CXX_COMPILER:' "$build/CMakeCache.txt" | cut -d= -f2)"
flags="$(grep -E '^CMAKE_CXX_FLAGS_RELEASE:' "$build/CMakeCache.txt" | cut -d= -f2) $(grep -E '^CMAKE_CXX_FLAGS:' "$build/CMakeCache.txt" | cut -d= -f2)"
pyscipy="none"
py=/usr/bin/python3; [ -x "$py" ] || py="$(command -v python3 || true)"
if [ -n "$py" ] && "$py" -c 'import scipy, numpy' 2>/dev/null; then
  pyscipy="$("$py" -c 'import sys, scipy, numpy; print(f"Python {sys.version.split()[0]}, scipy {scipy.__version__}, numpy {numpy.__version__}")')"
fi
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
# Before machine.txt is opened for writing: it is a tracked file, and truncating it would make every
# tree look modified.
gitstate="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')$(git -C "$root" diff --quiet 2>/dev/null || echo ' (working tree has uncommitted changes)')"
{
  echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores ($(lscpu | sed -n 's/^Thread(s) per core: *//p') thread(s) per core)"
  echo "Compiler: $("$cxx" --version | head -1)"
  echo "Flags: ${flags% } (CMAKE_BUILD_TYPE=Release)"
  echo "Libraries: SUNDIALS $(sed -n 's/#define SUNDIALS_VERSION "\(.*\)"/\1/p' /usr/include/sundials/sundials_config.h), Eigen $(sed -n 's/#define EIGEN_\(WORLD\|MAJOR\|MINOR\)_VERSION \([0-9]*\)/\2/p' /usr/include/eigen3/Eigen/src/Core/util/Macros.h | paste -sd.), Boost $(sed -n 's/#define BOOST_LIB_VERSION "\(.*\)"/\1/p' /usr/include/boost/version.hpp | tr _ .), Google Benchmark $(dpkg-query -W -f='${Version}' libbenchmark-dev 2>/dev/null)"
  echo "Peer: $pyscipy"
  echo "Kernel: $(uname -sr); git $gitstate"
} >"$raw/machine.txt"

# --- 4. work-precision harness (C++ methods), cold-heap exact, sweep --------------------------
if [ "$quick" = 1 ]; then wpargs=(--min-time 0.2 --max-repeats 3 --budget 1.5 --sweep-repeats 2); else wpargs=(--min-time 1 --max-repeats 15 --budget 4); fi
log "work-precision harness"
"$bin/work_precision" "${wpargs[@]}" --families exact,exact_peaks,modal,cvode_bdf_record,arkode_record,cvode_bdf,cvode_adams,arkode,rosenbrock4,dopri5 \
  --out "$raw/work_precision.csv" --sweep "$raw/sweep.csv" 2>&1 | tee "$work/work_precision.log" >&2
"$bin/work_precision" "${wpargs[@]}" --families exact,exact_peaks,modal --cold-heap --out "$raw/cold_heap.csv" 2>>"$work/work_precision.log"

# --- 5. external peer: scipy -------------------------------------------------------------------
scipy_status=""
if [ "$pyscipy" != none ]; then
  log "scipy peer ($pyscipy)"
  mkdir -p "$work/peer"
  "$bin/work_precision" --export-peer "$work/peer" >&2
  if [ "$quick" = 1 ]; then sargs=(--tols 1e-4 --budget 10 --total-budget 60); else sargs=(--tols 1e-4,1e-6,1e-8,1e-10 --budget 40 --total-budget 330); fi
  "$py" "$here/peers/scipy_peer.py" --problem "$work/peer" --out "$raw/scipy.csv" "${sargs[@]}" 2>&1 | tee "$work/scipy.log" >&2
  scipy_status="$pyscipy; per-run budget ${sargs[3]} s, total ${sargs[5]} s; runs over budget are listed as such"
else
  scipy_status="python3-scipy is not installed (apt-get install python3-scipy python3-numpy): the scipy peer was skipped"
  log "$scipy_status"
fi

# --- 5b. backlash work-precision (data/paper2022_backlash.toml): geardyn CVODE/ARKODE with event
# location, odeint rosenbrock4 on the dead zone inside the RHS, scipy Radau/LSODA with events ---
log "backlash work-precision harness"
if [ "$quick" = 1 ]; then
  blargs=(--tols 1e-6,1e-8 --min-time 0 --max-repeats 3 --budget 4)
  bsargs=(--tols 1e-6 --budget 30 --total-budget 60)
else
  blargs=(--tols 1e-5,1e-6,1e-7,1e-8,1e-9,1e-10,1e-11 --min-time 1 --max-repeats 5 --budget 10)
  bsargs=(--tols 1e-5,1e-6,1e-7,1e-8,1e-9,1e-10 --budget 60 --total-budget 420)
fi
"$bin/backlash_precision" --families exact,cvode_bdf,arkode,arkode_ark548,rosenbrock4_deadzone "${blargs[@]}" --out "$raw/backlash.csv" 2>&1 | tee "$work/backlash.log" >&2
backlash_scipy_status=""
if [ "$pyscipy" != none ]; then
  mkdir -p "$work/backlash_peer"
  "$bin/backlash_precision" --export-peer "$work/backlash_peer" >&2
  "$py" "$here/peers/scipy_backlash.py" --problem "$work/backlash_peer" --out "$raw/backlash_scipy.csv" "${bsargs[@]}" 2>&1 |
    tee "$work/backlash_scipy.log" >&2
  backlash_scipy_status="$pyscipy; per-run budget ${bsargs[3]} s, total ${bsargs[5]} s; runs over budget are listed as such"
else
  backlash_scipy_status="python3-scipy is not installed: the scipy backlash peer was skipped"
fi

# --- 5c. mesh stiffness (data/paper2022_mesh_stiffness.toml, ~2e5 stiffness switches over 8 s):
# geardyn CVODE/ARKODE and scipy Radau/LSODA with events on the first 0.5 s, geardyn over 8 s -----
log "mesh stiffness harness"
if [ "$quick" = 1 ]; then
  mwargs=(--tols 1e-6 --min-time 0 --max-repeats 3 --budget 4)
  msargs=(--tols 1e-5 --methods LSODA --budget 60 --total-budget 60)
  mfargs=(--t-end 0.6 --reference-rtol 1e-9 --tols 1e-6 --min-time 0 --budget 60 --repeat-below 0)
else
  mwargs=(--tols 1e-5,1e-6,1e-7,1e-8,1e-9,1e-10,1e-11,1e-12 --min-time 1 --max-repeats 5 --budget 10)
  msargs=(--tols 1e-5,1e-6,1e-7,1e-8 --budget 150 --total-budget 480)
  mfargs=(--reference-rtol 1e-11 --tols 1e-6,1e-7,1e-8,1e-9 --min-time 0 --budget 240 --repeat-below 0)
fi
"$bin/backlash_precision" --problem mesh_stiffness --t-end 0.5 --families exact,cvode_bdf,arkode "${mwargs[@]}" \
  --out "$raw/mesh_stiffness_window.csv" 2>&1 | tee "$work/mesh_stiffness_window.log" >&2
ms_scipy_status=""
if [ "$pyscipy" != none ]; then
  "$bin/backlash_precision" --problem mesh_stiffness --t-end 0.5 --export-peer "$work/mesh_stiffness_peer" >&2
  "$py" "$here/peers/scipy_backlash.py" --problem "$work/mesh_stiffness_peer" --name mesh_stiffness \
    --out "$raw/mesh_stiffness_scipy.csv" "${msargs[@]}" 2>&1 | tee "$work/mesh_stiffness_scipy.log" >&2
  ms_scipy_status="$pyscipy; per-run budget ${msargs[-3]} s, total ${msargs[-1]} s"
else
  ms_scipy_status="python3-scipy is not installed: the scipy mesh-stiffness peer was skipped"
fi
"$bin/backlash_precision" --problem mesh_stiffness --families exact,cvode_bdf,arkode "${mfargs[@]}" \
  --out "$raw/mesh_stiffness_full.csv" 2>&1 | tee "$work/mesh_stiffness_full.log" >&2

# --- 5d. the exact event-driven solver against every method on both event models, all errors
# against the long-double exact reference; fixed cost, cost per event, the 100-point sweep ------
log "exact event-driven solver harness"
bash "$here/exact_events.sh" "$bin" "$build/geardyn" "$raw/exact_events" "$work/exact_events" "$py" 2>&1 |
  tee "$work/exact_events.log" >&2

# --- 5e. shooting: one Newton iteration (P and its monodromy) on the Kahraman-Singh pair by the
# exact propagator, CVODES sensitivities and finite differences (shooting_problem.hpp) ------------
if [ "$quick" = 1 ]; then pbt=0.05; pbr=3; else pbt=0.3; pbr=7; fi
log "shooting cost per Newton iteration"
"$bin/bench_periodic" --benchmark_min_time=$pbt --benchmark_repetitions=$pbr --benchmark_report_aggregates_only=true \
  --benchmark_out="$raw/bench_periodic.json" --benchmark_out_format=json >"$work/bench_periodic.txt" 2>&1

# --- 5f. the damping workbench on the paper model: `geardyn damping`'s report (and, from the fit
# issue on, `geardyn fit` of the three damping ratios to the 8 s response) --------------------------
log "damping workbench"
"$bin/bench_damping" --benchmark_min_time=$pbt --benchmark_repetitions=$pbr --benchmark_report_aggregates_only=true \
  --benchmark_out="$raw/bench_damping.json" --benchmark_out_format=json >"$work/bench_damping.txt" 2>&1

# --- 6. Google Benchmark cross-check (same methods, other timing machinery) --------------------
if [ "$quick" = 1 ]; then gbt=0.05; else gbt=0.3; fi
log "Google Benchmark executables"
"$bin/bench_solvers" --benchmark_filter='^(exact|exact_peaks|modal|cvode_bdf_record/.*|arkode_record/.*|cvode_bdf/rtol=1e-10|arkode/rtol=1e-08|rosenbrock4/rtol=1e-08|dopri5/rtol=1e-08)$' \
  --benchmark_min_time=$gbt --benchmark_out="$raw/bench_solvers.json" --benchmark_out_format=json >"$work/bench_solvers.txt" 2>&1
"$bin/bench_sweep" --benchmark_min_time=$gbt --benchmark_out="$raw/bench_sweep.json" --benchmark_out_format=json >"$work/bench_sweep.txt" 2>&1
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"
echo "Load average (1, 5, 15 min): before $load_before, after $load_after (2 cores shared with other work: see BENCHMARKS.md on noise)" >>"$raw/machine.txt"
echo "Wall time of this run: $(( $(date +%s) - t_start )) s" >>"$raw/machine.txt"

# --- 7. report ----------------------------------------------------------------------------------
"$py" "$here/report.py" --wp "$raw/work_precision.csv" --cold "$raw/cold_heap.csv" --sweep "$raw/sweep.csv" \
  $( [ -f "$raw/scipy.csv" ] && echo --scipy "$raw/scipy.csv" ) --scipy-status "$scipy_status" \
  --backlash "$raw/backlash.csv" $( [ -f "$raw/backlash_scipy.csv" ] && echo --backlash-scipy "$raw/backlash_scipy.csv" ) \
  --backlash-scipy-status "$backlash_scipy_status" \
  --machine "$raw/machine.txt" --out "$results/$date.md" --plot-dir "$work" --benchmarks-md "$root/BENCHMARKS.md"
"$py" "$here/mesh_stiffness_report.py" --window "$raw/mesh_stiffness_window.csv" \
  $( [ -f "$raw/mesh_stiffness_scipy.csv" ] && echo --scipy "$raw/mesh_stiffness_scipy.csv" ) \
  --scipy-status "$ms_scipy_status" --full "$raw/mesh_stiffness_full.csv" >>"$results/$date.md"
{ echo; "$py" "$here/exact_events_report.py" --raw "$raw/exact_events"; } >>"$results/$date.md"
{ echo; "$py" "$here/periodic_report.py" "$raw/bench_periodic.json"; } >>"$results/$date.md"
{ echo; echo '## Damping workbench (median of repeats; targets: report <= 1 s, fit <= 2 s)'; echo; echo '```text'; grep -v '^\*\*\*' "$work/bench_damping.txt"; echo '```'; } >>"$results/$date.md"
{ echo; echo '## Google Benchmark cross-check'; echo; echo '```text'; cat "$work/bench_solvers.txt" "$work/bench_sweep.txt" | grep -v '^\*\*\*'; echo '```'; } >>"$results/$date.md"
# The same work-precision data as a PNG through geardyn's own plotting (gnuplot pngcairo), one
# series per method family, scipy included.
{ head -1 "$raw/work_precision.csv"; tail -n +2 "$raw/work_precision.csv"; [ -f "$raw/scipy.csv" ] && tail -n +2 "$raw/scipy.csv"; } |
  grep -v ',over_budget\|,failed' >"$work/wp_all.csv" || true
"$build/geardyn" plot work-precision "$work/wp_all.csv" --error-column err_mesh_force --out "$results/${date}_work_precision" \
  >/dev/null 2>&1 && rm -f "$results/${date}_work_precision.csv" || log "geardyn plot work-precision failed (no PNG)"
log "done: $results/$date.md"
