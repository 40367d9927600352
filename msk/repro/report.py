"""The reproduction report (rule ``report``): each claim of the paper beside what the tables measured,
with a verdict computed from them.

One function per claim, ``c1`` ... ``c15``: each takes the result tables it needs (DataFrames as
read from ``results/*.csv``) and returns ``(verdict, measured text, table name)``, the verdict one of
:data:`msk.repro.workflow.VERDICTS`. :func:`claims` runs them on a results folder (a claim whose
table this config does not produce is "not measured"), :func:`report_markdown` writes the report.
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from msk.certificate import TOLERANCE
from msk.io import atomic_path
from msk.repro import graphs, point_clouds, table1
from msk.repro.workflow import VERDICTS, pipe_table, start_log, verdict_regressions, write_table

REPRODUCED, DIFFERENT, INCONCLUSIVE, NOT, NOT_MEASURED = VERDICTS

# "exact" is the precision the kernels are certified to (KKT residual TOLERANCE = 1e-5, values to
# about 1e-6); "near" and "robust" are an RMS difference on the union of the two supports of at most
# 5 % of the kernels' peak value 1 (the area-weighted RMS over the whole mesh would shrink with the
# area outside a local kernel's support and so flatter small scales)
EXACT, NEAR = 1e-6, 0.05

Found = tuple[str, str, str]    # what a claim function returns: (verdict, measured text, its table)


# C1: "small" scales and a "local" support's largest share of the surface
LOCAL_SCALE, LOCAL_FRACTION = 1 / 64, 0.5


def c1(growth: pd.DataFrame) -> Found:
    """Local support, from ``support_growth.csv`` (kind, scale, support_area_fraction).

    Local: at every scale up to t_max/64 (the two smallest of Table 1, a 64th of the budget at
    which the kernel stops being local) the support covers at most half the surface, so that the
    kernel vanishes on most of it. A global kernel (G(., y), the heat kernel, a solve that ignores
    the L1 budget) covers all of it; on the cow at t_max/64, P_t's covers 8 % (about 5.4 t of
    area) and B_t's 29 %. Both kinds local: reproduced; one: with a difference; no scale that
    small in the table: inconclusive.
    """
    small = growth[growth.scale <= LOCAL_SCALE]
    if small.empty:
        return (INCONCLUSIVE, f"no scale at or below t_max/{round(1 / LOCAL_SCALE)} (smallest "
                f"t_max/{1 / growth.scale.min():.3g})", "support_growth.csv")
    widest = small.groupby("kind").support_area_fraction.max()
    text = "; ".join(f"{k}: support at most {f:.0%} of the area for t <= t_max/{round(1 / LOCAL_SCALE)}"
                     for k, f in widest.items()) + f" (local: at most {LOCAL_FRACTION:.0%})"
    local = int((widest <= LOCAL_FRACTION).sum())
    verdict = REPRODUCED if local == len(widest) else (DIFFERENT if local else NOT)
    return verdict, text, "support_growth.csv"


def c2(growth: pd.DataFrame) -> Found:
    """Gradual support, from ``support_growth.csv`` (kind, eps, outside_two_ring, lost_vertices)."""
    eps = growth.eps.iloc[0]
    by_kind = {k: (int((p.outside_two_ring > 0).sum()), int((p.lost_vertices > 0).sum()), len(p))
               for k, p in growth.groupby("kind")}
    outside = by_kind["prebiharmonic"][0]
    text = "; ".join(f"{k}: from t to t(1 + {eps:g}), {o} of {n} steps leave the two-ring "
                     f"({lost} drop a vertex)" for k, (o, lost, n) in by_kind.items())
    return (REPRODUCED if outside == 0 else NOT), text, "support_growth.csv"


def _limit(limits: pd.DataFrame, kind: str, paper_value: float | None) -> Found:
    """The QP's kernel of ``kind`` at and above t_max against its limit (``limits.csv``)."""
    part = limits[limits.kind == kind]
    above = part[part.scale > 1].max_abs_deviation.max()
    at = part[part.scale == 1].max_abs_deviation.max()
    text = (f"max |QP - limit| = {above:.1e} just above t_max (t = 1.05 t_max), "
            f"{at:.1e} at t = t_max exactly (degenerate QP)")
    if paper_value is not None:
        text += f"; paper: {paper_value:.0e}"
    if above <= TOLERANCE:  # the solver's precision on these QPs (see solver_agreement.csv)
        return (REPRODUCED if at <= TOLERANCE else DIFFERENT), text, "limits.csv"
    return NOT, text, "limits.csv"


