"""ADMM's iterate for B_t (msk.splitting) and the active set that finishes from it (msk.local)."""

import time

import numpy as np
import pytest

import msk
from msk import local, qp, splitting
from msk.certificate import SUPPORT_TOL
from msk.factor import SupportFactor
from msk.kernel import kernel, tmax
from msk.quality import stiffness
from msk.repro.timing import resized


def _threshold_by_bisection(z, w, t):
    """kappa with sum w max(|z| - kappa w, 0) = t, by bisection (0 inside the ball)."""
    if w @ np.abs(z) <= t:
        return 0.0
    low, high = 0.0, float(np.max(np.abs(z) / w))
    for _ in range(200):
        middle = (low + high) / 2
        low, high = (middle, high) if w @ np.maximum(np.abs(z) - middle * w, 0) > t else (low, middle)
    return low


def test_projection_onto_the_weighted_l1_ball_is_the_soft_threshold_bisection_finds():
    rng = np.random.default_rng(1)
    for _ in range(200):
        n = int(rng.integers(1, 60))
        z = rng.normal(size=n) * rng.choice([1e-3, 1.0, 1e3])
        w = rng.uniform(0.1, 3.0, n)
        t = rng.uniform(0.01, 1.5) * (w @ np.abs(z))
        start = float(rng.choice([0.0, rng.uniform(0.0, 10.0)]))    # any warm start
        g, kappa = splitting._project(z, w, t, start)
        expected = _threshold_by_bisection(z, w, t)
        assert kappa == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert w @ np.abs(g) == pytest.approx(min(t, w @ np.abs(z)), rel=1e-9)
        np.testing.assert_allclose(g, np.sign(z) * np.maximum(np.abs(z) - expected * w, 0.0),
                                   atol=1e-9 * np.abs(z).max())


def test_admm_forms_the_kernels_zero_band():
    """On the icosphere at t_max/8 B_t is zero on a third of the vertices: ADMM's iterate is zero on
    all of them and on few more, within 5e-3 of the kernel, and spends the budget exactly."""
    mesh = msk.sphere(4)
    problem = qp.kernel_problem(mesh, 0, "biharmonic", tmax(mesh, 0, "biharmonic") / 8)
    exact = kernel(mesh, 0, "biharmonic", t=problem.t, solver="clarabel").values
    g = splitting.admm(problem)
    band = np.abs(exact) <= SUPPORT_TOL
    assert band.sum() > mesh.n_vertices / 4
    assert np.all(g[band] == 0.0)
    assert (g == 0).sum() <= 1.1 * band.sum()
    assert np.abs(g - exact).max() < 5e-3
    assert problem.w @ np.abs(g) == pytest.approx(problem.t, rel=1e-12)


def test_admms_probe_waits_for_the_budget_to_bind(monkeypatch):
    """With rho started ten thousand times too large (RHO_START 3 on the icosphere at t_max/8), the
    budget binds only after the probe's PROBE iterations; the probe waits for it, sets rho from
    the budget's multiplier, and ADMM ends within 5e-3 of the kernel as from the usual start. Not
    waiting (PROBE_WAIT 0) keeps the large rho, and the iterate is more than 1e-2 off."""
    mesh = msk.sphere(4)
    problem = qp.kernel_problem(mesh, 0, "biharmonic", tmax(mesh, 0, "biharmonic") / 8)
    exact = kernel(mesh, 0, "biharmonic", t=problem.t, solver="clarabel").values
    monkeypatch.setattr(splitting, "RHO_START", 3.0)
    kappas, project = [], splitting._project

    def recorded(*args):
        g, kappa = project(*args)
        kappas.append(kappa)
        return g, kappa

    monkeypatch.setattr(splitting, "_project", recorded)
    g = splitting.admm(problem)
    assert next(i for i, kappa in enumerate(kappas) if kappa > 0) >= splitting.PROBE
    assert np.abs(g - exact).max() < 5e-3
    monkeypatch.setattr(splitting, "PROBE_WAIT", 0)
    assert np.abs(splitting.admm(problem) - exact).max() > 1e-2


def test_admm_is_for_the_biharmonic_kernel():
    mesh = msk.sphere(2)
    problem = qp.kernel_problem(mesh, 0, "prebiharmonic", mesh.area / 8)
    with pytest.raises(ValueError, match="B_t"):
        splitting.admm(problem)


