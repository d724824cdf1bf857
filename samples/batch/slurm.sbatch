#!/bin/bash
# A Slurm job array: 8 tasks, each bakes one shard of the manifest.
#   sbatch samples/batch/slurm.sbatch                 (from the repository root)
#   sbatch --array=3,5 samples/batch/slurm.sbatch     (rerun shards 3 and 5 only)
# --skip-existing keeps the jobs that the shard's report shows done (a rerun after a
# preemption or scancel bakes only the rest); --retry 1 bakes a job that failed once more.
# --array=0-7 makes SLURM_ARRAY_TASK_ID 0..7; texgraph's shards are 0-based, so it goes
# straight into --shard. N is written out (not SLURM_ARRAY_TASK_COUNT) so that a rerun of
# some tasks still slices the manifest into 8.
#SBATCH --job-name=texgraph-variants
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=logs/texgraph-%A_%a.out
set -euo pipefail
N=8
mkdir -p reports
texgraph batch samples/batch/variants.json \
  --shard "${SLURM_ARRAY_TASK_ID}/${N}" \
  --threads "${SLURM_CPUS_PER_TASK}" --quiet --skip-existing --retry 1 \
  --report "reports/variants.${SLURM_ARRAY_TASK_ID}.json"
