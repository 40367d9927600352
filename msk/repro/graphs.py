"""The kernels on a graph (rule ``graphs``; issue 19, the paper's future work: "graph Laplacians can
be used instead of the Laplace-Beltrami operator ... to generalize the kernels to the graph
setting", with "applications in areas such as high dimensional data analysis").

Semi-supervised classification of scikit-learn's 8x8 digits (``sklearn.datasets.load_digits``:
1797 images of 64 grey levels, ten classes) on their k-nearest-neighbour graph
(:meth:`msk.Graph.knn`: self-tuning Gaussian weights, degree masses). With ``l`` labelled points
per class (drawn per seed, nested: the labelled set at ``l`` holds the one at every smaller ``l``),
every other point is labelled by each method, and scored by its accuracy on those points
(:func:`accuracy`):

- the kernels as multiscale similarities: RBF interpolation of the one-hot labels at the ``m = 10 l``
  labelled nodes (:func:`interpolate_columns`, the same solve as :func:`msk.interpolate`, for the
  ten class columns at once), then the class of the largest interpolant. P_t and B_t at the
  paper's RBF budget ``t = Area / m`` (an absolute budget: the same L1 mass for both kinds; B_t's
  t_max is about 0.74 Area here), and at one fixed budget ``t = s Area`` (config ``fixed_scale``);
  the heat kernel (columns of :func:`msk.heat_kernel`) at the time whose support matches P_t's at
  ``t = Area / m`` (:func:`matched_heat_t`: chosen from the kernels alone, no label read);
- the standard baseline, scikit-learn's ``LabelSpreading(kernel="knn")`` with the same k on the
  same features (:func:`label_spreading`), and the trivial one, the nearest labelled point in
  feature space (:func:`nearest_labelled`).

The seconds of a kernel row are those of its own work: the columns it had to compute (a column at
the fixed budget is computed once per node and reused by later rows, so those rows count only
their new columns), the heat time's choice, and the solve.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

import msk
from msk.errors import KernelError
from msk.graph import Graph
from msk.interpolation import SINGULAR_CONDITION
from msk.repro.workflow import save_figure, start_log, write_table
from msk.spectral import heat_kernel_family

log = logging.getLogger(__name__)

REPRODUCED, DIFFERENT, NOT = "reproduced", "reproduced with a difference", "not reproduced"
LETTER = {"prebiharmonic": "P_t", "biharmonic": "B_t"}
SPREADING, NEAREST = "label spreading", "1-NN (features)"
HEAT = "heat (t matched to P_t)"
HEAT_FRACTION = 1 - np.exp(-2)   # the disk of radius 2 sqrt(2 t) holds this much of the heat
HEAT_GRID = 2.0 ** np.arange(-14.0, -3.9, 0.5)    # heat times tried (unit-area domain), half octaves
MARGIN = 0.02     # the verdict's tolerance: two points of accuracy
COLUMNS = ["method", "labels_per_class", "seed", "accuracy", "seconds"]


def scaled_method(kind: str) -> str:
    return f"{LETTER[kind]} (t = Area/m)"


def fixed_method(kind: str, scale: float) -> str:
    return f"{LETTER[kind]} (t = {scale:g} Area)"


def is_kernel_method(method: str) -> bool:
    """P_t or B_t rows (the ones the verdict speaks of)."""
    return method.startswith(("P_t", "B_t"))


# ---- data --------------------------------------------------------------------------------------

def digits(points: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The first ``points`` (all if None) of scikit-learn's digits: features (n, 64), labels (n,)."""
    from sklearn.datasets import load_digits

    X, labels = load_digits(return_X_y=True)
    n = len(X) if points is None else int(points)
    return np.asarray(X[:n], dtype=np.float64), np.asarray(labels[:n], dtype=np.int64)


def labelled_sets(labels, per_class, seed: int) -> dict[int, np.ndarray]:
    """``{l: labelled node ids}`` for each ``l`` of ``per_class``: per class (in increasing order) the
    first ``l`` of a permutation of its members drawn by ``numpy.random.default_rng(seed)``, so
    the sets are nested in ``l``; ids listed class by class. Raises ValueError if a class has no
    more than ``max(per_class)`` members (nothing would be left to predict there)."""
    labels = np.asarray(labels)
    rng = np.random.default_rng(seed)
    largest = max(per_class)
    orders = []
    for c in np.unique(labels):
        members = np.flatnonzero(labels == c)
        if len(members) <= largest:
            raise ValueError(f"class {c} has {len(members)} points; {largest} labelled per class "
                             "leaves none to predict")
        orders.append(rng.permutation(members))
    return {int(l): np.concatenate([o[:l] for o in orders]) for l in per_class}


