"""The coarse problem (msk.coarse) and the local solver started from its prediction."""

import numpy as np
import pytest
import scipy.sparse as sp

import msk
from msk import coarse, local, qp
from msk.certificate import certify_problem
from msk.kernel import kernel, tmax


def _path_graph(n):
    i = np.arange(n - 1)
    A = sp.coo_matrix((np.ones(n - 1), (i, i + 1)), shape=(n, n))
    return (A + A.T).tocsr()


def test_aggregates_of_a_path_by_hand():
    """0-1-2-3-4-5-6-7: 0 founds {0, 1}; 2 has a taken neighbour (1); 3 founds {2, 3, 4}; 5 has
    a taken neighbour (4); 6 founds {5, 6, 7}. On 0-1-2-3-4-5, 5 is left over (its neighbour 4 is
    taken) and joins 4's aggregate."""
    label, k = coarse.aggregates(_path_graph(8))
    assert k == 3 and label.tolist() == [0, 0, 1, 1, 1, 2, 2, 2]
    label, k = coarse.aggregates(_path_graph(6))
    assert k == 2 and label.tolist() == [0, 0, 1, 1, 1, 1]


@pytest.mark.parametrize("name", ["sphere3", "cow"])
def test_aggregates_cover_the_mesh_with_connected_groups(name):
    mesh = msk.sphere(3) if name == "sphere3" else msk.load_mesh("cow")
    label, k = coarse.aggregates(mesh.adjacency)
    assert label.min() == 0 and label.max() == k - 1 and len(np.unique(label)) == k
    assert 5 < mesh.n_vertices / k < 20          # a vertex, its ring and some left over each
    A = sp.csr_matrix(mesh.adjacency)
    for a in range(k):
        members = np.flatnonzero(label == a)
        inside = A[members][:, members]
        n_parts, _ = sp.csgraph.connected_components(inside, directed=False)
        assert n_parts == 1, a


def test_coarse_problem_keeps_the_constants_and_the_area():
    mesh = msk.load_mesh("cow")
    problem = qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=7, t=0.01,
                         zero_mean=True, formulation="exact")
    label, k = coarse.aggregates(mesh.adjacency)
    small = coarse.coarse_problem(problem, label, k)
    assert small.n == k and small.y == label[7] and small.t == problem.t
    assert np.isclose(small.w.sum(), problem.w.sum(), rtol=1e-13)
    assert np.abs(small.L @ np.ones(k)).max() <= 1e-12 * abs(small.L).max()
    assert abs(small.L - small.L.T).max() <= 1e-12 * abs(small.L).max()
    # one aggregate per vertex gives the problem back
    same = coarse.coarse_problem(problem, np.arange(problem.n), problem.n)
    assert abs(same.L - problem.L).max() == 0 and np.array_equal(same.w, problem.w)


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
def test_the_prediction_lies_over_the_support(kind):
    """The coarse kernel's support, read on the fine vertices and grown by PREDICTED_RINGS
    (local.predicted_region), holds nearly all of the kernel's (the working set grows the region
    over what it misses)."""
    mesh = msk.load_mesh("cow")
    y = 1500
    t = tmax(mesh, y, kind) / 16
    problem = qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=y, t=t,
                         zero_mean=kind == "biharmonic",
                         formulation="exact" if kind == "biharmonic" else "nonneg")
    predicted = local.predicted_region(mesh, problem)
    support = kernel(mesh, y, kind, t=t, solver="clarabel").support
    assert (support & ~predicted).sum() <= 0.02 * support.sum()
    assert predicted.sum() <= 2.5 * support.sum()


def test_no_prediction_below_the_coarse_tmin():
    mesh = msk.sphere(3)
    problem = qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=0,
                         t=2.05 * mesh.vertex_areas[0], zero_mean=True, formulation="exact")
    assert coarse.predicted_support(mesh, problem) is None


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
@pytest.mark.parametrize("scale", [1 / 64, 1 / 16, 1 / 4])
def test_kernels_from_the_prediction_equal_the_whole_mesh_ones(kind, scale, monkeypatch):
    """With every cold start predicted (PREDICT_FROM = 0), ``auto`` still gives the whole-mesh
    kernel, from the coarse start."""
    monkeypatch.setattr(local, "PREDICT_FROM", 0)
    mesh = msk.load_mesh("cow")
    y = 1500
    t_max = tmax(mesh, y, kind)
    auto = kernel(mesh, y, kind, scale=scale, t_max=t_max)
    whole = kernel(mesh, y, kind, scale=scale, t_max=t_max, solver="clarabel")
    assert np.abs(auto.values - whole.values).max() <= 1e-6
    if auto.solver == "local":
        assert auto.attempts[0]["start"] == "coarse"


def test_the_active_set_converges_from_the_coarse_kernel(monkeypatch):
    """From the support of the coarse kernel at budget t (the cold start of local.start_region
    with every cold start predicted), the active set alone reaches the whole-mesh kernel of P_t,
    certified (on the cow at t_max/16: 8 iterations)."""
    monkeypatch.setattr(local, "PREDICT_FROM", 0)
    mesh = msk.load_mesh("cow")
    t = mesh.area / 16
    problem = qp.kernel_problem(mesh, 1500, "prebiharmonic", t)
    region, signs, predicted = local.start_region(mesh, problem)
    whole = kernel(mesh, 1500, "prebiharmonic", t=t, solver="clarabel")
    assert predicted and (region != whole.support).sum() <= 0.1 * whole.support.sum()
    f, _, _ = local.active_set(problem, region, signs)
    assert f is not None and certify_problem(problem, f).passed
    assert np.abs(f - whole.values).max() <= 1e-6
