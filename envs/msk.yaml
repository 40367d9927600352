# The software of every rule, for `snakemake --sdm conda` on machines without the project's venv (e.g. cluster
# nodes): Python as here, every package at the version and hash of requirements.lock (from PyPI), then msk
# itself (msk.post-deploy.sh). Without --sdm conda the rules run in the Python that runs snakemake (`make`
# installs .venv from the same lock).
# Snakemake copies this file to <conda prefix>/<hash>.yaml and conda runs pip from that folder, so the project
# is found two levels up: this holds for the default prefix .snakemake/conda in the working directory (the repo).
channels:
  - conda-forge
dependencies:
  - python=3.11.7
  - pip
  - pip:
      - --require-hashes
      - -r ../../requirements.lock
