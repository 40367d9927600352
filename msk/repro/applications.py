"""The applications of Section 7 as the workflow runs them (rules in ``rules/applications.smk``):
RBF interpolation on a sphere and Figure 7 (C13); the correspondence pairs, their landmarks and
descriptors, and the maps between them with the Princeton-protocol error (C14).

Each ``*_main(snakemake)`` is the body of one rule's script: it only unpacks the rule's inputs,
outputs and parameters, calls the functions here, and writes what they return.
"""

from __future__ import annotations

import json
import logging
import time

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

import msk
from msk import variants
from msk.interpolation import interpolate
from msk.io import atomic_path
from msk.matching import (
    NORMALISE,
    THRESHOLDS,
    descriptor_times,
    descriptors,
    evaluate,
    nearest,
    normalised_columns,
)
from msk.mesh import Mesh
from msk.render import figure_grid, render
from msk.repro.drawing import view_of
from msk.repro.workflow import load_saved_mesh, save_figure, save_mesh, start_log, write_json, write_table
from msk.transfer import transfer

log = logging.getLogger(__name__)

LANDMARK_METHOD = ("farthest point sampling (Dijkstra along edges), first vertex drawn by numpy "
                   "default_rng(seed)")
COLOURS = {"biharmonic": "tab:red", "heat": "tab:blue", "global-biharmonic": "tab:gray"}


# --- stored landmarks and descriptors (app_meshes, app_descriptors; read by figures 8, 9) ---
def load_landmarks(path) -> dict[str, list[int]]:
    """The landmarks of each source shape, as :func:`app_meshes_main` stores them (vertex ids)."""
    return json.loads(open(path).read())["landmarks"]


