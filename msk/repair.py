"""Explicit mesh repair with pymeshlab's cleaning filters. msk never repairs a mesh silently."""

from __future__ import annotations

import numpy as np

from msk import meshlab
from msk.mesh import Mesh


def repair(V, F, *, name: str = "mesh", merge_coincident: bool = False) -> tuple[Mesh, np.ndarray]:
    """Make a valid :class:`Mesh` out of arrays that fail validation.

    Steps: drop faces with out-of-range indices and vertices with non-finite coordinates (numpy),
    then pymeshlab's filters: remove duplicate faces, zero-area faces, non-manifold edges (by
    removing faces), unreferenced vertices; optionally merge vertices at the same position
    (off by default: some meshes, e.g. ``cow``, have distinct vertices that coincide).

    Parameters
    ----------
    V : (n, 3) array_like
    F : (m, 3) array_like of int

    Returns
    -------
    mesh : Mesh
    old_to_new : (n,) int64
        New index of each input vertex, -1 where the vertex was removed. With
        ``merge_coincident``, merged vertices map to the one they were merged into.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    finite = np.isfinite(V).all(axis=1)
    keep = ((F >= 0) & (F < n)).all(axis=1)
    keep[keep] = finite[F[keep]].all(axis=1)
    F = F[keep]
    V = np.where(finite[:, None], V, 0.0)

    ms = meshlab.meshset(V, F, v_scalar_array=np.arange(n, dtype=float))
    if merge_coincident:
        meshlab.apply(ms, "meshing_remove_duplicate_vertices")
    meshlab.apply(ms, "meshing_remove_duplicate_faces")
    meshlab.apply(ms, "meshing_remove_null_faces")
    meshlab.apply(ms, "meshing_repair_non_manifold_edges", method="Remove Faces")
    meshlab.apply(ms, "meshing_remove_unreferenced_vertices")
    out = ms.current_mesh()
    origin = np.rint(out.vertex_scalar_array()).astype(np.int64)
    mesh = Mesh(out.vertex_matrix(), out.face_matrix(), name=f"{name}-repaired")

    old_to_new = np.full(n, -1, np.int64)
    old_to_new[origin] = np.arange(len(origin))
    if merge_coincident:
        # a merged vertex maps to the surviving vertex at its exact position
        lookup = {tuple(p): i for i, p in enumerate(mesh.V.tolist())}
        for i in np.flatnonzero((old_to_new < 0) & finite):
            old_to_new[i] = lookup.get(tuple(V[i].tolist()), -1)
    return mesh, old_to_new
