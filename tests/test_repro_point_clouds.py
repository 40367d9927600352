"""Point clouds against meshes (msk.repro.point_clouds): the measures on inputs whose answer is
known by hand or by a theorem, the partial scans' locality, and each verdict's three outcomes."""

import numpy as np
import pandas as pd
import pytest
import scipy.sparse as sp

import msk
from msk.certificate import SUPPORT_TOL
from msk.repro import point_clouds as pc

P, B = "prebiharmonic", "biharmonic"


# ---- the measures ----------------------------------------------------------------------------

def test_errors_by_hand():
    # d = (0, 1, -1), m = (1, 2, 1), reference (1, 1, 2): sum m d^2 = 3, sum m r^2 = 1 + 2 + 4 = 7
    rms, worst = pc.errors([1.0, 2.0, 1.0], [1.0, 1.0, 2.0], [1.0, 2.0, 1.0])
    assert rms == pytest.approx(np.sqrt(3 / 7))
    assert worst == pytest.approx(1 / 2)                 # max |d| = 1 over max |reference| = 2
    assert pc.errors([1.0, 2.0, 1.0], [1.0, 1.0, 2.0], [1, 2, 1], peak=4.0)[1] == pytest.approx(0.25)


def test_distinct_points_keeps_first_occurrences():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 1, 0], [1, 0, 0.0]])
    kept, dropped = pc.distinct_points(V)
    assert kept.tolist() == [0, 1, 3] and dropped == 2


def test_nearest_point_and_side_by_hand():
    points = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])
    assert pc.nearest_point(points, [1.4, 0.3, 0]) == 1
    assert pc.side(points, [1, 0, 0], 1.0, "positive").tolist() == [False, True, True]
    assert pc.side(points, [2, 0, 0], 2.0, "negative").tolist() == [True, True, False]
    with pytest.raises(ValueError, match="keep"):
        pc.side(points, [1, 0, 0], 1.0, "both")


def test_mean_spacing_of_a_grid():
    g = np.arange(10) * 0.1
    X, Y = np.meshgrid(g, g)
    assert pc.mean_spacing(np.column_stack([X.ravel(), Y.ravel(), 0 * X.ravel()])) == pytest.approx(0.1)


def test_noise_moves_points_by_sigma_spacings_in_rms():
    rng = np.random.default_rng(1)
    points = rng.random((20000, 3))
    h = 0.5 * pc.mean_spacing(points)
    moved = pc.noisy_points(points, 0.5, seed=0)
    length = np.linalg.norm(moved - points, axis=1)
    assert np.sqrt(np.mean(length**2)) == pytest.approx(h, rel=0.03)   # |N(0, h^2)| has RMS h
    # random directions: no preferred axis
    assert np.abs((moved - points).mean(axis=0)).max() < 0.03 * h
    assert np.array_equal(pc.noisy_points(points, 0.5, seed=0), moved)


def test_vertices_cloud_is_the_identity_map():
    mesh = msk.sphere(2)
    cloud, T, dropped = pc.vertices_cloud(mesh)
    assert dropped == 0 and cloud.n_vertices == mesh.n_vertices
    assert (T != sp.identity(mesh.n_vertices)).nnz == 0


def test_vertices_cloud_drops_repeated_positions():
    mesh = msk.load_mesh("cow")           # one vertex repeats another's position
    cloud, T, dropped = pc.vertices_cloud(mesh)
    assert dropped == 1 and cloud.n_vertices == mesh.n_vertices - 1
    f = np.arange(mesh.n_vertices, dtype=float)
    kept = T @ f
    assert np.array_equal(mesh.V[kept.astype(int)], cloud.V)


def test_sampled_cloud_carries_linear_functions_exactly():
    # barycentric interpolation reproduces a function linear on each face: the coordinates
    mesh = msk.sphere(2)
    cloud, T = pc.sampled_cloud(mesh, 500, seed=3)
    np.testing.assert_allclose(T @ mesh.V, cloud.V, atol=1e-14)
    np.testing.assert_allclose(np.asarray(T.sum(axis=1)).ravel(), 1.0)


# ---- convergence on the sphere, locality of the partial scan --------------------------------

@pytest.fixture(scope="module")
def sphere_table():
    cfg = {"n_neighbors": 30, "seed": 0, "scales": [1 / 16], "heat_t": [0.01], "vertices": True,
           "densities": [600, 2400]}
    table, _ = pc.mesh_table(msk.sphere(3), [0], cfg)
    return table


def test_clouds_of_the_sphere_approach_its_mesh_kernels(sphere_table):
    # the point-cloud Laplacian of the icosphere's own vertices is close to its cotan Laplacian,
    # and more sampled points bring the cloud's kernels nearer (measured: 1.8 % for P_t at 4K
    # random points of the 10K sphere)
    t = sphere_table.set_index(["cloud", "points", "kind"])
    assert t.loc[("vertices", 642, P), "error_rms"] < 0.05
    assert t.loc[("vertices", 642, "heat"), "error_rms"] < 0.05
    for kind in (P, B, "heat"):
        assert t.loc[("sampled", 2400, kind), "error_rms"] < t.loc[("sampled", 600, kind), "error_rms"]
    assert (sphere_table.budget[sphere_table.kind != "heat"] == "scale").all()