@pytest.mark.parametrize("name,scale", [("sphere4", 1 / 8), ("sphere4", 1 / 4), ("patch41", 1 / 4)])
def test_auto_finishes_a_banded_kernel_from_admm(name, scale):
    mesh = msk.sphere(4) if name == "sphere4" else msk.patch(41)
    t_max = tmax(mesh, 0, "biharmonic")
    problem = qp.kernel_problem(mesh, 0, "biharmonic", scale * t_max)
    found = local.solve(mesh, problem)
    whole = kernel(mesh, 0, "biharmonic", scale=scale, t_max=t_max, solver="clarabel")
    assert found.method == "admm+active-set" and found.certificate.passed
    assert [a.get("start") for a in found.attempts] == ["admm"]
    assert np.abs(found.f - whole.values).max() <= 1e-6


def _bunny_3k_at_a_quarter():
    mesh = resized(msk.load_mesh("bunny"), 3000)
    y = int(np.argmin(np.linalg.norm(mesh.V - mesh.V.mean(axis=0), axis=1)))
    t_max = tmax(mesh, y, "biharmonic")
    whole = kernel(mesh, y, "biharmonic", scale=1 / 4, t_max=t_max, solver="clarabel")
    return mesh, qp.kernel_problem(mesh, y, "biharmonic", t_max / 4), whole.values


def test_a_kernel_near_its_limit_is_settled_over_admms_zeros(monkeypatch):
    """On the bunny brought to 3K vertices, B_t at t_max/4 at the vertex nearest the centroid: ADMM
    leaves too few zeros for a band (under BAND_FROM of the mesh); solved exactly over them
    (local._settle), and the few changes of the step after settled on the same factor, the kernel
    certifies without a factorisation but _settle's first, and it is Clarabel's to 1e-6. Without
    that step the local solver does not answer."""
    mesh, problem, whole = _bunny_3k_at_a_quarter()
    found = local.solve(mesh, problem)
    stage = found.attempts[0]
    assert found.method == "admm+active-set"
    assert 0 < stage["zeros"] < local.BAND_FROM * mesh.n_vertices
    assert stage["settled"] >= stage["zeros"]
    assert stage["factorisations"] == 1
    assert np.abs(found.f - whole).max() <= 1e-6
    monkeypatch.setattr(local, "ZEROS_SETTLED", 0)
    assert local.solve(mesh, problem).f is None


def test_a_cycling_active_set_is_settled_over_the_vertices_it_changes(monkeypatch):
    """The same kernel from ADMM's support grown by a ring (its zeros not settled, the band test
    off): the active set goes round among a few vertices; solved exactly over those, the kernel
    is Clarabel's to 1e-6. Without that step the local solver fails."""
    mesh, problem, whole = _bunny_3k_at_a_quarter()
    monkeypatch.setattr(local, "ZEROS_SETTLED", 0)
    monkeypatch.setattr(local, "BAND_FROM", 0.0)
    found = local.solve(mesh, problem)
    assert found.method == "admm+active-set"
    assert 0 < found.attempts[0]["settled"] <= local.SETTLE_MAX
    assert np.abs(found.f - whole).max() <= 1e-6
    monkeypatch.setattr(local, "SETTLE_MAX", 0)
    assert local.solve(mesh, problem).f is None


def test_admm_is_not_tried_on_a_stiff_mesh():
    """The cow's stiffness is 409 per vertex (the icosphere's 5.9): at t_max/16 its B_t has a
    band, yet the local solver does not start from ADMM there."""
    cow, sphere = msk.load_mesh("cow"), msk.sphere(4)
    assert stiffness(cow.laplacian, cow.vertex_areas) > local.SPLIT_STIFFNESS * cow.n_vertices
    assert stiffness(sphere.laplacian, sphere.vertex_areas) < local.SPLIT_STIFFNESS * sphere.n_vertices
    y = int(np.argmin(np.linalg.norm(cow.V - cow.V.mean(axis=0), axis=1)))
    problem = qp.kernel_problem(cow, y, "biharmonic", tmax(cow, y, "biharmonic") / 16)
    region, _, predicted = local.start_region(cow, problem)
    assert predicted and local.SPLIT_FROM * cow.n_vertices <= region.sum()
    assert region.sum() <= (1 - local.BAND_FROM) * cow.n_vertices
    assert "admm" not in [a.get("start") for a in local.solve(cow, problem).attempts]


