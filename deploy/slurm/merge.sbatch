#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The merge job of deploy/slurm/campaign.sbatch (submit with --dependency=afterok:<array job id>).
#SBATCH --job-name=manhole-campaign-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=campaign-merge-%j.out
set -euo pipefail
manhole="${MANHOLE:-manhole}"
out="${CAMPAIGN_OUT:?set CAMPAIGN_OUT}"
exec "$manhole" campaign merge "$out"/shard-* --out "$out/merged"