def one_hot(labels, classes) -> np.ndarray:
    """(n, c) float: 1 where ``labels[i] == classes[j]``."""
    return (np.asarray(labels)[:, None] == np.asarray(classes)[None, :]).astype(np.float64)


def accuracy(predicted, truth, labelled) -> float:
    """Fraction of the points outside ``labelled`` whose predicted label is the true one."""
    predicted, truth = np.asarray(predicted), np.asarray(truth)
    test = np.ones(len(truth), bool)
    test[np.asarray(labelled, dtype=np.int64)] = False
    return float(np.mean(predicted[test] == truth[test]))


# ---- the kernels' classifier ------------------------------------------------------------------

def interpolate_columns(C, anchors, values) -> tuple[np.ndarray, float]:
    """RBF interpolation of several value columns at once: ``(C @ M^-1 values, cond(M))`` with
    ``M = C[anchors]`` (the solve of :func:`msk.interpolate`, for (m, c) ``values``).

    Raises KernelError if M is singular (condition above :data:`msk.interpolation.SINGULAR_CONDITION`).
    """
    C = np.asarray(C, dtype=np.float64)
    M = C[np.asarray(anchors, dtype=np.int64)]
    condition = float(np.linalg.cond(M))
    if not condition <= SINGULAR_CONDITION:
        raise KernelError(f"the {len(M)} x {len(M)} interpolation matrix is singular (condition "
                          f"{condition:.3g})")
    return C @ np.linalg.solve(M, np.asarray(values, dtype=np.float64)), condition


def classify(C, anchors, anchor_labels, classes) -> tuple[np.ndarray, float]:
    """The class of the largest interpolant of the one-hot labels (:func:`interpolate_columns`) at
    every node (ties: the first class), and cond(M). The anchors get their own labels back (the
    interpolant reproduces the data there)."""
    F, condition = interpolate_columns(C, anchors, one_hot(anchor_labels, classes))
    return np.asarray(classes)[np.argmax(F, axis=1)], condition


class Columns:
    """Kernel columns of one graph, each computed once: ``(kind, node, t) -> values``; P_t and B_t by
    :func:`msk.kernel` (its support's mass kept), heat by :func:`msk.heat_kernel`."""

    def __init__(self, graph: Graph):
        self.graph = graph
        self.values: dict[tuple, np.ndarray] = {}
        self.support_mass: dict[tuple, float] = {}

    def kernel(self, kind: str, y: int, t: float) -> np.ndarray:
        key = (kind, int(y), float(t))
        if key not in self.values:
            k = msk.kernel(self.graph, int(y), kind, t=float(t))
            self.values[key] = k.values
            self.support_mass[key] = float(self.graph.vertex_areas[k.support].sum())
        return self.values[key]

    def heat(self, y: int, t: float) -> np.ndarray:
        key = ("heat", int(y), float(t))
        if key not in self.values:
            self.values[key] = msk.heat_kernel(self.graph, int(y), float(t)).values
        return self.values[key]

    def matrix(self, kind: str, anchors, t: float) -> np.ndarray:
        get = self.heat if kind == "heat" else (lambda y, t: self.kernel(kind, y, t))
        return np.column_stack([get(int(y), t) for y in anchors])


def heat_support_mass(values, masses, fraction: float = HEAT_FRACTION) -> float:
    """Mass of the fewest nodes (largest values first) holding ``fraction`` of ``sum(masses *
    values)``: a heat column's support, as the disk of radius ``2 sqrt(2 t)`` holding 86 % of the heat
    on a surface (the rule of :func:`msk.interpolate`'s default heat time)."""
    values, masses = np.asarray(values, float), np.asarray(masses, float)
    order = np.argsort(-values, kind="stable")
    heat = np.cumsum(masses[order] * values[order])
    count = int(np.searchsorted(heat, fraction * heat[-1])) + 1
    return float(masses[order[:count]].sum())


