"""The common step of the robustness experiments (Figure 5; claims C5, C6, C8): the kernels of a
mesh variant at the original's scales or budgets, measured against the original's kernels; and the
rules of ``rules/robustness.smk`` (the resampled meshes, one variant's shard, one experiment's
table and plot).

Each ``*_main(snakemake)`` is the body of one rule's script: it only unpacks the rule's inputs,
outputs and parameters, calls the functions here, and writes what they return.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from msk import variants
from msk.certificate import SUPPORT_TOL
from msk.checks import KINDS
from msk.io import atomic_path
from msk.kernel import Kernel, kernels, tmax
from msk.mesh import Mesh
from msk.repro.drawing import LETTER
from msk.repro.workflow import (
    load_kernel,
    load_saved_mesh,
    pipe_table,
    save_figure,
    save_mesh,
    saved_laplacian,
    start_log,
    write_table,
)
from msk.transfer import closest_points, match_vertex, transfer
from msk.variants import Variant

log = logging.getLogger(__name__)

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
    if len(reference_scales) != len(family):
        raise ValueError(f"{len(reference_scales)} reference scales for {len(family)} kernels")
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, V=mesh.V, F=mesh.F, name=mesh.name, laplacian=mesh.laplacian_kind,
                 values=np.array([k.values for k in family]),
                 kinds=np.array([k.kind for k in family]), scales=np.array([k.scale for k in family]),
                 ts=np.array([k.t for k in family]), y=np.array([k.y for k in family]),
                 reference_scales=np.asarray(reference_scales, dtype=np.float64))


def load_family(path) -> tuple[Mesh, list[dict]]:
    """``(mesh, kernels)`` stored by :func:`save_family`; each kernel a dict with ``values``,
    ``kind``, ``scale``, ``t``, ``y`` and ``reference_scale``."""
    with np.load(path) as data:
        mesh = Mesh(data["V"], data["F"], name=str(data["name"]), laplacian=saved_laplacian(data))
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


# --- the rules ---
def resampled(original: Mesh, n: int, name: str) -> Mesh:
    """``original`` refined by butterfly subdivision until it has at least ``n`` vertices, then
    decimated to about ``n`` (when more than 1% above it); named ``name``.

    Butterfly subdivision (pymeshlab) keeps the original vertices and places the new ones on a
    smooth surface through them: a finer tessellation of the same shape. Midpoint subdivision
    would keep the surface exactly, but its new vertices lie on the old edges and quadric
    decimation turns those into zero-area faces.
    """
    fine = variants.subdivided(original, n, scheme="butterfly")
    log.info("%s", fine.description)
    mesh = fine.mesh
    if mesh.n_vertices > 1.01 * n:
        coarse = variants.decimated(mesh, n, seed=0)
        log.info("%s", coarse.description)
        mesh = coarse.mesh
    return Mesh(mesh.V, mesh.F, name=name, laplacian=original.laplacian_kind)


def resampled_mesh_main(snakemake) -> None:
    """Rule resampled_mesh: ``<mesh>-sub<n>``, the prepared mesh ``input[0]`` resampled to about n
    vertices (with the Laplacian kind it carries)."""
    start_log(snakemake)
    base, n = snakemake.wildcards.base, int(snakemake.wildcards.n)
    original = load_saved_mesh(snakemake.input[0])
    mesh = resampled(original, n, f"{base}-sub{n}")
    save_mesh(snakemake.output[0], mesh)
    log.info("%d vertices, area %.6g (%s: %.6g)", mesh.n_vertices, mesh.area, base, original.area)


def make_variant(original: Mesh, spec: dict, references) -> Variant:
    """The variant of ``original`` that a shard's ``spec`` names.

    Parameters
    ----------
    original : Mesh
    spec : dict
        ``type`` (noise, decimate, pose, bend, rigid, scale, submesh, cut) and its parameters.
    references : sequence of (values (n,), meta dict)
        The original's kernels; a submesh is the union of their supports at scale
        ``spec["around"]`` with its ``spec["rings"]``-ring.

    Returns
    -------
    Variant
    """
    kind = spec["type"]
    if kind == "noise":
        return variants.noisy(original, spec["sigma"], seed=spec["seed"], direction=spec["direction"])
    if kind == "decimate":
        # face orders tried until one gives a valid mesh: on the paper config's 50K bunny, the
        # first five orders all left duplicate faces at 28K vertices (the sixth did not)
        seeds = range(spec["seed"], spec["seed"] + 12)
        return variants.first_valid_decimation(original, spec["n_vertices"], seeds)
    if kind == "pose":
        return variants.human_pose(spec["pose"])
    if kind == "bend":
        return variants.bent(original, angle_deg=spec["angle_deg"])
    if kind == "rigid":
        return variants.rigid(original, seed=spec["seed"])
    if kind == "scale":
        return variants.scaled(original, spec["factor"])
    if kind == "submesh":
        # the union of the supports at scale `around`, with its 2-ring: the exact partial model
        around = [values for values, meta in references if np.isclose(meta["scale"], spec["around"])]
        support = np.any([np.abs(v) > SUPPORT_TOL for v in around], axis=0)
        return variants.submesh_around(original, support, spec["rings"])
    if kind == "cut":
        # remeshed at the part's own mean edge length, so that only the connectivity changes
        plain = variants.plane_cut(original, spec["normal"], spec["offset"], keep=spec["keep"])
        return variants.plane_cut(original, spec["normal"], spec["offset"], keep=spec["keep"],
                                  remesh=True, target_edge=plain.mesh.mean_edge_length)
    raise ValueError(f"unknown variant type {kind!r}")


def variant_table(original: Mesh, references, variant: Variant, shard: dict, name: str,
                  experiment: str) -> tuple[pd.DataFrame, list[Kernel]]:
    """One shard of a robustness table: :func:`variant_family` with the shard's settings.

    Parameters
    ----------
    original : Mesh
    references : sequence of (values (n,), meta dict)
    variant : Variant
    shard : dict
        ``y``, ``same``, ``on``, ``by``, ``support_tol`` and ``variant`` (its spec).
    name : str
        The variant's name in the table.
    experiment : str
        noise, tessellation, deformation or partial.

    Returns
    -------
    table : DataFrame
        The rows of :func:`variant_family`, with the variant, mesh and description first, what
        is kept (t / t_max or t), the variant's edge distortion (nan if its connectivity
        differs), for a partial model the area fraction of each reference's support it does not
        cover, for noise its sigma and direction.
    family : list of Kernel
    """
    spec = shard["variant"]
    rows, family = variant_family(original, references, variant, shard["y"], same=shard["same"],
                                  on=shard["on"], by=shard["by"], support_tol=shard["support_tol"])
    table = pd.DataFrame(rows)
    table.insert(0, "variant", name)
    table.insert(1, "mesh", original.name)
    table.insert(2, "description", variant.description)
    table["same"] = "t / t_max" if shard["same"] == "scale" else "t"
    for key in ("median", "p95", "max"):
        table[f"edge_distortion_{key}"] = (variant.distortion or {}).get(key, np.nan)
    if experiment == "partial":
        table["support_outside_part"] = [support_outside(original, values, variant.mesh)
                                         for values, _ in references]
    if experiment == "noise":
        table["sigma"], table["direction"] = spec["sigma"], spec["direction"]
    for row in rows:
        log.info("%s scale %.3g: max %.2e rms %.2e iou %.3f corr %.5f (%s)", row["kind"],
                 row["scale"], row["max_abs"], row["rms"], row["iou"], row["correlation"],
                 row["solver"])
    return table, family


def robustness_variant_main(snakemake) -> None:
    """Rule robustness_variant: one variant, its kernels, and their differences from the original's."""
    start_log(snakemake)
    shard = snakemake.params.shard
    original = load_saved_mesh(snakemake.input.mesh)
    references = [load_kernel(path) for path in snakemake.input.references]
    variant = make_variant(original, shard["variant"], references)
    log.info("%s: %d vertices (original %s, %d)", variant.description, variant.mesh.n_vertices,
             original.name, original.n_vertices)
    w = snakemake.wildcards
    table, family = variant_table(original, references, variant, shard, w.variant, w.experiment)
    write_table(table, snakemake.output.csv)
    save_family(snakemake.output.family, variant.mesh, family,
                [meta["scale"] for _, meta in references])


