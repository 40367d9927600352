#!/usr/bin/env bash
# Opt-in check (make slurm-check): the smoke workflow end to end through profiles/slurm on a single-node SLURM
# cluster on this host, into its own scratch folder; then checks that every job ran as a SLURM batch job.
# Starts the cluster (cluster/slurm-start.sh) if it is not up; leaves it running (cluster/slurm-stop.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=${MSK_SLURM_CHECK_DIR:-work/slurm-check}
DIR=${MSK_SLURM_DIR:-/tmp/msk-slurm}
BIN=.venv/bin

bash cluster/slurm-start.sh
"$BIN/python" -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
    || { echo "slurm-check: the SLURM executor plugin is missing: make slurm-check installs it" >&2; exit 1; }

rm -rf "$OUT"
mkdir -p "$OUT"
touch "$DIR/jobcomp.log"
skip=$(wc -l < "$DIR/jobcomp.log")   # lines of earlier runs
start=$(date +%s)
# This cluster has no accounting database (slurmdbd), so sacct cannot report jobs: squeue does (MinJobAge keeps
# finished jobs visible), and there are no accounts. Short polling intervals suit jobs of seconds.
"$BIN/snakemake" --profile profiles/slurm --configfile config/smoke.yaml \
    --config "work=$OUT" "results=$OUT/results" "figures=$OUT/paper_figures" \
    --slurm-status-command squeue --slurm-no-account \
    --slurm-init-seconds-before-status-checks 5 --seconds-between-status-checks 5 \
    --slurm-logdir "$OUT/slurm_logs" --slurm-keep-successful-logs \
    2>&1 | tee "$OUT/snakemake.log"
wall=$(( $(date +%s) - start ))
tail -n +"$((skip + 1))" "$DIR/jobcomp.log" > "$OUT/jobcomp.log"
"$BIN/python" cluster/verify_slurm_run.py "$OUT" "$wall"
