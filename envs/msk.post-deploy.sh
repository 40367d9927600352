#!/usr/bin/env bash
# Run by snakemake --sdm conda in the new environment of msk.yaml (copied to <conda prefix>/<hash>.post-deploy.sh):
# msk itself from the repository two levels up, its dependencies being the lock's, already installed.
set -euo pipefail
pip install --no-deps --no-build-isolation -e "$(dirname "$0")/../.."
