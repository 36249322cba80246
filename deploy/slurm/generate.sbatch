#!/bin/bash
# One shard of a sharded `gaitmap generate`, as a task of a SLURM job array.
# Submit with deploy/slurm/submit.sh, which sizes the array and chains the merge job.
#
#   sbatch --array=0-(SHARDS-1) generate.sbatch GENERATE_FLAGS...
# GENERATE_FLAGS are the input and physics flags of `gaitmap generate`
# (e.g. --shape data/part.csv --samples 2000 --fingers 3 --mu 0.3 --radius 7).
# Environment (exported by submit.sh, or set with `sbatch --export`):
#   GAITMAP        the gaitmap binary (default: gaitmap on PATH)
#   SHARDS         number of shards = array size (the array must be --array=0-(SHARDS-1))
#   PARTS          folder of the part files, on a file system every node sees
#
# A task that is requeued, preempted or killed continues from its journal (--resume).
#SBATCH --job-name=gaitmap-generate
#SBATCH --cpus-per-task=2
#SBATCH --requeue
set -euo pipefail
: "${GAITMAP:=gaitmap}" "${SHARDS:?set SHARDS}" "${PARTS:?set PARTS}"
mkdir -p "$PARTS"
exec "$GAITMAP" generate "$@" --shard "auto/$SHARDS" --resume -o "$PARTS/part-$SLURM_ARRAY_TASK_ID.gmap"
