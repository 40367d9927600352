# The software of every rule: Python and this project (pyproject.toml: msk and its pinned dependencies, all from
# PyPI), for `snakemake --sdm conda` on machines without the project's venv (e.g. cluster nodes).
# Without --sdm conda the rules run in the Python that runs snakemake (`make` installs it into .venv).
# Snakemake copies this file to <conda prefix>/<hash>.yaml and conda runs pip from that folder, so the project
# is found two levels up: this holds for the default prefix .snakemake/conda in the working directory (the repo).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
