"""The claims' verdicts (msk.repro.report): each claim function on small tables built here, with the
columns of the workflow's tables, driven to each verdict its logic can give."""

import numpy as np
import pandas as pd
import pytest

from msk.repro import report
from msk.repro.report import DIFFERENT, INCONCLUSIVE, NOT, NOT_MEASURED, REPRODUCED
from msk.repro.table1 import gather
from msk.repro.workflow import VERDICTS, write_table


def df(**columns):
    return pd.DataFrame(columns)


def verdict(found):
    assert found[0] in VERDICTS
    return found[0]


# --- C1, C2, C15: support_growth.csv ---
def growth(fraction=0.4, b_fraction=0.3, outside=0, small=0.01, center=1e-12, integral=1e-14,
           low=0.0):
    """Two kinds, two scales each: at scale ``small`` the prebiharmonic support has ``fraction`` of
    the area and ``outside``, the biharmonic ``b_fraction``; at scale 0.5 the whole area (not
    counted by C1). C15's values: P_t's ``center`` residual and minimum ``low``, B_t's
    ``integral`` residual; B_t's negative values and P_t's larger KKT residual not counted."""
    return df(kind=["prebiharmonic", "prebiharmonic", "biharmonic", "biharmonic"],
              scale=[small, 0.5, small, 0.5], eps=0.01,
              support_area_fraction=[fraction, 1.0, b_fraction, 1.0],
              outside_two_ring=[outside, 0, 1, 0], lost_vertices=[0, 0, 1, 0],
              kkt_worst=[9e-6, 1e-8, 1e-7, 1e-8], center_residual=[center, 0, 1e-13, 0],
              integral_residual=[0, 0, integral, 1e-15], min_value=[low, 0, -0.3, -0.2])


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED),
    ({"small": 1 / 64, "fraction": 0.5}, REPRODUCED),     # the bound and the scale inclusive
    ({"b_fraction": 0.6}, DIFFERENT),                     # P local, B not
    ({"fraction": 0.9}, DIFFERENT),
    ({"fraction": 0.99, "b_fraction": 0.7}, NOT),         # neither: not only a whole-surface support
    ({"small": 0.02}, INCONCLUSIVE),                      # no scale at or below t_max/64
])
def test_c1_local_support_at_most_half_the_area_up_to_t_max_over_64(kwargs, expected):
    found = report.c1(growth(**kwargs))
    assert verdict(found) == expected
    if expected != INCONCLUSIVE:
        assert "for t <= t_max/64 (local: at most 50%)" in found[1]
    else:
        assert found[1] == "no scale at or below t_max/64 (smallest t_max/50)"


@pytest.mark.parametrize(("outside", "expected"), [(0, REPRODUCED), (3, NOT)])
def test_c2_counts_the_steps_leaving_the_two_ring_and_judges_by_p(outside, expected):
    found = report.c2(growth(outside=outside))
    # B leaving the two-ring is not the claim (P's support grows through two-rings)
    assert verdict(found) == expected
    assert "biharmonic: from t to t(1 + 0.01), 1 of 2 steps leave the two-ring (1 drop a vertex)" in found[1]
    assert f"prebiharmonic: from t to t(1 + 0.01), {int(outside > 0)} of 2 steps" in found[1]


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED),
    ({"center": 1e-6, "integral": 1e-6, "low": -1e-6}, REPRODUCED),       # the bound inclusive
    ({"center": 5e-6}, DIFFERENT),          # certified (to 1e-5), not exact: f_y off by 5e-6
    ({"integral": 2e-6}, DIFFERENT),
    ({"low": -1e-5}, DIFFERENT),
    ({"low": -1e-4}, NOT),                  # P_t negative beyond the tolerance
    ({"center": 2e-5}, NOT),
])
def test_c15_the_constraints_on_the_values_to_1e_6(kwargs, expected):
    found = report.c15(growth(**kwargs))
    assert verdict(found) == expected
    assert found[1].startswith("over 8 kernels (the 4 pairs t, t(1 + eps))")
    assert "(worst KKT residual 9.0e-06), asked to 1e-06" in found[1]


def test_c15_not_measured_on_a_table_without_the_values():
    found = report.c15(growth().drop(columns=["center_residual", "min_value"]))
    assert verdict(found) == NOT_MEASURED and "has no center_residual, min_value" in found[1]