def test_settling_the_free_vertices_gives_the_kernels_pattern_there():
    """local._settle with the kernel's own pattern outside a set C of free vertices (the 120 of
    smallest |f| on the icosphere at t_max/4, B_t: its nodal line and its zeros), their signs
    scrambled: the small problem over C returns the kernel's zeros and signs on C, since every
    optimum over C and the rest of the pattern is the kernel (msk.local._settle's derivation)."""
    mesh = msk.sphere(4)
    problem = qp.kernel_problem(mesh, 0, "biharmonic", tmax(mesh, 0, "biharmonic") / 4)
    exact = qp.solve(problem, "clarabel", tight=True).f
    support = np.abs(exact) > SUPPORT_TOL
    free = np.zeros(mesh.n_vertices, bool)
    free[np.argsort(np.abs(exact), kind="stable")[:120]] = True
    clear = (np.abs(exact) > 1e-5) | (np.abs(exact) < 1e-9)    # away from SUPPORT_TOL
    assert (free & ~support).sum() > 0 and (free & support).sum() > 0
    scrambled = np.where(free, np.random.default_rng(0).choice([-1.0, 1.0], mesh.n_vertices),
                         np.sign(exact) * support)
    factor = SupportFactor(problem.L, problem.w)
    pattern, signs = local._settle(problem, support | free, scrambled, free, factor, keep=True)
    assert np.array_equal(pattern[clear], support[clear])
    assert np.array_equal(signs[clear], (np.sign(exact) * support)[clear])
    # the active set from there stops at once, on the columns the small problem left in the factor
    f, _, info = local.active_set(problem, pattern, signs, factor=factor)
    assert info["iterations"] == 1 and info["factorisations"] == 0
    assert np.abs(f - exact).max() < 1e-7
    # the scrambled signs themselves are not the kernel's
    assert not np.array_equal(scrambled[free & support], np.sign(exact)[free & support])


def test_settling_each_change_converges_where_the_plain_step_swings():
    """On the patch at t_max/8, B_t from its own pattern with the support's edge removed (its
    vertices within two rings of the zeros, as where ADMM's zeros overshoot the band): with each
    change of the step settled (local._by_settling) the kernel comes back, to 1e-6 of Clarabel's,
    in at most two steps; the plain active set from the same pattern does not converge within 12
    factorisations."""
    mesh = msk.patch(41)
    problem = qp.kernel_problem(mesh, 0, "biharmonic", tmax(mesh, 0, "biharmonic") / 8)
    exact = qp.solve(problem, "clarabel", tight=True).f
    support = np.abs(exact) > SUPPORT_TOL
    active = support & ~local._rings(mesh, ~support, 2)
    active[0] = True
    signs = np.where(active, np.sign(exact), 0.0)
    assert (support & ~active).sum() > 100
    info = {"iterations": 0, "settled": 0, "seconds": 0.0}
    f = local._by_settling(mesh, problem, active, signs, SupportFactor(problem.L, problem.w), info)
    assert f is not None and np.abs(f - exact).max() < 1e-6
    assert info["iterations"] <= 2 and info["settled"] > 0
    plain, _, _ = local.active_set(problem, active, signs, budget=12.0, patience=40)
    assert plain is None


def test_a_thin_band_edge_is_settled_before_the_active_set(monkeypatch):
    """_by_splitting settles a band's edge (EDGE_RINGS rings of ADMM's zeros next to its support)
    where it is under BAND_FROM of the mesh: on the patch at t_max/8 (zeros on 38 % of it) with
    BAND_FROM at 0.3 the edge is settled and the kernel certifies, within 1e-6 of Clarabel's;
    with EDGE_RINGS 0 nothing is settled and the active set starts from ADMM's support."""
    mesh = msk.patch(41)
    problem = qp.kernel_problem(mesh, 0, "biharmonic", tmax(mesh, 0, "biharmonic") / 8)
    exact = qp.solve(problem, "clarabel", tight=True).f
    monkeypatch.setattr(local, "BAND_FROM", 0.3)
    found = local._by_splitting(mesh, problem, None, time.perf_counter(), [])
    stage = found.attempts[-1]
    assert stage["zeros"] >= 0.3 * mesh.n_vertices and 0 < stage["settled"]
    assert found.f is not None and np.abs(found.f - exact).max() < 1e-6
    monkeypatch.setattr(local, "EDGE_RINGS", 0)
    found = local._by_splitting(mesh, problem, None, time.perf_counter(), [])
    assert found.attempts[-1]["settled"] == 0
