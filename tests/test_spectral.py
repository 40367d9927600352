"""msk.spectral against independent references: dense eigen-sums, a dense KKT solve, the analytic
heat kernel of an interval, and the algebraic properties of the kernels."""

import math

import numpy as np
import pytest
import scipy.linalg

import msk
from msk import KernelError
from msk.spectral import (
    biharmonic_distance,
    biharmonic_solver,
    global_biharmonic_kernel,
    heat_kernel,
    heat_kernel_family,
    laplace_eigenpairs,
)


def bumpy_sphere() -> msk.Mesh:
    """An icosphere with radii jittered by up to 10%: non-uniform areas, no symmetry."""
    s = msk.sphere(2)
    r = 1 + 0.1 * np.random.default_rng(0).random((s.n_vertices, 1))
    return msk.Mesh(s.V * r, s.F, name="bumpy")


DOMAINS = {"bumpy_sphere": bumpy_sphere, "patch": lambda: msk.patch(15),
           "path": lambda: msk.Path1D(n=201, length=2.0)}


@pytest.fixture(scope="module", params=list(DOMAINS))
def domain(request):
    return DOMAINS[request.param]()


def dense_spectrum(domain, unit_area=False):
    """All eigenpairs of L phi = lambda W phi, phi' W phi = I, by dense LAPACK."""
    w = domain.vertex_areas / (domain.vertex_areas.sum() if unit_area else 1.0)
    return scipy.linalg.eigh(domain.laplacian.toarray(), np.diag(w))


def dense_G(domain):
    lam, phi = dense_spectrum(domain)
    return (phi[:, 1:] / lam[1:] ** 2) @ phi[:, 1:].T