# --- C3, C4: limits.csv ---
def limits(p_above, p_at, b_above, b_at):
    """The deviations from the limit just above t_max (t = 1.05 t_max) and at it, of P and of B."""
    return df(kind=["prebiharmonic", "prebiharmonic", "biharmonic", "biharmonic"], scale=[1.0, 1.05] * 2,
              max_abs_deviation=[p_at, p_above, b_at, b_above])


@pytest.mark.parametrize(("above", "at", "expected"), [
    (1e-12, 4e-6, REPRODUCED), (1e-5, 1e-5, REPRODUCED),        # the tolerance inclusive
    (1e-12, 1e-3, DIFFERENT),                                   # degenerate at t_max only
    (1e-3, 1e-12, NOT), (2e-5, 1e-12, NOT),
])
def test_c3_limit_beyond_t_max_exact_and_at_it(above, at, expected):
    found = report.c3(limits(above, at, 1.0, 1.0))              # B's large deviations not looked at
    assert verdict(found) == expected and found[1].startswith(f"max |QP - limit| = {above:.1e} just above")


@pytest.mark.parametrize(("above", "at", "expected"), [
    (1e-9, 1e-9, REPRODUCED), (1e-9, 3e-3, DIFFERENT), (1e-4, 1e-12, NOT),
])
def test_c4_is_the_biharmonic_rows_with_the_papers_figure(above, at, expected):
    found = report.c4(limits(1.0, 1.0, above, at))              # P's large deviations not looked at
    assert verdict(found) == expected and found[1].endswith(f"{at:.1e} at t = t_max exactly (degenerate QP); "
                                                            "paper: 4e-07")


# --- C5, C6, C8: robustness tables ---
def partial(exact_max=1e-9, cut_rms=0.01, cut_outside=0.005):
    """A vertex-sharing part (``submesh``, support inside) and a remeshed cut; a third kernel whose
    support crosses the cut (its difference is reported, not judged)."""
    return df(variant=["submesh", "cut-z", "cut-z"], support_outside_part=[0.0, cut_outside, 0.3],
              max_abs=[exact_max, 0.02, 0.4], rms_support=[0.0, cut_rms, 0.2])


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED),
    ({"cut_rms": 0.08}, DIFFERENT),
    ({"exact_max": 1e-4}, NOT),
    ({"cut_outside": 0.02}, NOT),      # 2 % of the support off the remeshed cut: none holds its support
])
def test_c5_partial_models(kwargs, expected):
    found = report.c5(partial(**kwargs))
    assert verdict(found) == expected
    if "cut_outside" in kwargs:
        assert found[1].endswith("(no kernel with its support inside a part)")
    else:
        assert "(30.0% to 30.0% of it outside)" in found[1]


def deformation(control=1e-10, bent_rms=0.01):
    return df(variant=["rigid", "scaled", "bent", "bent"], max_abs=[control, control, 0.05, 0.04],
              rms_support=[0.0, 0.0, bent_rms, bent_rms / 2], edge_distortion_p95=[0, 0, 0.04, 0.04])


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED), ({"bent_rms": 0.05}, REPRODUCED), ({"bent_rms": 0.09}, DIFFERENT),
    ({"control": 1e-5}, NOT), ({"control": 1e-5, "bent_rms": 0.001}, NOT),
])
def test_c6_isometries(kwargs, expected):
    found = report.c6(deformation(**kwargs))
    rms = kwargs.get("bent_rms", 0.01)
    assert verdict(found) == expected
    assert f"bent (edge change p95 4.0%) RMS on the support {rms:.3f}" in found[1]


def noise_and_tessellation(noise_rms, tess_rms):
    noise = df(sigma=[0.1, 0.5], direction="normal", mesh="cow", rms_support=[0.01, noise_rms],
               max_abs=[0.05, 0.2])
    tess = df(variant_n_vertices=[1000, 2000], n_vertices=2904, mesh="cow", rms_support=[tess_rms, 0.01],
              centre_offset=[0.5, 0.0], max_abs=[0.1, 0.03])
    return noise, tess


