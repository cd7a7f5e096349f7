#!/bin/bash
# Joins the slices of a SLURM sweep (deploy/slurm/sweep.sbatch) into one sweep folder; run it
# after the array: sbatch --dependency=afterok:<jobid> deploy/slurm/merge.sbatch
#   SHARDS  the slices' folder   (out/shards)
#   OUT     the merged folder    (out/sweep)
#SBATCH --job-name=retarder-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
set -euo pipefail
SHARDS=${SHARDS:-out/shards}
OUT=${OUT:-out/sweep}
RETARDER=${RETARDER:-target/release/retarder}
"$RETARDER" merge "$SHARDS"/* --out "$OUT"
