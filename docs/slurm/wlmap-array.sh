#!/usr/bin/env bash
# SLURM job array for a wlmap study: one array task = one shard.
#
#   sbatch --array=0-63 docs/slurm/wlmap-array.sh paper.toml /scratch/$USER/wlmap-paper
#   # when every task has finished:
#   sbatch --dependency=afterok:<jobid> docs/slurm/wlmap-merge.sh /scratch/$USER/wlmap-paper
#
# Every shard writes its tasks into the same results directory (a shared filesystem): task
# files have distinct names and are written atomically, so shards never collide, and a shard
# that is re-queued skips the tasks it had already finished.
#SBATCH --job-name=wlmap
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=wlmap-%A_%a.log
set -euo pipefail
CONFIG=${1:?usage: wlmap-array.sh CONFIG.toml RESULTS_DIR}
OUT=${2:?usage: wlmap-array.sh CONFIG.toml RESULTS_DIR}
WLMAP=${WLMAP:-wlmap}
"$WLMAP" study --config "$CONFIG" --out "$OUT" \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --threads "${SLURM_CPUS_PER_TASK:-1}"