@pytest.mark.parametrize(("noise_rms", "tess_rms", "expected"),
                         [(0.04, 0.03, REPRODUCED), (0.07, 0.03, DIFFERENT), (0.04, 0.09, DIFFERENT),
                          (0.2, 0.03, NOT), (0.04, 0.11, NOT)])
def test_c8_robust_within_5_percent_with_a_difference_within_10(noise_rms, tess_rms, expected):
    found = report.c8(*noise_and_tessellation(noise_rms, tess_rms))
    assert verdict(found) == expected
    # the sizes from the finest down
    assert "decimation of cow (2904 vertices) to 2000, 1000" in found[1]


# --- C7, C9: solver_agreement.csv ---
def agreement(diff=1e-8, low=-1e-3, osqp_by="osqp"):
    """Clarabel (the reference), OSQP certified by ``osqp_by``; SCS polished, ECOS fallen back to
    Clarabel, MOSEK not certified (their differences not judged)."""
    return df(solver=["clarabel", "osqp", "scs", "ecos", "mosek"],
              certified_by=["clarabel", osqp_by, "scs+polish", "clarabel", "none"],
              max_abs_diff_vs_clarabel=[0.0, diff, 2e-8, 1.0, np.nan],
              formulation=["exact", "exact", "nonneg", "nonneg", "exact"],
              kind="prebiharmonic", min_value=[low, 0.0, -1.0, -1.0, np.nan])


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED), ({"diff": 1e-5}, REPRODUCED), ({"diff": 2e-5}, NOT),
    ({"osqp_by": "osqp+descent"}, INCONCLUSIVE),     # no solver but the reference certified alone
])
def test_c7_solvers_certified_alone_agree_with_clarabel(kwargs, expected):
    found = report.c7(agreement(**kwargs))
    assert verdict(found) == expected
    assert found[1].endswith(", 1 only by a fallback solver, 1 not certified")
    if expected == INCONCLUSIVE:
        assert found[1].startswith("0 solves by 0 solvers") and "(descent, polish; to 2.0e-08)" in found[1]
    else:
        assert found[1].startswith("1 solves by 1 solvers besides Clarabel, each certified alone, ")
        assert ("; 1 more certified after active-set steps from the solver's answer (polish; to 2.0e-08)"
                in found[1])


@pytest.mark.parametrize(("low", "expected"), [(-0.008, REPRODUCED), (-0.03, DIFFERENT), (-0.06, NOT)])
def test_c9_exact_form_minimum(low, expected):
    assert verdict(report.c9(agreement(low=low))) == expected    # the nonneg -1.0 not counted


# --- C10: figure2_1d.csv ---
@pytest.mark.parametrize(("ratio", "diff", "expected"),
                         [(2.02, 1e-3, REPRODUCED), (2.1, 1e-3, NOT), (2.0, 1e-2, NOT)])
def test_c10_stretching(ratio, diff, expected):
    one_d = df(width_ratio=[2.0, ratio], expected_ratio=2.0, max_abs_diff_stretched=[1e-4, diff])
    assert verdict(report.c10(one_d)) == expected


# --- C11: table1.csv and table1_slopes.csv ---
def timings(power=1.2, heat_as_paper=True, cap=4.0, load=1.0):
    """One row per call, as table1_time writes them: bunny at three sizes and a cow; kernel times
    c |V|^power, ``load`` times that on the middle bunny (timed while the machine was busy: the
    slope is the power's, those of the pairs of meshes are not); the heat kernel 10x slower at
    large t by expm and at small t by the spectral sum (or the reverse). The cow's whole-mesh P_t
    is 3 s."""
    rows = []
    for shape, n in (("bunny", 1000), ("bunny", 2000), ("bunny", 4000), ("cow", 1600)):
        mesh = {"shape": shape, "target_vertices": n, "mesh": f"{shape}{n}", "vertices": n,
                "stiffness": 1.0, "centre": 0}
        rows.append(mesh | {"family": "B", "method": "tmax", "scale": np.nan, "seconds": 0.01,
                            "cpu_seconds": np.nan, "status": "ok"})
        for family in ("B", "P"):
            for method in ("auto", "clarabel"):
                for scale in (0.25, 0.00390625):
                    seconds = 3.0 if shape == "cow" else 1e-3 * n ** power * (load if n == 2000 else 1)
                    rows.append(mesh | {"family": family, "method": method, "scale": scale,
                                        "seconds": seconds, "cpu_seconds": seconds, "status": "ok"})
        for method, slow_t in (("expm", 0.25), ("spectral", 0.00390625)):
            if not heat_as_paper:
                slow_t = 0.25 + 0.00390625 - slow_t
            for t in (0.25, 0.00390625):
                seconds = 0.1 * (10 if t == slow_t else 1)
                rows.append(mesh | {"family": "heat", "method": method, "scale": t, "seconds": seconds,
                                    "cpu_seconds": seconds, "status": "ok"})
    table = pd.DataFrame(rows)
    table["cap_seconds"] = cap
    return table


