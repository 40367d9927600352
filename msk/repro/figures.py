"""The paper's figures as the workflow draws them (Figures 1, 2, 4, 5, 6, 8, 9 and the gallery),
with the tables measured on them (supports, the 1D stretching C10, the centring C12, the separation
of points C14).

Each ``*_main(snakemake)`` is the body of one rule's script: it only unpacks the rule's inputs,
outputs and parameters, calls the functions here, and writes what they return.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from msk import variants
from msk.certificate import SUPPORT_TOL
from msk.checks import KINDS
from msk.colormap import paper_colors
from msk.geodesic import farthest_points
from msk.kernel import kernel
from msk.matching import curve_separation, nearest
from msk.mesh import Mesh
from msk.render import figure_grid, render
from msk.repro.applications import load_descriptors, load_landmarks, load_meshes, prepared
from msk.repro.centring import centring, matched_kernel, support_area
from msk.repro.drawing import LETTER, view_of
from msk.repro.robustness import load_family
from msk.repro.workflow import load_kernel, load_saved_mesh, save_figure, start_log, write_table
from msk.shapes import Path1D
from msk.spectral import heat_kernel_family
from msk.transfer import closest_points

log = logging.getLogger(__name__)


def kernel_image(mesh: Mesh, values, y: int, size: int, name: str | None = None) -> np.ndarray:
    """``values`` (n,) rendered on ``mesh`` from the view of data set ``name`` (default: the
    mesh's name), ``size`` x ``size`` pixels, the centre ``y`` marked; (size, size, 3) floats."""
    return render(mesh, values, size=(size, size), markers=[y], **view_of(name or mesh.name))


# --- the gallery ---
def gallery_panels(meshes, size: int) -> tuple[list, list]:
    """Each mesh shaded from its data set's view, titled with its name and vertex count."""
    images, titles = [], []
    for mesh in meshes:
        images.append(render(mesh, size=(size, size), **view_of(mesh.name)))
        titles.append(f"{mesh.name} ({mesh.n_vertices:,} v)")
        log.info("rendered %s", mesh.name)
    return images, titles


def gallery_main(snakemake) -> None:
    """Rule gallery: every data set of the config, shaded, in one figure."""
    start_log(snakemake)
    images, titles = gallery_panels([load_saved_mesh(p) for p in snakemake.input],
                                    snakemake.params.size)
    figure_grid(images, titles, ncols=min(5, len(images)), path=snakemake.output[0])


# --- Figure 1 ---
def support_table(mesh: Mesh, kernels) -> pd.DataFrame:
    """One row per stored kernel of ``mesh``: its scale, t, solver, support (``|K| > SUPPORT_TOL``:
    vertices and fraction of the area), minimum value, worst KKT residual, seconds.

    ``kernels`` is a sequence of (values (n,), meta dict) as :func:`msk.repro.workflow.load_kernel`
    returns them.
    """
    rows = []
    for values, meta in kernels:
        support = abs(values) > SUPPORT_TOL
        rows.append({"mesh": mesh.name, "kind": meta["kind"], "y": meta["y"],
                     "scale": meta["scale"], "t": meta["t"], "t_max": meta["t_max"],
                     "solver": meta["solver"], "support_vertices": int(support.sum()),
                     "support_area_fraction": float(mesh.vertex_areas[support].sum() / mesh.area),
                     "min_value": float(values.min()), "kkt_worst": meta["certificate"]["worst"],
                     "seconds": meta["seconds"]})
        log.info("%s", rows[-1])
    return pd.DataFrame(rows)


def figure1_main(snakemake) -> None:
    """Rule figure1: B_t on one shape at several scales, and its supports."""
    start_log(snakemake)
    mesh = load_saved_mesh(snakemake.input.mesh)
    kernels = [load_kernel(path) for path in snakemake.input.kernels]
    size = snakemake.params.size
    images = [kernel_image(mesh, values, meta["y"], size) for values, meta in kernels]
    titles = [f"t = {meta['scale']:.3g} t_max" for _, meta in kernels]
    table = support_table(mesh, kernels)
    figure_grid(images, titles, ncols=len(images), path=snakemake.output.figure)
    write_table(table, snakemake.output.csv)


# --- Figure 2 (C10) ---
def path_stretching(path: Path1D, kind: str, ts) -> tuple[dict, dict]:
    """The kernel at the middle node of a 1D path for two budgets, and how the second stretches the first.

    Parameters
    ----------
    path : Path1D
    kind : "prebiharmonic" or "biharmonic"
    ts : (t1, t2)
        Budgets (units of length on a path).

    Returns
    -------
    curves : dict
        t -> kernel values (n,).
    row : dict
        The support widths (``|K| > SUPPORT_TOL``, units of length) at t1 and t2, their ratio and
        the expected ratio t2 / t1, and max |K_t2(x) - K_t1(x t1 / t2)|.
    """
    y = path.n // 2
    curves = {t: kernel(path, y, kind, t=t, solver="clarabel").values for t in ts}
    t1, t2 = ts
    stretched = np.interp(path.x * t1 / t2, path.x, curves[t1])
    width = {t: np.ptp(path.x[np.abs(v) > SUPPORT_TOL]) for t, v in curves.items()}
    row = {"kind": kind, "t1": t1, "t2": t2, "nodes": path.n,
           "support_width_t1": width[t1], "support_width_t2": width[t2],
           "width_ratio": width[t2] / width[t1], "expected_ratio": t2 / t1,
           "max_abs_diff_stretched": float(np.abs(curves[t2] - stretched).max())}
    log.info("%s", row)
    return curves, row


def figure2(n: int, ts) -> tuple[Figure, pd.DataFrame]:
    """Figure 2: P_t and B_t on a path of ``n`` nodes and length 2 at the budgets ``ts`` (two),
    and one row of :func:`path_stretching` per kind."""
    path = Path1D(n=n, length=2.0)
    fig = Figure(figsize=(9, 3.4))
    axes = fig.subplots(1, 2, sharey=True)
    rows = []
    for ax, kind in zip(axes, KINDS):
        curves, row = path_stretching(path, kind, ts)
        for t, values in curves.items():
            ax.plot(path.x, values, label=f"t = {t:g}")
        ax.axhline(0, color="0.7", lw=0.8)
        ax.set_title(f"{LETTER[kind]}_t(x, 0) on a 1D path ({path.n} nodes)")
        ax.set_xlabel("x")
        ax.legend()
        rows.append(row)
    return fig, pd.DataFrame(rows)


def figure2_main(snakemake) -> None:
    """Rule figure2: the 1D figure and the C10 table."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    fig, table = figure2(cfg["n"], cfg["t"])
    save_figure(fig, snakemake.output.figure)
    write_table(table, snakemake.output.csv, snakemake.output.md)


# --- Figure 4 ---
def figure4_main(snakemake) -> None:
    """Rule figure4: P_t and B_t on one model at several scales."""
    start_log(snakemake)
    size = snakemake.params.size
    name = snakemake.wildcards.mesh
    mesh = load_saved_mesh(snakemake.input.mesh)
    images, titles = [], []
    for path in snakemake.input.kernels:
        values, meta = load_kernel(path)
        images.append(kernel_image(mesh, values, meta["y"], size, name))
        titles.append(f"{name}: {LETTER[meta['kind']]}, t = {meta['scale']:.3g} t_max")
        log.info("%s %s scale %s solver %s", name, meta["kind"], meta["scale"], meta["solver"])
    figure_grid(images, titles, ncols=len(snakemake.params.scales), path=snakemake.output[0])


# --- Figure 5 ---
def covered_region(original: Mesh, part: Mesh, f, y: int) -> tuple[Mesh, np.ndarray, int]:
    """The faces of ``original`` on the region ``part`` covers (every corner within half a mean
    edge length of it), ``f`` (n_original,) restricted to them, and ``y``'s index there."""
    _, _, distance = closest_points(part, original.V)
    near = distance <= 0.5 * original.mean_edge_length
    shown, kept = original.submesh(near[original.F].all(axis=1))
    return shown, f[kept], int(np.flatnonzero(kept == y)[0])


def figure5_pair(panel: dict, original: Mesh, f, y: int, variant: Mesh, family, rows: pd.DataFrame,
                 size: int) -> tuple[list, list]:
    """One row of Figure 5: the original's kernel and the variant's, on one legend and isolines.

    Parameters
    ----------
    panel : dict
        ``experiment``, ``variant``, ``kind``, ``scale`` (and optionally ``view``).
    original : Mesh
    f : (n_original,) array
        The original's kernel at ``y``.
    variant : Mesh
    family : list of dict
        The variant's kernels (:func:`msk.repro.robustness.load_family`).
    rows : DataFrame
        The variant's shard table (``kind``, ``scale``, ``rms_support``, ``max_abs``).
    size : int
        Pixels of each image's side.

    Returns
    -------
    images, titles : two of each
    """
    g = next(k for k in family if k["kind"] == panel["kind"]
             and np.isclose(k["reference_scale"], panel["scale"]))
    row = rows[(rows.kind == panel["kind"]) & np.isclose(rows.scale, panel["scale"])].iloc[0]
    shown = original
    if panel["experiment"] == "partial":
        # so that both are framed alike
        shown, f, y = covered_region(original, variant, f, y)
    view = view_of(original.name.split("-sub")[0])
    if "view" in panel:
        view["view"] = panel["view"]
    # one legend and one set of isoline levels for the pair
    levels = (min(f.min(), g["values"].min()), max(f.max(), g["values"].max()))
    images = [render(shown, f, size=(size, size), scale_to_max=False, isoline_range=levels,
                     markers=[y], **view),
              render(variant, g["values"], size=(size, size), scale_to_max=False,
                     isoline_range=levels, markers=[g["y"]], **view)]
    titles = [f"{panel['experiment']}: {original.name}, {LETTER[panel['kind']]} at "
              f"{panel['scale']:g} t_max",
              f"{panel['variant']}: RMS {row.rms_support:.3f}, max {row.max_abs:.2f}"]
    log.info("%s %s: %d -> %d vertices, rms on the support %.3g, max %.3g", panel["experiment"],
             panel["variant"], original.n_vertices, variant.n_vertices, row.rms_support, row.max_abs)
    return images, titles


def figure5_main(snakemake) -> None:
    """Rule figure5: original and variant side by side for each panel of the config."""
    start_log(snakemake)
    images, titles = [], []
    for panel, mesh_path, ref_path, family_path in zip(snakemake.params.panels,
                                                       snakemake.input.meshes,
                                                       snakemake.input.references,
                                                       snakemake.input.families):
        f, meta = load_kernel(ref_path)
        variant, family = load_family(family_path)
        rows = pd.read_csv(family_path.removesuffix(".npz") + ".csv")
        pair = figure5_pair(panel, load_saved_mesh(mesh_path), f, meta["y"], variant, family, rows,
                            snakemake.params.size)
        images += pair[0]
        titles += pair[1]
    # two pairs to a row: four pairs of 400-px images make 1600 x 900 px, not 800 x 1700
    figure_grid(images, titles, ncols=4, path=snakemake.output[0])


# --- Figure 6 (C12) ---
def heat_matched(mesh: Mesh, y: int, heat_t, threshold: float, tol: float) -> list[tuple]:
    """Heat kernels at each t and the P_t and B_t of the same support area.

    Parameters
    ----------
    mesh : Mesh
        Of unit area.
    y : int
    heat_t : sequence of float
        Times of the heat kernel (units of area).
    threshold : float
        The heat kernel's support is where it is at least this fraction of its maximum.
    tol : float
        Relative tolerance on the matched support areas (:func:`msk.repro.centring.matched_kernel`).

    Returns
    -------
    list of (t, dict)
        Per t (ascending), label ("heat", "P", "B") -> (values (n,), Kernel or None for heat,
        support area); the heat support area is the target.
    """
    ts = sorted(heat_t)
    heat = heat_kernel_family(mesh, y, ts, method="spectral")
    log.info("heat kernels at t = %s by the spectral sum (%d eigenpairs): %.1f s", ts,
             max(h.n_eigenpairs for h in heat), max(h.seconds for h in heat))
    found = []
    for h in heat:
        area = support_area(mesh, h.values, threshold)
        by_label = {"heat": (h.values, None, area)}
        for kind, label in LETTER.items():
            k, k_area = matched_kernel(mesh, y, kind, area, tol=tol)
            by_label[label] = (k.values, k, k_area)
            log.info("t = %g: heat support %.4f; %s scale %.4g support %.4f (%.2f s)", h.t, area,
                     label, k.scale, k_area, k.seconds)
        found.append((h.t, by_label))
    return found


def centring_table(name: str, mesh: Mesh, y: int, matched, levels, points: int) -> pd.DataFrame:
    """:func:`msk.repro.centring.centring` of each kernel of :func:`heat_matched`, one row per
    (heat t, kernel, isoline level)."""
    rows = []
    for t, by_label in matched:
        area = by_label["heat"][2]
        for label, (values, k, k_area) in by_label.items():
            common = {"mesh": name, "vertices": mesh.n_vertices, "y": y, "heat_t": t,
                      "kernel": label, "scale": np.nan if k is None else k.scale,
                      "support_area_fraction": k_area, "heat_support_area_fraction": area,
                      "kkt_worst": np.nan if k is None else k.certificate.worst}
            rows += [common | m for m in centring(mesh, values, y, area, levels, points)]
    return pd.DataFrame(rows)


def centring_summary(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (heat t, kernel) of :func:`centring_table`: scale, support area, the drifts,
    and a column ``circularity at <level> max`` per isoline level."""
    summary = (table.groupby(["heat_t", "kernel"], sort=False)
               .agg(scale=("scale", "first"),
                    support_area_fraction=("support_area_fraction", "first"),
                    max_drift=("max_drift", "first"), centroid_drift=("centroid_drift", "first")))
    spread = table.pivot_table(index=["heat_t", "kernel"], columns="level", values="circularity")
    spread.columns = [f"circularity at {level:g} max" for level in spread.columns]
    return summary.join(spread).reset_index()


def figure6_panels(mesh: Mesh, name: str, y: int, matched, size: int) -> tuple[list, list]:
    """Each kernel of :func:`heat_matched` rendered from the view of data set ``name``."""
    images, titles = [], []
    for t, by_label in matched:
        for label, (values, k, _) in by_label.items():
            images.append(kernel_image(mesh, values, y, size, name))
            titles.append(f"heat t=1/{round(1 / t)}" if k is None else f"{label} t={k.scale:.2g} t_max")
    return images, titles


def figure6_main(snakemake) -> None:
    """Rule figure6: the heat kernel beside P_t and B_t of the same support area; their centring."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    original = load_saved_mesh(snakemake.input.mesh)
    mesh = variants.scaled(original, 1 / np.sqrt(original.area)).mesh
    y = cfg["y"]
    matched = heat_matched(mesh, y, cfg["heat_t"], cfg["heat_threshold"], cfg["area_tolerance"])
    table = centring_table(original.name, mesh, y, matched, cfg["levels"],
                           cfg["points_per_isoline"])
    write_table(table, snakemake.output.csv)
    write_table(centring_summary(table), snakemake.output.summary, snakemake.output.md,
                floatfmt=".3g")
    images, titles = figure6_panels(mesh, original.name, y, matched, snakemake.params.size)
    figure_grid(images, titles, ncols=3, path=snakemake.output.figure)


# --- Figure 8 (C14) ---
def separation_points(mesh: Mesh, z: int, n: int, seed: int) -> np.ndarray:
    """``n`` vertices spread by farthest point sampling (seeded), ``z`` left out; (n,) int."""
    points = [v for v in farthest_points(mesh, n + 1, seed=seed).tolist() if v != z]
    return np.array(points[:n])


def separation_table(shape: str, z: int, points, curves: dict, close: float) -> tuple[pd.DataFrame, dict]:
    """How well each descriptor's curves for the landmark z tell ``points`` apart.

    Parameters
    ----------
    shape : str
    z : int
        The landmark (the descriptors' first).
    points : (m,) int array
    curves : dict
        kind -> (curves (m, scales): the descriptor of each point for z, times (scales,)).
    close : float
        Pairs closer than this fraction of the median curve norm count as close.

    Returns
    -------
    table : DataFrame
        One row per kind: the smallest distance between two points' curves over the median
        curve norm, the closest pair's vertices, the close pairs.
    found : dict
        kind -> :func:`msk.matching.curve_separation` result.
    """
    rows, found = [], {}
    for kind, (values, times) in curves.items():
        sep = found[kind] = curve_separation(values, times, close=close)
        rows.append({"mesh": shape, "descriptor": kind, "z": z, "points": len(points),
                     "scales": len(times), "min_relative_distance": sep.score,
                     "closest_a": int(points[sep.closest[0]]),
                     "closest_b": int(points[sep.closest[1]]),
                     "close_threshold": close, "close_pairs": sep.n_close, "pairs": sep.n_pairs})
        log.info("%s", rows[-1])
    return pd.DataFrame(rows), found


def figure8(mesh: Mesh, shape: str, z: int, points, found: dict, close: float, size: int) -> Figure:
    """The shape with a coloured disk (2-ring) per point, and each point's B_t and heat curves
    in its colour; the closest pair drawn thick."""
    levels = np.linspace(-1, 1, len(points))
    values = np.full(mesh.n_vertices, np.nan)
    for v, level in zip(points, levels, strict=True):
        values[mesh.ring([v], 2)] = level
    colours = paper_colors(levels)   # max |levels| = 1: the legend of the render
    image = render(mesh, values, size=(size, size), isolines=0, scale_to_max=False, markers=[z],
                   **view_of(shape))
    fig = Figure(figsize=(12, 3.6))
    axes = fig.subplots(1, 3, gridspec_kw={"width_ratios": [1, 1.2, 1.2]})
    axes[0].imshow(image)
    axes[0].set_axis_off()
    axes[0].set_title(f"{shape}: z (black) and {len(points)} points", fontsize=9)
    for ax, kind, label, log_x in ((axes[1], "biharmonic", "t / t_max", False),
                                   (axes[2], "heat", "t (unit area)", True)):
        sep = found[kind]
        for curve, colour in zip(sep.curves, colours, strict=True):
            ax.plot(sep.times, curve, color=colour, marker=".", lw=1)
        a, b = sep.closest
        ax.set_title(f"{kind}: closest pair at {sep.score:.3g} of the median norm "
                     f"({sep.n_close} pairs < {close:g})", fontsize=8)
        ax.set_xlabel(label)
        ax.set_ylabel("B_t(x, z)" if kind == "biharmonic" else "H_t(x, z)")
        if log_x:
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
        for i in (a, b):
            ax.plot(sep.times, sep.curves[i], color=colours[i], lw=2.5)
    fig.tight_layout()
    return fig


def figure8_main(snakemake) -> None:
    """Rule figure8: the separation table and figure for the shape's first landmark."""
    start_log(snakemake)
    p = snakemake.params
    mesh = load_saved_mesh(snakemake.input.mesh)
    z = load_landmarks(snakemake.input.landmarks)[p.shape][0]
    points = separation_points(mesh, z, p.points, p.seed)
    curves = {}
    for kind, path in zip(p.kinds, snakemake.input.descriptors, strict=True):
        D, times = load_descriptors(path)
        curves[kind] = (D[points][:, :len(times)], times)    # the columns of landmark 0 = z
    table, found = separation_table(p.shape, z, points, curves, p.close)
    write_table(table, snakemake.output.csv, snakemake.output.md)
    save_figure(figure8(mesh, p.shape, z, points, found, p.close, p.size), snakemake.output.figure)


# --- Figure 9 ---
def principal_function(mesh: Mesh) -> np.ndarray:
    """The sum of the mesh's first two principal coordinates, each scaled to [-1, 1], halved:
    (n,) in [-1, 1], smooth, varying both along and across the shape."""
    X = mesh.V - mesh.V.mean(axis=0)
    axes = np.linalg.eigh(X.T @ X)[1][:, ::-1][:, :2]
    coords = X @ axes
    return (coords / np.abs(coords).max(axis=0)).sum(axis=1) / 2


SHORT = {"biharmonic": "B_t", "heat": "heat", "global-biharmonic": "G"}


def figure9_panels(meshes: dict, landmarks: dict, stored: dict, pairs, kinds, k: int,
                   size: int) -> tuple[list, list]:
    """Figure 9's images: per pair, :func:`principal_function` on the source, on the target
    through the true map, and through each kind's map from ``k`` landmarks.

    ``stored`` maps (shape, kind) to (descriptors (n, landmarks * scales), times (scales,)); target
    vertex y gets f of the source vertex whose descriptor is nearest to y's.
    """
    images, titles = [], []
    for source, target in pairs:
        S, T = meshes[source], meshes[target]
        f = principal_function(S)
        view = view_of(source)
        marks = landmarks[source][:k]
        images.append(render(S, f, size=(size, size), markers=marks, **view))
        titles.append(f"{source} (source)")
        images.append(render(T, f, size=(size, size), markers=marks, **view))
        titles.append("true map")
        for kind in kinds:
            (Ds, times), (Dt, _) = stored[source, kind], stored[target, kind]
            per = len(times)
            Ds, Dt = prepared(S, Ds[:, :k * per], kind), prepared(T, Dt[:, :k * per], kind)
            back = nearest(Dt, Ds)                  # target vertex -> source vertex
            log.info("%s -> %s %s: %.1f%% of the target vertices exact", source, target, kind,
                     100 * np.mean(back == np.arange(T.n_vertices)))
            images.append(render(T, f[back], size=(size, size), markers=marks, **view))
            titles.append(SHORT[kind])
    return images, titles


def figure9_main(snakemake) -> None:
    """Rule figure9: dense maps from a few landmarks drawn through a smooth function."""
    start_log(snakemake)
    p = snakemake.params
    meshes = load_meshes(p.names, snakemake.input.meshes)
    shown = {shape for pair in p.pairs for shape in pair}
    stored = {key: load_descriptors(path)
              for key, path in zip(p.descriptor_keys, snakemake.input.descriptors, strict=True)
              if key[0] in shown}
    images, titles = figure9_panels(meshes, load_landmarks(snakemake.input.landmarks), stored,
                                    p.pairs, p.kinds, p.landmarks, p.size)
    figure_grid(images, titles, ncols=2 + len(p.kinds), path=snakemake.output[0])
