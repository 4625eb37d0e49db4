#!/bin/bash
# One shard of a sharded xtask workflow, as one task of a Slurm job array (docs/cluster.md).
#
#   sbatch --array=0-$((N-1)) scripts/slurm/shard.sbatch OUT COMMAND ARGS...
#
# runs, in task I of the array of N tasks,
#
#   $XTASK COMMAND ARGS... --shard I/N --out OUT/shard_I
#
# COMMAND is monte-carlo, push-sweep or roa. The array must be 0-(N-1) with no gaps: N is the array's task
# count. XTASK (default target/release/xtask) is the binary built once on the shared filesystem; submit from
# the repository root (scenario names resolve under its scenarios/).
#SBATCH --job-name=biped-shard
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=runs/slurm/%x-%A_%a.out
set -euo pipefail
if [ "$#" -lt 2 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 OUT COMMAND ARGS..." >&2
    exit 2
fi
OUT=$1
shift
I=${SLURM_ARRAY_TASK_ID:?not a job-array task: submit with sbatch --array=0-(N-1)}
N=${SLURM_ARRAY_TASK_COUNT:?not a job-array task}
XTASK=${XTASK:-target/release/xtask}
# Trials (or cells, or grid rows) of the shard run on rayon over the task's CPUs.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$XTASK" "$@" --shard "$I/$N" --out "$OUT/shard_$I"