def c3(limits: pd.DataFrame) -> Found:
    """P_t's limit 1 beyond t_max = Area, from ``limits.csv`` (kind, scale, max_abs_deviation)."""
    return _limit(limits, "prebiharmonic", None)


def c4(limits: pd.DataFrame) -> Found:
    """B_t's limit G(., y)/G(y, y) beyond t_max, from ``limits.csv``; the paper's difference 4e-7."""
    return _limit(limits, "biharmonic", 4e-7)


def c5(partial: pd.DataFrame) -> Found:
    """Partial models, from ``robustness_partial.csv`` (variant, support_outside_part, max_abs,
    rms_support)."""
    # a remeshed cut counts as holding the support when at most 1 % of the support's area is off
    # it (a band about an edge wide along the cut, where the remeshed border passes); the exact
    # part must hold all of it
    exact_part = partial.variant == "submesh"
    inside = partial.support_outside_part <= exact_part.map({True: 0.0, False: 0.01})
    exact, cut = partial[exact_part & inside], partial[~exact_part & inside]
    crossing = partial[~inside].sort_values("support_outside_part")
    text = (f"vertex-sharing part around the support: max difference {exact.max_abs.max():.1e} "
            f"over {len(exact)} kernels with the support inside; remeshed plane cuts "
            f"({', '.join(sorted(cut.variant.unique()))}), support inside: RMS on the support at "
            f"most {cut.rms_support.max():.3f}, max {cut.max_abs.max():.3f} ({len(cut)} kernels)")
    if len(crossing):
        text += (f"; support crossing the cut ({crossing.support_outside_part.min():.1%} to "
                 f"{crossing.support_outside_part.max():.1%} of it outside): max difference "
                 f"{crossing.max_abs.min():.2g} to {crossing.max_abs.max():.2g}")
    if exact.empty or cut.empty:
        return NOT, text + " (no kernel with its support inside a part)", "robustness_partial.csv"
    if exact.max_abs.max() > EXACT:
        return NOT, text, "robustness_partial.csv"
    return (REPRODUCED if cut.rms_support.max() <= NEAR else DIFFERENT), text, "robustness_partial.csv"


def c6(deform: pd.DataFrame) -> Found:
    """Isometries, from ``robustness_deformation.csv`` (variant, max_abs, rms_support,
    edge_distortion_p95); ``rigid`` and ``scaled`` are the exact controls."""
    controls = deform[deform.variant.isin(["rigid", "scaled"])]
    near = deform[~deform.variant.isin(["rigid", "scaled"])]
    worst = near.groupby("variant").agg(rms=("rms_support", "max"), p95=("edge_distortion_p95", "max"))
    text = (f"rigid motion (same t) and scaling (same t / t_max; t scales as an area, by the factor "
            f"squared): max difference {controls.max_abs.max():.1e}; near-isometric (same t): "
            + ", ".join(f"{v} (edge change p95 {r.p95:.1%}) RMS on the support {r.rms:.3f}"
                        for v, r in worst.iterrows()))
    if controls.max_abs.max() > EXACT:
        return NOT, text, "robustness_deformation.csv"
    return (REPRODUCED if worst.rms.max() <= NEAR else DIFFERENT), text, "robustness_deformation.csv"


def c7(agreement: pd.DataFrame) -> Found:
    """Solvers agree, from ``solver_agreement.csv`` (solver, certified_by, max_abs_diff_vs_clarabel).

    Judged on the solves another solver than the reference Clarabel certified alone; a solve
    certified after active-set steps from the solver's answer (``+polish``, ``+descent``), by a
    fallback solver, or by none ("none") is counted, not judged. None certified alone: inconclusive.
    """
    how = pd.Series(["alone" if by == solver else "none" if by == "none" else
                     "steps" if by.startswith(solver + "+") else "fallback"
                     for solver, by in zip(agreement.solver, agreement.certified_by, strict=True)],
                    index=agreement.index)
    own = agreement[(how == "alone") & (agreement.solver != "clarabel")]
    finished = agreement[how == "steps"]
    worst = own.max_abs_diff_vs_clarabel.max()
    steps = sorted({by.split("+", 1)[1] for by in finished.certified_by})
    text = (f"{len(own)} solves by {own.solver.nunique()} solvers besides Clarabel, each certified alone, "
            f"agree with Clarabel's to {worst:.1e}; {len(finished)} more certified after active-set steps "
            "from the solver's answer"
            + (f" ({', '.join(steps)}; to {finished.max_abs_diff_vs_clarabel.max():.1e})"
               if len(finished) else "")
            + f", {int((how == 'fallback').sum())} only by a fallback solver, "
            f"{int((how == 'none').sum())} not certified")
    if own.empty:
        return INCONCLUSIVE, text, "solver_agreement.csv"
    return (REPRODUCED if worst <= TOLERANCE else NOT), text, "solver_agreement.csv"