def matched_heat_t(graph: Graph, probes, target_mass: float, grid=HEAT_GRID) -> float:
    """The time of ``grid`` whose heat columns at ``probes`` have a median support mass
    (:func:`heat_support_mass`) nearest ``target_mass`` in ratio."""
    masses = np.array([[heat_support_mass(h.values, graph.vertex_areas)
                        for h in heat_kernel_family(graph, int(y), grid)]
                       for y in probes])
    median = np.median(masses, axis=0)
    best = int(np.argmin(np.abs(np.log(median / target_mass))))
    if best in (0, len(grid) - 1):
        log.warning("the heat time matched to a support mass of %.4g is at the end of the grid "
                    "(t = %.4g, median support mass %.4g)", target_mass, grid[best], median[best])
    return float(grid[best])


def spread(anchors, count: int) -> np.ndarray:
    """``count`` of ``anchors`` evenly spaced in their order (which is class by class, so they
    fall in as many classes as they can), all of them if there are no more."""
    anchors = np.asarray(anchors)
    if count >= len(anchors):
        return anchors
    return anchors[np.round(np.linspace(0, len(anchors) - 1, count)).astype(np.int64)]


def heat_classify(columns: Columns, anchors, anchor_labels, classes, t: float, grid=HEAT_GRID):
    """:func:`classify` with the heat columns at ``t``, or, if their matrix is singular (heat
    matrices are ill-conditioned, the more so the longer the time and the closer two anchors), at the
    largest smaller time of ``grid`` where it is not. Returns (predicted, condition, time used)."""
    for time_ in [t] + sorted((g for g in grid if g < t), reverse=True):
        try:
            return (*classify(columns.matrix("heat", anchors, float(time_)), anchors, anchor_labels,
                              classes), float(time_))
        except KernelError as exc:
            log.info("heat at t = %.4g: %s; trying a shorter time", time_, exc)
    raise KernelError(f"the heat kernel's interpolation matrix is singular at every time up to {t:.4g}")


# ---- the baselines ------------------------------------------------------------------------------

def label_spreading(X, labels, labelled, neighbours: int) -> np.ndarray:
    """scikit-learn's ``LabelSpreading(kernel="knn", n_neighbors=neighbours)`` (alpha and the rest
    at their defaults) fitted with the labels of ``labelled`` only: its transduction (n,)."""
    from sklearn.semi_supervised import LabelSpreading

    y = np.full(len(X), -1, dtype=np.int64)
    y[labelled] = np.asarray(labels)[labelled]
    return LabelSpreading(kernel="knn", n_neighbors=neighbours).fit(X, y).transduction_


def nearest_labelled(X, labels, labelled) -> np.ndarray:
    """The label of the nearest labelled point in feature space (Euclidean; ties: the first)."""
    from scipy.spatial import cKDTree

    labelled = np.asarray(labelled, dtype=np.int64)
    _, index = cKDTree(X[labelled]).query(X, 1)
    return np.asarray(labels)[labelled][index]


# ---- the experiment -------------------------------------------------------------------------------

def build_graph(X, cfg: dict) -> Graph:
    return Graph.knn(X, cfg["neighbours"], masses=cfg["masses"], name="digits")


