"""Table 1 (msk.repro.table1): the gathering of per-mesh timings into the table, its slopes and the
speed-ups, on timings built here; and the timing of one mesh with its cap and skips."""

import numpy as np
import pandas as pd
import pytest

from msk.repro import table1
from msk.repro.table1 import SOLVERS, gather, within_slope

SCALES = [0.25, 0.0625]
SIZES = [1000, 2000, 4000, 8000]


def timings(seconds, shape="bunny", sizes=SIZES, status=None):
    """One row per call as rule table1_time writes them: every method of Table 1 at ``SCALES`` on
    ``shape`` at ``sizes``, ``seconds(family, method, scale, n)`` CPU seconds each (wall the same),
    ``status(family, method, scale, n)`` (default "ok"; not "ok": no time)."""
    rows = []
    for n in sizes:
        mesh = {"shape": shape, "target_vertices": n, "mesh": f"{shape}-{n}", "vertices": n,
                "stiffness": 2.0}
        rows.append(mesh | {"family": "B", "method": "tmax", "scale": np.nan, "centre": 0, "repeat": 0,
                            "seconds": 0.01, "status": "ok"})
        for family, methods in (("B", SOLVERS), ("P", SOLVERS), ("heat", ["expm", "spectral"])):
            for method in methods:
                for scale in SCALES:
                    state = status(family, method, scale, n) if status else "ok"
                    s = seconds(family, method, scale, n) if state == "ok" else np.nan
                    rows.append(mesh | {"family": family, "method": method, "scale": scale, "centre": 0,
                                        "repeat": 0, "seconds": s, "cpu_seconds": s, "status": state})
    return pd.DataFrame(rows)


def power(p):
    """Times c n^p, with a different c for every series (family, method, scale)."""
    def seconds(family, method, scale, n):
        c = 1e-4 * (1 + ["B", "P", "heat"].index(family)) * (1 + 0.5 * len(method)) / scale
        return c * n ** p
    return seconds


def test_slopes_of_times_growing_as_n_to_the_1_5():
    table, _, slopes = gather([timings(power(1.5)), timings(power(3.0), shape="cow", sizes=[1500, 3000])],
                              cap=600)
    assert set(slopes["shape"]) == {"bunny"}                   # the first shape's meshes only
    # per method and scale (4 kernel ones and 2 heat ones, 2 scales each), the max over the scales,
    # and pooled over B, P and the scales (whole-mesh QP, auto)
    assert len(slopes) == 8 * 3 + 2
    assert np.allclose(slopes.slope, 1.5, rtol=0, atol=1e-9)
    assert (slopes.meshes == len(SIZES)).all() and (slopes.largest_vertices == 8000).all()
    assert len(table) == len(SIZES) * (1 + 8 * 2) + 2 * (1 + 8 * 2) and (table.cap_seconds == 600).all()


def test_calls_over_the_cap_leave_the_slopes():
    def status(family, method, scale, n):
        return "over cap" if (method, scale, n) == ("clarabel", 0.25, 8000) else "ok"

    _, text, slopes = gather([timings(power(1.5), status=status)], cap=4)
    one = slopes[(slopes.family == "B") & (slopes.method == "clarabel")].set_index("scale")
    # three meshes left at t_max/4 (still 1.5); the max over t only where every scale finished
    assert one.loc["1/4"].meshes == 3 and one.loc["1/4"].slope == pytest.approx(1.5, abs=1e-9)
    assert one.loc["max"].meshes == 3 and one.loc["1/16"].meshes == 4
    assert "| >4 " in text


def test_within_slope_fits_one_slope_with_an_intercept_per_group():
    x = np.array([1.0, 2.0, 4.0])
    assert within_slope([(x, 3 * x**2), (x, 7 * x**2), (x[:2], 0.1 * x[:2] ** 2)]) == pytest.approx(2.0)
    # a group at one size only has no slope to give
    assert np.isnan(within_slope([(x[:1], x[:1])]))


def whole_mesh(table):
    return (table.family != "heat") & table.method.isin(table1.WHOLE_MESH)


def test_the_pooled_interval_of_a_power_law_is_its_power_and_none_below_three_meshes():
    low, high = table1.pooled_interval(timings(power(1.5)), "bunny", table1.WHOLE_MESH)
    assert low == pytest.approx(1.5, abs=1e-9) and high == pytest.approx(1.5, abs=1e-9)
    assert np.isnan(table1.pooled_interval(timings(power(1.5), sizes=SIZES[:2]), "bunny",
                                           table1.WHOLE_MESH)).all()