def c8(noise: pd.DataFrame, tess: pd.DataFrame) -> Found:
    """Noise and tessellation, from ``robustness_noise.csv`` (sigma, direction, mesh, rms_support,
    max_abs) and ``robustness_tessellation.csv`` (variant_n_vertices, n_vertices, mesh,
    rms_support, centre_offset, max_abs)."""
    by_sigma = noise.groupby("sigma").rms_support.max()
    by_size = tess.groupby("variant_n_vertices").agg(rms=("rms_support", "max"),
                                                     offset=("centre_offset", "max")).iloc[::-1]
    loud = by_sigma[by_sigma > NEAR].index
    coarse = by_size[by_size.rms > NEAR]
    text = (f"noise (sigma / mean edge length {', '.join(f'{v:g}' for v in by_sigma.index)}; "
            f"{' and '.join(sorted(noise.direction.unique()))}; {noise.mesh.iloc[0]}): worst RMS on the "
            "support " + ", ".join(f"{v:.3f}" for v in by_sigma)
            + (f" (above {NEAR:g} at sigma {', '.join(f'{v:g}' for v in loud)})" if len(loud) else "")
            + f", max difference up to {noise.max_abs.max():.2f}; decimation of {tess.mesh.iloc[0]} "
            f"({tess.n_vertices.iloc[0]} vertices) to " + ", ".join(str(n) for n in by_size.index)
            + ": worst RMS on the support " + ", ".join(f"{v:.3f}" for v in by_size.rms)
            + (f" (above {NEAR:g} at " + ", ".join(f"{n} vertices, centre {r.offset:.2g} edges off y"
                                                   for n, r in coarse.iterrows()) + ")"
               if len(coarse) else "")
            + f", max {tess.max_abs.max():.2f}")
    # robust: within NEAR everywhere; within twice that, reproduced with a difference
    worst = max(by_sigma.max(), by_size.rms.max())
    verdict = REPRODUCED if worst <= NEAR else (DIFFERENT if worst <= 2 * NEAR else NOT)
    return verdict, text, "robustness_noise.csv, robustness_tessellation.csv"


def c9(agreement: pd.DataFrame) -> Found:
    """P_t's smallest value, from ``solver_agreement.csv`` (formulation, kind, min_value)."""
    exact = agreement[(agreement.formulation == "exact") & (agreement.kind == "prebiharmonic")]
    low = exact.min_value.min()
    text = f"min of the exact-form P_t = {low:.2e} (kernels are 1 at y)"
    verdict = REPRODUCED if low >= -0.01 else (DIFFERENT if low >= -0.05 else NOT)
    return verdict, text, "solver_agreement.csv"


def c10(one_d: pd.DataFrame) -> Found:
    """1D stretching, from ``figure2_1d.csv`` (width_ratio, expected_ratio, max_abs_diff_stretched)."""
    ratio_error = (one_d.width_ratio / one_d.expected_ratio - 1).abs().max()
    diff = one_d.max_abs_diff_stretched.max()
    text = (f"support width ratio off by {ratio_error:.1%} at most; max |K_2t - stretched K_t| = "
            f"{diff:.1e}")
    return (REPRODUCED if ratio_error <= 0.02 and diff <= 5e-3 else NOT), text, "figure2_1d.csv"


def _table1_cells(timings: pd.DataFrame) -> pd.DataFrame:
    """:func:`msk.repro.table1.cells` with ``seconds``: the median CPU seconds, or the cap (a lower
    bound) where a call of the cell was over it or skipped after one."""
    cells = table1.cells(timings)
    cells["seconds"] = cells.median_seconds.where(~cells.capped, timings.cap_seconds.iloc[0])
    return cells


