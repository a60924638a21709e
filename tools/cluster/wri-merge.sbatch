#!/usr/bin/env bash
# The merge job of tools/cluster/wri-slurm: runs after every task of the array has succeeded
# (--dependency=afterok) and merges the shard folders of WRI_STUDY into WRI_STUDY/merged.
#SBATCH --job-name=wri-merge
#SBATCH --ntasks=1
#SBATCH --time=00:10:00
set -euo pipefail
: "${WRI_STUDY:?WRI_STUDY (the study folder) is not set: submit with tools/cluster/wri-slurm}"
# shellcheck source=/dev/null
source "$WRI_STUDY/study.env"
exec "$WRI_TOOLS/wri-slurm" merge "$WRI_STUDY"
