"""msk: multiscale pre-biharmonic and biharmonic kernels on triangle meshes, point clouds and graphs.

Rustamov, "Multiscale Biharmonic Kernels", Computer Graphics Forum 30(5), SGP 2011.
Importing msk loads only numpy and scipy; solvers and pymeshlab load when first used.
The library is the modules of this package; ``msk.repro`` holds the reproduction's helpers.
"""

from msk.datasets import DATASETS, load_domain, load_mesh
from msk.errors import DatasetError, KernelError, MeshError, SolverError
from msk.geodesic import farthest_points
from msk.graph import Graph
from msk.interpolation import interpolate
from msk.io import read_mesh, write_ply, write_values
from msk.kernel import Kernel, biharmonic_kernel, kernel, kernels, prebiharmonic_kernel, tmax
from msk.matching import correspondence, descriptors, evaluate, separation
from msk.mesh import Mesh
from msk.operators import LAPLACIANS, cotan_laplacian, face_areas, intrinsic_delaunay_laplacian, vertex_areas
from msk.pointcloud import PointCloud, read_points, sample_surface
from msk.quality import MeshQuality, quality
from msk.render import render
from msk.shapes import Path1D, patch, sphere, torus
from msk.spectral import biharmonic_distance, global_biharmonic_kernel, heat_kernel, heat_kernels

__version__ = "0.1.0"

__all__ = [
    "DATASETS", "LAPLACIANS", "DatasetError", "Graph", "Kernel", "KernelError", "Mesh", "MeshError",
    "MeshQuality", "Path1D", "PointCloud", "SolverError", "biharmonic_distance", "biharmonic_kernel",
    "correspondence", "cotan_laplacian", "descriptors", "evaluate", "face_areas", "farthest_points",
    "global_biharmonic_kernel", "heat_kernel", "heat_kernels", "interpolate", "intrinsic_delaunay_laplacian",
    "kernel", "kernels", "load_domain", "load_mesh", "patch", "prebiharmonic_kernel", "quality", "read_mesh",
    "read_points", "render", "sample_surface", "separation", "sphere", "tmax", "torus", "vertex_areas",
    "write_ply", "write_values",
]
