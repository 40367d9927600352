"""The tables measured on the figures (msk.repro.figures) against theorems and hand-made inputs:
in 1D the kernel for 2t is the kernel for t stretched twice (C10, to the claim's 2 % on the
width ratio); P_t at t_max is 1 on the whole mesh (C3); two equal curves are at distance 0; the
principal coordinates of an axis-aligned rectangle are its x and y."""

import numpy as np
import pandas as pd
import pytest

import msk
from msk.kernel import kernel
from msk.mesh import Mesh
from msk.repro.figures import (
    centring_summary,
    path_stretching,
    principal_function,
    separation_points,
    separation_table,
    support_table,
)
from msk.repro.workflow import load_kernel, save_kernel
from msk.shapes import Path1D


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
def test_1d_support_width_ratio_is_the_budget_ratio(kind):
    path = Path1D(n=801, length=2.0)
    curves, row = path_stretching(path, kind, (0.1, 0.2))
    assert set(curves) == {0.1, 0.2} and all(len(v) == path.n for v in curves.values())
    assert row["expected_ratio"] == pytest.approx(2.0)
    # the claim C10 asks for 2 %
    assert abs(row["width_ratio"] / row["expected_ratio"] - 1) <= 0.02
    assert row["max_abs_diff_stretched"] <= 2e-2
    assert curves[0.1][path.n // 2] == pytest.approx(1.0, abs=1e-6)     # 1 at the centre


def test_support_table_of_kernels_at_and_below_t_max(tmp_path):
    patch = msk.patch(n=11)
    stored = []
    for i, scale in enumerate([0.05, 1.0]):
        save_kernel(tmp_path / f"{i}.npz", kernel(patch, 60, "prebiharmonic", scale=scale))
        stored.append(load_kernel(tmp_path / f"{i}.npz"))
    table = support_table(patch, stored)
    small, full = table.iloc[0], table.iloc[1]
    # C3: P_t = 1 everywhere at t = t_max = Area
    assert full.t_max == pytest.approx(patch.area)
    assert full.support_vertices == patch.n_vertices
    assert full.support_area_fraction == pytest.approx(1.0)
    assert full.min_value == pytest.approx(1.0, abs=1e-5)
    assert 0 < small.support_area_fraction < 1 and small.support_vertices < patch.n_vertices
    assert small.min_value >= -1e-7                          # P_t is nonnegative


def test_separation_table_finds_equal_curves():
    times = np.array([0.1, 0.5, 1.0])
    points = np.array([7, 3, 9])
    b = np.array([[1.0, 2.0, 2.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])   # points 3, 9 alike
    h = np.array([[3.0, 0.0, 4.0], [0.0, 0.0, 0.0], [0.0, 5.0, 0.0]])
    table, found = separation_table("s", 1, points, {"biharmonic": (b, times),
                                                     "heat": (h, times)}, close=0.05)
    row = table.set_index("descriptor").loc["biharmonic"]
    assert row.min_relative_distance == 0 and (row.closest_a, row.closest_b) == (3, 9)
    assert row.close_pairs == 1 and row.pairs == 3 and row.points == 3 and row.scales == 3
    heat = table.set_index("descriptor").loc["heat"]
    # norms 5, 0, 5 (median 5); distances 5 (7-3), sqrt(50) (7-9), 5 (3-9): the first pair wins
    assert heat.min_relative_distance == pytest.approx(1.0)
    assert (heat.closest_a, heat.closest_b) == (7, 3)
    assert heat.close_pairs == 0
    assert set(found) == {"biharmonic", "heat"}


def test_separation_points_leave_out_the_landmark():
    patch = msk.patch(n=11)
    first = separation_points(patch, -1, 5, seed=0)        # -1: no vertex is left out
    z = int(first[2])
    points = separation_points(patch, z, 5, seed=0)
    assert len(points) == 5 and z not in points and len(set(points.tolist())) == 5
    assert list(points[:2]) == list(first[:2])


def test_principal_function_of_a_rectangle():
    x, y = np.meshgrid(np.linspace(-2, 2, 9), np.linspace(-1, 1, 5), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    # the rectangle [-2, 2] x [-1, 1]: principal axes x (longer) then y, each scaled to [-1, 1]
    mesh = Mesh(V, _grid_faces(9, 5), name="rect")
    f = principal_function(mesh)
    expected = [(sx * x.ravel() / 2 + sy * y.ravel()) / 2 for sx in (1, -1) for sy in (1, -1)]
    assert min(np.abs(f - e).max() for e in expected) <= 1e-12


def _grid_faces(nx, ny):
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    a, b = (i * ny + j).ravel(), ((i + 1) * ny + j).ravel()
    return np.concatenate([np.stack([a, b, b + 1], 1), np.stack([a, b + 1, a + 1], 1)])


def test_centring_summary_one_row_per_kernel_and_a_column_per_level():
    rows = []
    for kernel_label, scale, circ in (("heat", np.nan, (0.1, 0.2)), ("P", 0.01, (0.3, 0.4))):
        for level, c in zip((0.25, 0.5), circ):
            rows.append({"heat_t": 0.5, "kernel": kernel_label, "scale": scale, "level": level,
                         "support_area_fraction": 0.1, "max_drift": 0.0, "centroid_drift": 0.01,
                         "circularity": c})
    summary = centring_summary(pd.DataFrame(rows))
    assert list(summary.kernel) == ["heat", "P"]
    assert list(summary.columns[-2:]) == ["circularity at 0.25 max", "circularity at 0.5 max"]
    assert summary.iloc[1]["circularity at 0.5 max"] == 0.4 and summary.iloc[1].scale == 0.01