def classification_table(X, labels, graph: Graph, cfg: dict) -> pd.DataFrame:
    """One row per (method, labels per class, seed): accuracy on the unlabelled points and seconds.

    cfg: the config's ``graphs`` (``labels_per_class``, ``seeds``, ``scaled_kinds`` (P_t, B_t at
    ``t = Area/m``), ``fixed_kinds`` and ``fixed_scale`` (at ``t = fixed_scale Area``), ``heat``
    (bool), ``heat_probes`` (nodes whose columns choose the heat time), ``neighbours``).
    """
    classes = np.unique(labels)
    columns = Columns(graph)
    rows = []

    def row(method, l, seed, predicted, labelled, start, note=""):
        rows.append({"method": method, "labels_per_class": l, "seed": seed,
                     "accuracy": accuracy(predicted, labels, labelled),
                     "seconds": time.perf_counter() - start})
        log.info("%s, l = %d, seed %d: accuracy %.4f (%.2f s)%s", method, l, seed, rows[-1]["accuracy"],
                 rows[-1]["seconds"], note)

    for seed in range(cfg["seeds"]):
        for l, anchors in labelled_sets(labels, cfg["labels_per_class"], seed).items():
            m = len(anchors)
            t_scaled = graph.area / m
            for kind in cfg["scaled_kinds"]:
                start = time.perf_counter()
                predicted, cond = classify(columns.matrix(kind, anchors, t_scaled), anchors,
                                           labels[anchors], classes)
                row(scaled_method(kind), l, seed, predicted, anchors, start, f", cond {cond:.3g}")
            for kind in cfg["fixed_kinds"]:
                start = time.perf_counter()
                predicted, cond = classify(columns.matrix(kind, anchors, cfg["fixed_scale"] * graph.area),
                                           anchors, labels[anchors], classes)
                row(fixed_method(kind, cfg["fixed_scale"]), l, seed, predicted, anchors, start,
                    f", cond {cond:.3g}")
            if cfg["heat"]:
                start = time.perf_counter()
                probes = spread(anchors, cfg["heat_probes"])
                columns.matrix("prebiharmonic", probes, t_scaled)
                target = float(np.median([columns.support_mass["prebiharmonic", int(y), t_scaled]
                                          for y in probes]))
                t_heat = matched_heat_t(graph, probes, target)
                predicted, cond, t_heat = heat_classify(columns, anchors, labels[anchors], classes,
                                                        t_heat)
                row(HEAT, l, seed, predicted, anchors, start,
                    f", t = {t_heat:.4g} (P_t support mass {target / graph.area:.3g} Area), cond {cond:.3g}")
            start = time.perf_counter()
            row(SPREADING, l, seed, label_spreading(X, labels, anchors, cfg["neighbours"]), anchors, start)
            start = time.perf_counter()
            row(NEAREST, l, seed, nearest_labelled(X, labels, anchors), anchors, start)
    return pd.DataFrame(rows, columns=COLUMNS)


def summary_table(table: pd.DataFrame) -> pd.DataFrame:
    """Mean and standard deviation (ddof 1; 0 for one seed) of the accuracy over the seeds, per
    method and labels per class, methods in the table's order."""
    order = {m: i for i, m in enumerate(dict.fromkeys(table.method))}
    out = (table.groupby(["method", "labels_per_class"]).accuracy
           .agg(mean="mean", std=lambda a: float(np.std(a, ddof=1)) if len(a) > 1 else 0.0,
                seeds="count").reset_index())
    out = out.sort_values(["method", "labels_per_class"], key=lambda c: c.map(order) if c.name == "method"
                          else c, kind="stable").reset_index(drop=True)
    return out


def class_profile(graph: Graph, labels, y: int, kinds, t: float) -> pd.DataFrame:
    """Mean kernel value per true class of the columns centred at ``y`` (P_t, B_t at budget t):
    rows (kind, class, mean)."""
    labels = np.asarray(labels)
    rows = []
    for kind in kinds:
        values = msk.kernel(graph, int(y), kind, t=t).values
        rows += [{"kind": kind, "class": int(c), "mean": float(values[labels == c].mean())}
                 for c in np.unique(labels)]
    return pd.DataFrame(rows)


# ---- the verdict --------------------------------------------------------------------------------

def verdict(table: pd.DataFrame) -> tuple[str, str, str]:
    """Hypothesis, stated before the run: the multiscale kernels classify the digits at least as
    well as label spreading. At a number of labels per class it holds when the best P_t or B_t row
    there (mean accuracy over the seeds) is no more than :data:`MARGIN`, two points of accuracy,
    below label spreading's mean, or above it.

    Why two points: label spreading is a strong, tuned baseline on this very graph type (a kNN
    graph and a diffusion on it), and the kernels were not designed for classification; matching
    it within the spread of a few seeds (a standard deviation of one to a few points at few labels
    is usual on digits) is the claim "can be used on graphs" worth making, while a loss of more than
    two points is a difference a reader would notice. The best of the P_t/B_t rows is taken (up to
    four configurations: a mild selection in their favour, stated in the measured text).

    Returns "reproduced" (holds at every number of labels), "reproduced with a difference" (at
    some), "not reproduced" (at none), with the measured text and the table's name.
    """
    means = table.groupby(["method", "labels_per_class"]).accuracy.mean().unstack("method")
    kernel_methods = [m for m in means.columns if is_kernel_method(m)]
    if not kernel_methods or SPREADING not in means.columns:
        return NOT, "no P_t/B_t rows or no label spreading rows", "graphs_summary.csv"
    best = means[kernel_methods].max(axis=1)
    which = means[kernel_methods].idxmax(axis=1)
    gap = best - means[SPREADING]
    holds = gap >= -MARGIN
    text = (f"best P_t/B_t mean accuracy minus label spreading's, per labels per class (of "
            f"{len(kernel_methods)} kernel configurations): "
            + "; ".join(f"{l}: {100 * g:+.1f} points ({which[l]} {best[l]:.3f} vs {means[SPREADING][l]:.3f})"
                        for l, g in gap.items())
            + f"; within {100 * MARGIN:g} points or better at {int(holds.sum())} of {len(holds)}")
    outcome = REPRODUCED if holds.all() else DIFFERENT if holds.any() else NOT
    return outcome, text, "graphs_summary.csv"