def c11(timings: pd.DataFrame, slopes: pd.DataFrame) -> Found:
    """Time against mesh size and the heat kernel's pattern, from ``table1.csv`` (one row per timed
    call) and ``table1_slopes.csv`` (family, method, scale, slope, paper_slope)."""
    cells = _table1_cells(timings)
    first = timings["shape"].iloc[0]
    mine = cells[cells["shape"] == first]
    at_max = slopes[slopes.scale == "max"].set_index(["family", "method"])
    whole = [at_max.slope.get((f, "clarabel"), float("nan")) for f in ("B", "P")]
    auto = [at_max.slope.get((f, "auto"), float("nan")) for f in ("B", "P")]
    pool = slopes[slopes.scale == "pooled"].set_index("method")
    # "about linear": the slope of the whole-mesh QP (the paper's method), pooled over B, P and
    # every scale (steadier than one series on a shared machine). The paper's own table gives
    # 1.27; up to 1.5 is linear up to the log factors of sparse factorisations (quadratic: 2).
    # Judged by its 95 % bootstrap interval over the meshes and each cell's centres (two default
    # runs measured 1.47 and 1.71): inside 1.5 linear, above it not, across it (or no interval:
    # fewer than 3 meshes) inconclusive
    low, high = table1.pooled_interval(timings, first, table1.WHOLE_MESH)
    largest = mine.vertices.max()
    heat = mine[mine.family == "heat"]
    ts = sorted(heat.scale.unique())

    def ratio(method, slow, fast):
        """The largest slow / fast time of ``method`` over the meshes where its fast end finished."""
        rows = heat[heat.method == method]
        found = (float("nan"), "", 0)
        for n in rows[(rows.scale == fast) & ~rows.capped].vertices:
            at = rows[rows.vertices == n].set_index("scale")
            r = at.seconds[slow] / at.seconds[fast]
            if not r <= found[0]:
                found = (r, ">= " if at.capped[slow] else "", int(n))
        return found

    expm, expm_bound, expm_n = ratio("expm", ts[-1], ts[0])
    spectral, spectral_bound, spectral_n = ratio("spectral", ts[0], ts[-1])
    # the direction is the point: the effect is 10-100x at quiet (the paper's table too), while
    # two calls on this shared machine can differ by 50 %; so 1.5x counts as slower (capped calls
    # count as the cap, a lower bound)
    heat_as_paper = expm >= 1.5 and spectral >= 1.5
    text = (f"slope of log max-over-t time against log |V| ({first}, {int(mine.vertices.min())} to "
            f"{int(largest)} vertices): whole-mesh QP (Clarabel) B {whole[0]:.2f}, P {whole[1]:.2f}; "
            f"msk auto B {auto[0]:.2f}, P {auto[1]:.2f}. Pooled over B, P and t: whole-mesh QP "
            f"{pool.slope['whole-mesh QP']:.2f} (95% interval {low:.2f} to {high:.2f}, bootstrap over "
            f"the meshes and the centres of each cell; linear: at most 1.5), auto "
            f"{pool.slope['auto']:.2f}, paper {pool.paper_slope['whole-mesh QP']:.2f}. Heat: expm "
            f"{expm_bound}{expm:.3g}x slower at t = {ts[-1]:g} than at t = {ts[0]:g} ({expm_n} "
            f"vertices), spectral sum {spectral_bound}{spectral:.3g}x slower at t = {ts[0]:g} than "
            f"at {ts[-1]:g} ({spectral_n} vertices). "
            + ("As in the paper's table: expm slows at LARGE t, the spectral sum at small t"
               if heat_as_paper else "The paper's heat pattern (expm slow at large t, spectral at "
               "small t) is not seen"))
    other = cells[(cells["shape"] != first) & (cells.family == "P") & (cells.method == "clarabel")
                  & ~cells.capped]
    if len(other):      # the same solver on another shape: how much the mesh itself matters
        o = other.sort_values(["vertices", "scale"]).iloc[-1]
        near = mine[(mine.family == "P") & (mine.method == "clarabel") & (mine.scale == o.scale)
                    & ~mine.capped]
        if len(near):
            b = near.iloc[(near.vertices - o.vertices).abs().argmin()]
            text += (f". Whole-mesh P_t at t_max/{round(1 / o.scale)}: {o.seconds:.3g} s on {o['shape']} "
                     f"({int(o.vertices)} vertices), {b.seconds:.3g} s on {first} ({int(b.vertices)})")
    if low > 1.5:
        return NOT, text, "table1.md"
    if not high <= 1.5:
        return INCONCLUSIVE, text, "table1.md"
    return (REPRODUCED if heat_as_paper else DIFFERENT), text, "table1.md"