def save_descriptors(path, D, times, landmarks, seconds: float) -> None:
    """Store a shape's descriptors (n, landmarks * scales), their times (scales,), the landmarks
    and the seconds they took as ``.npz``, atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, D=D, times=times, landmarks=np.asarray(landmarks), seconds=seconds)


def load_descriptors(path) -> tuple[np.ndarray, np.ndarray]:
    """``(D (n, landmarks * scales), times (scales,))`` stored by :func:`save_descriptors`;
    column ``i * scales + j`` is landmark i at time j."""
    with np.load(path) as data:
        return data["D"], data["times"]


def load_meshes(names, paths) -> dict[str, Mesh]:
    """The saved meshes by name (``names`` and ``paths`` in the same order)."""
    return {name: load_saved_mesh(path) for name, path in zip(names, paths, strict=True)}


def prepared(mesh: Mesh, D, kind: str) -> np.ndarray:
    """Descriptors ``D`` (n, columns) of ``mesh`` as the maps compare them: normalised per column
    (:func:`msk.matching.normalised_columns`) for the kinds of :data:`msk.matching.NORMALISE`."""
    return normalised_columns(mesh, D) if NORMALISE[kind] else D


# --- interpolation (C13, Figure 7) ---
def interpolation_methods(fixed_scale: float) -> list[tuple]:
    """``(label, kernel, options)`` of each interpolant; ``options(m)`` gives the keywords of
    :func:`msk.interpolate` for m anchors."""
    return [
        ("P_t, t = Area/m", "prebiharmonic", lambda m: {}),
        (f"P_t, t = {fixed_scale:g} Area", "prebiharmonic", lambda m: {"scale": fixed_scale}),
        ("heat, t = 1/(4m)", "heat", lambda m: {}),
        ("global biharmonic", "global-biharmonic", lambda m: {}),
    ]


def sphere_interpolation(sphere: Mesh, anchor_counts, methods, *, seed: int, n_jobs: int,
                         shown_m: int) -> tuple[pd.DataFrame, dict]:
    """Interpolate ``z`` on ``sphere`` from m farthest-point anchors (seeded), for each m and method.

    Returns
    -------
    table : DataFrame
        One row per (m, method): t, the anchor residual max |g(y_i) - z_i|, the area-weighted
        RMS and the max error against z over the vertices (units of the radius), the 2-norm
        condition number of the interpolation matrix, seconds.
    shown : dict
        label -> (interpolant (n,), anchors (m,)) at m = ``shown_m``.
    """
    truth = sphere.V[:, 2]
    w = sphere.vertex_areas
    rows, shown = [], {}
    for m in anchor_counts:
        anchors = msk.farthest_points(sphere, m, seed=seed)
        for label, kernel, options in methods:
            start = time.perf_counter()
            fit = interpolate(sphere, anchors, truth[anchors], kernel=kernel, return_details=True,
                              n_jobs=n_jobs, **options(m))
            error = fit.values - truth
            rows.append({"mesh": sphere.name, "vertices": sphere.n_vertices, "function": "z",
                         "kernel": kernel, "method": label, "anchors": m, "t": fit.t,
                         "anchor_residual": fit.residual, "condition": fit.condition,
                         "rms_error": float(np.sqrt(w @ error**2 / w.sum())),
                         "max_error": float(np.abs(error).max()),
                         "seconds": time.perf_counter() - start})
            log.info("%s", rows[-1])
            if m == shown_m:
                shown[label] = (fit.values, anchors)
    return pd.DataFrame(rows), shown


def figure7_panels(shape: Mesh, values, methods, sphere: Mesh, shown: dict, *, seed: int,
                   size: int, n_jobs: int) -> tuple[list, list]:
    """Figure 7's images and titles: ``shape`` with ``values`` prescribed at len(values)
    farthest-point anchors and each method's interpolant; then z on the sphere and the sphere's
    interpolants of ``shown`` (from :func:`sphere_interpolation`)."""
    view = view_of(shape.name)
    anchors = msk.farthest_points(shape, len(values), seed=seed)
    images = [render(shape, size=(size, size), markers=anchors, **view)]
    titles = [f"{shape.name}: {len(anchors)} anchors"]
    for label, kernel, options in methods:
        fit = interpolate(shape, anchors, values, kernel=kernel, return_details=True,
                          n_jobs=n_jobs, **options(len(anchors)))
        log.info("%s on %s: residual %.2e, condition %.3g", label, shape.name, fit.residual,
                 fit.condition)
        images.append(render(shape, fit.values, size=(size, size), markers=anchors, **view))
        titles.append(label)
    images.append(render(sphere, sphere.V[:, 2], size=(size, size)))
    titles.append("sphere: z")
    for label, (fitted, marks) in shown.items():
        images.append(render(sphere, fitted, size=(size, size), markers=marks))
        titles.append(f"{label}, m = {len(marks)}")
    return images, titles


def interpolation_main(snakemake) -> None:
    """Rule interpolation: the sphere table and Figure 7 (params: cfg, seed, size, laplacian)."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    seed, size, n_jobs = snakemake.params.seed, snakemake.params.size, snakemake.threads
    methods = interpolation_methods(cfg["fixed_scale"])
    laplacian = snakemake.params.laplacian
    sphere = msk.sphere(cfg["sphere"]).with_laplacian(laplacian)
    table, shown = sphere_interpolation(sphere, cfg["anchors"], methods, seed=seed, n_jobs=n_jobs,
                                        shown_m=cfg["figure"]["sphere_anchors"])
    write_table(table, snakemake.output.csv, snakemake.output.md)
    fig_cfg = cfg["figure"]
    shape = msk.load_mesh(fig_cfg["mesh"], laplacian=laplacian)
    images, titles = figure7_panels(shape, fig_cfg["values"], methods, sphere, shown, seed=seed,
                                    size=size, n_jobs=n_jobs)
    figure_grid(images, titles, ncols=len(methods) + 1, path=snakemake.output.figure)


# --- the correspondence pairs and their landmarks ---
def correspondence_meshes(cfg: dict, laplacian: str = "cotan") -> dict[str, Mesh]:
    """The shapes of the correspondence pairs by name.

    Parameters
    ----------
    cfg : dict
        ``poses`` (ids of the human's poses; none: no human), ``human_edge`` (remesh the human
        to this edge length in units of sqrt(area), or None), ``second`` (``mesh``, ``angle_deg``
        of its near-isometric bend).
    laplacian : str
        The Laplacian kind every mesh carries (see :class:`msk.Mesh`).

    Returns
    -------
    dict
        "human" and "human-pose-<k>" (the rest mesh's connectivity, the poses' vertices at the
        same barycentric positions in the posed triangles), the second shape and "<it>-bent".
    """
    meshes = {}
    if cfg["poses"]:
        rest = msk.load_mesh("human", laplacian=laplacian)
        source = rest
        if cfg["human_edge"] is not None:   # an edge length in units of sqrt(area)
            source = variants.remeshed(rest, target_edge=cfg["human_edge"] * np.sqrt(rest.area)).mesh
        meshes["human"] = source
    for k in cfg["poses"]:
        posed = msk.load_mesh(f"human-pose-{k}", laplacian=laplacian)
        V = posed.V if source is rest else transfer(posed.V, rest, source)
        meshes[f"human-pose-{k}"] = Mesh(V, source.F, name=f"{source.name}-pose-{k}",
                                         laplacian=source.laplacian_kind)
    second = cfg["second"]
    shape = msk.load_mesh(second["mesh"], laplacian=laplacian)
    meshes[second["mesh"]] = shape
    bent = variants.bent(shape, angle_deg=second["angle_deg"])
    log.info("%s", bent.description)
    meshes[f"{second['mesh']}-bent"] = bent.mesh
    return meshes


