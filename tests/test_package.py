"""The package imports light: no solver, pymeshlab or matplotlib until they are used."""

import subprocess
import sys


def test_import_msk_loads_no_solver_nor_pymeshlab():
    code = ("import sys, msk; heavy = ['cvxpy', 'clarabel', 'osqp', 'pymeshlab', 'matplotlib', "
            "'pandas', 'meshio']; print(','.join(m for m in heavy if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""

