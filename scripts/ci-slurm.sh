#!/usr/bin/env bash
# CI stage: geardyn sweeps on a real Slurm cluster (a single-node one, scripts/slurm-local.sh).
#
#   scripts/ci-slurm.sh [GEARDYN_BINARY]        # default build/geardyn; run as root
#
# 1. Starts the cluster, submits scripts/slurm_sweep.sh as a job array of 4 shards of a 40-point
#    grid of the bundled paper model (exact,modal), waits, checks every task, merges the shards
#    with geardyn merge and compares the result byte for byte with one `geardyn sweep` of the grid.
# 2. Pre-emption: the same grid with CVODE as well (about a second per point, so a task can be
#    caught mid-way) and a journal per shard; one running task that has finished some but not all
#    of its points is cancelled and requeued; it must resume from its journal (its log says how
#    many points it read back), and the merged CSV must again equal the single-process one. The
#    journals of the finished shards must merge to the same file too.
# Stops the cluster at the end in any case. Exits non-zero on any failure; one line per step with
# the seconds since the start. Needs the Debian packages slurm-wlm and munge.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
GEARDYN=$(readlink -f "${1:-build/geardyn}")
[ -x "$GEARDYN" ] || { echo "ci-slurm: no geardyn binary at ${1:-build/geardyn}" >&2; exit 2; }
export SLURM_LOCAL_DIR=${SLURM_LOCAL_DIR:-/tmp/geardyn-slurm-ci}
export SLURM_CONF=$SLURM_LOCAL_DIR/etc/slurm.conf
WORK=$ROOT/build-slurm           # shards, journals, job logs, references (kept for inspection)
WAIT=${CI_SLURM_TIMEOUT:-300}    # seconds a job array may take
start=$(date +%s)

step() { echo "ci-slurm: $* ($(($(date +%s) - start)) s)" >&2; }
fail() {
  echo "ci-slurm: FAILED: $* ($(($(date +%s) - start)) s)" >&2
  exit 1
}

# The job's settings, read by scripts/slurm_sweep.sh in each task (sbatch passes the environment).
export GEARDYN MODEL=$ROOT/data/paper2022.toml
export PARAMS='shaft.*.damping_ratio=0.005:0.007:4;mesh.main.damping_ratio=0.03:0.17:10'
export THREADS=1
POINTS=40 SHARDS=4

show_job_logs() {  # show_job_logs DIR: every task's log, verbatim
  local f
  for f in "$1"/slurm_*.log; do
    [ -e "$f" ] || continue
    echo "----- ${f#"$ROOT"/} -----" >&2
    cat "$f" >&2
  done
}

on_exit() {
  local rc=$?
  if [ "$rc" != 0 ] && [ -d "$SLURM_LOCAL_DIR/log" ]; then
    echo "----- jobs (scontrol show job) -----" >&2
    scontrol -o show job 2>/dev/null | tr ' ' '\n' |
      awk -F= '/^JobId=/ { if (line) print line; line = $0 } /^(ArrayJobId|ArrayTaskId|JobState|Reason|ExitCode|Restarts|RunTime)=/ { line = line " " $0 } END { if (line) print line }' >&2 || true
    for f in "$SLURM_LOCAL_DIR"/log/slurmctld.log "$SLURM_LOCAL_DIR"/log/slurmd.log; do
      [ -s "$f" ] && { echo "----- $(basename "$f") (last 40 lines) -----" >&2; tail -40 "$f" >&2; }
    done
  fi
  scripts/slurm-local.sh stop || rc=1
  if [ "$rc" = 0 ]; then step "done"; else echo "ci-slurm: failed, exit $rc; files in ${WORK#"$ROOT"/}/" >&2; fi
  exit "$rc"
}
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# A task's field from scontrol (finished tasks stay there for MinJobAge; there is no sacct
# without slurmdbd): task_field JOB K FIELD.
task_field() {
  scontrol -o show job "$1_$2" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$3=//p" | head -1
}

