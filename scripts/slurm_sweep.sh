#!/usr/bin/env bash
# Example: spread one geardyn damping sweep over a Slurm job array, then merge the shards.
#
#   sbatch --array=0-15 scripts/slurm_sweep.sh          # 16 shards, one per array task
#   # when all tasks have finished:
#   geardyn merge sweep.csv shards/sweep_*.csv           # refuses missing/duplicate/mismatched shards
#
# Every task runs the same grid; --shard I/N picks every N-th point starting at I. Each shard file
# starts with an identity line (hash of model, grid, solvers and geardyn version), so shards of
# different sweeps cannot be merged by mistake. Threads per task = the cores Slurm gives it.
#SBATCH --job-name=geardyn-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=shards/slurm_%A_%a.log
set -euo pipefail

GEARDYN=${GEARDYN:-geardyn}
MODEL=${MODEL:-data/paper2022.toml}
N=${SLURM_ARRAY_TASK_COUNT:?run this as a job array (sbatch --array=0-N)}
I=${SLURM_ARRAY_TASK_ID:?}
mkdir -p shards

"$GEARDYN" sweep "$MODEL" \
  --param 'shaft.*.damping_ratio=0.005:0.007:5' \
  --param 'mesh.main.damping_ratio=0.03:0.17:15' \
  --solver exact,modal \
  --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$I/$N" \
  --out "shards/sweep_$(printf '%04d' "$I").csv"
