"""The kernels beyond triangle meshes: graphs and point clouds (msk.graph, msk.pointcloud).

Independent expectations: hand-derived Laplacians, the mesh kernels of the sphere a cloud is
sampled from, the 1D stretching of Figure 2 (C10) on a path graph, a second solver, and the
partial model (C5) and two-ring growth (C2) that the local solver relies on.
"""

import numpy as np
import pytest
import scipy.sparse as sp

import msk
from msk import qp
from msk.certificate import certify_problem
from msk.cli import main
from msk.coarse import predicted_support
from msk.datasets import load_domain
from msk.local import gradient
from msk.pointcloud import read_points, sample_surface
from msk.transfer import closest_points

KINDS = ("prebiharmonic", "biharmonic")


def unit_sphere_points(n, seed=0):
    X = np.random.default_rng(seed).normal(size=(n, 3))
    X /= np.linalg.norm(X, axis=1)[:, None]
    X[0] = [0.0, 0.0, 1.0]
    return X


@pytest.fixture(scope="module")
def digits_graph():
    from sklearn.datasets import load_digits

    return msk.Graph.knn(load_digits().data[:600], k=10)


# ---- graphs: construction and errors -------------------------------------------------------------

def test_graph_laplacian_and_masses_by_hand():
    g = msk.Graph.from_edges([[0, 1], [1, 2], [0, 2], [2, 3]], [1.0, 2.0, 3.0, 0.5], masses="uniform")
    expected = [[4, -1, -3, 0], [-1, 3, -2, 0], [-3, -2, 5.5, -0.5], [0, 0, -0.5, 0.5]]
    assert np.array_equal(g.laplacian.toarray(), expected)
    assert g.vertex_areas.tolist() == [1, 1, 1, 1] and g.area == 4
    degree = msk.Graph(g.weights).vertex_areas
    assert degree.tolist() == [4, 3, 5.5, 0.5]
    assert g.ring([3], 1).tolist() == [2, 3] and g.ring([3], 2).tolist() == [0, 1, 2, 3]


def test_knn_graph_is_symmetric_with_self_tuning_weights():
    X = np.array([[0.0], [1.0], [3.0], [7.0]])
    g = msk.Graph.knn(X, k=1)
    s = np.array([1.0, 1.0, 2.0, 4.0])                  # distance to the nearest other point
    W = g.weights.toarray()
    assert np.array_equal(W, W.T)
    assert W[0, 1] == pytest.approx(np.exp(-1 / (s[0] * s[1])))
    assert W[1, 2] == pytest.approx(np.exp(-4 / (s[1] * s[2])))      # 2's nearest is 1
    assert W[2, 3] == pytest.approx(np.exp(-16 / (s[2] * s[3])))     # 3's nearest is 2
    assert W[0, 2] == 0 and W[0, 3] == 0


@pytest.mark.parametrize("weights, message", [
    (np.array([[0, 1, 0], [2, 0, 1], [0, 1, 0]]), r"not symmetric: \(0, 1\)"),
    (np.array([[0, -1, 1], [-1, 0, 1], [1, 1, 0]]), r"weight \(0, 1\) = -1"),
    (np.array([[0, 1, 0], [1, 0, 0], [0, 0, 0]]), "node 2 has no edges"),
    (np.array([[0, np.nan], [np.nan, 0]]), r"weight \(0, 1\) = nan"),
    (np.ones((2, 3)), "square matrix"),
])
def test_invalid_graphs_name_the_entry(weights, message):
    with pytest.raises(msk.MeshError, match=message):
        msk.Graph(weights)


def test_invalid_masses_and_edges_name_the_node():
    with pytest.raises(msk.MeshError, match="node 1 has mass 0"):
        msk.Graph.from_edges([[0, 1], [1, 2]], masses=[1.0, 0.0, 1.0])
    with pytest.raises(msk.MeshError, match=r"edge 1 \[1, 5\] refers to a node outside 0..2"):
        msk.Graph.from_edges([[0, 1], [1, 5]], n=3)
    with pytest.raises(ValueError, match="unknown masses 'area'"):
        msk.Graph.from_edges([[0, 1]], masses="area")