# Waits until the job array has left the queue (bounded), then checks that every task COMPLETED
# with exit code 0 and wrote its shard file.
wait_and_check() {  # wait_and_check JOB DIR WHAT
  local job=$1 dir=$2 what=$3 t0 k state code
  t0=$(date +%s)
  while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
    if [ $(($(date +%s) - t0)) -ge "$WAIT" ]; then
      squeue -j "$job" >&2 || true
      show_job_logs "$dir"
      fail "$what: job $job still queued or running after $WAIT s"
    fi
    sleep 1
  done
  for ((k = 0; k < SHARDS; k++)); do
    state=$(task_field "$job" "$k" JobState)
    code=$(task_field "$job" "$k" ExitCode)
    if [ "$state" != COMPLETED ] || [ "$code" != 0:0 ]; then
      show_job_logs "$dir"
      fail "$what: task ${job}_$k ended ${state:-?} with exit code ${code:-?}"
    fi
    [ -s "$dir/sweep_$(printf %04d "$k").csv" ] || { show_job_logs "$dir"; fail "$what: task ${job}_$k wrote no shard"; }
  done
  step "$what: all $SHARDS tasks of job $job COMPLETED with exit code 0:0"
}

submit() {  # submit DIR [VAR=VALUE ...]: the job id
  local dir=$1
  shift
  env SHARD_DIR="$dir" "$@" sbatch --parsable --array=0-$((SHARDS - 1)) --cpus-per-task=1 \
    --chdir="$ROOT" --output="$dir/slurm_%A_%a.log" scripts/slurm_sweep.sh
}

rows() { grep -c -v '^#' "$1" | awk '{ print $1 - 1 }'; }  # data rows of a sweep CSV

rm -rf "$WORK"
mkdir -p "$WORK/run1" "$WORK/run2"

scripts/slurm-local.sh start
step "cluster up: $(sinfo -h -o '%n %T %c CPUs' | head -1)"

# ---- 1: a job array of 4 shards, merged, against one process ------------------------------------
grid=()
IFS=';' read -ra params <<<"$PARAMS"
for p in "${params[@]}"; do grid+=(--param "$p"); done

job=$(submit "$WORK/run1" SOLVERS=exact,modal)
step "run 1: submitted job array $job (${SHARDS} shards, exact,modal)"
"$GEARDYN" sweep "$MODEL" "${grid[@]}" --solver exact,modal --out "$WORK/run1/reference.csv"
[ "$(rows "$WORK/run1/reference.csv")" = "$POINTS" ] ||
  fail "run 1: the grid has $(rows "$WORK/run1/reference.csv") points, not $POINTS"
step "run 1: single-process reference written, $POINTS points"
wait_and_check "$job" "$WORK/run1" "run 1"
grep -q "points=$POINTS " "$WORK/run1/sweep_0000.csv" || fail "run 1: shard 0 is not of a $POINTS-point sweep: $(head -1 "$WORK/run1/sweep_0000.csv")"
"$GEARDYN" merge "$WORK/run1/merged.csv" "$WORK/run1"/sweep_*.csv
cmp "$WORK/run1/merged.csv" "$WORK/run1/reference.csv" || fail "run 1: the merged shards differ from the single-process sweep"
step "run 1: merged shards identical to the single-process sweep"

# ---- 2: journals; one task killed mid-way and requeued -------------------------------------------
SOLVERS2=exact,modal,cvode
per_shard=$((POINTS / SHARDS))
# Finished points in a journal: its lines after the identity line and the CSV header.
# (wc -l counts only complete lines: a torn last line is not a finished point.)
journal_points() { if [ -f "$1" ]; then tail -n +3 "$1" | wc -l; else echo 0; fi; }