# ---- the figure ---------------------------------------------------------------------------------

STYLE = {"P_t": ("tab:blue", "-"), "B_t": ("tab:red", "-"), "heat": ("tab:orange", "-."),
         "label": ("black", "-"), "1-NN": ("grey", ":")}


def _style(method: str, fixed: bool):
    colour, line = next(v for k, v in STYLE.items() if method.startswith(k))
    return colour, ("--" if fixed and is_kernel_method(method) else line)


def figure(summary: pd.DataFrame, profile: pd.DataFrame | None, *, centre: int | None = None,
           centre_class: int | None = None, budget: str = "") -> Figure:
    """Accuracy against labels per class (mean and std over seeds, one line per method); beside it,
    if ``profile`` (:func:`class_profile`), the mean P_t and B_t value per true class at ``centre``."""
    panels = 1 if profile is None else 2
    fig = Figure(figsize=(6.4 + 4.2 * (panels - 1), 4.2))
    axes = fig.subplots(1, panels, squeeze=False, width_ratios=[1.5, 1][:panels])[0]
    ax = axes[0]
    for method, part in summary.groupby("method", sort=False):
        fixed = "Area/m" not in method and is_kernel_method(method)
        colour, line = _style(method, fixed)
        ax.errorbar(part.labels_per_class, part["mean"], yerr=part["std"], color=colour, linestyle=line,
                    marker="s" if fixed else "o", markersize=3, capsize=3, label=method)
    ax.set_xscale("log")
    ls = sorted(summary.labels_per_class.unique())
    ax.set_xticks(ls, [str(v) for v in ls])
    ax.minorticks_off()
    ax.set_xlabel("labelled points per class")
    ax.set_ylabel("accuracy on the unlabelled points")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("digits, kNN graph: semi-supervised classification", fontsize=9)
    if profile is not None:
        ax = axes[1]
        kinds = list(dict.fromkeys(profile.kind))
        width = 0.8 / len(kinds)
        for i, kind in enumerate(kinds):
            part = profile[profile.kind == kind]
            ax.bar(part["class"] + (i - (len(kinds) - 1) / 2) * width, part["mean"], width,
                   color=_style(LETTER[kind], False)[0], label=LETTER[kind])
        ax.axhline(0, color="black", linewidth=0.6)
        ax.set_xticks(range(10))
        ax.set_xlabel("true class")
        ax.set_ylabel("mean kernel value")
        ax.legend(fontsize=7)
        ax.set_title(f"columns at node {centre} (a {centre_class}), {budget}", fontsize=9)
    fig.tight_layout()
    return fig


def graphs_main(snakemake) -> None:
    """Rule ``graphs``: params cfg (the config's ``graphs``); outputs csv, md (one row per method,
    labels per class, seed), summary, summary_md, figure."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    out = snakemake.output
    start = time.perf_counter()
    X, labels = digits(cfg["points"])
    graph = build_graph(X, cfg)
    log.info("%r, total mass %.6g", graph, graph.area)
    table = classification_table(X, labels, graph, cfg)
    write_table(table, out.csv, out.md)
    summary = summary_table(table)
    write_table(summary, out.summary, out.summary_md)
    centre = int(cfg["profile_centre"])
    m = 10 * min(cfg["labels_per_class"])
    profile = class_profile(graph, labels, centre, ["prebiharmonic", "biharmonic"], graph.area / m)
    save_figure(figure(summary, profile, centre=centre, centre_class=int(labels[centre]),
                       budget=f"t = Area/{m}"), out.figure)
    found = verdict(table)
    log.info("verdict: %s: %s", found[0], found[1])
    log.info("done in %.1f s", time.perf_counter() - start)
