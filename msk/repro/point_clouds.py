"""Kernels on point clouds measured against the kernels of the mesh they were taken from (rules
``point_clouds`` and ``point_clouds_partial``; issue 19).

A cloud of a mesh is its vertices (:func:`vertices_cloud`) or points drawn uniformly by area on
its surface (:func:`sampled_cloud`, :func:`msk.sample_surface`); its Laplacian and masses are
robust-laplacian's point-cloud ones (:class:`msk.PointCloud`). Each cloud comes with the sparse
matrix ``T`` (points x mesh vertices) that carries a function on the mesh's vertices to its points:
barycentric coordinates in the face a sampled point was drawn in, the identity (a selection) for
the vertices. A cloud's kernel at its centre (the point nearest the mesh's centre vertex) is
compared with ``T @ mesh kernel`` by :func:`errors`:

- ``error_rms``: the relative area-weighted RMS difference on the cloud, weights the cloud's
  masses ``m``: ``sqrt(sum m (k_c - T k)^2 / sum m (T k)^2)``;
- ``error_max``: ``max |k_c - T k| / max |k|``: the largest difference in units of the mesh
  kernel's peak (P_t and B_t are 1 at y, so this is their max abs difference; the heat kernel's
  peak is ``H_t(y, y)``).

Scales are ``t / t_max`` on each domain (each its own area and, for B_t, its own ``t_max``); heat
times are times on the unit-area domain (:func:`msk.heat_kernel`).

Noise (C8 on clouds, :func:`noise_table`): each point of a sampled cloud moves along a random
direction (uniform on the sphere) by ``N(0, h^2)``, ``h = sigma`` times the mean nearest-neighbour
spacing of the clean cloud; the noisy cloud's kernel is compared with the clean cloud's at the same
points (``T`` the identity, weights the clean cloud's masses).

A partial scan (C5 without a mesh, :func:`partial_table`): the points of a dense sampled cloud on
one side of a plane, a cloud of their own; its kernel at a centre inside the part is compared with
the whole cloud's on the kept points, at the whole cloud's absolute budget ``t = scale t_max``
(the part has a smaller area and t_max, so equal scales would be different kernels).
"""

from __future__ import annotations

import logging
import time

import numpy as np
import pandas as pd
import scipy.sparse as sp
from scipy.spatial import cKDTree

import msk
from msk.certificate import SUPPORT_TOL
from msk.kernel import kernel, tmax
from msk.mesh import Mesh
from msk.pointcloud import PointCloud, sample_surface
from msk.repro.workflow import save_figure, start_log, write_table
from msk.spectral import heat_kernel

log = logging.getLogger(__name__)

KINDS = ("prebiharmonic", "biharmonic")
Found = tuple[str, str, str]    # as msk.repro.report.Found: (verdict, measured text, its table)
COLUMNS = ["mesh", "cloud", "points", "kind", "scale", "t", "centre", "error_rms", "error_max",
           "seconds", "solver"]


# ---- clouds and the map carrying mesh functions to them --------------------------------------

def distinct_points(V) -> tuple[np.ndarray, int]:
    """Indices of the first occurrence of each distinct row of ``V`` (in order), and how many
    rows repeat an earlier one (which :class:`msk.PointCloud` rejects)."""
    V = np.asarray(V)
    _, first = np.unique(V, axis=0, return_index=True)
    kept = np.sort(first)
    return kept, len(V) - len(kept)


def vertices_cloud(mesh: Mesh, n_neighbors: int = 30) -> tuple[PointCloud, sp.csr_matrix, int]:
    """The mesh's vertices as a cloud (repeated positions dropped: the first kept), the selection
    matrix ``T`` (points x vertices) and the number of vertices dropped."""
    kept, dropped = distinct_points(mesh.V)
    if dropped:
        log.info("%s: %d vertices repeat an earlier vertex's position; dropped from the cloud",
                 mesh.name, dropped)
    cloud = PointCloud(mesh.V[kept], n_neighbors=n_neighbors, name=f"{mesh.name}-vertices")
    T = sp.csr_matrix((np.ones(len(kept)), (np.arange(len(kept)), kept)),
                      shape=(len(kept), mesh.n_vertices))
    return cloud, T, dropped


