#!/bin/bash
# Submits a sharded workflow as a Slurm job array and its merge as a dependent job (docs/cluster.md).
#
#   scripts/slurm/submit.sh N OUT COMMAND ARGS...
#
# e.g.  scripts/slurm/submit.sh 20 runs/mc/walk_forward_real monte-carlo walk_forward_real --trials 2000 --seed 7
#       scripts/slurm/submit.sh 8 runs/push_sweep/hybrid push-sweep --controller hybrid --directions 16 --phases 6
#       scripts/slurm/submit.sh 10 runs/roa/hybrid roa --controller hybrid --grid 400
set -euo pipefail
if [ "$#" -lt 3 ]; then
    echo "usage: $0 N OUT COMMAND ARGS..." >&2
    exit 2
fi
N=$1
OUT=$2
COMMAND=$3
shift 3
case "$COMMAND" in
    monte-carlo) MERGE=monte-carlo-merge ;;
    push-sweep) MERGE=push-sweep-merge ;;
    roa) MERGE=roa-merge ;;
    *) echo "$0: COMMAND must be monte-carlo, push-sweep or roa, not $COMMAND" >&2; exit 2 ;;
esac
HERE=$(dirname "$0")
mkdir -p runs/slurm "$OUT"
JOB=$(sbatch --parsable --array=0-$((N - 1)) "$HERE/shard.sbatch" "$OUT" "$COMMAND" "$@")
MERGE_JOB=$(sbatch --parsable --dependency=afterok:"$JOB" "$HERE/merge.sbatch" "$OUT" "$MERGE")
echo "shards: job $JOB (array 0-$((N - 1))), merge: job $MERGE_JOB -> $OUT"