def c12(centring: pd.DataFrame) -> Found:
    """Centring about y, from ``figure6.csv`` (level, heat_t, kernel in heat/P/B, max_drift,
    centroid_drift, circularity, support_area_fraction)."""
    inner = centring.level.max()       # the innermost isoline: the one that circles y, if any
    per = centring[centring.level == inner].groupby(["heat_t", "kernel"]).agg(
        max_drift=("max_drift", "first"), centroid_drift=("centroid_drift", "first"),
        circularity=("circularity", "first"), area=("support_area_fraction", "first"))
    small, big = per.index.get_level_values("heat_t").min(), per.index.get_level_values("heat_t").max()
    at = per.loc[big]
    # lengths are relative to the radius r of a disc of the support's area. "Forgets y": the
    # largest value moves at least 0.2 r away from y (P and heat); "keeps y": B's maximum within
    # 0.1 r of y, and the spread of the distance to y along its innermost isoline at most half of
    # P's and the heat kernel's (a factor 2 is far above the sampling noise of the measure)
    forgets = at.max_drift["P"] >= 0.2 and at.max_drift["heat"] >= 0.2
    keeps = (at.max_drift["B"] <= 0.1
             and at.circularity["B"] <= 0.5 * min(at.circularity["P"], at.circularity["heat"]))
    text = (f"at heat t = {big:g} (support {at.area['heat']:.0%} of the area; P, B matched): drift of the "
            f"maximum from y, in support radii: heat {at.max_drift['heat']:.2f}, P {at.max_drift['P']:.2f}, "
            f"B {at.max_drift['B']:.2f}; of the half-maximum centroid: heat {at.centroid_drift['heat']:.2f}, "
            f"P {at.centroid_drift['P']:.2f}, B {at.centroid_drift['B']:.2f}; spread (std/mean) of the "
            f"distance to y along the isoline at {inner:g} max: heat {at.circularity['heat']:.3f}, "
            f"P {at.circularity['P']:.3f}, B {at.circularity['B']:.3f}. At t = {small:g} the maxima drift "
            "by " + ", ".join(f"{k} {per.loc[small].max_drift[k]:.2f}" for k in ("heat", "P", "B")))
    if forgets and keeps:
        return REPRODUCED, text, "figure6.md"
    return (DIFFERENT if keeps or forgets else NOT), text, "figure6.md"


def c13(interp: pd.DataFrame) -> Found:
    """RBF interpolation, from ``interpolation.csv`` (method, the paper's first; kernel, anchors,
    anchor_residual, condition, rms_error).

    The anchors are attained whatever the columns are (M c = g is solved for any nonsingular M), so
    they only catch a singular M; what catches wrong kernels is the error between the anchors. At
    a fixed scale (the QP's P_t at ``t = 0.4 Area``, say) a working interpolant of the smooth z
    converges at least at first order in the anchor spacing h ~ m^(-1/2): its error falls by
    sqrt(m_high / m_low) or more (tenfold per fourfold m measured); a fixed-scale P_t that does not
    is not reproduced. The paper's t = Area/m shrinks with the spacing (stationary interpolation):
    asked to halve its error, else a difference.
    """
    residual = interp.anchor_residual.max()
    m_low, m_high = interp.anchors.min(), interp.anchors.max()

    def rms(method, m):
        return interp[(interp.method == method) & (interp.anchors == m)].rms_error.iloc[0]

    methods = list(dict.fromkeys(interp.method))
    paper = methods[0]                                  # "P_t, t = Area/m", first by construction
    fixed = [k for k in dict.fromkeys(interp[interp.kernel == "prebiharmonic"].method) if k != paper]
    cond = interp[interp.method == paper].condition
    first_order = (m_low / m_high) ** 0.5
    text = (f"anchors reproduced to {residual:.1e} by every kernel; at t = Area/m cond(M) = "
            f"{cond.min():.2g} to {cond.max():.2g}; rms error against z on a sphere for m = "
            f"{m_low} -> {m_high}: " + ", ".join(f"{k} {rms(k, m_low):.3g} -> {rms(k, m_high):.3g}"
                                                 for k in methods))
    # a residual of a well-conditioned m x m solve is round-off: 1e-8 leaves a wide margin
    if residual > 1e-8:
        return NOT, text, "interpolation.csv"
    if not fixed:
        return INCONCLUSIVE, text + "; no fixed-scale P_t to measure convergence", "interpolation.csv"
    stalled = [k for k in fixed if rms(k, m_high) > first_order * rms(k, m_low)]
    if stalled:
        return NOT, text + (f"; {', '.join(stalled)}: error not down by {1 / first_order:.3g}x "
                            "(first order in the anchor spacing)"), "interpolation.csv"
    converges = rms(paper, m_high) <= 0.5 * rms(paper, m_low)
    return (REPRODUCED if converges else DIFFERENT), text + (
        "" if converges else "; at t = Area/m the error does not decrease with m (M is near the "
        "identity: stationary interpolation)"), "interpolation.csv"


