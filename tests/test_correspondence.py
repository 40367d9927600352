"""Descriptors, correspondence, its evaluation and the geodesic helper (msk.matching,
msk.geodesic)."""

import numpy as np
import pytest

import msk
from msk import variants
from msk.geodesic import farthest_points, pair_distances
from msk.matching import (
    correspondence,
    curve_separation,
    descriptor_times,
    descriptors,
    evaluate,
    nearest,
    normalised_columns,
    separation,
)

N_SCALES = 5


@pytest.fixture(scope="module")
def cow():
    """The cow decimated to 1,000 vertices (0.6 s per B_t), closed, irregular."""
    return variants.decimated(msk.load_mesh("cow"), 1000).mesh


@pytest.fixture(scope="module")
def landmarks(cow):
    return farthest_points(cow, 3, seed=0)


@pytest.fixture(scope="module")
def cow_b(cow, landmarks):
    return descriptors(cow, landmarks, n_scales=N_SCALES)


# ---- geodesic helper ---------------------------------------------------------------------------

def test_pair_distances_on_a_plane_are_euclidean():
    """A flat convex patch: geodesics are straight segments, exact up to round-off."""
    mesh = msk.patch(21)
    rng = np.random.default_rng(0)
    a, b = rng.integers(0, mesh.n_vertices, (2, 200))
    d = pair_distances(mesh, a, b)
    np.testing.assert_allclose(d, np.linalg.norm(mesh.V[a] - mesh.V[b], axis=1), atol=1e-9)
    assert np.all(d[a == b] == 0)


@pytest.mark.parametrize("subdivisions", [2, 3])
def test_pair_distances_on_a_sphere_are_great_circles(subdivisions):
    """The polyhedral geodesic of an inscribed icosphere differs from the great circle by the
    inscription error, O(h^2): measured max relative 0.010 and 0.0028, below ``1 - r_in`` (0.018,
    0.0045), r_in the smallest distance from the centre to a face plane."""
    mesh = msk.sphere(subdivisions)
    rng = np.random.default_rng(1)
    a, b = rng.integers(0, mesh.n_vertices, (2, 200))
    keep = a != b
    a, b = a[keep], b[keep]
    great_circle = np.arccos(np.clip((mesh.V[a] * mesh.V[b]).sum(axis=1), -1, 1))
    P = mesh.V[mesh.F]
    normal = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    r_in = np.abs((normal * P[:, 0]).sum(axis=1) / np.linalg.norm(normal, axis=1)).min()
    relative = pair_distances(mesh, a, b) / great_circle - 1
    assert np.abs(relative).max() < 1 - r_in


def test_pair_distances_errors():
    mesh = msk.patch(5)
    with pytest.raises(msk.KernelError, match="same length"):
        pair_distances(mesh, [0, 1], [2])
    with pytest.raises(msk.KernelError, match="out of range"):
        pair_distances(mesh, [0, 25], [1, 2])


def test_farthest_points_spread_and_seeded():
    mesh = msk.patch(21)
    points = farthest_points(mesh, 5, seed=3)
    assert len(set(points.tolist())) == 5
    np.testing.assert_array_equal(points, farthest_points(mesh, 5, seed=3))
    # farthest point sampling is within a factor 2 of the best max-min spacing (0.707 for 5
    # points on the unit square: the corners and the centre), in the edge-graph metric, which
    # exceeds the Euclidean one by under 10 % on this grid
    P = mesh.V[points]
    spacing = np.linalg.norm(P[:, None] - P[None], axis=2)[np.triu_indices(5, 1)].min()
    assert spacing > 0.707 / 2 / 1.1


# ---- evaluation --------------------------------------------------------------------------------

