# Set-up and entry points. Every target installs what it needs first (idempotent).
VENV := .venv
BIN := $(VENV)/bin

.PHONY: reproduce test smoke paper lint

$(VENV)/.installed: pyproject.toml
	@ldconfig -p | grep -q 'libGL.so.1 ' || (apt-get update -qq && apt-get install -y -qq libgl1)
	python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	touch $@

reproduce: $(VENV)/.installed   ## the reproduction workflow, default config
	$(BIN)/snakemake --cores 2

paper: $(VENV)/.installed       ## the paper-scale config (config/paper.yaml)
	$(BIN)/snakemake --cores 2 --configfile config/paper.yaml

smoke: $(VENV)/.installed       ## every rule, small sizes, into a scratch folder
	$(BIN)/snakemake --cores 2 --configfile config/smoke.yaml

test: $(VENV)/.installed
	$(BIN)/python -m pytest -q

lint: $(VENV)/.installed
	$(BIN)/ruff check msk tests experiments benchmarks
