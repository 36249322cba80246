#!/bin/bash
# Submit a sharded gaitmap generate as a SLURM job array plus the merge job that waits for it.
#
#   deploy/slurm/submit.sh SHARDS PARTS OUT -- GENERATE_FLAGS...
#
# e.g. deploy/slurm/submit.sh 8 /scratch/parts /scratch/part.gmap -- \
#        --shape data/part.csv --samples 2000 --fingers 3 --mu 0.3 --radius 7
# Extra sbatch options (partition, account, time) go in SBATCH_GENERATE / SBATCH_MERGE.
# Prints the two job ids.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
[ $# -ge 5 ] && [ "$4" = "--" ] || { echo "usage: $0 SHARDS PARTS OUT -- GENERATE_FLAGS..." >&2; exit 2; }
shards=$1 parts=$2 out=$3
shift 4
export GAITMAP="${GAITMAP:-$(command -v gaitmap)}" SHARDS="$shards" PARTS="$parts" OUT="$out"
mkdir -p "$parts"
# Parts of an earlier run would make the merge refuse the set (or, of the same request, stand in
# for the tasks' own): start from an empty folder.
if compgen -G "$parts/part-*.gmap" >/dev/null; then
  echo "$0: $parts already holds part files of an earlier run; remove them or choose another folder" >&2
  exit 1
fi
# shellcheck disable=SC2086 # extra sbatch options are a list of flags
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" ${SBATCH_GENERATE:-} \
  --output="$parts/generate-%A_%a.log" "$here/generate.sbatch" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --kill-on-invalid-dep=yes ${SBATCH_MERGE:-} \
  --output="$parts/merge-%j.log" "$here/merge.sbatch")
echo "generate array job $array, merge job ${merge%%;*}"
