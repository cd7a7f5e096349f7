#!/bin/bash
# A retarder sweep as a SLURM job array: task K of N runs the K-th slice (docs/cluster.md).
#
#   sbatch --array=1-8 deploy/slurm/sweep.sbatch            # 8 slices
#   sbatch --dependency=afterok:<jobid> deploy/slurm/merge.sbatch
#
# What to sweep comes from the environment (sbatch passes it on), with these defaults:
#   SCENARIO  the scenario file            (examples/brake-step.toml)
#   VARY      the --vary arguments         (--vary valve.spring_rate_n_m=50:500:10 --vary valve.port_shape=circular,rectangular)
#   SHARDS    the folder for the slices    (out/shards)
#   RETARDER  the binary                   (target/release/retarder)
#SBATCH --job-name=retarder-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=retarder-sweep-%A_%a.log
set -euo pipefail
SCENARIO=${SCENARIO:-examples/brake-step.toml}
VARY=${VARY:---vary valve.spring_rate_n_m=50:500:10 --vary valve.port_shape=circular,rectangular}
SHARDS=${SHARDS:-out/shards}
RETARDER=${RETARDER:-target/release/retarder}
K=${SLURM_ARRAY_TASK_ID:?run this as a job array: sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?this SLURM does not set SLURM_ARRAY_TASK_COUNT: set it, e.g. sbatch --export=ALL,SLURM_ARRAY_TASK_COUNT=8}
# shellcheck disable=SC2086 # VARY holds several arguments
"$RETARDER" sweep "$SCENARIO" $VARY --threads "${SLURM_CPUS_PER_TASK:-0}" --shard "$K/$N" --out "$SHARDS/$K" --quiet
