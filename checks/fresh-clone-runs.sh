#!/usr/bin/env bash
# Determinism on fresh clones: at one commit of this repository, in clones under $OUT (default
# /tmp/msk-fresh): A runs CI as it runs (CI=true bash .ci/run: make test, make lint, make smoke);
# B..E run make smoke; B then runs the smoke config with --cores 1; A runs make reproduce and then
# make smoke again. Each smoke run's tables and meshes are compared with B's (--cores 2) by
# python -m msk.repro.compare_runs (timings aside). Prints one line per run and per comparison.
# Usage: bash checks/fresh-clone-runs.sh [COMMIT]   (about 40 minutes on 2 cores)
set -u
repo=$(cd "$(dirname "$0")/.." && pwd)
commit=${1:-$(git -C "$repo" rev-parse HEAD)}
out=${OUT:-/tmp/msk-fresh}
rm -rf "$out" && mkdir -p "$out/logs"
say() { echo "$*" | tee -a "$out/summary.txt"; }
run() {  # run LABEL DIR COMMAND...: time a command in a clone, log its output
  local label=$1 dir=$2; shift 2
  local start=$(date +%s)
  (cd "$dir" && "$@" > "$out/logs/$label.log" 2>&1)
  say "$label: exit $? in $(( $(date +%s) - start )) s"
}
for x in A B C D E; do
  git clone -q "$repo" "$out/$x" && git -C "$out/$x" checkout -q "$commit"
done
say "commit $(git -C "$out/A" rev-parse --short HEAD)"
run A-ci "$out/A" env CI=true bash .ci/run
mv "$out/A/work/smoke" "$out/A-smoke-ci"
for x in B C D E; do run "$x-smoke" "$out/$x" make smoke; done
mv "$out/B/work/smoke" "$out/B-smoke"
run B-smoke-cores1 "$out/B" .venv/bin/snakemake --cores 1 --configfile config/smoke.yaml
run A-reproduce "$out/A" make reproduce
run A-smoke-after-reproduce "$out/A" make smoke
compare() { say "compare $1 with B (cores 2): $("$out/B/.venv/bin/python" -m msk.repro.compare_runs "$out/B-smoke" "$2" | tail -1)"; }
compare "A (CI)" "$out/A-smoke-ci"
for x in C D E; do compare "$x" "$out/$x/work/smoke"; done
compare "B (cores 1)" "$out/B/work/smoke"
compare "A (after make reproduce)" "$out/A/work/smoke"