def c14(sep: pd.DataFrame, corr: pd.DataFrame) -> Found:
    """Descriptors, from ``separation.csv`` (one row per descriptor: biharmonic, heat) and
    ``correspondence_summary.csv`` (group, landmarks, descriptor, mean_error, within_0_25)."""
    b, h = (sep[sep.descriptor == k].iloc[0] for k in ("biharmonic", "heat"))
    distinguishes = (b.min_relative_distance > h.min_relative_distance
                     and b.close_pairs <= h.close_pairs)
    k = corr.landmarks.min()
    two = corr[corr.landmarks == k]
    worst = two.groupby("descriptor").agg(mean_error=("mean_error", "max"),
                                          within=("within_0_25", "min"))
    means = two.groupby("descriptor").mean_error.mean()
    # "dense map" (the paper: every point placed in the correct relative location), stated as a
    # Princeton-protocol threshold in every group of pairs: mean error <= 0.05 sqrt(area) (a few
    # edge lengths on a 3K-vertex human) and >= 90 % of the vertices within 0.25 (gross errors,
    # e.g. swapped limbs, on at most a tenth of the shape)
    dense = worst.mean_error["biharmonic"] <= 0.05 and worst.within["biharmonic"] >= 0.9
    text = (f"separation of {int(b.points)} points from z on {b.mesh}: closest pair at "
            f"{b.min_relative_distance:.3g} (B) vs {h.min_relative_distance:.3g} (heat) of the "
            f"median curve norm, {int(b.close_pairs)} vs {int(h.close_pairs)} of {int(b.pairs)} "
            f"pairs within {b.close_threshold:g}; {k} landmarks, mean geodesic error / sqrt(area) "
            f"over {', '.join(dict.fromkeys(two.group))}: "
            + ", ".join(f"{d} {means[d]:.3f}" for d in means.sort_values().index)
            + f"; B: worst group {worst.mean_error['biharmonic']:.3f}, "
            f"{worst.within['biharmonic']:.0%} within 0.25")
    verdict = REPRODUCED if distinguishes and dense else (DIFFERENT if distinguishes or dense
                                                          else NOT)
    return verdict, text, "correspondence_summary.csv"


def c15(growth: pd.DataFrame) -> Found:
    """B_t integrates to zero, P_t is 1 at y and nonnegative, from ``support_growth.csv`` (kind,
    center_residual, integral_residual, min_value): the three measured on the values.

    Every kernel is certified to TOLERANCE = 1e-5 or its job dies, so a bound at the tolerance could
    not fail; these are constraints of the QPs, met to rounding by an exact solve (1e-12 and below
    measured), so they are asked to EXACT = 1e-6: reproduced; to the certificate's tolerance only:
    with a difference; beyond it (nonnegativity is in the certificate only through its
    stationarity residual, in units of its amplification next to slivers): not reproduced.
    """
    needed = {"center_residual", "integral_residual", "min_value"}
    if not needed <= set(growth.columns):
        return (NOT_MEASURED, "support_growth.csv has no " + ", ".join(sorted(needed - set(growth.columns)))
                + " (written before C15 was measured on the values)", "support_growth.csv")
    p, b = growth[growth.kind == "prebiharmonic"], growth[growth.kind == "biharmonic"]
    center, integral, negative = (growth.center_residual.max(), b.integral_residual.max(),
                                  max(-p.min_value.min(), 0.0))
    worst = max(center, integral, negative)
    text = (f"over {2 * len(growth)} kernels (the {len(growth)} pairs t, t(1 + eps)): |f_y - 1| at most "
            f"{center:.1e}; |integral of B_t| / integral of |B_t| at most {integral:.1e}; min P_t "
            f"{p.min_value.min():.1e} (nonneg form); certified to {TOLERANCE:g} (worst KKT residual "
            f"{growth.kkt_worst.max():.1e}), asked to {EXACT:g}")
    verdict = REPRODUCED if worst <= EXACT else (DIFFERENT if worst <= TOLERANCE else NOT)
    return verdict, text, "support_growth.csv"


