"""msk: multiscale pre-biharmonic and biharmonic kernels on triangle meshes.

Rustamov, "Multiscale Biharmonic Kernels", Computer Graphics Forum 30(5), SGP 2011.
Importing msk loads only numpy and scipy; solvers and pymeshlab load when first used.
"""

from msk.datasets import DATASETS, load_mesh
from msk.errors import DatasetError, KernelError, MeshError, SolverError
from msk.io import read_mesh, write_ply, write_values
from msk.kernel import Kernel, biharmonic_kernel, kernel, kernels, prebiharmonic_kernel, tmax
from msk.mesh import Mesh
from msk.operators import cotan_laplacian, face_areas, vertex_areas
from msk.render import render
from msk.shapes import Path1D, patch, sphere, torus
from msk.spectral import biharmonic_distance, global_biharmonic_kernel, heat_kernel

__version__ = "0.1.0"

__all__ = [
    "DATASETS", "DatasetError", "Kernel", "KernelError", "Mesh", "MeshError", "Path1D",
    "SolverError", "biharmonic_distance", "biharmonic_kernel", "cotan_laplacian", "face_areas",
    "global_biharmonic_kernel", "heat_kernel", "kernel", "kernels", "load_mesh", "patch",
    "prebiharmonic_kernel", "read_mesh", "render", "sphere", "tmax", "torus", "vertex_areas",
    "write_ply", "write_values",
]