def test_evaluate_exact_and_shifted_maps():
    """Unit square, 26 x 26 grid: the neighbour along the grid is h = 0.04 = 0.04 sqrt(area)."""
    mesh = msk.patch(26)
    truth = np.arange(mesh.n_vertices - 1)
    exact = evaluate(mesh, truth, truth, sample=None)
    assert exact["mean"] == 0 and exact["exact"] == 1 and np.all(exact["fraction"] == 1)
    shifted = evaluate(mesh, truth + 1, truth, sample=100, seed=0)
    assert len(shifted["errors"]) == 100
    assert shifted["exact"] == 0
    # vertex i*26 + 25 is at the end of a row: its successor starts the next row (sqrt(1 + h^2))
    in_row = (shifted["pairs"] % 26) != 25
    np.testing.assert_allclose(shifted["errors"][in_row], 0.04, rtol=1e-9)
    thresholds = shifted["thresholds"]
    np.testing.assert_allclose(thresholds, np.linspace(0, 0.25, 26))
    assert np.all(shifted["fraction"][thresholds < 0.039] == 0)
    assert shifted["within_0.05"] == pytest.approx(in_row.mean())


# ---- descriptors and correspondence ------------------------------------------------------------

def test_descriptor_shapes_and_times(cow, landmarks, cow_b):
    assert cow_b.shape == (cow.n_vertices, 3 * N_SCALES)
    np.testing.assert_allclose(descriptor_times("biharmonic", 5), [0.001, 0.25075, 0.5005,
                                                                   0.75025, 1.0])
    np.testing.assert_allclose(descriptor_times("heat", 4), [0.001, 0.01, 0.1, 1.0])
    # B_t is normalised by default: every column has unit area-weighted RMS
    w = cow.vertex_areas
    np.testing.assert_allclose(w @ cow_b**2 / w.sum(), 1.0, rtol=1e-12)
    G = descriptors(cow, landmarks, kind="global-biharmonic")
    assert G.shape == (cow.n_vertices, 3)
    np.testing.assert_allclose(G[landmarks, [0, 1, 2]], 1.0)        # G(z, z) / G(z, z)
    # the t -> t_max limit of B_t is G(., z) / G(z, z): the last scale of each landmark
    G_normalised = descriptors(cow, landmarks, kind="global-biharmonic", normalise=True)
    np.testing.assert_allclose(cow_b[:, N_SCALES - 1::N_SCALES], G_normalised, atol=1e-9)


def test_identity_map_is_exact(cow, cow_b):
    """A mesh to itself: every vertex has its own descriptor, so maps to itself."""
    found = nearest(cow_b, cow_b)
    assert np.mean(found == np.arange(cow.n_vertices)) == 1.0
    assert evaluate(cow, found, np.arange(cow.n_vertices))["mean"] == 0.0


def test_rigid_motion_map_is_exact(cow, landmarks, cow_b):
    """Intrinsic descriptors: a rotated and translated copy gives the same descriptors up to the
    solver's precision (measured: all vertices exact)."""
    moved = variants.rigid(cow, seed=4).mesh
    found = nearest(cow_b, descriptors(moved, landmarks, n_scales=N_SCALES))
    assert np.mean(found == np.arange(cow.n_vertices)) >= 0.99
    assert evaluate(moved, found, np.arange(cow.n_vertices))["mean"] < 1e-3


def test_bent_cow_map_is_close(cow, landmarks, cow_b):
    """A 15 degree bend (edge lengths change by 0.3 % median, 4 % at most). Measured: mean error
    0.0050 sqrt(area), 98.2 % of the vertices within 0.05, 100 % within 0.25, 81.5 % exact
    (0.0077, 96.7 %, 77 % with an earlier solver); the bounds leave a margin of 2.5 or more over
    both runs."""
    bent = variants.bent(cow, angle_deg=15).mesh
    found = nearest(cow_b, descriptors(bent, landmarks, n_scales=N_SCALES))
    result = evaluate(bent, found, np.arange(cow.n_vertices), sample=None)
    assert result["mean"] < 0.02
    assert result["within_0.05"] > 0.9
    assert result["exact"] > 0.5


@pytest.mark.parametrize("descriptor", ["heat", "global-biharmonic"])
def test_correspondence_api_on_rigid_motion(cow, landmarks, descriptor):
    moved = variants.rigid(cow, seed=5).mesh
    pairs = list(zip(landmarks.tolist(), landmarks.tolist(), strict=True))
    found = correspondence(cow, moved, pairs, descriptor=descriptor, n_scales=N_SCALES)
    assert found.shape == (cow.n_vertices,) and found.dtype == np.int64
    assert evaluate(moved, found, np.arange(cow.n_vertices))["mean"] < 1e-3