def table1_inputs(**kwargs):
    table, _, slopes = gather([timings(**kwargs)], 4.0)
    return table, slopes


def test_c11_linear_time_and_the_papers_heat_pattern():
    found = report.c11(*table1_inputs())
    assert verdict(found) == REPRODUCED
    assert "whole-mesh QP (Clarabel) B 1.20, P 1.20" in found[1]
    assert ("whole-mesh QP 1.20 (95% interval 1.20 to 1.20, bootstrap over the meshes and the centres of "
            "each cell") in found[1]
    assert "expm 10x slower at t = 0.25 than at t = 0.00390625 (1000 vertices)" in found[1]
    assert "3 s on cow (1600 vertices), " in found[1]


@pytest.mark.parametrize(("power", "load", "heat_as_paper", "expected"), [
    (1.2, 1.0, True, REPRODUCED),
    (1.0, 1.2, True, REPRODUCED),        # pairs of meshes at 1.26 and 0.74: inside 1.5
    (1.2, 1.0, False, DIFFERENT),        # linear, the heat pattern reversed
    (1.45, 2.0, True, INCONCLUSIVE),     # slope 1.45, pairs at 2.45 and 0.45: across 1.5
    (1.45, 2.0, False, INCONCLUSIVE),
    (2.0, 1.0, True, NOT),
    (2.0, 1.2, True, NOT),               # pairs at 2.26 and 1.74: above 1.5
])
def test_c11_judged_by_the_slopes_interval(power, load, heat_as_paper, expected):
    found = report.c11(*table1_inputs(power=power, load=load, heat_as_paper=heat_as_paper))
    assert verdict(found) == expected and f"whole-mesh QP {power:.2f} (95% interval" in found[1]


def test_c11_a_capped_slow_end_counts_as_the_cap():
    table = timings()
    slow = (table.method == "expm") & (table.scale == 0.25)
    table.loc[slow, ["seconds", "cpu_seconds", "status"]] = [np.nan, np.nan, "over cap"]
    table, _, slopes = gather([table], 4.0)
    found = report.c11(table, slopes)
    # cap 4 s over 0.1 s: at least 40x
    assert "expm >= 40x slower" in found[1] and verdict(found) == REPRODUCED


# --- C12: figure6.csv ---
def centring(p_drift=0.5, heat_drift=0.5, b_drift=0.05, b_circularity=0.01):
    rows = []
    for heat_t in (0.01, 0.1):
        for level in (0.25, 0.75):
            for kernel, drift, circularity in (("heat", heat_drift, 0.1), ("P", p_drift, 0.1),
                                               ("B", b_drift, b_circularity)):
                big = heat_t == 0.1
                if level == 0.25:         # the outer isoline: not the one judged
                    drift, circularity = 9.0, 9.0
                rows.append({"heat_t": heat_t, "level": level, "kernel": kernel,
                             "max_drift": drift if big else 0.0, "centroid_drift": 0.0,
                             "circularity": circularity, "support_area_fraction": 0.9})
    return pd.DataFrame(rows)


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED),
    ({"b_drift": 0.5}, DIFFERENT),                      # all forget y
    ({"b_circularity": 0.08}, DIFFERENT),               # B's isoline not round
    ({"p_drift": 0.0, "heat_drift": 0.0}, DIFFERENT),   # all keep y
    ({"p_drift": 0.0, "b_drift": 0.5}, NOT),
])
def test_c12_p_and_heat_forget_y_b_keeps_it(kwargs, expected):
    found = report.c12(centring(**kwargs))
    assert verdict(found) == expected and "isoline at 0.75 max" in found[1]
    assert f"B {kwargs.get('b_drift', 0.05):.2f}; of the half-maximum centroid" in found[1]


