"""Table 1 of the paper (claim C11): every method timed on one mesh (rule ``table1_time``), and the
table gathered from those timings beside the paper's, with log-log slopes and a plot (rule
``table1_gather``).

Timing one mesh (:func:`time_mesh`): the mesh is one shape brought to about ``n`` vertices
(:func:`msk.repro.timing.resized`): the shape itself or its midpoint subdivision where that is
within 1 % of ``n``, else its isotropic remeshing (well-shaped triangles at every size, so the
series varies the size, not the shape). On it, for t = t_max/4 ... t_max/256, P_t and B_t by each
of :data:`SOLVERS` (``auto``; ``clarabel`` and ``cvxpy:CLARABEL``, the whole-mesh QP), and the heat
kernel of the unit-area mesh at t = 1/4 ... 1/256 by the matrix exponential and by the spectral
sum. The Laplacian, the areas and the adjacency are built before any timing (the paper does not
time the Laplacian either); t_max of B_t is computed once per centre and timed on its own (method
``tmax``).

Every call runs in a forked child of this process (:func:`msk.repro.timing.timed_call`), timed
inside it, and is killed at the cap (``cap_seconds``): it is then recorded with status ``over cap``
like the paper's ">600"; the calls that would cost about as much or more are not run (status
``skipped``): the same method at the other centres of that scale, the heat kernel by expm at larger
t and by the spectral sum at smaller t, and a kernel method's other scales once two in a row were
over the cap (:func:`skips_rest`). The whole-mesh solvers run at
``whole_mesh_scales`` and ``slow_centres`` centres, the heat kernel at ``slow_centres`` centres,
``auto`` at all ``centres``. Fast calls (under ``repeat_below_seconds``) are repeated ``repeats``
times.

Gathering (:func:`gather`): ``table1.csv`` (tidy: one row per timed call), ``table1.md`` (the
paper's layout: one row per mesh, for each t the median seconds of each method and the paper's
figure beside them; then the speed-up of ``auto`` over the whole-mesh QP), ``table1_slopes.csv`` /
``.md`` (least-squares slope of log seconds against log |V| over the first shape's meshes, ours
and the paper's; per method and scale, of the maximum over the scales, and pooled over kinds and
scales) and the plot ``table1_loglog.png``. Claim C11 is judged by :func:`pooled_interval`, a bootstrap
interval of the pooled slope over the meshes and the centres of each cell.
"""

from __future__ import annotations

import logging
import statistics
import time
from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk.io import atomic_path
from msk.kernel import kernel, tmax, tmin
from msk.repro.timing import resized, timed_call
from msk.repro.workflow import pipe_table, save_figure, start_log, write_table
from msk.spectral import heat_kernel

log = logging.getLogger(__name__)

SOLVERS = ["auto", "clarabel", "cvxpy:CLARABEL"]    # the kernel solvers timed (auto: msk's local)
WHOLE_MESH = ["clarabel", "cvxpy:CLARABEL"]         # the whole-mesh QP (the paper's method)


def kernel_call(mesh, y, kind, scale, solver, t_max):
    """A call (for :func:`msk.repro.timing.timed_call`) of the kernel of ``kind`` at ``y``, ``scale``."""
    def fn():
        k = kernel(mesh, y, kind, scale=scale, solver=solver, t_max=t_max)
        return {"used": k.solver, "attempts": max(1, len(k.attempts)),
                "support_vertices": int(k.support.sum()), "kkt_worst": k.certificate.worst}
    return fn


def heat_call(mesh, y, t, method):
    """A call of the heat kernel at ``y`` for time ``t`` (on the unit-area mesh) by ``method``."""
    def fn():
        h = heat_kernel(mesh, y, t, method=method)
        return {"used": method, "n_eigenpairs": h.n_eigenpairs}
    return fn