# per experiment: the plot's x column, the columns naming one line, and the Markdown's own columns
LAYOUT = {
    "noise": ("sigma", ["direction", "scale"], ["direction", "sigma"]),
    "tessellation": ("variant_n_vertices", ["scale"], ["variant_n_vertices", "centre_offset"]),
    "deformation": ("scale", ["variant"], ["variant", "mesh", "edge_distortion_median",
                                           "edge_distortion_p95"]),
    "partial": ("scale", ["variant"], ["variant", "mesh", "t", "variant_n_vertices",
                                       "support_outside_part"]),
}
# the rows' order in the table (the vertex counts descending, the rest ascending)
ORDER = {"noise": ["direction", "sigma", "kind", "scale"],
         "tessellation": ["variant_n_vertices", "kind", "scale"]}
MEASURES = ["max_abs", "rms", "rms_support", "iou", "correlation", "transfer", "same"]


def gathered(shards, experiment: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The shard tables of one experiment in one, sorted, and its Markdown's columns.

    Parameters
    ----------
    shards : sequence of DataFrame
        :func:`variant_table` outputs.
    experiment : str
        A key of :data:`LAYOUT`.

    Returns
    -------
    table : DataFrame
        All rows, by :data:`ORDER` (variant, kind, scale by default); vertex counts descending.
    markdown : DataFrame
        The experiment's own columns, kind, scale and :data:`MEASURES`.
    """
    table = pd.concat(shards, ignore_index=True)
    _, _, own = LAYOUT[experiment]
    order = ORDER.get(experiment, ["variant", "kind", "scale"])
    table = table.sort_values(order, ascending=[c != "variant_n_vertices" for c in order],
                              kind="stable")
    return table, table[list(dict.fromkeys([*own, "kind", "scale", *MEASURES]))]


def robustness_plot(table: pd.DataFrame, experiment: str) -> Figure:
    """The differences (RMS on the supports and max, kernels 1 at y) against the experiment's x
    (:data:`LAYOUT`), one panel per (measure, kind), log scale; partial models whose support
    crosses the cut marked."""
    x, lines, _ = LAYOUT[experiment]
    fig = Figure(figsize=(10, 7))
    axes = fig.subplots(2, 2, sharex=True)
    for col, kind in enumerate(KINDS):
        part = table[table.kind == kind]
        for r, (measure, label) in enumerate([("rms_support", "RMS difference on the supports"),
                                              ("max_abs", "max |difference|")]):
            ax = axes[r, col]
            first = None
            for key, group in part.groupby(lines, sort=False):
                key = key if isinstance(key, tuple) else (key,)
                group = group.sort_values(x)
                name = ", ".join(f"{c} {v:g}" if isinstance(v, float) else str(v)
                                 for c, v in zip(lines, key))
                first = first or name
                ax.plot(group[x], np.maximum(group[measure], 1e-16), marker="o", label=name)
                if experiment == "partial":
                    out = group[group.support_outside_part > 0]
                    ax.scatter(out[x], np.maximum(out[measure], 1e-16), marker="x", color="black",
                               zorder=3, label="support crosses the cut" if name == first else None)
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylabel(label)
            if r == 0:
                ax.set_title(f"{LETTER[kind]}_t ({experiment})")
            if r == 1:
                ax.set_xlabel({"sigma": "noise sigma / mean edge length",
                               "variant_n_vertices": "vertices of the decimated mesh",
                               "scale": "t / t_max (original)"}[x])
            if x in ("scale", "variant_n_vertices"):
                ax.set_xscale("log")
    axes[0, 1].legend(fontsize=7)
    fig.suptitle(f"Kernel on the variant against the original "
                 f"({'; '.join(table.transfer.unique())}); kernels are 1 at y", fontsize=10)
    return fig


def robustness_table_main(snakemake) -> None:
    """Rule robustness_table: one experiment's shards in one table (CSV, Markdown) and its plot."""
    start_log(snakemake)
    experiment = snakemake.wildcards.experiment
    table, markdown = gathered([pd.read_csv(path) for path in snakemake.input], experiment)
    write_table(table, snakemake.output.csv)
    with atomic_path(snakemake.output.md) as tmp:
        Path(tmp).write_text(pipe_table(markdown, ".3g") + "\n")
    save_figure(robustness_plot(table, experiment), snakemake.output.plot)
    log.info("%d rows", len(table))
