#!/usr/bin/env bash
# Merge and report a study run by wlmap-array.sh (run after every array task has finished).
#SBATCH --job-name=wlmap-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
OUT=${1:?usage: wlmap-merge.sh RESULTS_DIR}
WLMAP=${WLMAP:-wlmap}
"$WLMAP" merge "$OUT"
"$WLMAP" report "$OUT"
