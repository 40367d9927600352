"""Test configuration: one BLAS thread (the machine has two cores shared by the test processes)."""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
