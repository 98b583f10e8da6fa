#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# One shard of a `manhole campaign` as a Slurm job-array task. Submit the array and a dependent merge:
#
#   jid=$(sbatch --parsable --array=0-3 deploy/slurm/campaign.sbatch)
#   sbatch --dependency=afterok:$jid deploy/slurm/merge.sbatch
#
# Each task runs the runs k with k mod SLURM_ARRAY_TASK_COUNT == its index (`--shard auto`) into
# $CAMPAIGN_OUT/shard-<index>; the merge job writes $CAMPAIGN_OUT/merged (the same summary.json as an
# unsharded campaign). Settings through the environment (sbatch --export=ALL,...):
#   MANHOLE (the manhole executable), CAMPAIGN_OUT, CAMPAIGN_SCENARIOS ("builtin:straight builtin:right-angle"),
#   CAMPAIGN_SEEDS ("1-1000"), CAMPAIGN_DRIFT (0), CAMPAIGN_JOBS (the task's CPUs).
#SBATCH --job-name=manhole-campaign
#SBATCH --cpus-per-task=1
#SBATCH --output=campaign-%A_%a.out
set -euo pipefail
manhole="${MANHOLE:-manhole}"
out="${CAMPAIGN_OUT:?set CAMPAIGN_OUT}"
scenarios=()
for s in ${CAMPAIGN_SCENARIOS:-builtin:straight builtin:right-angle}; do scenarios+=(--scenario "$s"); done
task=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
exec "$manhole" campaign "${scenarios[@]}" --seeds "${CAMPAIGN_SEEDS:-1-100}" --drift "${CAMPAIGN_DRIFT:-0}" \
  --jobs "${CAMPAIGN_JOBS:-${SLURM_CPUS_PER_TASK:-1}}" --shard auto --quiet --out "$out/shard-$task"
