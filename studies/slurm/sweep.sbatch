#!/bin/bash
# legible sweep as a SLURM job array: array task i of n runs `legible sweep --shard i/n` and
# writes only its own shard directory, "$LEGIBLE_RUN"/sweep/shard-i-of-n/ (resumable: a task
# killed or requeued goes on with the grid points it had not finished).
#
# Before submitting, run `legible study` once (on any machine) so that the run directory holds
# the trained checkpoint.safetensors and dataset.hdf5, and `make build` in the repository on a
# node of the cluster. Nothing in this file needs editing; it reads the environment (sbatch
# passes the submitter's environment by default, or give `--export=ALL,NAME=value,...`):
#
#   LEGIBLE_REPO        the built repository (default: the directory sbatch was run in,
#                       $SLURM_SUBMIT_DIR); the job runs $LEGIBLE_REPO/target/release/legible
#                       in that directory, so relative paths below are relative to it
#   LEGIBLE_STUDY       the study TOML (default: studies/block_reach.toml)
#   LEGIBLE_RUN         the study's run directory, on a file system the nodes share (default:
#                       legible's own, runs/<study>/full, or runs/<study>/quick with --quick)
#   LEGIBLE_SWEEP_ARGS  more `legible sweep` arguments, split on spaces (e.g. "--quick --json")
#   LEGIBLE_SHARDS      the shard count n (default: $SLURM_ARRAY_TASK_COUNT); set it when
#                       submitting only some of the tasks again, e.g. --array=3,7 of 13
#
# Submit from the repository, n = the number of array tasks (the partition is the cluster's
# default, or `sbatch -p NAME`; the log is legible-sweep-<job>_<task>.log in the submit
# directory, or `sbatch -o FILE`):
#
#     sbatch --export=ALL,LEGIBLE_RUN=/shared/runs/block_reach/full studies/slurm/sweep.sbatch
#
# The grid of studies/block_reach.toml has 65 settings; the default --array=0-12 gives 5
# settings a task (`sbatch --array=0-(n-1)` for n shards). Each task asks for 2 CPUs, so a
# 2-CPU node runs one task at a time; `--array=0-12%1` runs one at a time on any cluster.
# When all tasks are done (`sbatch --wait` waits for them), merge them with
#
#     legible report "$LEGIBLE_RUN"/sweep/shard-*-of-13 --publish
#
#SBATCH --job-name=legible-sweep
#SBATCH --array=0-12
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=legible-sweep-%A_%a.log

set -euo pipefail

repo=${LEGIBLE_REPO:-${SLURM_SUBMIT_DIR:-$PWD}}
study=${LEGIBLE_STUDY:-studies/block_reach.toml}
shards=${LEGIBLE_SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}
task=${SLURM_ARRAY_TASK_ID:-}
read -r -a extra <<<"${LEGIBLE_SWEEP_ARGS:-}"

legible=$repo/target/release/legible
if [[ ! -x $legible ]]; then
    echo "sweep.sbatch: no $legible: set LEGIBLE_REPO to the repository built with" \
        "\`make build\`, or submit from it" >&2
    exit 2
fi
if [[ -z $task || -z $shards ]]; then
    echo "sweep.sbatch: not an array task (submit with sbatch --array=0-(n-1))" >&2
    exit 2
fi
if ((task >= shards)); then
    echo "sweep.sbatch: array task $task is not below the shard count $shards (set" \
        "LEGIBLE_SHARDS when submitting only some of the tasks)" >&2
    exit 2
fi
run=()
if [[ -n ${LEGIBLE_RUN:-} ]]; then
    run=(--run "$LEGIBLE_RUN")
fi

cd "$repo"
# One thread per allocated CPU: libtorch's OpenMP otherwise spins on every core of the node.
export OMP_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
echo "sweep.sbatch: job ${SLURM_JOB_ID:-?} shard $task/$shards on $(hostname -s)" \
    "with $OMP_NUM_THREADS CPUs: $study" >&2
exec "$legible" --quiet sweep "$study" "${run[@]}" --shard "$task/$shards" "${extra[@]}"
