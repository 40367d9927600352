"""The common step of the robustness experiments (Figure 5; claims C5, C6, C8): the kernels of a
mesh variant at the original's scales or budgets, measured against the original's kernels.
"""

from __future__ import annotations

import numpy as np

from msk.certificate import SUPPORT_TOL
from msk.checks import KINDS
from msk.kernel import Kernel, kernels, tmax
from msk.mesh import Mesh
from msk.transfer import closest_points, match_vertex, transfer
from msk.variants import Variant

SAME = ("scale", "t")


def variant_family(original: Mesh, references, variant: Variant, y: int, *, same: str = "scale",
                   on: str = "original", by: str = "vertex map",
                   support_tol: float = SUPPORT_TOL) -> tuple[list[dict], list[Kernel]]:
    """The kernels of ``variant.mesh`` matching ``references`` on ``original``, and their differences.

    Parameters
    ----------
    original : Mesh
    references : sequence of (values (n_original,), meta dict)
        Kernels of ``original`` at vertex ``y`` as :func:`msk.repro.workflow.load_kernel` returns them
        (``meta`` has ``kind``, ``scale``, ``t``).
    variant : Variant
        Made from ``original``.
    y : int
        Centre on ``original``; on the variant, :func:`msk.transfer.match_vertex` of it, through
        the vertex map when ``by`` is "vertex map", else the variant's vertex nearest to it.
    same : "scale" or "t"
        The variant's kernel has the reference's ``t / t_max`` (the variant's own t_max), or its
        absolute budget ``t`` (units of area; a part of the mesh has a smaller t_max).
    on, by, support_tol
        See :func:`compare_variant`.

    Returns
    -------
    rows : list of dict
        One per reference: kind, scale and t on both meshes, the variant's centre, its distance
        from the original's (``centre_offset``, in mean edge lengths of the original) and size, the
        measures of :func:`compare`, the transfer, the solver and worst KKT residual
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


def support_outside(original: Mesh, values, part: Mesh, *, tol: float = SUPPORT_TOL) -> float:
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


def compare_variant(original: Mesh, f, variant: Variant, g, *, on: str = "original",
                    by: str = "vertex map", support_tol: float = SUPPORT_TOL) -> dict:
    """:func:`compare` a function ``f`` on ``original`` with ``g`` on ``variant.mesh``.

    Parameters
    ----------
    original : Mesh
    f : (n_original,) array_like
    variant : Variant
        Made from ``original``.
    g : (n_variant,) array_like
    on : "original" or "variant"
        The mesh the two are compared on (its vertex areas weigh the measures); the other
        function is carried to it with :func:`transfer`.
    by : "vertex map" or "closest point"
        How it is carried: through ``variant.vertex_map`` (vertices without a match, and every
        vertex when the map is None, by closest point) or by closest point and barycentric
        interpolation only (a decimation's surviving vertices have moved).
    support_tol : float
        See :func:`compare`.

    Returns
    -------
    dict
        The measures of :func:`compare` and ``transfer``, e.g. "variant -> original by vertex
        map".
    """
    if on not in ("original", "variant"):
        raise ValueError(f"on must be 'original' or 'variant', got {on!r}")
    if by not in ("vertex map", "closest point"):
        raise ValueError(f"by must be 'vertex map' or 'closest point', got {by!r}")
    mapped = by == "vertex map" and variant.vertex_map is not None
    if on == "variant":
        a = transfer(f, original, variant.mesh,
                     vertex_map=variant.vertex_map if mapped else None)
        b, w = g, variant.mesh.vertex_areas
    else:
        a = f
        b = transfer(g, variant.mesh, original,
                     vertex_map=variant.inverse_map(original.n_vertices) if mapped else None)
        w = original.vertex_areas
    source, target = ("original", "variant") if on == "variant" else ("variant", "original")
    return compare(a, b, w, support_tol=support_tol) | {
        "transfer": f"{source} -> {target} by {'vertex map' if mapped else 'closest point'}"}


def compare(a, b, w, *, support_tol: float = SUPPORT_TOL) -> dict:
    """Differences between two kernels on the same mesh (both 1 at their centre).

    Parameters
    ----------
    a, b : (n,) array_like
        Kernel values, e.g. the original kernel and the variant's kernel transferred to the
        original mesh.
    w : (n,) array_like
        Vertex areas of that mesh (``mesh.vertex_areas``).
    support_tol : float
        ``|f| > support_tol`` is the support. 1e-7 (the solver-precision threshold of
        :attr:`msk.Kernel.support`) suits kernels compared vertex for vertex; a kernel
        transferred from a remeshed variant is interpolated, which smears values across the
        support border, so use a looser threshold such as 1e-3 there.

    Returns
    -------
    dict
        ``max_abs``: max |a - b|; ``rms``: sqrt(sum w (a - b)^2 / sum w); ``rms_support``: the
        same sum over the union of the supports only (a local kernel's RMS over the whole mesh
        shrinks with the area outside it; this one does not; 0.0 if both are empty); ``iou``:
        area of the intersection of the supports over the area of their union (1.0 if both are
        empty);
        ``correlation``: area-weighted Pearson correlation (nan if a kernel is constant).
    """
    a, b, w = (np.asarray(v, dtype=np.float64) for v in (a, b, w))
    diff = a - b
    sa, sb = np.abs(a) > support_tol, np.abs(b) > support_tol
    union = w[sa | sb].sum()
    da, db = a - w @ a / w.sum(), b - w @ b / w.sum()
    with np.errstate(divide="ignore", invalid="ignore"):
        correlation = (w @ (da * db)) / np.sqrt((w @ da**2) * (w @ db**2))
    both = sa | sb
    return {"max_abs": float(np.abs(diff).max()),
            "rms": float(np.sqrt(w @ diff**2 / w.sum())),
            "rms_support": float(np.sqrt(w[both] @ diff[both]**2 / union)) if union > 0 else 0.0,
            "iou": float(w[sa & sb].sum() / union) if union > 0 else 1.0,
            "correlation": float(correlation)}