def sampled_cloud(mesh: Mesh, n: int, *, seed: int, n_neighbors: int = 30
                  ) -> tuple[PointCloud, sp.csr_matrix]:
    """``n`` points drawn on the surface of ``mesh`` (:func:`msk.sample_surface`, ``seed``) as a
    cloud, and ``T`` (points x vertices), each row the point's barycentric coordinates."""
    points, faces, bary = sample_surface(mesh, n, seed=seed)
    kept, dropped = distinct_points(points)
    if dropped:      # probability zero; kept honest all the same
        log.info("%s: %d sampled points repeat; dropped", mesh.name, dropped)
        points, faces, bary = points[kept], faces[kept], bary[kept]
    rows = np.repeat(np.arange(len(points)), 3)
    T = sp.csr_matrix((bary.ravel(), (rows, mesh.F[faces].ravel())),
                      shape=(len(points), mesh.n_vertices))
    return PointCloud(points, n_neighbors=n_neighbors, name=f"{mesh.name}-sampled{n}"), T


def nearest_point(points, x) -> int:
    """The index of the row of ``points`` nearest to ``x`` (the first of equals)."""
    return int(np.argmin(np.linalg.norm(np.asarray(points) - np.asarray(x), axis=1)))


def errors(cloud_values, reference, masses, peak: float | None = None) -> tuple[float, float]:
    """``(error_rms, error_max)`` of ``cloud_values`` against ``reference`` (both on the cloud's
    points): ``sqrt(sum m d^2 / sum m reference^2)`` and ``max |d| / peak`` (``peak`` default
    ``max |reference|``), ``d`` the difference and ``m`` the masses."""
    k = np.asarray(cloud_values, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    m = np.asarray(masses, dtype=np.float64)
    d = k - r
    peak = float(np.max(np.abs(r))) if peak is None else float(peak)
    return float(np.sqrt(m @ d**2 / (m @ r**2))), float(np.max(np.abs(d)) / peak)


def mean_spacing(points) -> float:
    """The mean distance from each point to its nearest other point."""
    distance, _ = cKDTree(points).query(points, k=2)
    return float(distance[:, 1].mean())


def noisy_points(points, sigma: float, *, seed: int) -> np.ndarray:
    """``points`` each moved along a random unit direction (uniform on the sphere) by
    ``N(0, h^2)``, ``h = sigma * mean_spacing(points)``."""
    rng = np.random.default_rng(seed)
    points = np.asarray(points, dtype=np.float64)
    directions = rng.standard_normal(points.shape)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    h = sigma * mean_spacing(points)
    return points + h * rng.standard_normal(len(points))[:, None] * directions


# ---- the kernels of one domain ---------------------------------------------------------------

def kernel_set(domain, y: int, scales, heat_t, *, solver: str = "auto", t_of=None) -> dict:
    """P_t and B_t at each of ``scales`` (t / t_max of ``domain``) and the heat kernel at each of
    ``heat_t`` on ``domain`` at ``y``: ``{(kind, scale or t): (values, t, seconds, solver)}``.

    ``t_of``, if given, maps ``(kind, scale)`` to the absolute budget to use instead of
    ``scale * t_max`` (the partial scans); seconds cover t_max and the solve."""
    out = {}
    for kind in KINDS:
        start = time.perf_counter()
        t_max = tmax(domain, y, kind)
        setup = time.perf_counter() - start
        for scale in scales:
            start = time.perf_counter()
            t = float(scale) * t_max if t_of is None else float(t_of(kind, scale))
            k = kernel(domain, y, kind, t=t, t_max=t_max, solver=solver)
            seconds = time.perf_counter() - start + setup
            setup = 0.0
            out[kind, float(scale)] = (k.values, t, seconds, k.solver)
            log.info("%s y=%d %s scale %g: %s, support %d, %.2f s", domain.name, y, kind,
                     k.t / t_max, k.solver, int(k.support.sum()), seconds)
    for t in heat_t:
        start = time.perf_counter()
        h = heat_kernel(domain, y, float(t))
        out["heat", float(t)] = (h.values, float(t), time.perf_counter() - start, h.method)
    return out


# ---- point clouds against meshes -------------------------------------------------------------

def clouds_of(mesh: Mesh, cfg: dict):
    """The clouds of ``mesh`` by the config: ``(label, cloud, T, note)`` for the vertices (if
    ``cfg["vertices"]``) and each of ``cfg["densities"]`` sampled points (seed ``cfg["seed"]``)."""
    k = cfg["n_neighbors"]
    if cfg["vertices"]:
        cloud, T, dropped = vertices_cloud(mesh, k)
        yield "vertices", cloud, T, (f"{dropped} repeated vertices dropped" if dropped else "")
    for n in cfg["densities"]:
        cloud, T = sampled_cloud(mesh, int(n), seed=cfg["seed"], n_neighbors=k)
        yield "sampled", cloud, T, ""


def mesh_table(mesh: Mesh, centres, cfg: dict, solver: str = "auto", budgets=("scale",)
               ) -> tuple[pd.DataFrame, tuple]:
    """Every cloud of ``mesh`` (:func:`clouds_of`) against the mesh at each centre (vertex ids).

    ``budgets``: "scale" (the cloud's kernels at ``t / t_max`` of the cloud, as the mesh's at its
    own), and/or "mesh t" (the cloud's P_t and B_t at the mesh kernel's absolute ``t``: local
    agreement apart from a difference of ``t_max``, which a cloud that closes the mesh's holes has).

    Returns the table (:data:`COLUMNS`, ``budget`` and ``note``: repeated vertices dropped, the
    centre's distance to the mesh vertex in mean spacings) and ``(references, kept)`` for the
    figure: the mesh's kernel sets by centre and ``{(label, points): (cloud, T, {centre: (point,
    kernel_set)})}`` (the "scale" budget's)."""
    rows, kept = [], {}
    references = {y: kernel_set(mesh, y, cfg["scales"], cfg["heat_t"], solver=solver) for y in centres}
    for label, cloud, T, note in clouds_of(mesh, cfg):
        spacing = mean_spacing(cloud.V)
        sets = {}
        for y in centres:
            c = nearest_point(cloud.V, mesh.V[y])
            away = np.linalg.norm(cloud.V[c] - mesh.V[y]) / spacing
            for budget in budgets:
                if budget == "scale":
                    found = kernel_set(cloud, c, cfg["scales"], cfg["heat_t"], solver=solver)
                    sets[y] = (c, found)
                elif budget == "mesh t":
                    found = kernel_set(cloud, c, cfg["scales"], [], solver=solver,
                                       t_of=lambda kind, scale, y=y: references[y][kind, float(scale)][1])
                else:
                    raise ValueError(f"unknown budget {budget!r}; choose 'scale' or 'mesh t'")
                for key, (values, t, seconds, used) in found.items():
                    reference = references[y][key][0]
                    rms, worst = errors(values, T @ reference, cloud.vertex_areas,
                                        peak=np.max(np.abs(reference)))
                    rows.append({"mesh": mesh.name, "cloud": label, "points": cloud.n_vertices,
                                 "kind": key[0], "scale": key[1] if key[0] != "heat" else np.nan,
                                 "t": t, "centre": y, "error_rms": rms, "error_max": worst,
                                 "seconds": seconds, "solver": used,
                                 "budget": budget if key[0] != "heat" else "",
                                 "note": "; ".join(x for x in (note, f"centre {away:.2f} spacings "
                                                               "from the vertex") if x)})
            log.info("%s %s %d points, centre %d: done", mesh.name, label, cloud.n_vertices, y)
        kept[label, cloud.n_vertices] = (cloud, T, sets)
    return pd.DataFrame(rows).reindex(columns=COLUMNS + ["budget", "note"]), (references, kept)


def noise_table(mesh: Mesh, y: int, cfg: dict, solver: str = "auto") -> pd.DataFrame:
    """Noise on a sampled cloud of ``mesh`` (``cfg["points"]`` points, seed ``cfg["seed"]``):
    for each of ``cfg["sigmas"]`` (fractions of the mean spacing) the noisy cloud's kernels at
    the centre point (nearest the mesh's vertex ``y``) against the clean cloud's at the same
    points; columns mesh, points, sigma, spacing, kind, scale, t, centre, error_rms, error_max,
    seconds, solver."""
    clean, _ = sampled_cloud(mesh, int(cfg["points"]), seed=cfg["seed"], n_neighbors=cfg["n_neighbors"])
    c = nearest_point(clean.V, mesh.V[y])
    reference = kernel_set(clean, c, cfg["scales"], cfg["heat_t"], solver=solver)
    spacing = mean_spacing(clean.V)
    rows = []
    for sigma in cfg["sigmas"]:
        points = noisy_points(clean.V, float(sigma), seed=cfg["seed"])
        cloud = PointCloud(points, n_neighbors=cfg["n_neighbors"], name=f"{clean.name}-noise{sigma:g}")
        for key, (values, t, seconds, used) in kernel_set(cloud, c, cfg["scales"], cfg["heat_t"],
                                                          solver=solver).items():
            rms, worst = errors(values, reference[key][0], clean.vertex_areas)
            rows.append({"mesh": mesh.name, "points": cloud.n_vertices, "sigma": float(sigma),
                         "spacing": spacing, "kind": key[0],
                         "scale": key[1] if key[0] != "heat" else np.nan, "t": t, "centre": y,
                         "error_rms": rms, "error_max": worst, "seconds": seconds, "solver": used})
        log.info("noise %g done", sigma)
    return pd.DataFrame(rows)


def verdict(table: pd.DataFrame) -> Found:
    """"The kernels on point clouds converge to the mesh kernels as density grows."

    On the sampled clouds of each mesh, centre, kind and scale (P_t, B_t; heat aside, a check on
    the Laplacian alone), the error_rms against the number of points:

    - holds ("reproduced") if it falls with density (the densest cloud's error below the sparsest
      one's, for every such series) and the densest cloud is within 5 % RMS for P_t and 10 % for
      B_t in every series (B_t oscillates and is negative away from y, so the same absolute error
      is a larger relative one; thresholds set in the issue before the run, from the 1.8 % / 3.5 %
      measured on 4K random points of the unit sphere against its 10K icosphere);
    - partly ("reproduced with a difference") if it falls in every series but some densest cloud
      is above its threshold;
    - does not hold ("not reproduced") if some series does not fall.

    Only the "scale" budget counts (the kernels as defined on each domain); the "mesh t" rows,
    added after the first run showed the bunny10k cloud's t_max of B_t 38 % above the mesh's (the
    cloud closes the mesh's holes), are a diagnosis, not part of the test.

    "Falls" compares the ends of each series, not every step: sampled clouds of neighbouring sizes
    are independent draws, so one step may rise a little by chance.
    """
    rows = table[(table.cloud == "sampled") & table.kind.isin(KINDS) & (table.budget == "scale")]
    if rows.empty:
        return ("not measured", "no sampled clouds", "point_clouds.md")
    limit = {"prebiharmonic": 0.05, "biharmonic": 0.10}
    falls, within, worst = True, True, {}
    for (_, _, kind, _), series in rows.groupby(["mesh", "centre", "kind", "scale"]):
        series = series.sort_values("points")
        first, last = series.error_rms.iloc[0], series.error_rms.iloc[-1]
        if len(series) > 1 and not last < first:
            falls = False
        within &= bool(last <= limit[kind])
        worst[kind] = max(worst.get(kind, 0.0), float(last))
    densest = int(rows.points.max())
    measured = (f"densest clouds ({densest:,} points at most): worst RMS error P_t "
                f"{100 * worst.get('prebiharmonic', np.nan):.2g} %, B_t "
                f"{100 * worst.get('biharmonic', np.nan):.2g} %; error "
                + ("falls with density in every series" if falls else "does not fall in every series"))
    verdict_ = ("reproduced" if falls and within else
                "reproduced with a difference" if falls else "not reproduced")
    return (verdict_, measured, "point_clouds.md")


# ---- the figure ------------------------------------------------------------------------------

def visible(C, spacing: float) -> np.ndarray:
    """Mask of the points of ``C`` (camera coordinates, z towards the viewer) not hidden: in each
    screen cell of ``2 spacing``, the points within ``2 spacing`` of the nearest one's depth."""
    cells = np.floor(C[:, :2] / (2 * spacing)).astype(np.int64)
    _, cell = np.unique(cells, axis=0, return_inverse=True)
    cell = cell.ravel()
    front = np.full(cell.max() + 1, -np.inf)
    np.maximum.at(front, cell, C[:, 2])
    return C[:, 2] >= front[cell] - 2 * spacing


def scatter_panel(ax, C, values, centre=None, *, size: float = 2.0) -> None:
    """``values`` on the points ``C`` (camera coordinates: x right, y up, z towards the viewer) as
    a scatter on the screen plane in the paper's legend (divided by max |values|), hidden points
    left out (:func:`visible`), far ones drawn first; ``centre`` (3,) a black dot."""
    from msk.colormap import paper_colors

    colours = paper_colors(values)
    shown = np.flatnonzero(visible(C, mean_spacing(C)))
    order = shown[np.argsort(C[shown, 2])]
    ax.scatter(C[order, 0], C[order, 1], c=colours[order], s=size, linewidths=0)
    if centre is not None:
        ax.scatter([centre[0]], [centre[1]], c="k", s=12)
    ax.set_aspect("equal")
    ax.set_axis_off()


def figure(mesh: Mesh, references: dict, kept: dict, table: pd.DataFrame, cfg: dict, size: int):
    """The kernels of one centre (the first) at ``cfg["figure_scale"]`` on the mesh (rendered) and
    on the clouds of ``cfg["figure_points"]`` (camera-plane scatter, points sorted by depth), one
    row per kind, and a last column: error_rms against points (log-log) per kind and scale, one
    panel per mesh of ``table`` (its first centre, the "scale" budget)."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullLocator

    from msk.render import render, view_matrix
    from msk.repro.drawing import LETTER, view_of

    view = view_of(mesh.name)
    R = view_matrix(view.get("view", (10, -60)), view.get("up", "z"))
    y = next(iter(references))
    scale = float(cfg["figure_scale"])
    shown = [key for key in kept if key[1] in cfg["figure_points"] or
             (key[0] == "vertices" and "vertices" in cfg["figure_points"])]
    ncols = 1 + len(shown) + 1
    fig = Figure(figsize=(2.6 * ncols, 5.4))
    axes = fig.subplots(2, ncols, squeeze=False)
    for row, kind in enumerate(KINDS):
        image = render(mesh, references[y][kind, scale][0], size=(size, size), markers=[y], **view)
        axes[row, 0].imshow(image)
        axes[row, 0].set_axis_off()
        axes[row, 0].set_title(f"mesh ({mesh.n_vertices:,} v): {LETTER[kind]}, t = {scale:g} t_max",
                               fontsize=8)
        for col, key in enumerate(shown, start=1):
            cloud, _, sets = kept[key]
            c, found = sets[y]
            C = cloud.V @ R.T
            scatter_panel(axes[row, col], C, found[kind, scale][0], C[c],
                          size=max(0.3, 2.0 * 4000 / cloud.n_vertices))
            axes[row, col].set_title(f"{key[0]} ({cloud.n_vertices:,} points): {LETTER[kind]}",
                                     fontsize=8)
    gs = axes[0, -1].get_gridspec()
    for ax in axes[:, -1]:
        ax.remove()
    meshes = list(dict.fromkeys(table.mesh))
    inner = gs[:, -1].subgridspec(len(meshes), 1, hspace=0.5)
    for i, name in enumerate(meshes):
        ax = fig.add_subplot(inner[i])
        rows = table[(table.mesh == name) & (table.cloud == "sampled") & (table.budget == "scale")]
        y_first = rows.centre.iloc[0]
        for (kind, s), series in rows[(rows.centre == y_first)].groupby(["kind", "scale"]):
            series = series.sort_values("points")
            ax.loglog(series.points, series.error_rms, "o-" if kind == "prebiharmonic" else "s--",
                      label=f"{LETTER[kind]}, {s:g} t_max", ms=3)
        ticks = sorted(rows.points.unique())
        ax.set_xticks(ticks, [f"{n / 1000:g}K" for n in ticks])
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xlabel("points", fontsize=7)
        ax.set_ylabel("relative RMS error", fontsize=7)
        ax.tick_params(which="both", labelsize=6)
        ax.set_title(f"{name} (centre {y_first}): sampled clouds vs mesh", fontsize=7)
        ax.grid(True, which="both", lw=0.3)
        if i == 0:
            ax.legend(fontsize=5)
    fig.tight_layout()
    return fig


# ---- partial scans ---------------------------------------------------------------------------

PARTIAL_COLUMNS = ["name", "mesh", "points", "kept", "kind", "scale", "t", "centre",
                   "centre_to_plane", "support_outside", "error_rms", "error_max", "error_rms_far",
                   "seconds", "solver"]


def side(points, normal, offset: float, keep: str) -> np.ndarray:
    """Boolean mask of the points on the ``keep`` side ("positive": ``normal . x >= offset``,
    "negative": ``<=``) of the plane."""
    s = np.asarray(points) @ np.asarray(normal, dtype=np.float64) - float(offset)
    if keep not in ("positive", "negative"):
        raise ValueError(f"keep must be 'positive' or 'negative', got {keep!r}")
    return s >= 0 if keep == "positive" else s <= 0


def partial_table(mesh: Mesh, y: int, cut: dict, cfg: dict, solver: str = "auto") -> pd.DataFrame:
    """A sampled cloud of ``mesh`` (``cfg["points"]``, seed ``cfg["seed"]``) cut by the plane of
    ``cut`` (``normal``, ``offset``, ``keep``): the part's kernels at the point nearest vertex
    ``y`` against the whole cloud's on the kept points, at the whole cloud's budgets
    ``t = scale * t_max`` for each of ``cfg["scales"]``.

    Columns (:data:`PARTIAL_COLUMNS`): centre_to_plane (distance in mean spacings),
    support_outside (the fraction of the whole kernel's support mass, ``|K| > SUPPORT_TOL``, on
    the dropped side: 0 when the support lies inside the part), error_rms and error_max as in
    :func:`errors` (weights: the part's masses), error_rms_far (the same on the kept points more
    than ``cfg["near_cut"]`` spacings from the plane)."""
    whole, _ = sampled_cloud(mesh, int(cfg["points"]), seed=cfg["seed"], n_neighbors=cfg["n_neighbors"])
    keep = side(whole.V, cut["normal"], cut["offset"], cut["keep"])
    kept = np.flatnonzero(keep)
    part = PointCloud(whole.V[kept], n_neighbors=cfg["n_neighbors"], name=f"{whole.name}-{cut['name']}")
    c = nearest_point(whole.V, mesh.V[y])
    if not keep[c]:
        raise ValueError(f"{cut['name']}: the centre (point {c}) is on the dropped side of the plane")
    c_part = int(np.searchsorted(kept, c))
    spacing = mean_spacing(whole.V)
    normal = np.asarray(cut["normal"], dtype=np.float64)
    distance = np.abs(whole.V @ normal - cut["offset"]) / np.linalg.norm(normal) / spacing
    far = distance[kept] > cfg["near_cut"]
    reference = kernel_set(whole, c, cfg["scales"], [], solver=solver)
    found = kernel_set(part, c_part, cfg["scales"], [], solver=solver,
                       t_of=lambda kind, scale: reference[kind, float(scale)][1])
    rows = []
    for key, (values, t, seconds, used) in found.items():
        whole_values = reference[key][0]
        support = np.abs(whole_values) > SUPPORT_TOL
        w = whole.vertex_areas
        rms, worst = errors(values, whole_values[kept], part.vertex_areas)
        rms_far, _ = errors(values[far], whole_values[kept][far], part.vertex_areas[far])
        rows.append({"name": cut["name"], "mesh": mesh.name, "points": whole.n_vertices,
                     "kept": part.n_vertices, "kind": key[0], "scale": key[1], "t": t, "centre": y,
                     "centre_to_plane": float(distance[c]),
                     "support_outside": float(w[support & ~keep].sum() / w[support].sum()),
                     "error_rms": rms, "error_max": worst, "error_rms_far": rms_far,
                     "seconds": seconds, "solver": used})
        log.info("%s", rows[-1])
    return pd.DataFrame(rows).reindex(columns=PARTIAL_COLUMNS)


def partial_verdict(table: pd.DataFrame) -> Found:
    """"A kernel whose support lies inside the kept part of a cut cloud equals the whole cloud's
    kernel" (C5, the partial model, without a mesh).

    Rows whose whole-cloud kernel has no support on the dropped side (``support_outside == 0``)
    are "inside", the others "reaching". Away from the cut the kept points keep their
    neighbourhoods, so an inside kernel should agree with the whole cloud's up to how far the
    changed neighbourhoods at the cut reach into its support; 5 % RMS is the robustness
    experiments' threshold for "the same kernel" (:data:`msk.repro.report.NEAR`). The reaching
    kernels are reported (the paper claims nothing of them):

    - holds ("reproduced"): every inside row within 5 % RMS;
    - partly ("reproduced with a difference"): every inside row within 10 %, some above 5 %;
    - does not hold ("not reproduced"): some inside row above 10 %;
    - "inconclusive": no kernel of the table lies inside the part.
    """
    if table.empty:
        return ("not measured", "no partial scans", "point_clouds_partial.md")
    inside = table[table.support_outside == 0]
    reaching = table[table.support_outside > 0]
    worst_inside = float(inside.error_rms.max()) if len(inside) else np.nan
    measured = (f"{len(inside)} kernels inside the part: worst RMS difference "
                f"{100 * worst_inside:.2g} % of the whole cloud's"
                + (f"; {len(reaching)} reaching the cut differ by {100 * reaching.error_rms.min():.2g} "
                   f"to {100 * reaching.error_rms.max():.2g} %" if len(reaching) else ""))
    if inside.empty:
        return ("inconclusive", measured, "point_clouds_partial.md")
    if worst_inside <= 0.05:
        return ("reproduced", measured, "point_clouds_partial.md")
    if worst_inside <= 0.10:
        return ("reproduced with a difference", measured, "point_clouds_partial.md")
    return ("not reproduced", measured, "point_clouds_partial.md")


# ---- the rules' entry points -----------------------------------------------------------------

def _markdown(table: pd.DataFrame, path) -> None:
    """``table`` as the report's Markdown (:func:`msk.repro.workflow.pipe_table`), NaN as blank."""
    from pathlib import Path

    from msk.io import atomic_path
    from msk.repro.workflow import pipe_table

    with atomic_path(path) as tmp:
        Path(tmp).write_text(pipe_table(table.astype(object).where(table.notna(), ""), ".3g") + "\n")


def point_clouds_main(snakemake) -> None:
    """Rule ``point_clouds``: params cfg (the config's ``point_clouds``), solver, size; outputs
    csv, md, noise_csv, noise_md, figure."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    solver = snakemake.params.solver
    tables, figure_data = [], None
    for entry in cfg["meshes"]:
        mesh = msk.load_mesh(entry["mesh"])
        table, data = mesh_table(mesh, entry["centres"], cfg | entry, solver, entry["budgets"])
        tables.append(table)
        if figure_data is None:
            figure_data = (mesh, *data)
    table = pd.concat(tables, ignore_index=True)
    write_table(table, snakemake.output.csv)
    _markdown(table, snakemake.output.md)
    noise_cfg = cfg["noise"] | {k: cfg[k] for k in ("scales", "heat_t", "n_neighbors", "seed")
                                 if k not in cfg["noise"]}
    noise = noise_table(msk.load_mesh(noise_cfg["mesh"]), noise_cfg["centre"], noise_cfg, solver)
    write_table(noise, snakemake.output.noise_csv)
    _markdown(noise, snakemake.output.noise_md)
    mesh, references, kept = figure_data
    save_figure(figure(mesh, references, kept, table, cfg, snakemake.params.size), snakemake.output.figure)
    log.info("verdict: %s", verdict(table))


def point_clouds_partial_main(snakemake) -> None:
    """Rule ``point_clouds_partial``: params cfg (the config's ``point_clouds.partial`` with the
    key's n_neighbors and seed), solver; outputs csv, md."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    tables = [partial_table(msk.load_mesh(cut["mesh"]), cut["centre"], cut, cfg, snakemake.params.solver)
              for cut in cfg["cuts"]]
    table = pd.concat(tables, ignore_index=True)
    write_table(table, snakemake.output.csv)
    _markdown(table, snakemake.output.md)
    log.info("verdict: %s", partial_verdict(table))

