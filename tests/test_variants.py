"""Mesh variants (msk.variants) against independent expectations: statistics of the noise,
Euler-count targets, exact midpoints, the plane's sign test, the C5 partial-model identity,
exactness of barycentric interpolation for linear functions, and hand-computed measures."""

import numpy as np
import pytest

import msk
from msk import variants as mv
from msk.kernel import prebiharmonic_kernel
from msk.repro.robustness import compare
from msk.transfer import closest_points, match_vertex, transfer


@pytest.fixture(scope="module")
def cow():
    return msk.load_mesh("cow")


@pytest.fixture(scope="module")
def bunny10k():
    return msk.load_mesh("bunny10k")


PLANE = np.array([1.0, 0.3, 0.2]) / np.linalg.norm([1.0, 0.3, 0.2])


def _signed(mesh, normal, offset):
    return mesh.V @ normal - offset


def _diagonal(mesh):
    return np.linalg.norm(np.ptp(mesh.V, axis=0))


# ---- noise --------------------------------------------------------------------------------------

@pytest.mark.parametrize("direction", ["normal", "isotropic"])
def test_noise_has_the_requested_spread_and_is_seeded(cow, direction):
    sigma = 0.2
    h = sigma * cow.mean_edge_length
    v = mv.noisy(cow, sigma, seed=3, direction=direction)
    D = v.mesh.V - cow.V
    if direction == "normal":
        along = (D * cow.vertex_normals).sum(axis=1)
        assert np.abs(D - along[:, None] * cow.vertex_normals).max() < 1e-12   # only along n
        spread = along.std()
    else:
        spread = D.std()                                # every coordinate has std h
    assert abs(spread / h - 1) < 0.1
    assert np.array_equal(v.mesh.F, cow.F)
    assert np.array_equal(v.vertex_map, np.arange(cow.n_vertices))
    assert np.array_equal(mv.noisy(cow, sigma, seed=3, direction=direction).mesh.V, v.mesh.V)
    assert not np.allclose(mv.noisy(cow, sigma, seed=4, direction=direction).mesh.V, v.mesh.V)
    with pytest.raises(ValueError, match="direction"):
        mv.noisy(cow, sigma, seed=3, direction="tangent")


# ---- decimation ---------------------------------------------------------------------------------

@pytest.mark.parametrize("name, target", [("cow", 1000), ("bunny10k", 2000)])
def test_decimation_hits_the_target_and_maps_vertices_nearby(name, target, cow, bunny10k):
    fine = {"cow": cow, "bunny10k": bunny10k}[name]
    v = mv.decimated(fine, target)
    coarse = v.mesh
    assert abs(coarse.n_vertices / target - 1) < 0.03
    assert abs(coarse.area / fine.area - 1) < 0.02
    f2c = v.fine_to_coarse
    assert f2c.shape == (fine.n_vertices,) and f2c.min() >= 0 and f2c.max() < coarse.n_vertices
    assert len(np.unique(f2c)) == coarse.n_vertices                   # every coarse vertex is hit
    gap = np.linalg.norm(fine.V - coarse.V[f2c], axis=1)
    assert gap.max() <= 4 * coarse.mean_edge_length
    # each coarse vertex's survivor is collapsed into that very vertex
    assert np.array_equal(f2c[v.vertex_map], np.arange(coarse.n_vertices))
    assert len(np.unique(v.vertex_map)) == coarse.n_vertices


def test_decimation_is_deterministic_per_seed(cow):
    a, b, c = (mv.decimated(cow, 800, seed=s) for s in (1, 1, 2))
    assert np.array_equal(a.mesh.V, b.mesh.V) and np.array_equal(a.mesh.F, b.mesh.F)
    assert a.mesh.n_vertices != c.mesh.n_vertices or not np.allclose(a.mesh.V, c.mesh.V)


# ---- subdivision --------------------------------------------------------------------------------

@pytest.mark.parametrize("make, target, rounds", [(lambda: msk.sphere(2), 2000, 2),
                                                  (lambda: msk.load_mesh("cow"), 5000, 1)])