job=$(submit "$WORK/run2" SOLVERS=$SOLVERS2 JOURNAL=1)
step "run 2: submitted job array $job ($SOLVERS2, journals)"
victim='' t0=$(date +%s)
while [ -z "$victim" ]; do
  for ((k = 0; k < SHARDS; k++)); do
    [ "$(task_field "$job" "$k" JobState)" = RUNNING ] || continue
    n=$(journal_points "$WORK/run2/journal_$(printf %04d "$k").txt")
    # Well before the end, so that the task is still computing when the signal arrives.
    if [ "$n" -ge 1 ] && [ "$n" -le $((per_shard / 2)) ]; then victim=$k; break; fi
  done
  [ -n "$victim" ] && break
  if [ -z "$(squeue -h -j "$job" -o %i)" ]; then
    show_job_logs "$WORK/run2"
    fail "run 2: job $job left the queue before a running task had between 1 and $((per_shard / 2)) of its $per_shard points in its journal"
  fi
  if [ $(($(date +%s) - t0)) -ge "$WAIT" ]; then
    show_job_logs "$WORK/run2"
    fail "run 2: no running task had between 1 and $((per_shard / 2)) of its $per_shard points in its journal within $WAIT s"
  fi
  sleep 0.2
done
journal=$WORK/run2/journal_$(printf %04d "$victim").txt
scancel "${job}_$victim"
step "run 2: cancelled task ${job}_$victim while RUNNING with $n of $per_shard points in its journal"
t0=$(date +%s)
until [[ $(task_field "$job" "$victim" JobState) =~ ^(CANCELLED|FAILED|COMPLETED|TIMEOUT)$ ]]; do
  [ $(($(date +%s) - t0)) -lt 60 ] || fail "run 2: task ${job}_$victim did not end within 60 s of scancel"
  sleep 0.2
done
state=$(task_field "$job" "$victim" JobState)
n=$(journal_points "$journal")
[ "$state" = CANCELLED ] || fail "run 2: task ${job}_$victim ended $state, not CANCELLED"
[ ! -e "$WORK/run2/sweep_$(printf %04d "$victim").csv" ] || fail "run 2: the cancelled task wrote its shard anyway"
{ [ "$n" -ge 1 ] && [ "$n" -lt "$per_shard" ]; } || fail "run 2: the cancelled task's journal holds $n of $per_shard points"
step "run 2: task ${job}_$victim CANCELLED (exit $(task_field "$job" "$victim" ExitCode)), no shard, $n of $per_shard points in its journal"
# Requeue the cancelled task itself: `scontrol requeue` takes a finished (here: cancelled) batch
# job back to PENDING under the same job and array index, as a pre-emption with
# PreemptMode=REQUEUE would, so the task reruns with the same SLURM_ARRAY_TASK_COUNT and the same
# log (appended). It starts again after AuthInfo cred_expire (10 s in slurm-local.sh).
scontrol requeue "${job}_$victim" || fail "run 2: scontrol requeue ${job}_$victim refused"
step "run 2: requeued task ${job}_$victim ($(task_field "$job" "$victim" JobState))"
"$GEARDYN" sweep "$MODEL" "${grid[@]}" --solver "$SOLVERS2" --out "$WORK/run2/reference.csv"
step "run 2: single-process reference written"
wait_and_check "$job" "$WORK/run2" "run 2"
log=$WORK/run2/slurm_${job}_$victim.log
[ "$(task_field "$job" "$victim" Restarts)" = 1 ] || fail "run 2: task ${job}_$victim restarted $(task_field "$job" "$victim" Restarts) times, not once"
resumed=$(grep 'resumed' "$log" || true)
if [ -z "$resumed" ]; then
  show_job_logs "$WORK/run2"
  fail "run 2: the requeued task did not say it resumed from its journal"
fi
echo "----- ${log#"$ROOT"/} -----" >&2
cat "$log" >&2
step "run 2: the requeued task resumed: $resumed"
"$GEARDYN" merge "$WORK/run2/merged.csv" "$WORK/run2"/sweep_*.csv
cmp "$WORK/run2/merged.csv" "$WORK/run2/reference.csv" || fail "run 2: the merged shards differ from the single-process sweep"
"$GEARDYN" merge "$WORK/run2/merged_journals.csv" "$WORK/run2"/journal_*.txt
cmp "$WORK/run2/merged_journals.csv" "$WORK/run2/reference.csv" || fail "run 2: the merged journals differ from the single-process sweep"
step "run 2: merged shards and merged journals identical to the single-process sweep"
