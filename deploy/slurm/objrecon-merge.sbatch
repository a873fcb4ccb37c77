#!/bin/bash
# After the array: merges its shards into ROOT/batch-report.{md,json}; fails if a sequence is
# missing or was done twice. deploy/slurm/submit runs it with --dependency=afterok:<array job>.
#SBATCH --job-name=objrecon-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:15:00
#SBATCH --output=objrecon-merge-%j.log
set -euo pipefail
: "${ROOT:?set ROOT to the output folder of the array job}"
OBJRECON=${OBJRECON:-objrecon}
# shellcheck disable=SC2086
exec $OBJRECON eval --merge "$ROOT"
