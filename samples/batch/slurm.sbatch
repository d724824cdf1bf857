#!/bin/bash
# A Slurm job array: 8 tasks, each bakes one shard of the manifest.
#   sbatch samples/batch/slurm.sbatch
# SLURM_ARRAY_TASK_ID runs 0..7 (--array=0-7), SLURM_ARRAY_TASK_COUNT is 8: texgraph's
# shards are 0-based, so they go straight into --shard.
#SBATCH --job-name=texgraph-variants
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=logs/texgraph-%A_%a.out
set -euo pipefail
texgraph batch samples/batch/variants.json \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --threads "${SLURM_CPUS_PER_TASK}" --quiet \
  --report "reports/variants.${SLURM_ARRAY_TASK_ID}.json"