def test_a_kernel_inside_the_part_is_the_whole_clouds():
    # the part's Laplacian rows agree with the whole's away from the cut, so a kernel whose
    # support (and its neighbourhood) lies inside the part is the same kernel
    cut = {"name": "cap", "normal": [0, 0, 1], "offset": 0.5, "keep": "negative"}
    cfg = {"points": 2000, "seed": 0, "n_neighbors": 30, "scales": [1 / 256, 1 / 4], "near_cut": 3.0}
    mesh = msk.sphere(3)
    y = int(np.argmin(mesh.V[:, 2]))                   # the south pole, far from z = 0.5
    table = pc.partial_table(mesh, y, cut, cfg).set_index(["kind", "scale"])
    for kind in (P, B):
        small = table.loc[(kind, 1 / 256)]
        assert small.support_outside == 0 and small.error_rms < 1e-3
        large = table.loc[(kind, 1 / 4)]
        assert large.support_outside > 0 and large.error_rms > 0.05
    assert (table.kept < table.points).all()


def test_kernel_set_budgets_by_scale_or_by_t():
    mesh = msk.sphere(2)
    by_scale = pc.kernel_set(mesh, 0, [0.1], [])
    t = by_scale[P, 0.1][1]
    assert t == pytest.approx(0.1 * mesh.area)
    by_t = pc.kernel_set(mesh, 0, [0.1], [], t_of=lambda kind, scale: 2 * t)
    assert by_t[P, 0.1][1] == pytest.approx(2 * t)
    assert np.sum(np.abs(by_t[P, 0.1][0]) > SUPPORT_TOL) > np.sum(np.abs(by_scale[P, 0.1][0]) > SUPPORT_TOL)


# ---- the verdicts ----------------------------------------------------------------------------

def _clouds(errors: dict) -> pd.DataFrame:
    """A table of sampled clouds: {(kind, scale): [error at 1000, 4000 points]}."""
    rows = [{"mesh": "m", "cloud": "sampled", "points": n, "kind": kind, "scale": scale, "centre": 0,
             "error_rms": e, "budget": "scale"}
            for (kind, scale), es in errors.items() for n, e in zip((1000, 4000), es)]
    rows.append({"mesh": "m", "cloud": "vertices", "points": 500, "kind": P, "scale": 0.1, "centre": 0,
                 "error_rms": 0.9, "budget": "scale"})          # not a density series
    rows.append({"mesh": "m", "cloud": "sampled", "points": 4000, "kind": "heat", "scale": np.nan,
                 "centre": 0, "error_rms": 0.9, "budget": ""})   # heat aside
    return pd.DataFrame(rows)


def test_verdict_holds_when_errors_fall_within_thresholds():
    table = _clouds({(P, 0.1): [0.2, 0.04], (B, 0.1): [0.3, 0.09]})
    assert pc.verdict(table)[0] == "reproduced"


def test_verdict_partly_when_errors_fall_but_stay_above():
    table = _clouds({(P, 0.1): [0.2, 0.06], (B, 0.1): [0.3, 0.09]})
    assert pc.verdict(table)[0] == "reproduced with a difference"
    # the "mesh t" rows do not count
    extra = _clouds({(B, 0.1): [0.3, 0.5]}).assign(budget="mesh t")
    assert pc.verdict(pd.concat([_clouds({(P, 0.1): [0.2, 0.04]}), extra]))[0] == "reproduced"


def test_verdict_does_not_hold_when_an_error_grows():
    table = _clouds({(P, 0.1): [0.2, 0.04], (B, 0.1): [0.05, 0.08]})
    found = pc.verdict(table)
    assert found[0] == "not reproduced" and found[2] == "point_clouds.md"


def _partial(inside, reaching) -> pd.DataFrame:
    return pd.DataFrame([{"support_outside": 0.0, "error_rms": e} for e in inside]
                        + [{"support_outside": 0.2, "error_rms": e} for e in reaching])


def test_partial_verdict_outcomes():
    assert pc.partial_verdict(_partial([1e-4, 0.01], [0.3]))[0] == "reproduced"
    assert pc.partial_verdict(_partial([1e-4], [0.02]))[0] == "reproduced"      # reaching: reported only
    assert pc.partial_verdict(_partial([1e-4, 0.08], [0.3]))[0] == "reproduced with a difference"
    assert pc.partial_verdict(_partial([0.12], [0.3]))[0] == "not reproduced"
    assert pc.partial_verdict(_partial([], [0.3]))[0] == "inconclusive"
    text = pc.partial_verdict(_partial([1e-4], [0.02, 0.3]))[1]
    assert "0.01 %" in text and "2 to 30 %" in text