# (id, the paper's claim, its function, the tables in results/ it takes, in order)
CLAIMS = [
    ("C1", "local support: kernels vanish away from y for t < t_max", c1, ["support_growth.csv"]),
    ("C2", "gradual support: grows with t, through two-rings (P)", c2, ["support_growth.csv"]),
    ("C3", "P: t_max = Area and P_t = 1 beyond", c3, ["limits.csv"]),
    ("C4", "B: t >= t_max gives G(., y)/G(y, y) (paper: max difference 4e-7)", c4, ["limits.csv"]),
    ("C5", "partial model: kernel on a part containing its support equals the whole", c5,
     ["robustness_partial.csv"]),
    ("C6", "intrinsic: invariant to isometries", c6, ["robustness_deformation.csv"]),
    ("C7", "unique solution: different solvers agree", c7, ["solver_agreement.csv"]),
    ("C8", "robust to noise and tessellation (50K to 5K vertices)", c8,
     ["robustness_noise.csv", "robustness_tessellation.csv"]),
    ("C9", "P_t is never noticeably negative", c9, ["solver_agreement.csv"]),
    ("C10", "1D: the kernel for 2t is the kernel for t stretched twice", c10, ["figure2_1d.csv"]),
    ("C11", "time about linear in mesh size; heat by expm slows at large t, the spectral sum at "
     "small t", c11, ["table1.csv", "table1_slopes.csv"]),
    ("C12", "P forgets y at large t like heat; B keeps isocontours centred on y", c12, ["figure6.csv"]),
    ("C13", "RBF interpolation with P_t at t = Area/m reproduces the anchors", c13, ["interpolation.csv"]),
    ("C14", "B descriptors distinguish points better than heat; two landmarks give a dense map",
     c14, ["separation.csv", "correspondence_summary.csv"]),
    ("C15", "B_t integrates to zero; P_t is 1 at y and nonnegative", c15, ["support_growth.csv"]),
]

# beyond the paper (issue 19, the paper's future work): the kernels on point clouds and graphs; each
# a hypothesis judged like a claim, reported in beyond.csv and its own table of the report
BEYOND = [
    ("B1", "point clouds: the kernels of a cloud sampled on a surface converge to the mesh's as the "
     "density grows", point_clouds.verdict, ["point_clouds.csv"]),
    ("B2", "partial scans: a kernel inside a plane-cut cloud equals the whole cloud's (C5 without a "
     "mesh)", point_clouds.partial_verdict, ["point_clouds_partial.csv"]),
    ("B3", "graphs: on a k-NN graph of the digits, P_t or B_t classify as well as label spreading",
     graphs.verdict, ["graphs.csv"]),
]

# the Markdown tables of the report, in order: (file in results/, section title)
TABLES = [
    ("limits.md", "Limits (C3, C4)"),
    ("solver_agreement.md", "Solvers (C7, C9)"),
    ("figure2_1d.md", "1D stretching (C10)"),
    # --- robustness tables ---
    ("robustness_partial.md", "Partial models (C5)"),
    ("robustness_deformation.md", "Isometries and near-isometric deformations (C6)"),
    ("robustness_noise.md", "Noise (C8)"),
    ("robustness_tessellation.md", "Tessellation (C8)"),
    # --- application tables ---
    ("interpolation.md", "RBF interpolation (C13)"),
    ("correspondence_summary.md", "Correspondence by descriptors (C14)"),
    ("separation.md", "Separation of points by descriptor curves (C14)"),
    ("correspondence_meshes.md", "Correspondence pairs"),
    # --- timing tables ---
    ("table1.md", "Table 1: timings (C11)"),
    ("table1_slopes.md", "Table 1: log-log slopes (C11)"),
    ("figure6.md", "Figure 6: heat, P and B of matched support (C12)"),
    ("bench_solvers.md", "Solver benchmark, 28K bunny (issue 4)"),
    # --- hard meshes (no claim: how every method fares on slivers) ---
    ("hard_meshes.md", "Hard meshes: every method on slivers, caps, tiny areas, boundaries"),
    # --- beyond the paper ---
    ("point_clouds.md", "Point clouds against meshes (B1)"),
    ("point_clouds_noise.md", "Point clouds with noise (B1)"),
    ("point_clouds_partial.md", "Partial scans (B2)"),
    ("graphs_summary.md", "Graphs: semi-supervised classification of the digits (B3)"),
    ("datasets.md", "Data sets"),
]