def test_bad_descriptor_requests(cow):
    with pytest.raises(msk.KernelError, match="unknown descriptor"):
        descriptors(cow, [0], kind="wave")
    with pytest.raises(msk.KernelError, match="out of range"):
        descriptors(cow, [cow.n_vertices], kind="global-biharmonic")
    with pytest.raises(msk.KernelError, match="pairs"):
        correspondence(cow, cow, [1, 2, 3], descriptor="global-biharmonic")
    with pytest.raises(msk.KernelError, match="same width"):
        nearest(np.zeros((3, 2)), np.zeros((3, 4)))


# ---- separation (Figure 8) ---------------------------------------------------------------------

def test_separation_biharmonic_beats_heat(cow, landmarks):
    """Figure 8: the B_t curves of points spread over the shape stay apart, the heat curves of
    far points crowd together (all near 0 at small t, all near 1 at large t). Measured on 12
    points: closest pair at 0.0031 (B_t) and 0.00094 (heat) of the median curve norm, the same
    pair (nearly symmetric about z), and 2 and 5 pairs within 5 %."""
    points = farthest_points(cow, 12, seed=1)
    b = separation(cow, int(landmarks[0]), points, kind="biharmonic", n_scales=N_SCALES)
    h = separation(cow, int(landmarks[0]), points, kind="heat", n_scales=N_SCALES)
    assert b.curves.shape == h.curves.shape == (12, N_SCALES)
    assert b.n_pairs == 66
    assert b.score > 2 * h.score
    assert b.n_close < h.n_close
    i, j = b.closest
    assert np.linalg.norm(b.curves[i] - b.curves[j]) == pytest.approx(
        b.score * np.median(np.linalg.norm(b.curves, axis=1)))


def test_curve_separation_by_hand():
    """Curves (0, 0), (3, 4), (6, 8): norms 0, 5, 10 (median 5), pair distances 5, 10, 5, so the
    closest pair is at 5 / 5 = 1 (the first such pair, (0, 1)) and 2 pairs are below 1.5."""
    sep = curve_separation([[0, 0], [3, 4], [6, 8]], [0.1, 0.2], close=1.5)
    assert sep.score == pytest.approx(1.0)
    assert sep.closest == (0, 1)
    assert (sep.n_close, sep.n_pairs) == (2, 3)
    with pytest.raises(msk.KernelError, match="curves must be"):
        curve_separation([[0, 0, 1]], [0.1, 0.2, 0.3])


def test_normalised_columns_have_unit_area_rms():
    """A constant column c becomes 1 (its area-weighted RMS is |c|); any column gets RMS 1."""
    mesh = msk.sphere(1)
    w = mesh.vertex_areas
    D = np.column_stack([np.full(mesh.n_vertices, -3.0), mesh.V[:, 0] + 2])
    N = normalised_columns(mesh, D)
    np.testing.assert_allclose(N[:, 0], -1.0, rtol=1e-12)
    np.testing.assert_allclose(w @ N**2 / w.sum(), 1.0, rtol=1e-12)
    with pytest.raises(msk.KernelError, match="n_vertices"):
        normalised_columns(mesh, D[:-1])


def test_heat_descriptors_match_the_matrix_exponential():
    """Heat descriptors (the rational approximant, LUs shared by the landmarks) against a second
    method, expm_multiply of the unit-area operator, one landmark at a time: both are exact to
    rounding, so they agree to 1e-11 of the column's maximum."""
    from msk.spectral import heat_kernel

    mesh = msk.sphere(2)
    D = descriptors(mesh, [5, 77], kind="heat", n_scales=3, normalise=False)
    for i, z in enumerate([5, 77]):
        for j, t in enumerate(descriptor_times("heat", 3)):
            np.testing.assert_allclose(D[:, 3 * i + j], heat_kernel(mesh, z, t, method="expm").values,
                                       rtol=0, atol=1e-11 * D[:, 3 * i + j].max())


def test_package_exports_the_applications():
    import subprocess
    import sys

    code = ("import sys, msk; print(callable(msk.correspondence), callable(msk.interpolate), "
            "'potpourri3d' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True", "False"]