def test_self_loops_do_not_change_the_laplacian():
    W = np.array([[0.0, 1.0, 2.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    looped = msk.Graph(W + np.diag([5.0, 1.0, 1.0]))
    assert np.array_equal(looped.laplacian.toarray(), msk.Graph(W).laplacian.toarray())


# ---- kernels on graphs ---------------------------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_c10_stretching_on_a_path_graph_with_degree_masses(kind):
    """C10 on a generic graph: unit weights, degree masses (2 per inner node), t in those units."""
    n, y = 3201, 1600
    path = msk.Graph.from_edges(np.column_stack([np.arange(n - 1), np.arange(1, n)]))
    k1 = msk.kernel(path, y, kind, t=320.0).values
    k2 = msk.kernel(path, y, kind, t=640.0).values
    x = np.arange(n) - y
    assert np.abs(k2 - np.interp(x / 2, x, k1)).max() <= 3e-3
    # in these units (L of order 1, supports of hundreds of hops) the objective is about 1e-8 and
    # the solvers' answers are exact to about 1e-5 only: the support is read above that
    support = lambda k: np.ptp(x[np.abs(k) > 1e-4])  # noqa: E731
    assert support(k2) / support(k1) == pytest.approx(2.0, rel=0.02)


@pytest.mark.parametrize("kind", KINDS)
def test_path_graph_kernels_are_path1d_kernels(kind):
    """A path graph of the same weights and masses built from its edges gives Path1D's kernels."""
    n, h = 801, 2.0 / 800
    masses = np.full(n, h)
    masses[[0, -1]] = h / 2
    g = msk.Graph.from_edges(np.column_stack([np.arange(n - 1), np.arange(1, n)]),
                             np.full(n - 1, 1 / h), masses=masses)
    for scale in (0.05, 0.2):
        a = msk.kernel(g, 400, kind, scale=scale).values
        b = msk.kernel(msk.Path1D(n), 400, kind, scale=scale, solver="clarabel").values
        assert np.abs(a - b).max() < 1e-6


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("scale", [1 / 64, 1 / 8])
def test_kernels_on_a_knn_graph_agree_with_whole_graph_clarabel(digits_graph, kind, scale):
    local = msk.kernel(digits_graph, 7, kind, scale=scale)
    whole = msk.kernel(digits_graph, 7, kind, scale=scale, solver="clarabel")
    assert local.certificate.passed and whole.certificate.passed
    assert np.abs(local.values - whole.values).max() < 1e-6
    if kind == "biharmonic":
        assert abs(digits_graph.vertex_areas @ local.values) < 1e-8   # C15 on a graph
    else:
        assert local.values.min() > -1e-8 and local.values[7] == 1.0


def test_a_perturbed_graph_kernel_fails_its_certificate(digits_graph):
    k = msk.kernel(digits_graph, 3, "biharmonic", scale=1 / 16)
    problem = qp.kernel_problem(digits_graph, 3, "biharmonic", k.t)
    bumped = k.values.copy()
    outside = np.flatnonzero(~k.support)[0]
    bumped[outside] += 1e-3
    assert certify_problem(problem, k.values).passed
    assert not certify_problem(problem, bumped).passed


def test_tmax_and_the_limit_on_a_graph(digits_graph):
    G = msk.global_biharmonic_kernel(digits_graph, 5)
    limit = msk.kernel(digits_graph, 5, "biharmonic", scale=1.0)
    assert np.allclose(limit.values, G.values / G.values[5])
    just_below = msk.kernel(digits_graph, 5, "biharmonic", scale=0.999)
    assert np.abs(just_below.values - limit.values).max() < 0.05
    assert msk.tmax(digits_graph, 5, "prebiharmonic") == pytest.approx(digits_graph.area)


def test_graph_part_is_the_partial_model(digits_graph):
    """C5 on a graph: the part's Laplacian rows on the chosen nodes are the whole graph's, so a
    kernel whose support and its ring lie in the part is the part's kernel."""
    k = msk.kernel(digits_graph, 11, "prebiharmonic", scale=1 / 64)
    region = digits_graph.ring(np.flatnonzero(k.support), 2)
    part, vertex_map = digits_graph.part(region)
    inside = np.searchsorted(vertex_map, region)
    L, Lp = digits_graph.laplacian, part.laplacian
    assert abs(Lp[inside][:, inside] - L[region][:, region]).max() == 0
    assert np.array_equal(part.vertex_areas, digits_graph.vertex_areas[vertex_map])
    on_part = msk.kernel(part, int(np.searchsorted(vertex_map, 11)), "prebiharmonic", t=k.t)
    assert np.abs(on_part.values - k.values[vertex_map]).max() < 1e-7


def test_dual_residual_vanishes_beyond_two_rings_on_a_graph(digits_graph):
    """C2's mechanism on a graph: the gradient 2 L W^-1 L f of a kernel is zero beyond the two-ring
    of its support, since L couples neighbours only."""
    k = msk.kernel(digits_graph, 20, "biharmonic", scale=1 / 32)
    problem = qp.kernel_problem(digits_graph, 20, "biharmonic", k.t)
    g = gradient(problem.L, problem.w, k.values)
    beyond = np.ones(digits_graph.n_vertices, bool)
    beyond[digits_graph.ring(np.flatnonzero(k.support), 2)] = False
    assert beyond.any() and np.all(g[beyond] == 0)
    assert np.any(g[digits_graph.ring(np.flatnonzero(k.support), 2)] != 0)


def test_coarse_prediction_on_a_graph_covers_the_support(digits_graph):
    k = msk.kernel(digits_graph, 9, "prebiharmonic", scale=1 / 16)
    predicted = predicted_support(digits_graph, qp.kernel_problem(digits_graph, 9, "prebiharmonic",
                                                                       k.t))
    grown = np.zeros(digits_graph.n_vertices, bool)
    grown[digits_graph.ring(np.flatnonzero(predicted), 2)] = True
    assert k.support[~grown].sum() <= 0.05 * k.support.sum()


def test_interpolation_on_a_graph_attains_its_anchors(digits_graph):
    anchors = np.arange(0, 600, 30)
    values = np.sin(anchors.astype(float))
    f = msk.interpolate(digits_graph, anchors, values)
    assert np.abs(f[anchors] - values).max() < 1e-6


# ---- point clouds ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def sphere_mesh():
    return msk.sphere(5)


@pytest.mark.parametrize("kind, tolerance", [("prebiharmonic", 0.03), ("biharmonic", 0.06)])
def test_point_cloud_kernels_of_a_sphere_converge_to_the_mesh_kernels(sphere_mesh, kind, tolerance):
    """Random points on the unit sphere against the 10K icosphere's kernel at the same scale,
    read at the points by closest point: the error is small and falls with density."""
    y = int(np.argmax(sphere_mesh.V[:, 2]))
    reference = msk.kernel(sphere_mesh, y, kind, scale=1 / 16).values
    errors = []
    for n in (1000, 4000):
        X = unit_sphere_points(n)
        cloud = msk.PointCloud(X)
        k = msk.kernel(cloud, 0, kind, scale=1 / 16)
        assert k.certificate.passed
        faces, bary, _ = closest_points(sphere_mesh, X)
        ref = (bary * reference[sphere_mesh.F[faces]]).sum(axis=1)
        errors.append(np.sqrt(cloud.vertex_areas @ (k.values - ref) ** 2
                              / (cloud.vertex_areas @ ref**2)))
    assert errors[1] < tolerance and errors[1] < 0.6 * errors[0]


def test_point_cloud_masses_and_heat_on_a_sphere(sphere_mesh):
    X = unit_sphere_points(4000)
    cloud = msk.PointCloud(X)
    assert cloud.area == pytest.approx(4 * np.pi, rel=0.01)
    h = msk.heat_kernel(cloud, 0, 0.1)
    y = int(np.argmax(sphere_mesh.V[:, 2]))
    ref_mesh = msk.heat_kernel(sphere_mesh, y, 0.1).values
    faces, bary, _ = closest_points(sphere_mesh, X)
    ref = (bary * ref_mesh[sphere_mesh.F[faces]]).sum(axis=1)
    assert np.sqrt(cloud.vertex_areas @ (h.values - ref) ** 2 / (cloud.vertex_areas @ ref**2)) < 0.03
    assert cloud.vertex_areas @ h.values == pytest.approx(cloud.area, rel=1e-9)   # heat is conserved


def test_point_cloud_errors_name_the_point():
    X = unit_sphere_points(100)
    X[40] = X[7]
    with pytest.raises(msk.MeshError, match="point 40 repeats point 7"):
        msk.PointCloud(X)
    X[40, 1] = np.inf
    with pytest.raises(msk.MeshError, match="point 40 has a non-finite coordinate"):
        msk.PointCloud(X)
    with pytest.raises(msk.MeshError, match="too few for n_neighbors = 30"):
        msk.PointCloud(X[:20])


def test_sample_surface_lies_on_the_mesh_and_is_seeded():
    mesh = msk.load_mesh("cow")
    P, faces, bary = sample_surface(mesh, 500, seed=3)
    assert np.allclose(P, np.einsum("pc,pcd->pd", bary, mesh.V[mesh.F[faces]]))
    assert np.all(bary >= 0) and np.allclose(bary.sum(axis=1), 1)
    assert np.array_equal(P, sample_surface(mesh, 500, seed=3)[0])
    assert not np.array_equal(P, sample_surface(mesh, 500, seed=4)[0])


@pytest.mark.parametrize("suffix", [".xyz", ".npy", ".ply"])
def test_read_points_in_every_format(tmp_path, suffix):
    X = unit_sphere_points(200)
    path = tmp_path / f"cloud{suffix}"
    if suffix == ".xyz":
        np.savetxt(path, np.column_stack([X, np.ones(len(X))]))     # extra columns are ignored
    elif suffix == ".npy":
        np.save(path, X)
    else:
        msk.write_values(path, X[:, 0], msk.PointCloud(X))
    back = read_points(path)
    assert back.shape == X.shape
    assert np.abs(back - X).max() < (1e-6 if suffix == ".ply" else 1e-15)   # .ply stores float32
    assert type(load_domain(path)).__name__ == "PointCloud"


def test_cli_kernel_and_info_on_a_point_cloud(tmp_path, capsys):
    X = unit_sphere_points(1000)
    np.savetxt(tmp_path / "sphere.xyz", X)
    out = tmp_path / "k.npy"
    assert main(["kernel", str(tmp_path / "sphere.xyz"), "--kind", "biharmonic", "-y", "0",
                 "--scale", "0.1", "-o", str(out)]) == 0
    expected = msk.kernel(msk.PointCloud(X), 0, "biharmonic", scale=0.1).values
    assert np.abs(np.load(out) - expected).max() < 1e-6
    assert main(["info", str(tmp_path / "sphere.xyz"), "--json"]) == 0
    info = capsys.readouterr().out.strip().splitlines()[-1]
    assert '"points": 1000' in info and '"components": 1' in info
    assert main(["kernel", "bunny10k", "--points", "--kind", "prebiharmonic", "-y", "3", "--scale", "0.05",
                 "-o", str(tmp_path / "bunny.ply")]) == 0
    assert read_points(tmp_path / "bunny.ply").shape == (msk.load_mesh("bunny10k").n_vertices, 3)


def test_cli_rejects_a_bad_cloud_in_one_line(tmp_path, capsys):
    X = unit_sphere_points(100)
    X[12] = X[3]
    np.save(tmp_path / "bad.npy", X)
    assert main(["info", str(tmp_path / "bad.npy")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "point 12 repeats point 3" in err


def test_graph_has_no_ply(tmp_path):
    g = msk.Graph(sp.eye(3, k=1) + sp.eye(3, k=-1))
    with pytest.raises(ValueError, match="a graph has no positions"):
        msk.write_values(tmp_path / "g.ply", np.zeros(3), g)


def test_delaunay_weights_within_the_flip_tolerance_are_zero():
    """A weight of -1.6e-7 (within robust-laplacian's Delaunay tolerance of 1e-6) becomes 0; one
    of -1e-3 stays, and the Graph built from it names the edge."""
    from msk.pointcloud import DELAUNAY_EPS, delaunay_weights

    W = np.array([[0.0, 1.0, -1.6e-7], [1.0, 0.0, 0.5], [-1.6e-7, 0.5, 0.0]])
    L = np.diag(W.sum(axis=1)) - W
    kept = delaunay_weights(L).toarray()
    assert kept[0, 2] == 0.0 and kept[2, 0] == 0.0 and kept[0, 1] == 1.0 and kept[1, 2] == 0.5
    assert 1.6e-7 < DELAUNAY_EPS
    W[0, 2] = W[2, 0] = -1e-3
    bad = delaunay_weights(np.diag(W.sum(axis=1)) - W)
    assert bad[0, 2] == -1e-3
    with pytest.raises(msk.MeshError, match=r"weight \(0, 2\) = -0.001"):
        msk.Graph(bad, np.ones(3))