def pair_table(meshes: dict, pairs, n_landmarks: int, seed: int) -> tuple[pd.DataFrame, dict]:
    """Landmarks of each pair's source and how far each target is from an isometry of it.

    Parameters
    ----------
    meshes : dict of Mesh
    pairs : sequence of (source, target) names; the target has the source's connectivity
    n_landmarks : int
        Farthest points (seeded) on each source; the first k are the k-landmark set.
    seed : int

    Returns
    -------
    table : DataFrame
        One row per pair: sizes, both areas, the median, 95th percentile and max of the relative
        change of the edge lengths (dimensionless), the landmarks.
    landmarks : dict
        source name -> list of vertex ids (the same ids on the target).
    """
    rows, landmarks = [], {}
    for s, t in pairs:
        landmarks[s] = msk.farthest_points(meshes[s], n_landmarks, seed=seed).tolist()
        d = variants.edge_distortion(meshes[s], meshes[t].V)
        rows.append({"source": s, "target": t, "vertices": meshes[t].n_vertices,
                     "faces": meshes[t].n_faces, "source_area": meshes[s].area,
                     "target_area": meshes[t].area, "edge_change_median": d["median"],
                     "edge_change_p95": d["p95"], "edge_change_max": d["max"],
                     "landmarks": " ".join(map(str, landmarks[s]))})
        log.info("%s", rows[-1])
    return pd.DataFrame(rows), landmarks


def app_meshes_main(snakemake) -> None:
    """Rule app_meshes: the pairs' meshes (with the run's Laplacian, params.laplacian), their
    landmarks (JSON) and table."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    meshes = correspondence_meshes(cfg, snakemake.params.laplacian)
    table, landmarks = pair_table(meshes, snakemake.params.pairs, max(cfg["landmarks"]), cfg["seed"])
    for name, path in zip(snakemake.params.names, snakemake.output.meshes, strict=True):
        save_mesh(path, meshes[name])
    write_json(snakemake.output.landmarks, {"seed": cfg["seed"], "method": LANDMARK_METHOD,
                                            "landmarks": landmarks})
    write_table(table, snakemake.output.csv, snakemake.output.md)


def app_descriptors_main(snakemake) -> None:
    """Rule app_descriptors: one shape's descriptors of one kind at its pair's landmarks, unnormalised."""
    start_log(snakemake)
    kind = snakemake.wildcards.descriptor
    mesh = load_saved_mesh(snakemake.input.mesh)
    landmarks = load_landmarks(snakemake.input.landmarks)[snakemake.params.source]
    n_scales = snakemake.params.n_scales
    start = time.perf_counter()
    D = descriptors(mesh, landmarks, kind=kind, n_scales=n_scales, normalise=False,
                    solver=snakemake.params.solver, n_jobs=snakemake.threads)
    seconds = time.perf_counter() - start
    log.info("%s %s: %d vertices, landmarks %s, %s descriptors in %.1f s", mesh.name, kind,
             mesh.n_vertices, landmarks, D.shape, seconds)
    save_descriptors(snakemake.output[0], D, descriptor_times(kind, n_scales), landmarks, seconds)


# --- the maps (C14) ---
def correspondence_table(meshes: dict, stored: dict, pairs, kinds, landmarks, *, sample: int,
                         seed: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every source vertex to the target vertex of nearest descriptor; the error against identity.

    Parameters
    ----------
    meshes : dict of Mesh
    stored : dict
        (shape, kind) -> (descriptors (n, landmarks * per) as :func:`prepared` gives them, per:
        the scales per landmark).
    pairs : sequence of (group, source, target); the true map is the vertex identity
    kinds : sequence of str
    landmarks : sequence of int
        The landmark counts k: the first k * per columns.
    sample, seed : int
        The source vertices evaluated (the same for every kind and k), see :func:`msk.evaluate`.

    Returns
    -------
    table : DataFrame
        One row per (pair, kind, k): the mean geodesic error over sqrt(target area), the
        fractions within 0.05 and 0.25 and exact.
    curves : DataFrame
        The cumulative fraction of vertices within each threshold of
        :data:`msk.matching.THRESHOLDS`, per (pair, kind, k).
    """
    rows, curves = [], []
    for group, source, target in pairs:
        n = meshes[source].n_vertices
        for kind in kinds:
            (Ds, per), (Dt, _) = stored[source, kind], stored[target, kind]
            for k in landmarks:
                found = nearest(Ds[:, :k * per], Dt[:, :k * per])
                result = evaluate(meshes[target], found, np.arange(n), sample=sample, seed=seed)
                rows.append({"group": group, "source": source, "target": target, "vertices": n,
                             "descriptor": kind, "landmarks": k, "columns": k * per,
                             "evaluated": len(result["errors"]), "mean_error": result["mean"],
                             "within_0.05": result["within_0.05"],
                             "within_0.25": result["within_0.25"], "exact": result["exact"]})
                curves += [{**{key: rows[-1][key] for key in ("group", "source", "target",
                                                              "descriptor", "landmarks")},
                            "threshold": float(x), "fraction": float(f)}
                           for x, f in zip(result["thresholds"], result["fraction"], strict=True)]
                log.info("%s", rows[-1])
    return pd.DataFrame(rows), pd.DataFrame(curves)