def test_midpoint_subdivision_keeps_the_surface(make, target, rounds):
    mesh = make()
    v = mv.subdivided(mesh, target)
    n = mesh.n_vertices
    assert v.mesh.n_vertices >= target
    assert v.mesh.n_faces == 4**rounds * mesh.n_faces
    assert abs(v.mesh.area / mesh.area - 1) < 1e-9
    assert np.array_equal(v.mesh.V[:n], mesh.V) and np.array_equal(v.vertex_map[:n], np.arange(n))
    assert np.all(v.vertex_map[n:] == -1)
    if rounds == 1:  # the new vertices are exactly the edge midpoints
        mid = 0.5 * (mesh.V[mesh.edges[:, 0]] + mesh.V[mesh.edges[:, 1]])
        assert np.array_equal(np.unique(v.mesh.V[n:], axis=0), np.unique(mid, axis=0))


def test_butterfly_subdivision_interpolates_off_the_edges(cow):
    v = mv.subdivided(cow, cow.n_vertices + 1, scheme="butterfly")
    n = cow.n_vertices
    # one round: one new vertex per edge, four faces per face, the original vertices kept
    assert v.mesh.n_vertices == n + len(cow.edges) and v.mesh.n_faces == 4 * cow.n_faces
    assert np.array_equal(v.mesh.V[:n], cow.V)
    mid = 0.5 * (cow.V[cow.edges[:, 0]] + cow.V[cow.edges[:, 1]])
    assert not np.allclose(np.unique(v.mesh.V[n:], axis=0), np.unique(mid, axis=0))  # off the edges
    assert abs(v.mesh.area / cow.area - 1) < 0.02
    with pytest.raises(ValueError, match="scheme"):
        mv.subdivided(cow, 5000, scheme="loop")


# ---- plane cut ----------------------------------------------------------------------------------

def test_plane_cut_halves_partition_the_mesh(cow):
    d = float(cow.V.mean(axis=0) @ PLANE)
    tol = 1e-6 * _diagonal(cow)
    halves = {keep: mv.plane_cut(cow, PLANE, d, keep=keep) for keep in ("positive", "negative")}
    assert abs(sum(h.mesh.area for h in halves.values()) / cow.area - 1) < 1e-6
    s_original = _signed(cow, PLANE, d)
    for keep, sign in (("positive", 1), ("negative", -1)):
        part, vmap = halves[keep].mesh, halves[keep].vertex_map
        s = _signed(part, PLANE, d)
        assert np.all(sign * s >= -tol)
        # original vertices keep their exact position; the kept ones are those on this side
        old = vmap >= 0
        assert np.array_equal(part.V[old], cow.V[vmap[old]])
        assert len(np.unique(vmap[old])) == old.sum()
        assert set(vmap[old].tolist()) == set(np.flatnonzero(sign * s_original > 0).tolist())
        # the new vertices, and the whole boundary of the closed cow's part, are on the plane
        boundary = np.concatenate(part.boundary_loops)
        assert np.abs(s[~old]).max() < tol and np.abs(s[boundary]).max() < tol
        assert np.all(vmap[boundary] == -1)


def test_plane_cut_normal_length_and_misses(cow):
    d = float(cow.V.mean(axis=0) @ PLANE)
    unit = mv.plane_cut(cow, PLANE, d).mesh
    doubled = mv.plane_cut(cow, 2 * PLANE, 2 * d).mesh
    assert np.allclose(unit.V, doubled.V, atol=1e-12) and np.array_equal(unit.F, doubled.F)
    with pytest.raises(ValueError, match="no part"):
        mv.plane_cut(cow, PLANE, 10.0)
    whole = mv.plane_cut(cow, PLANE, -10.0)
    assert whole.mesh.n_faces == cow.n_faces and whole.mesh.is_closed


