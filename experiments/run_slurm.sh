#!/usr/bin/env bash
# A sweep spread over a Slurm job array: task i of n runs shard i/n into the shared
# output directory; `ssvdag report` then merges every shard's records.
#   sbatch --array=0-15 experiments/run_slurm.sh experiments/paper.json out/paper
# Each shard takes whole (scene, level) groups, so no voxelization is repeated and no two
# tasks write one cache folder. The array is a contiguous range starting anywhere
# (--array=0-15 or 1-16; a step such as 0-30:2 is not supported).
# $SSVDAG names the binary (default build/ssvdag; sbatch passes the environment on).
# Validated on a single-node Slurm by experiments/slurm_local_test.sh.
#SBATCH --job-name=ssvdag-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem=32G
#SBATCH --time=04:00:00
set -euo pipefail
config=${1:?config}
out=${2:?out dir}
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
i=$(( ${SLURM_ARRAY_TASK_ID:?run as a job array} - ${SLURM_ARRAY_TASK_MIN:-0} ))
cd "${SLURM_SUBMIT_DIR:-.}"
"${SSVDAG:-build/ssvdag}" sweep "$config" --out "$out" --shard "$i/$n" --quiet
# After the array: build/ssvdag report out/paper
