#!/usr/bin/env bash
# One task of the job array of tools/cluster/wri-slurm: shard SLURM_ARRAY_TASK_ID of the study in
# WRI_STUDY (its study.env: CASES, N, WRI). Slurm runs a copy of this script from its spool folder,
# so nothing here is found relative to the script; wri-slurm passes WRI_STUDY in the environment.
#SBATCH --job-name=wri-batch
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
set -euo pipefail
: "${WRI_STUDY:?WRI_STUDY (the study folder) is not set: submit with tools/cluster/wri-slurm}"
: "${SLURM_ARRAY_TASK_ID:?not a task of a job array (sbatch --array)}"
# shellcheck source=/dev/null
source "$WRI_STUDY/study.env"
# The shard count is the study's N: SLURM_ARRAY_TASK_COUNT is N only for the first submission
# (--array=0-N-1); a resubmission of the failed shards (--array=1,5) has a smaller count.
n=${N:-$SLURM_ARRAY_TASK_COUNT}
i=$SLURM_ARRAY_TASK_ID
((i < n)) || { echo "wri-array-task: task $i is not a shard of N = $n" >&2; exit 2; }
echo "wri-array-task: shard $i/$n of $CASES on $(hostname) (job ${SLURM_ARRAY_JOB_ID:-?}_$i," \
     "${SLURM_ARRAY_TASK_COUNT:-?} task(s) in this submission)" >&2
exec "$WRI" batch "$CASES" --out "$WRI_STUDY/shard-$i" --shard "$i/$n"
