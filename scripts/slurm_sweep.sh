#!/usr/bin/env bash
# Example: spread one geardyn damping sweep over a Slurm job array, then merge the shards.
#
#   mkdir -p shards                                      # Slurm opens the log there before we run
#   sbatch --array=0-15 scripts/slurm_sweep.sh          # 16 shards, one per array task
#   # when all tasks have finished:
#   geardyn merge sweep.csv shards/sweep_*.csv           # refuses missing/duplicate/mismatched shards
#
# Every task runs the same grid; --shard I/N picks every N-th point starting at I. Each shard file
# starts with an identity line (hash of model, grid, solvers and geardyn version), so shards of
# different sweeps cannot be merged by mistake. Threads per task = the cores Slurm gives it.
#
# Pre-emption: with JOURNAL=1 each task appends every finished point to SHARD_DIR/journal_I.txt
# (geardyn sweep --journal). A task that is killed (pre-empted, scancel, node failure) and then
# requeued (`scontrol requeue JOBID_I`, or Slurm itself for a pre-emption with PreemptMode=REQUEUE)
# reruns the same command, reads the finished points back and computes only the missing ones; its
# shard file is byte-identical to an uninterrupted run's. The log is appended to, so it shows
# every run of the task.
#
#   JOURNAL=1 sbatch --array=0-15 scripts/slurm_sweep.sh
#
# Settings (environment variables; sbatch passes the submitting shell's environment on):
#   GEARDYN    the geardyn binary (default: geardyn on PATH)
#   MODEL      the model file (default data/paper2022.toml, relative to the submission directory)
#   PARAMS     the grid: --param values separated by ';'
#              (default 'shaft.*.damping_ratio=0.005:0.007:5;mesh.main.damping_ratio=0.03:0.17:15')
#   SOLVERS    --solver list (default exact,modal)
#   THREADS    --threads (default: the task's CPUs, SLURM_CPUS_PER_TASK)
#   SHARD_DIR  where the shards, journals and (with the default --output) logs go (default shards;
#              another directory needs --output=DIR/slurm_%A_%a.log on the sbatch command line,
#              as #SBATCH lines cannot read variables)
#   JOURNAL    1: keep a journal per shard and resume from it
#   SHARDS     the number of shards N (default: the array's task count, SLURM_ARRAY_TASK_COUNT;
#              set it when resubmitting some tasks alone: SHARDS=16 sbatch --array=3,7 ...)
# Arguments after the script name are passed on to geardyn sweep (e.g. --damping-model LIST).
#SBATCH --job-name=geardyn-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=shards/slurm_%A_%a.log
#SBATCH --open-mode=append
#SBATCH --requeue
set -euo pipefail

GEARDYN=${GEARDYN:-geardyn}
MODEL=${MODEL:-data/paper2022.toml}
PARAMS=${PARAMS:-'shaft.*.damping_ratio=0.005:0.007:5;mesh.main.damping_ratio=0.03:0.17:15'}
SOLVERS=${SOLVERS:-exact,modal}
THREADS=${THREADS:-${SLURM_CPUS_PER_TASK:-1}}
SHARD_DIR=${SHARD_DIR:-shards}
JOURNAL=${JOURNAL:-0}
N=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run this as a job array (sbatch --array=0-N)}}
I=${SLURM_ARRAY_TASK_ID:?}
mkdir -p "$SHARD_DIR"

grid=()
IFS=';' read -ra params <<<"$PARAMS"
for p in "${params[@]}"; do
  [ -n "$p" ] && grid+=(--param "$p")
done
[ ${#grid[@]} -gt 0 ] || { echo "slurm_sweep: PARAMS is empty" >&2; exit 2; }

tag=$(printf '%04d' "$I")
journal=()
if [ "$JOURNAL" = 1 ]; then journal=(--journal "$SHARD_DIR/journal_$tag.txt"); fi

echo "slurm_sweep: job ${SLURM_ARRAY_JOB_ID:-?}_$I, shard $I/$N on $(hostname -s)," \
  "run $((${SLURM_RESTART_COUNT:-0} + 1)), $(date -u +%FT%TZ)"
# exec: the signal of a pre-emption or scancel reaches geardyn itself, which then leaves no
# partial output behind (and with a journal, every point it finished).
exec "$GEARDYN" sweep "$MODEL" \
  "${grid[@]}" \
  --solver "$SOLVERS" \
  --threads "$THREADS" \
  --shard "$I/$N" \
  "${journal[@]}" \
  --out "$SHARD_DIR/sweep_$tag.csv" \
  "$@"
