#!/bin/bash
# Join the parts of a sharded run once every array task has succeeded
# (submit.sh chains it with --dependency=afterok:<array job>).
#
# Environment: GAITMAP, PARTS as for generate.sbatch; OUT, the merged map file.
#SBATCH --job-name=gaitmap-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${GAITMAP:=gaitmap}" "${PARTS:?set PARTS}" "${OUT:?set OUT}"
exec "$GAITMAP" merge "$PARTS"/part-*.gmap -o "$OUT"
