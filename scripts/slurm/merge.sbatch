#!/bin/bash
# The merge after a sharded job array (docs/cluster.md):
#
#   sbatch --dependency=afterok:JOBID scripts/slurm/merge.sbatch OUT MERGE_COMMAND
#
# runs $XTASK MERGE_COMMAND OUT/shard_* --out OUT, with MERGE_COMMAND one of monte-carlo-merge,
# push-sweep-merge or roa-merge. afterok on the array's job id waits for every task to succeed.
#SBATCH --job-name=biped-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:20:00
#SBATCH --output=runs/slurm/%x-%j.out
set -euo pipefail
if [ "$#" -ne 2 ]; then
    echo "usage: sbatch --dependency=afterok:JOBID $0 OUT MERGE_COMMAND" >&2
    exit 2
fi
OUT=$1
XTASK=${XTASK:-target/release/xtask}
exec "$XTASK" "$2" "$OUT"/shard_* --out "$OUT"
