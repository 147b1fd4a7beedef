#!/usr/bin/env bash
# geardyn benchmarks — the exact event-driven solver (issue 15) against every integrator on both
# bundled event models, in one run, each error against the same long-double exact reference:
#
#   bash benchmarks/exact_events.sh BIN_DIR GEARDYN RAW_DIR WORK_DIR [PYTHON]
#
# BIN_DIR holds backlash_precision, GEARDYN is the CLI, RAW_DIR receives the CSVs (published),
# WORK_DIR the logs and peer input. Run by benchmarks/run.sh (section 5d), or alone after a
# benchmark build. GEARDYN_BENCH_QUICK=1: few tolerances, short budgets. The report is
# benchmarks/exact_events_report.py on RAW_DIR.
set -euo pipefail
bin="$1"; cli="$2"; raw="$3"; work="$4"; py="${5:-}"
quick="${GEARDYN_BENCH_QUICK:-0}"
mkdir -p "$raw" "$work"
log() { printf '[exact_events.sh] %s\n' "$*" >&2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bp="$bin/backlash_precision"
if [ "$quick" = 1 ]; then
  tols=1e-6,1e-8; ms_tols=1e-6; full_tols=1e-6; reps=(--min-time 0 --max-repeats 3 --budget 4)
  scipy_tols=1e-6; scipy_budget=(--budget 30 --total-budget 60); sweep_reps=1
else
  tols=1e-6,1e-7,1e-8,1e-9,1e-10,1e-11,1e-12; ms_tols=1e-6,1e-8,1e-10,1e-12; full_tols=1e-8,1e-10
  reps=(--min-time 1 --max-repeats 9 --budget 20)
  scipy_tols=1e-6,1e-8,1e-10; scipy_budget=(--budget 60 --total-budget 300); sweep_reps=3
fi
families=exact,exact_peaks,exact_linear,exact_linear_peaks,cvode_bdf,arkode,arkode_ark548,rosenbrock4_deadzone

# 1. backlash, 8 s (~750 events), and its first 2 s (no event: the event path's cost per sample).
log "backlash 8 s"
"$bp" --reference exact --families "$families" --tols "$tols" "${reps[@]}" --out "$raw/backlash.csv" 2>&1 | tee "$work/backlash.log" >&2
"$bp" --reference exact --t-end 2 --families exact,exact_peaks,exact_linear,exact_linear_peaks --tols 1e-8 "${reps[@]}" \
  --out "$raw/backlash_2s.csv" 2>&1 | tee "$work/backlash_2s.log" >&2
# 2. mesh stiffness: the first 0.5 s (~1.9e3 switches) with every method; 8 s (~2e5 events) with geardyn's.
log "mesh stiffness 0.5 s and 8 s"
"$bp" --problem mesh_stiffness --t-end 0.5 --reference exact --families "$families" --tols "$ms_tols" "${reps[@]}" \
  --out "$raw/mesh_stiffness_window.csv" 2>&1 | tee "$work/mesh_stiffness_window.log" >&2
"$bp" --problem mesh_stiffness --reference exact --families exact,exact_peaks,exact_linear,cvode_bdf,arkode --tols "$full_tols" \
  --min-time 0 --budget 240 --repeat-below 10 --out "$raw/mesh_stiffness_full.csv" 2>&1 | tee "$work/mesh_stiffness_full.log" >&2
# 3. scipy (Radau, LSODA with terminal events) on the same exported problems and references.
if [ -n "$py" ] && "$py" -c 'import scipy, numpy' 2>/dev/null; then
  for p in backlash mesh_stiffness; do
    extra=(); [ "$p" = mesh_stiffness ] && extra=(--problem mesh_stiffness --t-end 0.5)
    "$bp" "${extra[@]}" --reference exact --export-peer "$work/${p}_peer" >&2
    "$py" "$here/peers/scipy_backlash.py" --problem "$work/${p}_peer" --name "$p" --out "$raw/${p}_scipy.csv" \
      --tols "$scipy_tols" "${scipy_budget[@]}" 2>&1 | tee "$work/${p}_scipy.log" >&2
  done
else
  log "python3-scipy missing: the scipy peer is skipped"
fi
# 4. a 100-point backlash sweep with exact (the default for this model), 1 and 2 threads, interleaved.
log "100-point sweep"
echo "threads,repeat,wall_s" >"$raw/sweep_threads.csv"
for rep in $(seq 1 "$sweep_reps"); do
  for th in 1 2; do
    t0=$(date +%s%N)
    "$cli" sweep "$here/../data/paper2022_backlash.toml" --param 'mesh.main.backlash=50um:150um:100' \
      --threads "$th" --out "$work/sweep_$th.csv" >/dev/null 2>&1
    ms=$(( ($(date +%s%N) - t0) / 1000000 ))
    printf '%s,%s,%d.%03d\n' "$th" "$rep" $((ms / 1000)) $((ms % 1000)) >>"$raw/sweep_threads.csv"
  done
done
cmp -s "$work/sweep_1.csv" "$work/sweep_2.csv" && echo "identical" >"$raw/sweep_threads_identical.txt" ||
  echo "differ" >"$raw/sweep_threads_identical.txt"
log "done"
