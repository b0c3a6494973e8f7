#!/bin/bash
# legible sweep as a SLURM job array: task i of n runs `legible sweep --shard i/n` and writes
# only its own shard directory; when all tasks are done, merge them with
#
#     legible report "$RUN_DIR"/sweep/shard-*-of-$SLURM_ARRAY_TASK_COUNT --publish
#
# Before submitting, run `legible study` once (on any machine) so that $RUN_DIR holds the
# trained checkpoint.safetensors and dataset.hdf5, and `make build` in $REPO on a node of the
# cluster. Edit the four lines marked EDIT, then: sbatch studies/slurm/sweep.sbatch
# The grid of studies/block_reach.toml has 65 settings; --array=0-12 gives 5 settings a task.
#
#SBATCH --job-name=legible-sweep
#SBATCH --partition=cpu                 # EDIT: your partition
#SBATCH --array=0-12                    # EDIT: 0-(n-1) for n shards
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=02:00:00
#SBATCH --output=legible-sweep-%A_%a.log

set -euo pipefail
REPO=$HOME/legible                      # EDIT: the repository, built with `make build`
RUN_DIR=$REPO/runs/block_reach/full     # EDIT: the study's run directory (shared file system)
STUDY=$REPO/studies/block_reach.toml

cd "$REPO"
# One thread per core: libtorch's OpenMP otherwise spins on every core of the node.
export OMP_NUM_THREADS=$SLURM_CPUS_PER_TASK
exec target/release/legible --quiet sweep "$STUDY" --run "$RUN_DIR" \
    --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
