#!/bin/bash
# One Slurm array task = one shard of `objrecon batch`. Submit with deploy/slurm/submit, or:
#   sbatch --array=0-15 --export=ALL,LIST=/data/ycbv/sequences.txt,ROOT=/scratch/ycbv-out objrecon-array.sbatch
# The shard count is the array size; tasks may be rerun or requeued at will (finished sequences are skipped).
#SBATCH --job-name=objrecon
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=1G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --output=objrecon-%A_%a.log
set -euo pipefail
: "${LIST:?set LIST to the sequence list (one recording a line)}"
: "${ROOT:?set ROOT to the output folder on shared storage}"
: "${SLURM_ARRAY_TASK_ID:?submit as an array job (sbatch --array=0-N)}"
# The installed tool, or e.g. OBJRECON="apptainer exec objrecon.sif objrecon" for the container image.
OBJRECON=${OBJRECON:-objrecon}
# Shards are 0-based and contiguous: index and count from the array's bounds (step 1).
index=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN))
count=$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))
# shellcheck disable=SC2086
exec $OBJRECON batch --list "$LIST" --shard "$index/$count" --out "$ROOT" --threads "${SLURM_CPUS_PER_TASK:-1}"