def claims(results, measures=CLAIMS) -> pd.DataFrame:
    """Every claim of ``measures`` (:data:`CLAIMS`, or :data:`BEYOND`) measured on the tables in
    the folder ``results``.

    Returns
    -------
    DataFrame, one row per claim: id, paper (the claim), measured (text), verdict, table; a claim
    with one of its tables missing is "not measured"
    """
    results = Path(results)
    rows = []
    for claim_id, statement, measure, names in measures:
        paths = [results / name for name in names]
        if all(path.exists() for path in paths):
            verdict, measured, source = measure(*(pd.read_csv(path) for path in paths))
        else:
            verdict, measured, source = NOT_MEASURED, "no table in this config", ""
        rows.append({"id": claim_id, "paper": statement, "measured": measured, "verdict": verdict,
                     "table": source})
    return pd.DataFrame(rows)


def report_markdown(claims: pd.DataFrame, results, figures, beyond: pd.DataFrame | None = None) -> str:
    """The report: the claims table, the ``beyond`` table (:data:`BEYOND`) if given, then each of
    :data:`TABLES` found in ``results``, then every PNG in ``figures`` (linked relative to
    ``results``)."""
    results, figures = Path(results), Path(figures)
    sections = ["# msk reproduction report", "",
                "Each claim of Rustamov, *Multiscale Biharmonic Kernels* (SGP 2011), beside what this "
                "run measured. Verdicts are computed from the tables by `msk/repro/report.py`; "
                "provenance (commit, config, machine) is in `provenance.json`.", "",
                "## Claims", "", pipe_table(claims), ""]
    if beyond is not None:
        sections += ["## Beyond the paper", "", "The paper's future work (kernels on point clouds and "
                     "graphs), each question judged like a claim.", "", pipe_table(beyond), ""]
    for name, title in TABLES:
        if (results / name).exists():
            sections += [f"## {title}", "", (results / name).read_text(), ""]
    sections += ["## Figures", ""]
    for png in sorted(figures.glob("*.png")):
        sections += [f"![{png.stem}]({os.path.relpath(png, results)})", ""]
    return "\n".join(sections)


def main(snakemake) -> None:
    """Rule ``report``: params results, figures (folders); outputs claims and beyond (CSV, of
    :data:`CLAIMS` and :data:`BEYOND`), report (Markdown)."""
    log = start_log(snakemake)
    found = claims(snakemake.params.results)
    further = claims(snakemake.params.results, BEYOND)
    for claim_id, verdict in zip([*found.id, *further.id], [*found.verdict, *further.verdict]):
        log.info("%s: %s", claim_id, verdict)
    write_table(found, snakemake.output.claims)
    write_table(further, snakemake.output.beyond)
    with atomic_path(snakemake.output.report) as tmp:
        Path(tmp).write_text(report_markdown(found, snakemake.params.results, snakemake.params.figures,
                                             further))


def check_main(snakemake) -> None:
    """Rule ``check_verdicts``: fail if a claim's verdict is worse than in ``input.baseline``.

    Inputs current and baseline (claims.csv), params unchecked (claim ids), output[0] a one-line
    summary; raises SystemExit naming the regressed claims.
    """
    log = start_log(snakemake)
    baseline = pd.read_csv(snakemake.input.baseline)
    current = pd.read_csv(snakemake.input.current)
    unchecked = snakemake.params.unchecked
    regressed = verdict_regressions(baseline, current, unchecked=unchecked)
    for line in regressed:
        log.error("verdict regressed: %s", line)
    if regressed:
        raise SystemExit(f"{len(regressed)} claim verdicts regressed from {snakemake.input.baseline}: "
                         + "; ".join(regressed))
    with atomic_path(snakemake.output[0]) as tmp, open(tmp, "w") as fh:
        fh.write(f"{len(baseline) - len(unchecked)} claims, none worse than in "
                 f"{snakemake.input.baseline}; not checked: {', '.join(unchecked) or 'none'}\n")
    log.info("%d claims checked against %s", len(baseline), snakemake.input.baseline)

