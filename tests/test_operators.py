"""Cotangent Laplacian and Voronoi areas against hand-derived values and a second implementation."""

import numpy as np
import pytest
import scipy.sparse as sp

import msk
from msk.operators import cotan_laplacian, vertex_areas

S3 = np.sqrt(3.0)


def test_right_triangle_by_hand():
    # angles: 90 degrees at v0, 45 at v1 and v2; cot 90 = 0, cot 45 = 1
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    F = np.array([[0, 1, 2]])
    L = cotan_laplacian(V, F).toarray()
    expected = np.array([[1, -0.5, -0.5], [-0.5, 0.5, 0], [-0.5, 0, 0.5]])
    np.testing.assert_allclose(L, expected, atol=1e-15)
    # a right triangle is not obtuse: Voronoi areas are 1/4, 1/8, 1/8 (circumcentre on the hypotenuse)
    np.testing.assert_allclose(vertex_areas(V, F), [0.25, 0.125, 0.125], atol=1e-15)


def test_obtuse_triangle_gets_mixed_areas():
    # angle at v2 is obtuse: it receives half the area, the others a quarter each
    V = np.array([[0, 0, 0], [2, 0, 0], [1, 0.2, 0]], float)
    area = 0.2
    np.testing.assert_allclose(vertex_areas(V, [[0, 1, 2]]), [area / 4, area / 4, area / 2])


def test_regular_tetrahedron_by_hand():
    a = 1.7
    V = a / np.sqrt(8) * np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    L = cotan_laplacian(V, F).toarray()
    # every edge sees two 60 degree angles: weight -(2 cot 60)/2 = -1/sqrt(3)
    expected = np.full((4, 4), -1 / S3) + np.eye(4) * (1 / S3 + 3 / S3)
    np.testing.assert_allclose(L, expected, atol=1e-14)
    np.testing.assert_allclose(vertex_areas(V, F), np.full(4, S3 * a**2 / 4), rtol=1e-14)


def test_regular_octahedron_by_hand():
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    L = cotan_laplacian(V, F).toarray()
    opposite = np.array([1, 0, 3, 2, 5, 4])
    for i in range(6):
        for j in range(6):
            want = 4 / S3 if i == j else (0 if j == opposite[i] else -1 / S3)
            assert L[i, j] == pytest.approx(want, abs=1e-14)
    edge2 = 2.0  # squared edge length sqrt(2)^2
    np.testing.assert_allclose(vertex_areas(V, F), np.full(6, 8 * S3 / 4 * edge2 / 6), rtol=1e-14)


def _fem_stiffness(V, F):
    """Second implementation: linear finite elements, K_T = area * grad(phi)' grad(phi)."""
    n = len(V)
    K = np.zeros((n, n))
    for tri in F:
        P = V[tri]
        normal = np.cross(P[1] - P[0], P[2] - P[0])
        area = np.linalg.norm(normal) / 2
        unit = normal / (2 * area)
        grads = [np.cross(unit, P[(c + 2) % 3] - P[(c + 1) % 3]) / (2 * area) for c in range(3)]
        for a in range(3):
            for b in range(3):
                K[tri[a], tri[b]] += area * grads[a] @ grads[b]
    return K


def _voronoi_by_circumcentre(V, F):
    """Second implementation: Meyer et al. by explicit circumcentre and polygon areas."""
    w = np.zeros(len(V))
    for tri in F:
        P = V[tri]
        area = np.linalg.norm(np.cross(P[1] - P[0], P[2] - P[0])) / 2
        angles = []
        for c in range(3):
            u, v = P[(c + 1) % 3] - P[c], P[(c + 2) % 3] - P[c]
            angles.append(np.arccos(u @ v / np.linalg.norm(u) / np.linalg.norm(v)))
        if max(angles) > np.pi / 2:
            for c in range(3):
                w[tri[c]] += area / 2 if angles[c] > np.pi / 2 else area / 4
            continue
        a, b = P[1] - P[0], P[2] - P[0]
        axb = np.cross(a, b)
        centre = P[0] + np.cross((a @ a) * b - (b @ b) * a, axb) / (2 * axb @ axb)
        for c in range(3):
            m1 = (P[c] + P[(c + 1) % 3]) / 2
            m2 = (P[c] + P[(c + 2) % 3]) / 2
            quad = (np.linalg.norm(np.cross(m1 - P[c], centre - P[c]))
                    + np.linalg.norm(np.cross(centre - P[c], m2 - P[c]))) / 2
            w[tri[c]] += quad
    return w


@pytest.mark.parametrize("name", ["cow", "patch"])
def test_against_second_implementation(name):
    mesh = msk.load_mesh(name)
    # a region of the mesh keeps the loops short; bunny10k-like boundaries come from the cut
    keep = mesh.ring([0], 12)
    sub, _ = mesh.submesh(np.isin(mesh.F, keep).all(axis=1))
    L = cotan_laplacian(sub.V, sub.F).toarray()
    K = _fem_stiffness(sub.V, sub.F)
    assert np.abs(L - K).max() <= 1e-10 * np.abs(K).max()
    w, w2 = vertex_areas(sub.V, sub.F), _voronoi_by_circumcentre(sub.V, sub.F)
    assert np.abs(w - w2).max() <= 1e-10 * w2.max()
    assert not sub.is_closed


@pytest.mark.parametrize("name", ["bunny10k", "cow", "torus", "patch"])
def test_areas_sum_to_surface_area_and_constants_in_null_space(name):
    mesh = msk.load_mesh(name)
    assert mesh.vertex_areas.sum() == pytest.approx(mesh.area, rel=1e-12)
    assert np.all(mesh.vertex_areas > 0)
    L = mesh.laplacian
    assert np.abs(L @ np.ones(mesh.n_vertices)).max() < 1e-10 * abs(L).max()
    assert abs(L - L.T).max() == 0


def test_laplacian_is_positive_semidefinite():
    from scipy.linalg import eigh

    mesh = msk.sphere(2)
    evals = eigh(mesh.laplacian.toarray(), eigvals_only=True)
    assert evals[0] > -1e-10 and evals[1] > 1e-3  # one zero eigenvalue on a connected mesh


def test_scale_invariance():
    mesh = msk.load_mesh("cow")
    L2 = cotan_laplacian(3 * mesh.V, mesh.F)
    assert abs(L2 - mesh.laplacian).max() < 1e-9
    np.testing.assert_allclose(vertex_areas(3 * mesh.V, mesh.F), 9 * mesh.vertex_areas, rtol=1e-12)


def test_sphere_laplacian_spectrum_approaches_analytic():
    # Laplace-Beltrami eigenvalues of the unit sphere: l(l+1) with multiplicity 2l+1
    from scipy.sparse.linalg import eigsh

    mesh = msk.sphere(4)
    vals = np.sort(eigsh(mesh.laplacian, k=9, M=sp.diags(mesh.vertex_areas),
                         sigma=-1e-3)[0])
    np.testing.assert_allclose(vals[1:4], 2.0, rtol=5e-3)
    np.testing.assert_allclose(vals[4:9], 6.0, rtol=5e-3)
