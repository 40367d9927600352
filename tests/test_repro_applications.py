"""The applications' tables (msk.repro.applications) against hand-derived values: a uniformly
scaled copy changes every edge by the factor and the area by its square; a map that reflects a unit
square has the errors |2x - 1|; interpolants reproduce their anchors, and P_t's budget is the area
over m (the paper's choice) or the fixed fraction of t_max = Area (C3)."""

import numpy as np
import pandas as pd
import pytest

import msk
from msk.mesh import Mesh
from msk.repro.applications import (
    correspondence_summary,
    correspondence_table,
    interpolation_methods,
    load_descriptors,
    pair_table,
    save_descriptors,
    sphere_interpolation,
)

N = 11   # the grid of the patch: N x N vertices on the unit square


@pytest.fixture(scope="module")
def patch():
    return msk.patch(n=N)


def test_pair_table_of_a_scaled_copy(patch):
    meshes = {"a": patch, "a2": Mesh(2 * patch.V, patch.F, name="a2")}
    table, landmarks = pair_table(meshes, [("a", "a2")], 3, seed=0)
    row = table.iloc[0]
    assert row.edge_change_median == pytest.approx(1.0)     # |2 l / l - 1|
    assert row.edge_change_max == pytest.approx(1.0)
    assert row.target_area == pytest.approx(4 * row.source_area)
    assert len(set(landmarks["a"])) == 3
    assert row.landmarks == " ".join(map(str, landmarks["a"]))
    # nested sets: the first k of the farthest points are the k-landmark set
    _, fewer = pair_table(meshes, [("a", "a2")], 2, seed=0)
    assert fewer["a"] == landmarks["a"][:2]


def test_correspondence_of_a_reflection(patch):
    # target vertex (N-1-i, j) has the descriptor of source vertex (i, j): a reflection x -> 1 - x
    i, j = np.divmod(np.arange(patch.n_vertices), N)
    reflect = (N - 1 - i) * N + j
    Ds = np.random.default_rng(0).normal(size=(patch.n_vertices, 4))
    Dt = np.empty_like(Ds)
    Dt[reflect] = Ds
    meshes = {"a": patch, "b": patch}
    stored = {("a", "heat"): (Ds, 2), ("b", "heat"): (Dt, 2),
              ("a", "biharmonic"): (Ds, 2), ("b", "biharmonic"): (Ds, 2)}
    table, curves = correspondence_table(meshes, stored, [("g", "a", "b")],
                                         ["heat", "biharmonic"], [1, 2], sample=None, seed=0)
    assert len(table) == 4 and list(table.columns[:4]) == ["group", "source", "target", "vertices"]
    heat = table[table.descriptor == "heat"]
    # errors |2x - 1| at x = k / 10, each on N vertices; the area is 1
    errors = np.abs(2 * np.arange(N) / (N - 1) - 1)
    assert np.allclose(heat.mean_error, errors.mean(), atol=1e-9)
    assert np.allclose(heat.exact, 1 / N) and np.allclose(heat["within_0.05"], 1 / N)
    assert np.allclose(heat["within_0.25"], np.mean(errors <= 0.25 + 1e-12))
    assert list(heat["columns"]) == [2, 4]
    same = table[table.descriptor == "biharmonic"]             # identical descriptors: identity
    assert (same.mean_error == 0).all() and (same.exact == 1).all()
    last = curves[(curves.descriptor == "heat") & (curves.landmarks == 1)]
    assert last.fraction.iloc[-1] == pytest.approx(np.mean(errors <= last.threshold.iloc[-1] + 1e-12))


def test_correspondence_summary_averages_pairs():
    table = pd.DataFrame({"group": ["g", "g", "g"], "source": ["a", "a", "a"],
                          "target": ["b", "c", "b"], "descriptor": ["heat", "heat", "heat"],
                          "landmarks": [2, 2, 3], "mean_error": [0.1, 0.3, 0.2],
                          "within_0.05": [0.5, 0.7, 0.1], "within_0.25": [1.0, 0.8, 0.9],
                          "exact": [0.2, 0.4, 0.0]})
    summary = correspondence_summary(table)
    two = summary[summary.landmarks == 2].iloc[0]
    assert two.pairs == 2 and two.mean_error == pytest.approx(0.2)
    assert two.worst_pair_mean_error == pytest.approx(0.3)
    assert two.within_0_05 == pytest.approx(0.6) and two.exact == pytest.approx(0.3)
    assert summary[summary.landmarks == 3].iloc[0].pairs == 1


def test_descriptors_round_trip(tmp_path):
    D, times = np.arange(12.0).reshape(4, 3), np.array([0.1, 0.2, 0.3])
    save_descriptors(tmp_path / "d.npz", D, times, [3, 1], 1.5)
    D2, times2 = load_descriptors(tmp_path / "d.npz")
    assert np.array_equal(D2, D) and np.array_equal(times2, times)


def test_sphere_interpolation_reproduces_anchors():
    sphere = msk.sphere(2)
    methods = interpolation_methods(0.4)
    table, shown = sphere_interpolation(sphere, [12], methods, seed=0, n_jobs=1, shown_m=12)
    assert list(table.method) == [label for label, _, _ in methods]
    assert set(shown) == set(table.method)
    assert (table.anchor_residual <= 1e-8).all()
    assert (table.rms_error <= table.max_error).all()
    p = table.set_index("method")["t"]
    assert p["P_t, t = Area/m"] == pytest.approx(sphere.area / 12)
    assert p["P_t, t = 0.4 Area"] == pytest.approx(0.4 * sphere.area)   # t_max of P_t is the area