# --- C13: interpolation.csv ---
def interpolation(residual=1e-15, paper_rms_high=0.05, fixed_rms_high=0.003, fixed_kernel="prebiharmonic"):
    """The paper's P_t (t = Area/m) and a fixed-scale one (``fixed_kernel``) at m = 8 and 32."""
    methods = ["P_t, t = Area/m", "P_t, t = 0.4 Area"]
    return df(method=methods * 2, kernel=["prebiharmonic", fixed_kernel] * 2, anchors=[8, 8, 32, 32],
              anchor_residual=[residual, 0, 0, 0], condition=[2.0, 20.0, 2.5, 30.0],
              rms_error=[0.2, 0.03, paper_rms_high, fixed_rms_high])


@pytest.mark.parametrize(("kwargs", "expected", "says"), [
    ({}, REPRODUCED, "cond(M) = 2 to 2.5"),
    ({"paper_rms_high": 0.1}, REPRODUCED, "P_t, t = Area/m 0.2 -> 0.1"),             # halved
    ({"paper_rms_high": 0.15}, DIFFERENT, "stationary interpolation"),
    ({"residual": 1e-6}, NOT, "anchors reproduced to 1.0e-06"),
    # interpolates the anchors but not z: the fixed-scale error must fall by sqrt(32 / 8) = 2
    ({"fixed_rms_high": 0.016}, NOT, "P_t, t = 0.4 Area: error not down by 2x"),
    ({"fixed_rms_high": 0.015}, REPRODUCED, "P_t, t = 0.4 Area 0.03 -> 0.015"),
    ({"fixed_kernel": "heat"}, INCONCLUSIVE, "no fixed-scale P_t"),
])
def test_c13_anchors_attained_and_the_error_falls_with_m(kwargs, expected, says):
    found = report.c13(interpolation(**kwargs))
    assert verdict(found) == expected and says in found[1]


# --- C14: separation.csv and correspondence_summary.csv ---
def descriptors(b_distance=0.01, b_error=0.01):
    sep = df(mesh="bone", descriptor=["biharmonic", "heat"], points=8,
             min_relative_distance=[b_distance, 0.005], close_threshold=0.05, close_pairs=[1, 3], pairs=28)
    corr = df(group=["bent", "bent", "pose", "pose", "bent"], landmarks=[2, 2, 2, 2, 3],
              descriptor=["biharmonic", "heat", "biharmonic", "heat", "biharmonic"],
              mean_error=[0.005, 0.1, b_error, 0.2, 0.9], within_0_25=[1.0, 0.8, 0.95, 0.7, 0.0])
    return sep, corr


@pytest.mark.parametrize(("kwargs", "expected"), [
    ({}, REPRODUCED),
    ({"b_error": 0.1}, DIFFERENT),                      # not dense
    ({"b_distance": 0.001}, DIFFERENT),                 # closer than heat's
    ({"b_distance": 0.001, "b_error": 0.1}, NOT),
])
def test_c14_distinguishes_and_dense(kwargs, expected):
    found = report.c14(*descriptors(**kwargs))
    # the 3-landmark row (worse) is not the claim: two landmarks are
    assert verdict(found) == expected
    assert f"B: worst group {kwargs.get('b_error', 0.01):.3f}, 95% within 0.25" in found[1]


# --- the report of a results folder ---
def test_claims_not_measured_without_their_tables_and_the_report_lists_what_is_there(tmp_path):
    results, figures = tmp_path / "results", tmp_path / "figures"
    results.mkdir()
    figures.mkdir()
    write_table(growth(), results / "support_growth.csv")
    (results / "limits.md").write_text("| a |\n")
    (figures / "figure1.png").write_bytes(b"")
    found = report.claims(results)
    assert list(found.id) == [f"C{i}" for i in range(1, 16)]
    measured = found.set_index("id").verdict
    assert (measured[["C1", "C2", "C15"]] == REPRODUCED).all()
    assert (measured.drop(["C1", "C2", "C15"]) == NOT_MEASURED).all()
    text = report.report_markdown(found, results, figures)
    assert "## Limits (C3, C4)\n\n| a |\n" in text and "## Solvers" not in text
    assert "![figure1](../figures/figure1.png)" in text