def test_remeshed_plane_cut_is_valid_and_keeps_the_area(cow):
    d = float(cow.V.mean(axis=0) @ PLANE)
    part = mv.plane_cut(cow, PLANE, d).mesh
    v = mv.plane_cut(cow, PLANE, d, remesh=True)
    assert v.vertex_map is None and isinstance(v.mesh, msk.Mesh)
    assert abs(v.mesh.area / part.area - 1) < 0.03
    assert len(v.mesh.boundary_loops) == len(part.boundary_loops)
    assert abs(v.mesh.mean_edge_length / cow.mean_edge_length - 1) < 0.25
    assert np.all(_signed(v.mesh, PLANE, d) >= -1e-3 * _diagonal(cow))


# ---- exact partial model (C5) -----------------------------------------------------------------

def test_kernel_on_the_submesh_around_its_support_is_the_same(cow):
    y, t = 1500, 0.004
    whole = prebiharmonic_kernel(cow, y, t=t, solver="clarabel")
    v = mv.submesh_around(cow, whole.support, 2)
    assert v.mesh.n_vertices < cow.n_vertices / 3
    assert np.array_equal(v.mesh.V, cow.V[v.vertex_map])
    y_part = match_vertex(y, cow, v.mesh, v.vertex_map)
    piece = prebiharmonic_kernel(v.mesh, y_part, t=t, solver="clarabel")
    back = transfer(piece.values, v.mesh, cow, vertex_map=v.inverse_map(cow.n_vertices))
    outside = v.inverse_map(cow.n_vertices) < 0
    back[outside] = 0.0
    assert np.abs(back - whole.values).max() <= 1e-6


# ---- transfer -----------------------------------------------------------------------------------

def _linear(V):
    return V @ np.array([0.7, -1.3, 2.1]) + 0.4


def _brute_distance(mesh, points):
    """Distance to the surface over all faces: interior by plane projection, else edges."""
    A, B, C = (mesh.V[mesh.F[:, c]] for c in range(3))
    best = np.full(len(points), np.inf)
    for p_index, p in enumerate(points):
        n = np.cross(B - A, C - A)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        h = ((p - A) * n).sum(axis=1)
        q = p - h[:, None] * n
        inside = np.ones(len(A), bool)
        for u, v in ((A, B), (B, C), (C, A)):
            inside &= (np.cross(v - u, q - u) * n).sum(axis=1) >= 0
        d = np.where(inside, np.abs(h), np.inf)
        for u, v in ((A, B), (B, C), (C, A)):
            s = np.clip(((p - u) * (v - u)).sum(axis=1) / ((v - u) ** 2).sum(axis=1), 0, 1)
            d = np.minimum(d, np.linalg.norm(p - (u + s[:, None] * (v - u)), axis=1))
        best[p_index] = d.min()
    return best


def test_closest_points_match_brute_force():
    mesh = msk.sphere(2)
    rng = np.random.default_rng(0)
    points = rng.normal(size=(150, 3)) * rng.uniform(0.3, 1.6, size=(150, 1))
    faces, bary, distance = closest_points(mesh, points)
    assert np.all(bary >= -1e-12) and np.allclose(bary.sum(axis=1), 1)
    q = np.einsum("pc,pcd->pd", bary, mesh.V[mesh.F[faces]])
    assert np.allclose(np.linalg.norm(points - q, axis=1), distance)
    assert np.allclose(distance, _brute_distance(mesh, points), atol=1e-12)


def test_transfer_reproduces_linear_functions_on_the_plane():
    patch = msk.patch()
    f = _linear(patch.V)
    coarse = mv.decimated(patch, 300, seed=0).mesh
    assert np.abs(coarse.V[:, 2]).max() < 1e-12                     # still planar
    assert np.abs(transfer(f, patch, coarse) - _linear(coarse.V)).max() < 1e-12
    # back to the fine patch: exact where the fine vertex lies on the coarse surface
    inside = closest_points(coarse, patch.V)[2] < 1e-12
    assert inside.mean() > 0.8
    back = transfer(_linear(coarse.V), coarse, patch)
    assert np.abs(back - f)[inside].max() < 1e-12
    remeshed = mv.plane_cut(patch, [1, 1, 0], 0.9, remesh=True, target_edge=0.04).mesh
    assert np.abs(transfer(f, patch, remeshed) - _linear(remeshed.V)).max() < 1e-9


