"""The common step of the robustness experiments (Figure 5; claims C5, C6, C8): the kernels of a
mesh variant at the original's scales or budgets, measured against the original's kernels.
"""

from __future__ import annotations

import numpy as np

from msk.kernel import KINDS, Kernel, kernels, tmax
from msk.mesh import Mesh
from msk.variants import Variant, closest_points, compare_variant, match_vertex

SAME = ("scale", "t")


def variant_family(original: Mesh, references, variant: Variant, y: int, *, same: str = "scale",
                   on: str = "original", by: str = "vertex map",
                   support_tol: float = 1e-7) -> tuple[list[dict], list[Kernel]]:
    """The kernels of ``variant.mesh`` matching ``references`` on ``original``, and their differences.

    Parameters
    ----------
    original : Mesh
    references : sequence of (values (n_original,), meta dict)
        Kernels of ``original`` at vertex ``y`` as :func:`msk.workflow.load_kernel` returns them
        (``meta`` has ``kind``, ``scale``, ``t``).
    variant : Variant
        Made from ``original``.
    y : int
        Centre on ``original``; on the variant, :func:`msk.variants.match_vertex` of it, through
        the vertex map when ``by`` is "vertex map", else the variant's vertex nearest to it.
    same : "scale" or "t"
        The variant's kernel has the reference's ``t / t_max`` (the variant's own t_max), or its
        absolute budget ``t`` (units of area; a part of the mesh has a smaller t_max).
    on, by, support_tol
        See :func:`msk.variants.compare_variant`.

    Returns
    -------
    rows : list of dict
        One per reference: kind, scale and t on both meshes, the variant's centre, its distance
        from the original's (``centre_offset``, in mean edge lengths of the original) and size, the
        measures of :func:`msk.variants.compare`, the transfer, the solver and worst KKT residual
        of the variant's kernel.
    kernels : list of Kernel
        The variant's kernels, in the order of ``references``.
    """
    if same not in SAME:
        raise ValueError(f"same must be one of {SAME}, got {same!r}")
    # by closest point: the nearest vertex (a decimation's surviving vertex may have moved)
    y_variant = match_vertex(y, original, variant.mesh,
                             variant.vertex_map if by == "vertex map" else None)
    found: dict[int, Kernel] = {}
    for kind in KINDS:
        mine = [i for i, (_, meta) in enumerate(references) if meta["kind"] == kind]
        if not mine:
            continue
        if same == "scale":
            scales = [references[i][1]["scale"] for i in mine]
        else:
            t_max = tmax(variant.mesh, y_variant, kind)
            scales = [references[i][1]["t"] / t_max for i in mine]
        family = kernels(variant.mesh, [y_variant], scales, kind, n_jobs=1, progress=False)[0]
        found.update(zip(mine, family))
    offset = float(np.linalg.norm(variant.mesh.V[y_variant] - original.V[y]) / original.mean_edge_length)
    rows = []
    for i, (values, meta) in enumerate(references):
        k = found[i]
        measures = compare_variant(original, values, variant, k.values, on=on, by=by,
                                   support_tol=support_tol)
        rows.append({"kind": meta["kind"], "scale": meta["scale"], "t": meta["t"],
                     "variant_scale": k.scale, "variant_t": k.t, "y": y, "variant_y": y_variant,
                     "centre_offset": offset,
                     "n_vertices": original.n_vertices, "variant_n_vertices": variant.mesh.n_vertices,
                     **measures, "solver": k.solver, "kkt_worst": k.certificate.worst})
    return rows, [found[i] for i in range(len(references))]


def support_outside(original: Mesh, values, part: Mesh, *, tol: float = 1e-7) -> float:
    """Area fraction of a kernel's support on ``original`` that ``part`` does not cover.

    A support vertex counts as outside when the part's surface is farther from it than half the
    original's mean edge length.

    Parameters
    ----------
    original : Mesh
    values : (n_original,) array_like
    part : Mesh
        A partial model of ``original`` (a plane cut, a sub-mesh).
    tol : float
        ``|values| > tol`` is the support.

    Returns
    -------
    float in [0, 1]
    """
    support = np.flatnonzero(np.abs(np.asarray(values)) > tol)
    w = original.vertex_areas[support]
    _, _, distance = closest_points(part, original.V[support])
    return float(w[distance > 0.5 * original.mean_edge_length].sum() / w.sum())


def save_family(path, mesh: Mesh, family, reference_scales) -> None:
    """Store a variant mesh and its kernels as one ``.npz``, atomically.

    Parameters
    ----------
    path : str or Path
    mesh : Mesh
    family : sequence of Kernel
        Kernels on ``mesh``.
    reference_scales : sequence of float
        For each kernel, the scale t / t_max of the original's kernel it is compared with (its
        own scale differs when the budget t is kept).
    """
    from msk.io import atomic_path

    if len(reference_scales) != len(family):
        raise ValueError(f"{len(reference_scales)} reference scales for {len(family)} kernels")
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, V=mesh.V, F=mesh.F, name=mesh.name, values=np.array([k.values for k in family]),
                 kinds=np.array([k.kind for k in family]), scales=np.array([k.scale for k in family]),
                 ts=np.array([k.t for k in family]), y=np.array([k.y for k in family]),
                 reference_scales=np.asarray(reference_scales, dtype=np.float64))


def load_family(path) -> tuple[Mesh, list[dict]]:
    """``(mesh, kernels)`` stored by :func:`save_family`; each kernel a dict with ``values``,
    ``kind``, ``scale``, ``t``, ``y`` and ``reference_scale``."""
    with np.load(path) as data:
        mesh = Mesh(data["V"], data["F"], name=str(data["name"]))
        family = [{"values": v, "kind": str(k), "scale": float(s), "t": float(t), "y": int(y),
                   "reference_scale": float(r)}
                  for v, k, s, t, y, r in zip(data["values"], data["kinds"], data["scales"],
                                              data["ts"], data["y"], data["reference_scales"])]
    return mesh, family
