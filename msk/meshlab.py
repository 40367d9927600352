"""pymeshlab, called so that a filter's result depends on its arguments alone.

pymeshlab fills a parameter left out of a call from the filter's defaults, and some of MeshLab's
defaults are not constants: ``meshing_isotropic_explicit_remeshing`` takes the values of its
last call in the same process, and its ``checksurfdist`` starts as whatever the memory held
(MeshLab's ``ExtraMeshFilterPlugin`` never initialises ``lastisor_CheckSurfDist``), so the
same remeshing gave two different meshes, one of them non-manifold, depending on what the
process had done before. :func:`apply` therefore refuses a call that leaves a parameter out.
"""

from __future__ import annotations

import numpy as np


def meshset(V, F, **attributes):
    """A ``pymeshlab.MeshSet`` holding one mesh.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int
    **attributes
        Further arguments of ``pymeshlab.Mesh`` (e.g. ``v_scalar_array``,
        ``v_tex_coords_matrix``).
    """
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=np.asarray(V, dtype=np.float64),
                               face_matrix=np.asarray(F), **attributes))
    return ms


def apply(ms, filter_name: str, **parameters) -> None:
    """Apply the pymeshlab filter ``filter_name`` to the current mesh of ``ms``, every parameter
    given.

    Raises
    ------
    ValueError
        If a parameter of the filter is missing (its value would depend on the process's past) or
        unknown.
    """
    expected = set(ms.filter_parameter_values(filter_name))
    missing, unknown = expected - set(parameters), set(parameters) - expected
    if missing or unknown:
        raise ValueError(f"pymeshlab filter {filter_name}: give every parameter, no other; "
                         f"missing {sorted(missing)}, unknown {sorted(unknown)}")
    ms.apply_filter(filter_name, **parameters)


def percentage(value: float):
    """A pymeshlab length given as a percentage of the mesh's bounding-box diagonal."""
    import pymeshlab

    return pymeshlab.PercentageValue(value)


def absolute(value: float):
    """A pymeshlab length given in the units of the positions."""
    import pymeshlab

    return pymeshlab.PureValue(float(value))


def remesh_isotropic(V, F, edge: float, *, iterations: int, feature_deg: float,
                     max_surface_distance: float | None = 1.0):
    """``meshing_isotropic_explicit_remeshing`` with MeshLab's documented defaults stated: no
    adaptivity, all faces, every step (split, collapse, swap, smooth, reproject).

    Parameters
    ----------
    V : (n, 3) array_like
    F : (m, 3) array_like of int
    edge : float
        Target edge length, units of the positions.
    iterations : int
    feature_deg : float
        Dihedral angle in degrees above which an edge is kept as a crease.
    max_surface_distance : float or None
        Each local operation keeps the mesh within this percentage of the bounding-box diagonal
        from the input surface (MeshLab's default, 1); None: no such check.

    Returns
    -------
    V, F : (n', 3) float64, (m', 3) int64
        As pymeshlab returns them (unused vertices included).
    """
    ms = meshset(V, F)
    apply(ms, "meshing_isotropic_explicit_remeshing", iterations=int(iterations), adaptive=False,
          selectedonly=False, targetlen=absolute(edge), featuredeg=float(feature_deg),
          checksurfdist=max_surface_distance is not None,
          maxsurfdist=percentage(1.0 if max_surface_distance is None else max_surface_distance),
          splitflag=True, collapseflag=True,
          swapflag=True, smoothflag=True, reprojectflag=True)
    out = ms.current_mesh()
    return out.vertex_matrix(), out.face_matrix().astype(np.int64)