def test_transfer_through_the_vertex_map_is_exact(cow):
    f = np.random.default_rng(1).normal(size=cow.n_vertices)
    noisy = mv.noisy(cow, 0.3, seed=0)
    assert np.array_equal(transfer(f, cow, noisy.mesh, vertex_map=noisy.vertex_map), f)
    # cut part: mapped vertices exact, new vertices (on original edges) reproduce linear functions
    cut = mv.plane_cut(cow, PLANE, float(cow.V.mean(axis=0) @ PLANE))
    old = cut.vertex_map >= 0
    moved = transfer(f, cow, cut.mesh, vertex_map=cut.vertex_map)
    assert np.array_equal(moved[old], f[cut.vertex_map[old]])
    g = transfer(_linear(cow.V), cow, cut.mesh, vertex_map=cut.vertex_map)
    assert np.abs(g - _linear(cut.mesh.V)).max() < 1e-7
    both = transfer(np.stack([f, 2 * f], 1), cow, noisy.mesh, vertex_map=noisy.vertex_map)
    assert both.shape == (cow.n_vertices, 2) and np.array_equal(both[:, 1], 2 * f)


def test_round_trip_through_a_decimation(bunny10k):
    f = _linear(bunny10k.V)
    coarse = mv.decimated(bunny10k, 1500).mesh
    back = transfer(transfer(f, bunny10k, coarse), coarse, bunny10k)
    # error bounded by |a| times the distance between the surfaces: small against the range
    assert np.abs(back - f).max() < 0.02 * np.ptp(f)


def test_match_vertex(cow):
    cut = mv.plane_cut(cow, PLANE, float(cow.V.mean(axis=0) @ PLANE))
    y = int(cut.vertex_map[100])
    assert match_vertex(y, cow, cut.mesh, cut.vertex_map) == 100
    assert np.array_equal(cut.mesh.V[match_vertex(y, cow, cut.mesh)], cow.V[y])
    noisy = mv.noisy(cow, 0.1, seed=0)
    assert match_vertex(7, cow, noisy.mesh, noisy.vertex_map) == 7


# ---- exact controls and deformations ----------------------------------------------------------

def _signed_volume(mesh):
    A, B, C = (mesh.V[mesh.F[:, c]] for c in range(3))
    return (A * np.cross(B, C)).sum() / 6


def test_rigid_motion_and_scaling_distortion(cow):
    v = mv.rigid(cow, seed=5)
    assert v.distortion["max"] < 1e-12
    assert not np.allclose(v.mesh.V, cow.V)
    assert abs(_signed_volume(v.mesh) / _signed_volume(cow) - 1) < 1e-12   # a proper rotation
    assert np.array_equal(mv.rigid(cow, seed=5).mesh.V, v.mesh.V)
    d = mv.scaled(cow, 2.0).distortion
    assert all(abs(d[key] - 1.0) < 1e-12 for key in ("median", "p95", "max"))


def test_bending_a_strip_is_isometric_and_turns_by_the_angle():
    patch = msk.patch()
    v = mv.bent(patch, angle_deg=90, axis=[0, 1, 0])
    assert v.distortion["max"] < 1e-3                      # chords of a circle: l^2 / 24 R^2
    ends = v.mesh.V[[0, 40 * 41]]                          # (x, y) = (0, 0) and (1, 0)
    R = 1 / np.radians(90)
    assert abs(np.linalg.norm(ends[1] - ends[0]) - 2 * R * np.sin(np.radians(45))) < 1e-9
    with pytest.raises(ValueError, match="angle_deg"):
        mv.bent(patch, angle_deg=0)


def test_bending_the_cow_is_near_isometric(cow):
    d = mv.bent(cow, angle_deg=30).distortion
    assert d["median"] < 0.02 and d["p95"] < 0.1
    with pytest.raises(ValueError, match="thickness"):
        mv.bent(cow, angle_deg=300, axis=[1, 0, 0])      # about x the cow is 1.1 thick, 1.8 long