def relerr(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


# ---- global biharmonic kernel -------------------------------------------------------------

def test_column_matches_eigen_sum(domain):
    G = dense_G(domain)
    for y in (0, 37, domain.vertex_areas.size - 1):
        assert relerr(global_biharmonic_kernel(domain, y).values, G[:, y]) < 1e-10


def test_column_solves_the_bordered_system(domain):
    """[[L W^-1 L, w], [w', 0]] [g; 0] = [e_y - w/A; 0], checked with dense matrices."""
    L, w = domain.laplacian.toarray(), domain.vertex_areas
    y = 11
    k = global_biharmonic_kernel(domain, y)
    rhs = -w / w.sum()
    rhs[y] += 1
    K = L @ np.diag(1 / w) @ L
    assert np.linalg.norm(K @ k.values - rhs) / np.linalg.norm(rhs) < 1e-8
    assert k.residual < 1e-8
    assert abs(w @ k.values) < 1e-12 * (w @ np.abs(k.values))


def test_symmetry(domain):
    x, y = 3, 50
    gx, gy = global_biharmonic_kernel(domain, x).values, global_biharmonic_kernel(domain, y).values
    assert gx[y] == pytest.approx(gy[x], rel=1e-10)


def test_limit_minimises_the_biharmonic_energy(domain):
    """f* = G(., y)/G(y, y) solves min f' L W^-1 L f s.t. f_y = 1, w'f = 0 (dense KKT)."""
    L, w = domain.laplacian.toarray(), domain.vertex_areas
    n, y = len(w), 20
    e = np.zeros(n)
    e[y] = 1
    C = np.stack([e, w])                                  # constraints C f = (1, 0)
    KKT = np.block([[2 * L @ np.diag(1 / w) @ L, C.T], [C, np.zeros((2, 2))]])
    f = np.linalg.solve(KKT, np.r_[np.zeros(n), 1.0, 0.0])[:n]
    k = global_biharmonic_kernel(domain, y)
    assert relerr(k.limit, f) < 1e-8
    assert k.limit[y] == 1.0


def test_t_max(domain):
    k = global_biharmonic_kernel(domain, 5)
    g = dense_G(domain)[:, 5]
    assert k.t_max == pytest.approx(domain.vertex_areas @ np.abs(g) / g[5], rel=1e-10)


def test_t_max_has_area_units():
    small, big = msk.sphere(2), msk.sphere(2, radius=2.0)
    assert global_biharmonic_kernel(big, 9).t_max == pytest.approx(
        4 * global_biharmonic_kernel(small, 9).t_max, rel=1e-10)


def test_solver_is_cached():
    m = msk.sphere(1)
    assert biharmonic_solver(m) is biharmonic_solver(m)
    assert biharmonic_solver(m) is not biharmonic_solver(msk.sphere(1))


# ---- biharmonic distance ------------------------------------------------------------------

def test_distance_matches_eigen_sum(domain):
    G = dense_G(domain)
    y = 17
    expected = np.sqrt(np.maximum(np.diag(G) + G[y, y] - 2 * G[:, y], 0))
    d = biharmonic_distance(domain, y)
    assert d[y] == 0.0
    assert np.abs(d - expected).max() < 1e-9 * expected.max()


def test_distance_symmetric_and_metric(domain):
    dx, dy = biharmonic_distance(domain, 4), biharmonic_distance(domain, 60)
    assert dx[60] == pytest.approx(dy[4], rel=1e-10)
    assert np.all(dx <= dx[60] + dy + 1e-12)              # triangle inequality through 60


def test_truncated_distance_matches_truncated_sum(domain):
    lam, phi = dense_spectrum(domain)
    y, k = 8, 25
    expected = np.sqrt((((phi[:, 1:k + 1] - phi[y, 1:k + 1]) / lam[1:k + 1]) ** 2).sum(axis=1))
    d = biharmonic_distance(domain, y, k_eig=k)
    assert np.abs(d - expected).max() < 1e-9 * expected.max()
    exact = biharmonic_distance(domain, y)
    assert np.abs(biharmonic_distance(domain, y, k_eig=len(lam) - 1) - exact).max() \
        < 1e-9 * exact.max()


# ---- eigenpairs -------------------------------------------------------------------------

def test_eigenpairs_match_dense_and_grow():
    m = msk.sphere(3)                                     # 642 vertices: eigsh, then dense
    lam_ref, _ = dense_spectrum(m, unit_area=True)
    lam, phi = laplace_eigenpairs(m, 40)
    assert np.allclose(lam, lam_ref[:40], rtol=1e-9, atol=1e-9)
    W = m.vertex_areas / m.area
    assert np.allclose(phi.T @ (W[:, None] * phi), np.eye(40), atol=1e-9)
    lam, _ = laplace_eigenpairs(m, 642)
    assert np.allclose(lam, lam_ref, rtol=1e-9, atol=1e-9)


# ---- heat kernel --------------------------------------------------------------------------

@pytest.mark.parametrize("t", [1e-3, 1e-2, 0.1])
def test_heat_expm_and_spectral_agree(domain, t):
    a = heat_kernel(domain, 9, t, method="expm")
    b = heat_kernel(domain, 9, t, method="spectral", tol=1e-6)
    assert np.abs(a.values - b.values).max() < 1e-5 * a.values.max()
    assert a.n_eigenpairs is None and a.truncation is None
    assert b.truncation < 1e-6 and 1 <= b.n_eigenpairs <= len(domain.vertex_areas)


def test_heat_matches_dense_eigen_sum(domain):
    lam, phi = dense_spectrum(domain, unit_area=True)
    t, y = 0.02, 30
    expected = phi @ (np.exp(-t * lam) * phi[y])
    assert relerr(heat_kernel(domain, y, t).values, expected) < 1e-10


@pytest.mark.parametrize("method", ["expm", "spectral"])
def test_heat_integrates_to_one(domain, method):
    w = domain.vertex_areas / domain.vertex_areas.sum()
    k = heat_kernel(domain, 2, 0.05, method=method)
    assert w @ k.values == pytest.approx(1.0, abs=1e-10)
    assert k.mass == pytest.approx(1.0, abs=1e-10)


def test_heat_symmetry(domain):
    x, y, t = 1, 45, 0.01
    assert heat_kernel(domain, x, t).values[y] == pytest.approx(
        heat_kernel(domain, y, t).values[x], rel=1e-8)


def test_heat_semigroup():
    """H_{s+t}(., y) = sum_z w_z H_s(., z) H_t(z, y) with the unit-area w."""
    m = bumpy_sphere()
    w = m.vertex_areas / m.area
    s, t, y = 0.004, 0.007, 13
    Hs = np.stack([heat_kernel(m, z, s).values for z in range(m.n_vertices)], axis=1)
    composed = Hs @ (w * heat_kernel(m, y, t).values)
    assert relerr(composed, heat_kernel(m, y, s + t).values) < 1e-9


def neumann_heat(x, y, tau):
    """Heat kernel of d^2/dx^2 on [-1, 1] with Neumann ends, by image sums."""
    m = np.arange(-3, 4)[:, None]
    def gauss(d):
        return np.exp(-d**2 / (4 * tau)) / math.sqrt(4 * math.pi * tau)
    return (gauss(x - y - 4 * m) + gauss(x + y + 2 - 4 * m)).sum(axis=0)


@pytest.mark.parametrize("method", ["expm", "spectral"])
@pytest.mark.parametrize("y", [300, 0])
def test_heat_on_interval_matches_neumann_images(method, y):
    """A path on [-1, 1] (length 2): w -> w/2 with L unchanged is the operator 2 W^-1 L, so the
    kernel at t is twice the continuous one at time 2 t (a path's L is not scale invariant).
    The O(h^2 / t) discretisation error is 2e-4 at t = 1e-3."""
    path = msk.Path1D(n=801, length=2.0)
    for t in (1e-3, 3e-3):
        exact = 2 * neumann_heat(path.x, path.x[y], 2 * t)
        h = heat_kernel(path, y, t, method=method).values
        assert np.abs(h - exact).max() < 5e-4 * exact.max()


@pytest.mark.parametrize("method", ["expm", "spectral"])
def test_heat_family_matches_single_calls(method):
    m = msk.sphere(3)
    ts = np.geomspace(1e-3, 1, 20)[::-1]                  # any order
    family = heat_kernel_family(m, 5, ts, method=method)
    assert [k.t for k in family] == list(ts)
    for k in family[::6]:
        single = heat_kernel(m, 5, k.t, method=method)
        assert np.abs(k.values - single.values).max() < 1e-9 * single.values.max()
    if method == "spectral":
        counts = [k.n_eigenpairs for k in family]
        assert counts == sorted(counts)                    # larger t needs fewer eigenpairs
        lam, _ = dense_spectrum(m, unit_area=True)
        for k in family:                                   # the paper's criterion, minimal count
            assert math.exp(-k.t * lam[k.n_eigenpairs - 1]) < 1e-6 or k.n_eigenpairs == len(lam)
            assert math.exp(-k.t * lam[k.n_eigenpairs - 2]) >= 1e-6


def test_heat_is_scale_invariant():
    """t lives on the unit-area domain: a sphere of radius 3 gives the same kernel."""
    a = heat_kernel(msk.sphere(2), 7, 0.01).values
    b = heat_kernel(msk.sphere(2, radius=3.0), 7, 0.01).values
    assert relerr(b, a) < 1e-10


# ---- errors -----------------------------------------------------------------------------

@pytest.mark.parametrize("y", [-1, 162, 2.0, True])
def test_bad_vertex(y):
    m = msk.sphere(2)
    for call in (lambda: global_biharmonic_kernel(m, y), lambda: heat_kernel(m, y, 0.1),
                 lambda: biharmonic_distance(m, y)):
        with pytest.raises(KernelError, match=r"0\.\.161"):
            call()


@pytest.mark.parametrize("t", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_t(t):
    with pytest.raises(KernelError, match="t > 0"):
        heat_kernel(msk.sphere(1), 0, t)


def test_bad_method_tol_and_k_eig():
    m = msk.sphere(1)
    with pytest.raises(KernelError, match="expm"):
        heat_kernel(m, 0, 0.1, method="chebyshev")
    with pytest.raises(KernelError, match="0 < tol < 1"):
        heat_kernel(m, 0, 0.1, method="spectral", tol=0.0)
    with pytest.raises(KernelError, match=r"1\.\.41"):
        biharmonic_distance(m, 0, k_eig=42)


def test_disconnected_domain():
    s = msk.sphere(1)
    two = msk.Mesh(np.vstack([s.V, s.V + 5]), np.vstack([s.F, s.F + s.n_vertices]))
    with pytest.raises(KernelError, match="2 components"):
        global_biharmonic_kernel(two, 0)
    k = heat_kernel(two, 0, 0.01)                          # the heat kernel stays in its component
    assert np.all(k.values[s.n_vertices:] < 1e-12 * k.values.max())