def correspondence_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per (group, k, kind) of :func:`correspondence_table`: pairs, mean and worst pair's mean
    error, and the mean fractions within 0.05, 0.25 and exact."""
    return (table.groupby(["group", "landmarks", "descriptor"], sort=False)
            .agg(pairs=("target", "size"), mean_error=("mean_error", "mean"),
                 worst_pair_mean_error=("mean_error", "max"), within_0_05=("within_0.05", "mean"),
                 within_0_25=("within_0.25", "mean"), exact=("exact", "mean"))
            .reset_index())


def correspondence_plot(curves: pd.DataFrame, summary: pd.DataFrame, groups, kinds,
                        landmarks) -> Figure:
    """The cumulative error curves averaged over each group's pairs: one panel per (group, k)."""
    mean_curves = curves.groupby(["group", "landmarks", "descriptor", "threshold"],
                                 sort=False).fraction.mean().reset_index()
    fig = Figure(figsize=(3.2 * len(landmarks), 2.8 * len(groups)))
    axes = fig.subplots(len(groups), len(landmarks), squeeze=False, sharex=True, sharey=True)
    for r, group in enumerate(groups):
        for c, k in enumerate(landmarks):
            ax = axes[r, c]
            for kind in kinds:
                part = mean_curves[(mean_curves.group == group) & (mean_curves.landmarks == k)
                                   & (mean_curves.descriptor == kind)]
                err = summary[(summary.group == group) & (summary.landmarks == k)
                              & (summary.descriptor == kind)].mean_error.iloc[0]
                ax.plot(part.threshold, part.fraction, color=COLOURS[kind],
                        label=f"{kind} (mean {err:.3f})")
            ax.set_title(f"{group}, {k} landmarks", fontsize=9)
            ax.set_xlim(0, THRESHOLDS[-1])
            ax.set_ylim(0, 1.02)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="lower right")
            if r == len(groups) - 1:
                ax.set_xlabel("geodesic error / sqrt(area)")
            if c == 0:
                ax.set_ylabel("fraction of vertices")
    fig.tight_layout()
    return fig


def app_correspondence_main(snakemake) -> None:
    """Rule app_correspondence: the maps' table, curves, summary and plot."""
    start_log(snakemake)
    p = snakemake.params
    meshes = load_meshes(p.names, snakemake.input.meshes)
    stored = {}
    for path, (shape, kind) in zip(snakemake.input.descriptors, p.descriptor_keys, strict=True):
        D, times = load_descriptors(path)
        stored[shape, kind] = (prepared(meshes[shape], D, kind), len(times))
    table, curves = correspondence_table(meshes, stored, p.pairs, p.kinds, p.landmarks,
                                         sample=p.sample, seed=p.seed)
    write_table(table, snakemake.output.csv)
    write_table(curves, snakemake.output.curves)
    summary = correspondence_summary(table)
    write_table(summary, snakemake.output.summary, snakemake.output.md)
    groups = list(dict.fromkeys(g for g, _, _ in p.pairs))
    save_figure(correspondence_plot(curves, summary, groups, p.kinds, p.landmarks),
                snakemake.output.figure)
