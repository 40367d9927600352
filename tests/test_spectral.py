"""msk.spectral against independent references: dense eigen-sums, a dense KKT solve, the analytic
heat kernel of an interval, and the algebraic properties of the kernels."""

import math

import numpy as np
import pytest
import scipy.linalg

import msk
import msk.spectral
from msk import KernelError
from msk.repro.hard_meshes import build
from msk.spectral import (
    _CF_POLES,
    _CF_RESIDUES,
    auto_heat_method,
    biharmonic_distance,
    biharmonic_solver,
    global_biharmonic_kernel,
    heat_kernel,
    heat_kernel_family,
    heat_kernels,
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


@pytest.mark.parametrize("method", ["auto", "expm", "rational", "spectral"])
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


# ---- heat kernel by the rational approximation -------------------------------------------

def cf_approximant(x):
    """The rational approximation of exp(-x) that method="rational" applies, at scalars x >= 0."""
    return -2 * (_CF_RESIDUES / (x + _CF_POLES)).real.sum()


def test_cf_coefficients_approximate_exp():
    """The poles and residues copied into msk.spectral: error 2.6e-14 at most on [0, 1e6] (rounding:
    the best approximation's own is 2.1e-16), 4e-15 beyond x = 30; changing the 12th digit of one
    residue fails this. Beyond x = 1e4 it decays like 2.8e-12 / x, as exp(-x) does."""
    xs = np.concatenate([np.linspace(0, 30, 30001), np.geomspace(30, 1e6, 2001)])
    err = np.array([abs(cf_approximant(x) - math.exp(-x)) for x in xs])
    assert 1e-14 < err.max() < 3e-14
    assert err[xs >= 30].max() < 5e-15
    for x in (1e6, 1e9, 1e12):
        assert cf_approximant(x) * x == pytest.approx(-2.84e-12, rel=2e-2)


@pytest.mark.parametrize("t", [1e-3, 1e-2, 0.1, 1.0])
def test_rational_matches_expm(domain, t):
    """At most 2.6e-14 / sqrt(w_x w_y) apart in exact arithmetic (unit-area w), largest at y;
    measured up to 4e-12 of the largest value (the path), 1.4e-13 on the surfaces."""
    for y in (0, 9):
        a = heat_kernel(domain, y, t, method="expm").values
        b = heat_kernel(domain, y, t, method="rational")
        assert np.abs(b.values - a).max() < 1e-11 * a.max()
        assert b.method == "rational" and b.n_eigenpairs is None and b.truncation is None


@pytest.mark.parametrize("mesh", [lambda: msk.sphere(3), lambda: msk.patch(11)])
def test_rational_matches_expm_on_clean_meshes(mesh):
    """Measured: up to 3.7e-13 of the largest value (2.2e-13 in the 2-norm) on msk.sphere(3),
    1.4e-13 on msk.patch(11)."""
    m = mesh()
    for t in (1e-3, 0.05, 1.0):
        a = heat_kernel(m, 5, t, method="expm").values
        b = heat_kernel(m, 5, t, method="rational").values
        assert np.abs(b - a).max() < 1e-11 * a.max()
        assert relerr(b, a) < 1e-12


@pytest.mark.parametrize("method", ["expm", "rational", "spectral"])
def test_heat_kernels_of_many_centres_match_each_centre_by_expm(method):
    """Many centres at once (one set of LUs, eigenpairs or exponential steps for all) against each
    centre alone by expm_multiply: within 1e-11 of the largest value for expm and rational, within
    the truncation (tol 1e-6) for spectral; and H_t(x, y) = H_t(y, x) between the centres."""
    m = bumpy_sphere()
    ys, ts = [0, 9, 77, 9], [0.5, 0.01, 0.05]
    many = heat_kernels(m, ys, ts, method=method)
    assert [[(k.y, k.t, k.method) for k in row] for row in many] == \
        [[(y, t, method) for t in ts] for y in ys]
    for y, row in zip(ys, many):
        for k in row:
            alone = heat_kernel(m, y, k.t, method="expm").values
            tol = 1e-11 if method != "spectral" else 1e-5
            assert np.abs(k.values - alone).max() < tol * alone.max()
    for a, b in ((0, 1), (1, 2), (0, 2)):
        for j in range(len(ts)):
            assert many[a][j].values[ys[b]] == pytest.approx(many[b][j].values[ys[a]], rel=1e-9)
    with pytest.raises(KernelError, match="vertex"):
        heat_kernels(m, [0, m.n_vertices], ts)


@pytest.fixture(scope="module")
def needle():
    """The icosphere of 162 vertices with vertex 0 within 1e-9 of a neighbour: edge weights of
    1.4e9, ||W^-1 L||_1 = 7.9e11: expm_multiply would need some 4e10 sparse products at t = 0.01."""
    return build("sphere2-needle-1e-9")


@pytest.mark.parametrize("t", [0.01, 0.1])
def test_rational_on_needle_matches_dense_eigen_sum(needle, t):
    """The dense generalized eigendecomposition is the independent reference, but it is itself
    good to only about t * 1e-4: LAPACK's backward error eps ||W^-1/2 L W^-1/2|| (7.9e11) moves
    every eigenvalue by ~1e-4 (lambda_0 comes out 1.3e-6, not 0). Measured: 1e-6 (t = 0.01) and
    2.5e-6 (t = 0.1) of the largest value, where the rational method is within 1e-12 of its long
    double evaluation (test_rational_on_needle_matches_long_double): the difference is the
    reference's."""
    lam, phi = dense_spectrum(needle, unit_area=True)
    for y in (0, 5):
        expected = phi @ (np.exp(-t * lam) * phi[y])
        h = heat_kernel(needle, y, t, method="rational").values
        assert np.abs(h - expected).max() < 1e-5 * expected.max()


def long_double_rational(domain, y, t):
    """method="rational" in long double by dense Gaussian elimination (partial pivoting), each
    solve refined twice with residuals summed edge by edge, all in long double."""
    L = domain.laplacian.toarray().astype(np.longdouble)
    w = np.asarray(domain.vertex_areas, dtype=np.longdouble)
    w = w / w.sum()
    off = L - np.diag(np.diag(L))
    b = np.zeros(len(w), dtype=np.clongdouble)
    b[y] = 1

    def solve(M, r):
        M, r = M.copy(), r.copy()
        for k in range(len(r)):
            p = k + int(np.argmax(np.abs(M[k:, k])))
            M[[k, p]], r[[k, p]] = M[[p, k]], r[[p, k]]
            f = M[k + 1:, k] / M[k, k]
            M[k + 1:, k:] -= f[:, None] * M[k, k:]
            r[k + 1:] -= f * r[k]
        x = np.zeros_like(r)
        for k in range(len(r) - 1, -1, -1):
            x[k] = (r[k] - M[k, k + 1:] @ x[k + 1:]) / M[k, k]
        return x

    h = np.zeros(len(w), dtype=np.longdouble)
    for alpha, theta in zip(_CF_RESIDUES, _CF_POLES):
        theta, tl = np.clongdouble(theta), np.longdouble(t)
        M = tl * L + theta * np.diag(w)
        x = solve(M, b)
        for _ in range(2):
            x += solve(M, b - tl * (off * (x[None, :] - x[:, None])).sum(axis=1) - theta * w * x)
        h -= 2 * (np.clongdouble(alpha) * x).real
    return h


@pytest.mark.skipif(np.finfo(np.longdouble).eps > 1e-18, reason="long double is double here")
def test_rational_on_needle_matches_long_double(needle):
    """The rounding of the double-precision solves (SuperLU, refined) against the same sums in
    long double: measured 1.5e-14 of the largest value, where LU without refinement is 6e-6 off at
    t = 10 (test_rational_needs_refinement_on_needle)."""
    for y, t in ((0, 0.01), (5, 10.0)):
        expected = long_double_rational(needle, y, t).astype(np.float64)
        h = heat_kernel(needle, y, t, method="rational").values
        assert np.abs(h - expected).max() < 1e-12 * expected.max()


def test_rational_on_needle_conserves_heat_and_is_symmetric(needle):
    """Mass 1 to 1e-13 (measured 1e-14; the approximation's r(0) = 1 - 7e-15), where the dense
    eigen-sum is off by 1.4e-5 at t = 10, and H_t(x, y) = H_t(y, x)."""
    w = needle.vertex_areas / needle.area
    for t in (0.01, 10.0):
        ks = {y: heat_kernel(needle, y, t, method="rational") for y in (0, 1, 5)}
        for k in ks.values():
            assert abs(w @ k.values - 1) < 1e-13 and abs(k.mass - 1) < 1e-13
        for x, y in ((0, 1), (0, 5), (1, 5)):
            assert ks[y].values[x] == pytest.approx(ks[x].values[y], rel=1e-12)   # 1.6e-14


def test_rational_needs_refinement_on_needle(needle, monkeypatch):
    """Without the refinement the LU alone loses eps t 1.4e9 of heat at the needle: more than
    1e-7 at t = 10 (measured 6e-6), against 1e-13 refined (test above)."""
    monkeypatch.setattr(msk.spectral, "_REFINEMENTS", 0)
    w = needle.vertex_areas / needle.area
    assert abs(w @ heat_kernel(needle, 5, 10.0, method="rational").values - 1) > 1e-7


def test_auto_takes_expm_where_fast_and_rational_on_slivers(needle):
    """auto is expm below t ||W^-1 L||_1 = 150 n^0.4 (2.0e3 on msk.sphere(3), whose norm is 6.5e3),
    rational above, and its values are the bytes of the method it took."""
    m = msk.sphere(3)
    ts = [0.01, 0.25, 0.35, 1.0]                          # the switch is at t = 0.31
    assert [auto_heat_method(m, t) for t in ts] == ["expm", "expm", "rational", "rational"]
    assert auto_heat_method(needle, 1e-6) == "rational"
    family = heat_kernel_family(m, 3, ts)                 # the default is auto
    for k in family:
        alone = heat_kernel(m, 3, k.t, method=k.method)
        assert k.method == auto_heat_method(m, k.t)
        assert np.abs(k.values - alone.values).max() <= 1e-12 * alone.values.max()
    for t, method in ((0.25, "expm"), (0.35, "rational")):
        assert heat_kernel(m, 3, t).values.tobytes() == \
            heat_kernel(m, 3, t, method=method).values.tobytes()


def neumann_heat(x, y, tau):
    """Heat kernel of d^2/dx^2 on [-1, 1] with Neumann ends, by image sums."""
    m = np.arange(-3, 4)[:, None]
    def gauss(d):
        return np.exp(-d**2 / (4 * tau)) / math.sqrt(4 * math.pi * tau)
    return (gauss(x - y - 4 * m) + gauss(x + y + 2 - 4 * m)).sum(axis=0)


@pytest.mark.parametrize("method", ["expm", "rational", "spectral"])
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


@pytest.mark.parametrize("method", ["auto", "expm", "rational", "spectral"])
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
    with pytest.raises(KernelError, match=r"'chebyshev' is unknown.*'auto', 'expm', 'rational', "
                                          r"'spectral'"):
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
