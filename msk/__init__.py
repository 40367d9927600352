"""msk: multiscale pre-biharmonic and biharmonic kernels on triangle meshes.

Rustamov, "Multiscale Biharmonic Kernels", Computer Graphics Forum 30(5), SGP 2011.
Importing msk loads only numpy and scipy; solvers and pymeshlab load when first used.
"""

from msk.datasets import DATASETS, load_mesh
from msk.errors import DatasetError, KernelError, MeshError, SolverError
from msk.io import read_mesh, write_ply, write_values
from msk.mesh import Mesh
from msk.operators import cotan_laplacian, face_areas, vertex_areas
from msk.shapes import Path1D, patch, sphere, torus

__version__ = "0.1.0"

__all__ = [
    "DATASETS", "DatasetError", "KernelError", "Mesh", "MeshError", "Path1D", "SolverError",
    "cotan_laplacian", "face_areas", "load_mesh", "patch", "read_mesh", "sphere", "torus",
    "vertex_areas", "write_ply", "write_values",
]