def time_mesh(shape: str, target: int, cfg: dict, laplacian: str = "cotan") -> pd.DataFrame:
    """Every Table 1 method on ``shape`` brought to about ``target`` vertices, in this process.

    Parameters
    ----------
    shape : name for :func:`msk.load_mesh`
    target : number of vertices asked
    cfg : the config's ``table1`` (seed, centres, slow_centres, scales, whole_mesh_scales, heat_t,
        cap_seconds, repeats, repeat_below_seconds)
    laplacian : the Laplacian kind of the mesh (see :class:`msk.Mesh`)

    Returns
    -------
    DataFrame, one row per call (and per repeat): the mesh (shape, target_vertices, mesh, vertices,
    stiffness), family (B, P, heat), method, scale (of t_max, or heat t), centre, repeat, seconds
    (wall), status (ok, over cap, skipped, failed) and what the call reported (cpu_seconds, used,
    ...)
    """
    mesh = resized(msk.load_mesh(shape, laplacian=laplacian), target)
    mesh.laplacian, mesh.vertex_areas, mesh.adjacency, mesh.edges  # noqa: B018  (built before timing)
    n = mesh.n_vertices
    centres = [int(c) for c in np.random.default_rng(cfg["seed"]).choice(n, cfg["centres"], replace=False)]
    slow_centres = centres[:cfg["slow_centres"]]
    cap, repeats, fast = cfg["cap_seconds"], cfg["repeats"], cfg["repeat_below_seconds"]
    log.info("%s (asked %d): %d vertices; centres %s; cap %g s", mesh.name, target, n, centres, cap)
    # the stiffness bounds ||W^-1 L|| on the unit-area mesh within a factor 2: the matrix
    # exponential's cost grows with t times it (badly shaped triangles make it large)
    stiffness = mesh.quality.stiffness
    common = {"shape": shape, "target_vertices": target, "mesh": mesh.name, "vertices": n,
              "stiffness": stiffness}
    rows = []
    t_max = {}
    for y in centres:
        start = time.perf_counter()
        t_max[y] = tmax(mesh, y, "biharmonic")
        rows.append(common | {"family": "B", "method": "tmax", "scale": np.nan, "centre": y, "repeat": 0,
                              "seconds": time.perf_counter() - start, "status": "ok"})
    # warm, untimed: every solver once on a small mesh (imports, first-call set-up), then what the
    # first kernel call builds and caches on this mesh, so that every timed child starts alike
    small = msk.load_mesh("patch")
    for kind in ("prebiharmonic", "biharmonic"):
        for solver in SOLVERS:
            kernel(small, small.n_vertices // 2, kind, scale=0.05, solver=solver)
        top = t_max[centres[0]] if kind == "biharmonic" else mesh.area
        kernel(mesh, centres[0], kind, t=max(min(cfg["scales"]) * top, 1.01 * tmin(mesh, centres[0], kind)),
               t_max=top)
    for method in ("expm", "spectral"):
        heat_kernel(small, small.n_vertices // 2, 0.01, method=method)

    def run(family, method, label, order, make, monotone=False):
        """Time ``make(y, scale)`` for each scale in ``order`` at the centres of ``method``; after a
        call over the cap the other centres of its scale are skipped, and the later scales as
        :func:`skips_rest` says (``monotone``: the time grows along ``order``)."""
        ys = centres if method == "auto" else slow_centres
        over_at = []
        for scale in order:
            over, skip = False, skips_rest(over_at, monotone)
            for y in ys:
                base = common | {"family": family, "method": method, "scale": scale, "centre": y}
                if over or skip:
                    rows.append(base | {"repeat": 0, "seconds": np.nan, "status": "skipped"})
                    continue
                for r in range(repeats):
                    seconds, info = timed_call(make(y, scale), cap)
                    if info is not None and "error" in info:
                        rows.append(base | info | {"repeat": r, "seconds": np.nan, "status": "failed"})
                        log.warning("%s %s %s scale %g y %d failed: %s", mesh.name, label, method, scale,
                                    y, info["error"])
                        break
                    if seconds is None:
                        over = True
                        rows.append(base | {"repeat": r, "seconds": np.nan, "status": "over cap"})
                        break
                    rows.append(base | info | {"repeat": r, "seconds": seconds, "status": "ok"})
                    log.info("%s %s %s scale %g y %d: %.3f s", mesh.name, label, method, scale, y, seconds)
                    if seconds >= fast:
                        break
                if over:
                    log.info("%s %s %s scale %g: over the cap of %g s", mesh.name, label, method, scale,
                             cap)
            over_at.append(over)

    scales = sorted(cfg["scales"])
    for kind, family in (("biharmonic", "B"), ("prebiharmonic", "P")):
        for solver in SOLVERS:
            run(family, solver, kind, scales if solver == "auto" else sorted(cfg["whole_mesh_scales"]),
                lambda y, s, kind=kind, solver=solver: kernel_call(
                    mesh, y, kind, s, solver, t_max[y] if kind == "biharmonic" else None))
    heat_ts = sorted(cfg["heat_t"])
    run("heat", "expm", "heat", heat_ts, lambda y, t: heat_call(mesh, y, t, "expm"),  # slower as t grows
        monotone=True)
    run("heat", "spectral", "heat", heat_ts[::-1],                                    # as t shrinks
        lambda y, t: heat_call(mesh, y, t, "spectral"), monotone=True)
    return pd.DataFrame(rows)


def skips_rest(over_at: list[bool], monotone: bool) -> bool:
    """Whether a method's next scale is skipped, given which of its scales tried so far (in order)
    went over the cap: after one if its time grows along the order (``monotone``: heat by expm as
    t grows, by the spectrum as t shrinks), else after two in a row. A kernel's time need not grow
    with its scale: Clarabel's iterations on the whole mesh vary with it, and ``auto`` goes from
    local solves to the whole mesh, then to the closed form at t_max."""
    last = 1 if monotone else 2
    return len(over_at) >= last and all(over_at[-last:])


def time_main(snakemake) -> None:
    """Rule ``table1_time``: wildcards shape, n; params cfg (the config's ``table1``), laplacian;
    output[0] CSV."""
    start_log(snakemake)
    write_table(time_mesh(snakemake.wildcards.shape, int(snakemake.wildcards.n), snakemake.params.cfg,
                          snakemake.params.laplacian), snakemake.output[0])


# The paper's Table 1 (seconds; MATLAB + MOSEK, 3.06 GHz Intel T9900 laptop, single thread).
# Columns t_max/4, /16, /64, /256 (kernels) and t = 1/4 ... 1/256 on unit area (heat); None: ">600"
# (">1200" on the last row). Its last two rows are other models (TOSCA cat0, michael0).
PAPER_VERTICES = [2000, 4300, 8000, 16000, 27900, 52600]
PAPER = {
    "B": [[0.47, 0.42, 0.41, 0.36], [0.94, 0.97, 1.00, 0.92], [2.08, 2.01, 1.65, 1.92],
          [5.16, 5.66, 7.35, 6.30], [8.74, 14.52, 9.75, 8.86], [28.91, 26.41, 25.10, 22.78]],
    "P": [[0.31, 0.31, 0.31, 0.27], [0.56, 0.61, 0.59, 0.51], [1.09, 1.33, 1.23, 1.06],
          [3.20, 3.60, 4.21, 3.28], [5.12, 5.72, 6.33, 6.45], [12.84, 14.10, 17.58, 15.83]],
    "expm": [[3.01, 0.91, 0.33, 0.12], [29.94, 7.56, 2.52, 0.83], [151.81, 49.42, 15.66, 4.83],
             [206.63, 65.08, 21.34, 6.40], [None, None, None, 599.08], [None, None, None, None]],
    "spectral": [[0.07, 0.11, 0.40, 9.29], [0.16, 0.18, 0.98, 17.25], [0.33, 0.41, 3.32, 38.67],
                 [0.70, 0.71, 5.11, 46.93], [1.60, 1.60, 11.30, 107.03], [0.17, 0.17, 0.74, 14.78]],
}
PAPER_CAP = [None, None, None, None, 600, 1200]
PAPER_SCALES = [1 / 4, 1 / 16, 1 / 64, 1 / 256]
FAMILIES = [("B", SOLVERS, "B"), ("P", SOLVERS, "P"),
            ("heat", ["expm"], "expm"), ("heat", ["spectral"], "spectral")]
SHORT = {"auto": "auto", "clarabel": "clarabel", "cvxpy:CLARABEL": "cvxpy", "expm": "expm",
         "spectral": "spectral"}


def fraction(scale: float) -> str:
    """``scale`` (of t_max, or heat t) as the paper writes it: 0.25 -> "1/4"."""
    return f"1/{round(1 / scale)}"


CELL = ["shape", "target_vertices", "mesh", "vertices", "family", "method", "scale"]


def per_centre(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (cell, centre) of the finished calls of ``table`` (table1.csv, ``tmax`` rows
    left out): the median over the centre's repeats of its CPU seconds (``cpu_seconds``) and
    wall seconds (``seconds``). A cell's median is over these, so that a centre fast enough to be
    repeated weighs as much as one timed once."""
    timed = table[(table.method != "tmax") & table.cpu_seconds.notna()]
    return timed.groupby(CELL + ["centre"])[["cpu_seconds", "seconds"]].median().reset_index()


def cells(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (shape, mesh, family, method, scale): the median over centres of each centre's
    median CPU seconds of its finished calls (:func:`per_centre`; and wall seconds), the calls
    finished, and whether any call was over the cap (or skipped after one)."""
    timed = table[table.method != "tmax"]
    status = timed.groupby(CELL).agg(
        calls=("cpu_seconds", "count"),
        capped=("status", lambda s: bool(s.isin(["over cap", "skipped"]).any())),
        failed=("status", lambda s: int((s == "failed").sum())))
    medians = per_centre(table).groupby(CELL).agg(median_seconds=("cpu_seconds", "median"),
                                                  median_wall_seconds=("seconds", "median"))
    return status.join(medians).reset_index()[CELL + ["median_seconds", "median_wall_seconds",
                                                      "calls", "capped", "failed"]]


def paper_row(vertices: int) -> int | None:
    """Index of the paper's row of about ``vertices`` vertices (within 10 %), else None."""
    i = int(np.argmin([abs(v - vertices) for v in PAPER_VERTICES]))
    return i if abs(PAPER_VERTICES[i] - vertices) <= 0.1 * PAPER_VERTICES[i] else None


def paper_value(key: str, row: int | None, j: int) -> str:
    """The paper's seconds of ``key`` (B, P, expm, spectral) at ``row`` and scale index ``j``, as text
    (">600" over its cap, "" for no row)."""
    if row is None:
        return ""
    value = PAPER[key][row][j]
    return f">{PAPER_CAP[row]}" if value is None else f"{value:.3g}"


def meshes_in_order(cell: pd.DataFrame) -> pd.DataFrame:
    """The meshes (shape, mesh, vertices) of ``cell``: the shapes as they come, each by size."""
    meshes = cell[["shape", "mesh", "vertices"]].drop_duplicates()
    order = {shape: i for i, shape in enumerate(cell["shape"].unique())}
    meshes = meshes.assign(order=meshes["shape"].map(order)).sort_values(["order", "vertices"])
    return meshes


def lookup(index: pd.DataFrame, key: tuple):
    """The row of ``index`` at ``key`` (mesh, family, method, scale), or None."""
    return index.loc[key] if key in index.index else None


def markdown(cell: pd.DataFrame, cap: float) -> str:
    """The paper's layout, one section per column group; our medians beside the paper's."""
    index = cell.set_index(["mesh", "family", "method", "scale"])
    out = []
    for family, methods, key in FAMILIES:
        title = {"B": "Multiscale biharmonic B_t", "P": "Multiscale pre-biharmonic P_t",
                 "expm": "Heat, matrix exponential", "spectral": "Heat, spectral sum"}[key]
        scales = "t = t_max/4 ... t_max/256" if family != "heat" else "t = 1/4 ... 1/256 on unit area"
        rows = []
        for m in meshes_in_order(cell).itertuples():
            row = {"mesh": m.mesh, "|V|": m.vertices}
            p = paper_row(m.vertices)
            for j, scale in enumerate(PAPER_SCALES):
                for method in methods:
                    found = lookup(index, (m.mesh, family, method, scale))
                    if found is None:
                        text = "-"
                    elif found.capped:
                        text = f">{cap:g}"
                    elif found.failed and not found.calls:
                        text = "failed"
                    else:
                        text = f"{found.median_seconds:.3g}"
                    row[f"{fraction(scale)} {SHORT[method]}"] = text
                row[f"{fraction(scale)} paper"] = paper_value(key, p, j)
            rows.append(row)
        out += [f"### {title} ({scales}), seconds", "", pipe_table(pd.DataFrame(rows)), ""]
    return "\n".join(out)


def speedups(cell: pd.DataFrame, cap: float) -> str:
    """Median whole-mesh Clarabel time over median ``auto`` time, per mesh, kind and scale (a
    lower bound ``>=`` where Clarabel was over the cap, counted as the cap)."""
    index = cell.set_index(["mesh", "family", "method", "scale"])
    rows = []
    for m in meshes_in_order(cell).itertuples():
        row = {"mesh": m.mesh, "|V|": m.vertices}
        for family in ("B", "P"):
            for scale in PAPER_SCALES:
                auto = lookup(index, (m.mesh, family, "auto", scale))
                whole = lookup(index, (m.mesh, family, "clarabel", scale))
                text = "-"
                if auto is not None and whole is not None and not auto.capped and auto.calls:
                    seconds = cap if whole.capped else whole.median_seconds
                    text = f"{'>=' if whole.capped else ''}{seconds / auto.median_seconds:.3g}"
                row[f"{family} {fraction(scale)}"] = text
        rows.append(row)
    return ("### Speed-up of `auto` over whole-mesh Clarabel (ratio of the medians)\n\n"
            + pipe_table(pd.DataFrame(rows)) + "\n")


def fit(x, y) -> float:
    """Least-squares slope of log ``y`` against log ``x`` (arrays of one length, positive)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def slopes(cell: pd.DataFrame, shape: str) -> pd.DataFrame:
    """Log-log slopes over ``shape``'s meshes: per method and scale, and of the maximum over the
    scales (the paper's statement: 'the maximum time over t is about linear in the mesh size')."""
    mine = cell[(cell["shape"] == shape) & ~cell.capped & (cell.calls > 0)]
    rows = []
    for (family, method), part in mine.groupby(["family", "method"]):
        key = family if family != "heat" else method
        for scale, one in list(part.groupby("scale")) + [("max", None)]:
            if one is None:     # maximum over the scales, on meshes where every scale finished
                wide = part.pivot_table(index="vertices", columns="scale", values="median_seconds")
                wide = wide.dropna()
                xs, ys = wide.index.to_numpy(float), wide.max(axis=1).to_numpy()
                j_paper = list(range(4))
            else:
                xs, ys = one.vertices.to_numpy(float), one.median_seconds.to_numpy()
                j_paper = [PAPER_SCALES.index(scale)] if scale in PAPER_SCALES else []
            paper_x, paper_y = [], []
            for i, v in enumerate(PAPER_VERTICES):
                values = [PAPER[key][i][j] for j in j_paper]
                if j_paper and all(value is not None for value in values):
                    paper_x.append(v)
                    paper_y.append(max(values))
            rows.append({"shape": shape, "family": family, "method": method,
                         "scale": scale if scale == "max" else fraction(scale),
                         "meshes": len(xs), "smallest_vertices": int(xs.min()) if len(xs) else None,
                         "largest_vertices": int(xs.max()) if len(xs) else None,
                         "slope": fit(xs, ys) if len(xs) >= 3 else np.nan,
                         "paper_slope": fit(paper_x, paper_y) if len(paper_x) >= 3 else np.nan,
                         "paper_meshes": len(paper_x)})
    return pd.DataFrame(rows)


def within_slope(groups) -> float:
    """Common slope of log y on log x over groups of (x, y), each group its own intercept."""
    num = den = 0.0
    for x, y in groups:
        lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
        num += ((lx - lx.mean()) * (ly - ly.mean())).sum()
        den += ((lx - lx.mean()) ** 2).sum()
    return num / den if den > 0 else np.nan


def pooled(cell: pd.DataFrame, shape: str) -> pd.DataFrame:
    """One slope per solver group over every kind and scale of ``shape`` (each series its own
    intercept): steadier than one series on a noisy machine. The paper's: B and P, every t."""
    mine = cell[(cell["shape"] == shape) & ~cell.capped & (cell.calls > 0) & (cell.family != "heat")]
    paper = within_slope([(PAPER_VERTICES, [PAPER[f][i][j] for i in range(len(PAPER_VERTICES))])
                          for f in ("B", "P") for j in range(4)])
    rows = []
    for name, methods in (("whole-mesh QP", WHOLE_MESH), ("auto", ["auto"])):
        part = mine[mine.method.isin(methods)]
        groups = [(g.vertices, g.median_seconds) for _, g in part.groupby(["family", "method", "scale"])
                  if len(g) >= 2]
        rows.append({"shape": shape, "family": "B and P", "method": name, "scale": "pooled",
                     "meshes": part.vertices.nunique(),
                     "smallest_vertices": int(part.vertices.min()) if len(part) else None,
                     "largest_vertices": int(part.vertices.max()) if len(part) else None,
                     "slope": within_slope(groups) if part.vertices.nunique() >= 3 else np.nan,
                     "paper_slope": paper, "paper_meshes": len(PAPER_VERTICES)})
    return pd.DataFrame(rows)


def pooled_interval(table: pd.DataFrame, shape: str, methods, *, level: float = 0.95,
                    draws: int = 2000, seed: int = 0) -> tuple[float, float]:
    """Bootstrap interval of :func:`pooled`'s slope of ``methods`` (B and P, every scale) over
    ``shape``'s meshes, from the timed calls ``table`` (table1.csv).

    Each draw takes the meshes with replacement (a mesh's calls share its shape and the machine's
    load while it was timed: the mesh is what varies between runs) and, in each of its cells, the
    centres' medians (:func:`per_centre`) with replacement, their median; its slope is
    :func:`within_slope` over the series. Draws of one distinct mesh have no slope and are left
    out. Returns the central ``level`` of the draws' slopes; NaN with fewer than 3 meshes.
    """
    cell = cells(table)
    keep = cell[(cell["shape"] == shape) & ~cell.capped & (cell.calls > 0) & (cell.family != "heat")
                & cell.method.isin(methods)]
    calls = per_centre(table).groupby(["mesh", "family", "method", "scale"]).cpu_seconds
    series = [{c.mesh: (c.vertices, calls.get_group((c.mesh, *key)).to_numpy()) for c in g.itertuples()}
              for key, g in keep.groupby(["family", "method", "scale"]) if len(g) >= 2]
    meshes = sorted(keep.mesh.unique())
    if len(meshes) < 3:
        return np.nan, np.nan
    rng = np.random.default_rng(seed)
    found = []
    for _ in range(draws):
        pick = rng.choice(meshes, len(meshes))
        if len(set(pick)) < 2:
            continue
        groups = []
        for one in series:
            drawn = [(n, statistics.median(seconds[rng.integers(0, len(seconds), len(seconds))].tolist()))
                     for n, seconds in (one[m] for m in pick if m in one)]
            if drawn:
                groups.append(tuple(zip(*drawn, strict=True)))
        found.append(within_slope(groups))
    low, high = np.percentile(found, [50 * (1 - level), 50 * (1 + level)])
    return float(low), float(high)


def plot(cell: pd.DataFrame, cap: float, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator, NullLocator

    colours = dict(zip(PAPER_SCALES, ["#1b9e77", "#d95f02", "#7570b3", "#e7298a"], strict=True))
    styles = {"auto": "-", "clarabel": "--", "cvxpy:CLARABEL": ":", "expm": "-", "spectral": "-"}
    shapes = list(cell["shape"].unique())
    fig, axes = plt.subplots(1, 4, figsize=(18, 5.2), sharey=True)
    for ax, (family, methods, key) in zip(axes, FAMILIES, strict=True):
        for j, scale in enumerate(PAPER_SCALES):
            c = colours[scale]
            paper_y = [PAPER[key][i][j] for i in range(len(PAPER_VERTICES))]
            ax.plot(PAPER_VERTICES, [np.nan if v is None else v for v in paper_y], color=c, lw=5, alpha=0.2)
            for method in methods:
                for k, shape in enumerate(shapes):
                    one = cell[(cell.family == family) & (cell.method == method) & (cell.scale == scale)
                               & (cell["shape"] == shape)].sort_values("vertices")
                    if one.empty:
                        continue
                    y = np.where(one.capped, np.nan, one.median_seconds)
                    ax.plot(one.vertices, y, styles[method], color=c, marker="o" if k == 0 else "s",
                            mfc=c if k == 0 else "none")
                    over = one[one.capped]
                    ax.plot(over.vertices, np.full(len(over), cap), "^", color=c, ms=9, mfc="none")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ticks = [v for v in (2000, 4000, 8000, 16000, 32000, 64000)
                 if cell.vertices.min() / 1.5 <= v <= max(cell.vertices.max(), PAPER_VERTICES[-1]) * 1.5]
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xticklabels([f"{v // 1000}K" for v in ticks])
        ax.set_xlabel("|V|")
        ax.set_title({"B": "B_t", "P": "P_t", "expm": "heat, matrix exponential",
                      "spectral": "heat, spectral sum"}[key])
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_ylabel("seconds (median)")
    handles = ([Line2D([], [], color=colours[s], lw=2,
                       label=f"t = t_max/{round(1 / s)} (heat: t = 1/{round(1 / s)})") for s in PAPER_SCALES]
               + [Line2D([], [], color="k", ls=styles[m], label=SHORT[m]) for m in SOLVERS]
               + [Line2D([], [], color="gray", lw=5, alpha=0.3, label="paper")]
               + [Line2D([], [], color="k", marker="o" if k == 0 else "s", mfc="k" if k == 0 else "none",
                         ls="", label=shape) for k, shape in enumerate(shapes)]
               + [Line2D([], [], color="k", marker="^", mfc="none", ls="", label=f"over the {cap:g} s cap")])
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=9, frameon=False)
    fig.suptitle("Table 1: time against mesh size (log-log); the paper: MATLAB + MOSEK, 2011 laptop "
                 "(compare slopes, not seconds)", fontsize=10)
    fig.subplots_adjust(bottom=0.24, top=0.88, wspace=0.08)
    save_figure(fig, path)
    plt.close(fig)


def header(table: pd.DataFrame, cap: float) -> str:
    """The paragraph above Table 1: what the columns are, t_max's times and the meshes' stiffness."""
    t_max_seconds = table[table.method == "tmax"].groupby("mesh", sort=False).seconds.median()
    stiffness = table.groupby("mesh", sort=False).stiffness.first()
    return ("Seconds per kernel column: the median over centres of each centre's median over its "
            "repeats (see table1.csv). Ours: this machine, one process per mesh, one BLAS thread; "
            "CPU seconds of the call (its wall time on an idle core; steadier than wall time on a "
            "shared machine; the wall time is in table1.csv); `auto` is msk's local solver, "
            "`clarabel` the whole-mesh QP, `cvxpy` the paper's formulation through cvxpy and "
            "Clarabel. `paper`: Rustamov's Table 1, MATLAB + MOSEK on a 3.06 GHz laptop, single "
            "thread, 2011; its two largest rows are other models (TOSCA cat0, michael0). Compare "
            "shapes and ratios, not "
            f"seconds. `>{cap:g}`: over the per-call cap of {cap:g} s of wall time (or not run after "
            "calls of the same method that were). B_t's t_max (one sparse factorisation) is timed apart: "
            + ", ".join(f"{m} {s:.2g} s" for m, s in t_max_seconds.items()) + ". The matrix "
            "exponential's cost grows with t max_i (W^-1 L)_ii on the unit-area mesh: "
            + ", ".join(f"{m} {s:.3g}" for m, s in stiffness.items()) + ".")


def gather(tables, cap: float) -> tuple[pd.DataFrame, str, pd.DataFrame]:
    """Table 1 from the per-mesh timings (:func:`time_mesh`'s tables, in the config's order).

    Returns
    -------
    (table, markdown, slopes)
        every timed call with ``cap_seconds``; the paper's layout as Markdown (:func:`header`,
        :func:`markdown`, :func:`speedups`); the slopes over the first shape's meshes
        (:func:`slopes`, then :func:`pooled`)
    """
    table = pd.concat(list(tables), ignore_index=True)
    table["cap_seconds"] = cap
    cell = cells(table)
    text = header(table, cap) + "\n\n" + markdown(cell, cap) + "\n" + speedups(cell, cap)
    first_shape = table["shape"].iloc[0]
    slope = pd.concat([slopes(cell, first_shape), pooled(cell, first_shape)], ignore_index=True)
    return table, text, slope


def gather_main(snakemake) -> None:
    """Rule ``table1_gather``: input the per-mesh CSVs; params cap (seconds); outputs csv, md,
    slopes, slopes_md, figure."""
    start_log(snakemake)
    cap = snakemake.params.cap
    table, text, slope = gather([pd.read_csv(p) for p in snakemake.input], cap)
    write_table(table, snakemake.output.csv)
    with atomic_path(snakemake.output.md) as tmp:
        Path(tmp).write_text(text)
    write_table(slope, snakemake.output.slopes, snakemake.output.slopes_md, floatfmt=".2f")
    log.info("slopes:\n%s", slope.to_string())
    plot(cells(table), cap, snakemake.output.figure)
