# Set-up and entry points. Every target installs what it needs first (idempotent).
VENV := .venv
BIN := $(VENV)/bin

.PHONY: reproduce test smoke report-check provenance-check paper lint lock report slurm-start slurm-stop \
	slurm-check fresh-clone-check

# Every package from requirements.lock (exact versions and their hashes), then msk itself without
# dependencies, built by the locked setuptools.
$(VENV)/.installed: requirements.lock pyproject.toml
	@ldconfig -p | grep -q 'libGL.so.1 ' || (apt-get update -qq && apt-get install -y -qq libgl1)
	@command -v chromium >/dev/null || (apt-get update -qq && apt-get install -y -qq chromium)
	python3 -m venv $(VENV)
	$(BIN)/pip install -q --require-hashes -r requirements.lock
	$(BIN)/pip install -q --no-deps --no-build-isolation -e .
	touch $@

# requirements.lock from pyproject.toml (its dependencies, the dev and cluster extras) by uv in a
# scratch venv, for Python 3.11 on Linux x86_64 with glibc 2.36 (pymeshlab's wheels need 2.35).
# Versions already in the lock are kept; LOCK_FLAGS=--upgrade takes the newest ones.
UV := uv==0.13.15
lock:                           ## refresh requirements.lock after a change of pyproject.toml's dependencies
	tmp=$$(mktemp -d) && python3 -m venv $$tmp && $$tmp/bin/pip install -q '$(UV)' && \
	$$tmp/bin/uv pip compile pyproject.toml --extra dev --extra cluster --generate-hashes \
		--python-version 3.11 --python-platform x86_64-manylinux_2_36 --custom-compile-command 'make lock' \
		$(LOCK_FLAGS) -o requirements.lock; status=$$?; rm -rf $$tmp; exit $$status

# Without its work folder (a fresh clone) a run regenerates everything, --forceall: Snakemake would
# otherwise keep the committed results, whose inputs (the cached kernels in work/) it does not
# rebuild. With the work folder (an interrupted or earlier run) it redoes only what is missing or
# out of date, and the jobs an interruption left incomplete (--rerun-incomplete: else Snakemake stops on them).
reproduce: $(VENV)/.installed   ## the reproduction workflow, default config, then its HTML report
	$(BIN)/snakemake --cores 2 --rerun-incomplete $(if $(wildcard work/kernels),,--forceall) --report results/report.html --report-after-run

paper: $(VENV)/.installed       ## the paper-scale config (config/paper.yaml), then its HTML report
	$(BIN)/snakemake --cores 2 --rerun-incomplete --configfile config/paper.yaml $(if $(wildcard work/paper/kernels),,--forceall) \
		--report results/paper/report.html --report-after-run

smoke: $(VENV)/.installed       ## every rule, small sizes, into a scratch folder (work/smoke), and its HTML report
	$(BIN)/snakemake --cores 2 --rerun-incomplete --configfile config/smoke.yaml --report work/smoke/results/report.html --report-after-run

# The smoke run's page (work/smoke/results/index.html) in headless Chromium: fails if it is missing.
report-check: $(VENV)/.installed  ## the browser test of the reader's page of the last smoke run
	MSK_REPORT=work/smoke/results/index.html $(BIN)/python -m pytest -q tests/test_report_page.py

# The committed results against the code now (msk/repro/manifest.py): fails naming each table or
# figure whose file or code changed since the rule that wrote it ran, unless its folder holds STALE.md.
provenance-check: $(VENV)/.installed  ## committed results/ (and results/paper/) made by the code now, or declared stale
	$(BIN)/python -m msk.repro.manifest results/manifest.csv results/paper/manifest.csv

report: $(VENV)/.installed      ## Snakemake's HTML report (provenance, rule graph, runtimes) of the last default run
	$(BIN)/snakemake --report results/report.html

test: $(VENV)/.installed        ## the test suite (pytest; CI runs it, then lint, then smoke)
	$(BIN)/python -m pytest -q

# Each linter exits non-zero on any finding (snakemake --lint: exit 1 on any lint), which fails the
# target and CI.
lint: $(VENV)/.installed        ## ruff on the code, snakemake's linter on the workflow
	$(BIN)/ruff check msk tests experiments benchmarks cluster
	$(BIN)/snakemake --lint

# Opt-in, not in CI: a single-node SLURM cluster on this host (Debian's slurm-wlm; root) and the smoke
# workflow through the SLURM profile (profiles/slurm) into work/slurm-check.
slurm-start:
	bash cluster/slurm-start.sh

slurm-stop:
	bash cluster/slurm-stop.sh

slurm-check: $(VENV)/.installed
	bash cluster/slurm-check.sh

# Opt-in, not in CI (about 40 minutes): CI, make smoke five times, --cores 1 and make reproduce on
# fresh clones of HEAD, and their tables compared (checks/fresh-clone-runs.sh; OUT=/tmp/msk-fresh).
fresh-clone-check:
	bash checks/fresh-clone-runs.sh