def test_human_pose_is_a_variant_of_the_rest_body():
    rest = msk.load_mesh("human")
    v = mv.human_pose(1)
    assert np.array_equal(v.mesh.F, rest.F)
    assert np.array_equal(v.vertex_map, np.arange(rest.n_vertices))
    mine = mv.edge_distortion(rest, v.mesh.V)
    assert all(abs(mine[key] - v.distortion[key]) < 1e-12 for key in ("median", "p95", "max"))
    # skinning moves most edges rigidly, and stretches some at the joints
    assert v.distortion["median"] < 1e-9 and v.distortion["p95"] > 1e-3


# ---- compare ------------------------------------------------------------------------------------

def test_compare_identical_and_hand_computed():
    rng = np.random.default_rng(2)
    a = np.concatenate([[1.0], rng.uniform(0, 1, 20), np.zeros(10)])
    w = rng.uniform(0.5, 2, len(a))
    same = compare(a, a, w)
    assert same["max_abs"] == 0 and same["rms"] == 0 and same["iou"] == 1
    assert abs(same["correlation"] - 1) < 1e-12
    # w = (1, 1, 2), a = (1, 0.5, 0), b = (1, 0, 0): computed by hand
    got = compare([1, 0.5, 0], [1, 0, 0], [1, 1, 2])
    assert got["max_abs"] == 0.5
    assert abs(got["rms"] - 0.25) < 1e-15                  # sqrt(1 * 0.25 / 4)
    assert got["iou"] == 0.5                               # supports {0, 1} and {0}: 1 / 2
    assert abs(got["rms_support"] - np.sqrt(0.125)) < 1e-15  # union {0, 1}: sqrt(0.25 / 2)
    assert same["rms_support"] == 0
    assert abs(got["correlation"] - 0.625 / np.sqrt(0.6875 * 0.75)) < 1e-12


def test_first_valid_decimation_takes_the_first_seed_that_gives_a_valid_mesh():
    cow = msk.load_mesh("cow")
    first = mv.first_valid_decimation(cow, 1000, [7, 8])
    assert np.array_equal(first.mesh.V, mv.decimated(cow, 1000, seed=7).mesh.V)
    with pytest.raises(msk.MeshError, match="no seed given"):
        mv.first_valid_decimation(cow, 1000, [])


def test_remeshed_reaches_the_size_with_near_equilateral_triangles():
    cow = msk.load_mesh("cow")
    n = 2000
    out = mv.remeshed(cow, n)
    mesh = out.mesh
    assert abs(mesh.n_vertices - n) <= 0.01 * n and mesh.is_closed and out.vertex_map is None
    # equilateral triangles, two per vertex: area = n * sqrt(3) / 2 * edge^2
    assert mesh.mean_edge_length == pytest.approx(np.sqrt(2 * mesh.area / (np.sqrt(3) * n)), rel=0.05)
    # well shaped where quadric decimation to the same size leaves slivers: the 1st percentile
    # of each face's smallest angle (60 degrees in an equilateral triangle)
    def smallest_angles(m):
        edges = [m.V[m.F[:, (i + 1) % 3]] - m.V[m.F[:, i]] for i in range(3)]
        cosines = [-(a * b).sum(1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
                   for a, b in zip(edges, edges[1:] + edges[:1])]
        return np.degrees(np.arccos(np.clip(np.max(cosines, axis=0), -1, 1)))
    assert np.percentile(smallest_angles(mesh), 1) > 20
    assert np.percentile(smallest_angles(mv.decimated(cow, n, seed=0).mesh), 1) < 10
    by_edge = mv.remeshed(cow, target_edge=2 * cow.mean_edge_length)
    assert by_edge.mesh.mean_edge_length == pytest.approx(2 * cow.mean_edge_length, rel=0.1)
    with pytest.raises(ValueError, match="exactly one"):
        mv.remeshed(cow, n, target_edge=0.1)
    with pytest.raises(ValueError, match="target_edge must be > 0"):
        mv.remeshed(cow, target_edge=-1.0)