def test_the_pooled_interval_draws_the_meshes_and_the_calls_of_each_cell():
    # the 4000-vertex mesh timed under load: every call 1.5x slower
    table = timings(power(1.5))
    table.loc[whole_mesh(table) & (table.vertices == 4000), ["seconds", "cpu_seconds"]] *= 1.5
    _, _, slopes = gather([table], cap=600)
    slope = slopes.set_index("method").slope["whole-mesh QP"]
    low, high = table1.pooled_interval(table, "bunny", table1.WHOLE_MESH)
    assert low < 1.5 < high and low < slope < high
    assert (low, high) == table1.pooled_interval(table, "bunny", table1.WHOLE_MESH)    # seeded
    # three centres a cell at 8000 vertices, one 3x slower: the medians (and the slope) are the
    # power's, the draws that take the slow centre twice are not
    table = timings(power(1.5))
    big = table[whole_mesh(table) & (table.vertices == 8000)]
    slow = big.assign(centre=2, seconds=3 * big.seconds, cpu_seconds=3 * big.cpu_seconds)
    table = pd.concat([table, big.assign(centre=1), slow], ignore_index=True)
    low, high = table1.pooled_interval(table, "bunny", table1.WHOLE_MESH)
    assert low == pytest.approx(1.5, abs=1e-9) and high > 1.6


def test_a_cells_median_is_over_centres_of_each_centres_median_over_its_repeats():
    # centre 0 repeated three times at 0.1 s (and 0.4 s wall), centres 1 and 2 timed once at 1
    # and 2 s: pooled, the median would be 0.1 s; over the centres' medians it is 1 s
    table = timings(lambda *_: 1.0, sizes=[2000])
    one = table[(table.family == "B") & (table.method == "auto") & (table.scale == 0.25)]
    fast = [one.assign(repeat=r, seconds=0.4, cpu_seconds=0.1) for r in range(3)]
    table = pd.concat([table.drop(one.index), *fast, one.assign(centre=1),
                       one.assign(centre=2, seconds=2.0, cpu_seconds=2.0)], ignore_index=True)
    cell = table1.cells(table).set_index(["family", "method", "scale"]).loc[("B", "auto", 0.25)]
    assert cell.median_seconds == pytest.approx(1.0) and cell.median_wall_seconds == pytest.approx(1.0)
    assert cell.calls == 5 and not cell.capped


def test_the_papers_row_of_a_mesh_is_within_ten_percent():
    assert table1.paper_row(2100) == 0 and table1.paper_row(27000) == 4
    assert table1.paper_row(3000) is None and table1.paper_row(60000) is None
    assert table1.paper_value("expm", 4, 0) == ">600" and table1.paper_value("B", 0, 0) == "0.47"


def test_speedup_of_auto_over_whole_mesh_clarabel():
    def seconds(family, method, scale, n):
        return {"auto": 0.5, "clarabel": 2.0}.get(method, 1.0)

    def status(family, method, scale, n):
        return "over cap" if (family, method) == ("P", "clarabel") else "ok"

    cell = table1.cells(timings(seconds, sizes=[2000], status=status))
    text = table1.speedups(cell, cap=4)
    row = [c.strip() for c in text.splitlines()[-1].split("|")[3:-1]]
    # B: 2 / 0.5; P: over the 4 s cap, at least 4 / 0.5; t_max/64 and /256 not timed
    assert row == ["4", "4", "-", "-", ">=8", ">=8", "-", "-"]


def test_a_kernel_method_skips_its_later_scales_only_after_two_in_a_row_over_the_cap():
    # heat: its time grows along the order, one over the cap is enough
    assert not table1.skips_rest([], monotone=True) and not table1.skips_rest([False], monotone=True)
    assert table1.skips_rest([False, True], monotone=True)
    # kernels: B_t at t_max/4 may be cheaper than at t_max/16 (the whole mesh), so one over is not
    assert not table1.skips_rest([False, True], monotone=False)
    assert not table1.skips_rest([True, False, True], monotone=False)
    assert table1.skips_rest([False, True, True], monotone=False)
