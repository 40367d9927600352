"""The paper's claims C1-C7, C9, C10, C15 on small meshes, each against an independent expectation."""

import numpy as np
import pytest

import msk
from msk.kernel import biharmonic_kernel, kernel, prebiharmonic_kernel, tmax
from msk.spectral import global_biharmonic_kernel

KINDS = ["prebiharmonic", "biharmonic"]


@pytest.fixture(scope="module")
def cow_part():
    """A 1.2K-vertex piece of the cow (open, irregular, obtuse triangles): seconds per kernel."""
    cow = msk.load_mesh("cow")
    part, _ = cow.submesh(np.isin(cow.F, cow.ring([1500], 14)).all(axis=1))
    return part


@pytest.fixture(scope="module")
def sphere():
    return msk.sphere(3)


def _centre(mesh):
    """A vertex near the middle of the mesh (far from its boundary)."""
    return int(np.argmin(np.linalg.norm(mesh.V - mesh.V.mean(axis=0), axis=1)))


# ---- C15: P_t is 1 at y and nonnegative, B_t integrates to zero -------------------------------

@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("scale", [0.02, 0.1, 0.4])
def test_c15_constraints_and_certificate(cow_part, kind, scale):
    y = _centre(cow_part)
    k = kernel(cow_part, y, kind, scale=scale, solver="clarabel")
    assert k.values[y] == pytest.approx(1.0, abs=1e-9)
    assert k.certificate.passed and k.certificate.budget_active
    w = cow_part.vertex_areas
    assert w @ np.abs(k.values) <= k.t * (1 + 1e-7)
    if kind == "prebiharmonic":
        assert k.values.min() >= -1e-9
    else:
        assert abs(w @ k.values) <= 1e-8 * (w @ np.abs(k.values))
        assert k.values.min() < -1e-3          # B_t has a negative ring


# ---- C3, C4: limits --------------------------------------------------------------------------

# At t = t_max exactly the QP is degenerate (the budget is active with a zero multiplier) and an
# interior-point solve stops some 1e-5 away; like the paper we take t a little above t_max.

@pytest.mark.parametrize("scale", [1.05, 1.5])
def test_c3_prebiharmonic_limit_is_one(cow_part, scale):
    y = _centre(cow_part)
    assert tmax(cow_part, y, "prebiharmonic") == pytest.approx(cow_part.area)
    for formulation in ["nonneg", "exact"]:
        k = prebiharmonic_kernel(cow_part, y, scale=scale, solver="clarabel",
                                 formulation=formulation)
        assert np.abs(k.values - 1).max() <= 1e-6
    assert np.all(prebiharmonic_kernel(cow_part, y, scale=2.0).values == 1.0)


@pytest.mark.parametrize("scale", [1.05, 1.5])
def test_c4_biharmonic_limit_is_scaled_green_function(cow_part, scale):
    y = _centre(cow_part)
    limit = global_biharmonic_kernel(cow_part, y).limit
    assert tmax(cow_part, y, "biharmonic") == pytest.approx(cow_part.vertex_areas @ np.abs(limit))
    k = biharmonic_kernel(cow_part, y, scale=scale, solver="clarabel")
    assert np.abs(k.values - limit).max() <= 1e-6
    assert not k.certificate.budget_active
    auto = biharmonic_kernel(cow_part, y, scale=scale)
    assert auto.solver == "limit" and np.abs(auto.values - limit).max() <= 1e-12


def test_below_t_max_the_biharmonic_kernel_differs_from_the_limit(cow_part):
    y = _centre(cow_part)
    limit = global_biharmonic_kernel(cow_part, y).limit
    k = biharmonic_kernel(cow_part, y, scale=0.9, solver="clarabel")
    assert np.abs(k.values - limit).max() > 1e-3


# ---- C1, C2: local and gradual support -------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_c1_support_is_local_and_grows(sphere, kind):
    fractions = []
    for scale in [0.01, 0.04, 0.16]:
        k = kernel(sphere, 0, kind, scale=scale, solver="clarabel")
        fractions.append(sphere.vertex_areas[k.support].sum() / sphere.area)
    assert fractions[0] < 0.1 and fractions[-1] < 0.9
    assert np.all(np.diff(fractions) > 0)


def test_c1_support_area_is_proportional_to_t_on_a_plane():
    # on a plane P_t(x) = p(|x - y| / rho) with rho^2 proportional to t: support area ~ t
    patch = msk.patch(41)
    y = _centre(patch)
    area = [patch.vertex_areas[prebiharmonic_kernel(patch, y, t=t, solver="clarabel").support].sum()
            for t in (0.01, 0.02, 0.04)]
    np.testing.assert_allclose(np.array(area[1:]) / area[:-1], 2.0, rtol=0.12)


def test_c2_support_grows_through_two_rings(sphere):
    y = 0
    grid = np.linspace(0.004, 0.06, 25)
    supports = [np.flatnonzero(prebiharmonic_kernel(sphere, y, scale=s, solver="clarabel",
                                                    formulation="exact").values > 1e-6)
                for s in grid]
    for before, after in zip(supports, supports[1:]):
        assert set(after) <= set(sphere.ring(before, 2))
        assert set(before) <= set(after)
    assert len(supports[-1]) > 4 * len(supports[0])   # the grid really did grow the support


# ---- C5: partial model -----------------------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_c5_kernel_on_a_part_containing_its_support_is_the_same(kind):
    cow = msk.load_mesh("cow")
    y = 1500
    whole = kernel(cow, y, kind, t=0.004, solver="clarabel")
    # the part keeps every face touching the two-ring of the support: same L, w where they matter
    keep = cow.ring(np.flatnonzero(whole.support), 2)
    part, vertex_map = cow.submesh(np.isin(cow.F, keep).any(axis=1))
    assert part.n_vertices < cow.n_vertices / 3
    y_part = int(np.flatnonzero(vertex_map == y)[0])
    piece = kernel(part, y_part, kind, t=0.004, solver="clarabel")
    on_part = np.zeros(cow.n_vertices)
    on_part[vertex_map] = piece.values
    assert np.abs(on_part - whole.values).max() <= 1e-6


# ---- C6: isometry invariance -----------------------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_c6_rigid_motion_and_scaling(cow_part, kind):
    y = _centre(cow_part)
    rng = np.random.default_rng(7)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moved = msk.Mesh(cow_part.V @ Q.T + rng.normal(size=3), cow_part.F)
    scaled = msk.Mesh(2.5 * cow_part.V, cow_part.F)
    base = kernel(cow_part, y, kind, scale=0.1, solver="clarabel")
    for other in (moved, scaled):
        k = kernel(other, y, kind, scale=0.1, solver="clarabel")
        assert np.abs(k.values - base.values).max() <= 1e-6
    # absolute budgets scale with area: t -> 2.5^2 t gives the same kernel
    k = kernel(scaled, y, kind, t=2.5**2 * base.t, solver="clarabel")
    assert np.abs(k.values - base.values).max() <= 1e-6


# ---- C7: unique solution, every solver agrees --------------------------------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_c7_solvers_agree(cow_part, kind):
    y = _centre(cow_part)
    reference = kernel(cow_part, y, kind, scale=0.05, solver="clarabel")
    for solver in ["clarabel-faer", "osqp", "cvxpy:CLARABEL", "cvxpy:OSQP", "cvxpy:SCS"]:
        k = kernel(cow_part, y, kind, scale=0.05, solver=solver)
        assert k.certificate.passed
        assert np.abs(k.values - reference.values).max() <= 1e-5, solver
        if solver in ("clarabel-faer", "osqp", "cvxpy:CLARABEL"):
            assert k.solver == solver           # certified without falling back


# ---- C9: P_t is never noticeably negative ------------------------------------------------------

def test_c9_exact_form_is_close_to_the_nonneg_form(cow_part):
    y = _centre(cow_part)
    for scale in [0.02, 0.1]:
        exact = prebiharmonic_kernel(cow_part, y, scale=scale, solver="clarabel", formulation="exact")
        nonneg = prebiharmonic_kernel(cow_part, y, scale=scale, solver="clarabel")
        assert exact.values.min() > -0.05          # measured: about -2% at worst (see report)
        assert np.abs(exact.values - nonneg.values).max() < 0.05


# ---- C10: 1D, the kernel for 2t is the kernel for t stretched twice ----------------------------

@pytest.mark.parametrize("kind", KINDS)
def test_c10_one_dimensional_stretching(kind):
    path = msk.Path1D(n=3201, length=2.0)
    y = 1600
    k1 = kernel(path, y, kind, t=0.1, solver="clarabel").values
    k2 = kernel(path, y, kind, t=0.2, solver="clarabel").values
    stretched = np.interp(path.x / 2, path.x, k1)
    assert np.abs(k2 - stretched).max() <= 2e-3
    support = lambda k: np.ptp(path.x[np.abs(k) > 1e-6])  # noqa: E731
    assert support(k2) / support(k1) == pytest.approx(2.0, rel=0.02)


# ---- errors ------------------------------------------------------------------------------------

def test_bad_requests_name_the_valid_range(sphere):
    with pytest.raises(msk.KernelError, match=r"valid vertices are 0\.\.641"):
        prebiharmonic_kernel(sphere, 642, scale=0.1)
    with pytest.raises(msk.KernelError, match="scale must be > 0"):
        prebiharmonic_kernel(sphere, 0, scale=0)
    with pytest.raises(msk.KernelError, match="exactly one of scale"):
        prebiharmonic_kernel(sphere, 0, scale=0.1, t=0.1)
    w0 = sphere.vertex_areas[0]
    with pytest.raises(msk.KernelError, match="below the smallest feasible budget"):
        biharmonic_kernel(sphere, 0, t=1.5 * w0)
    with pytest.raises(msk.KernelError, match="unknown solver 'mosek'"):
        prebiharmonic_kernel(sphere, 0, scale=0.1, solver="mosek")
    with pytest.raises(msk.KernelError, match="unknown kind"):
        kernel(sphere, 0, "heat", scale=0.1)


# ---- families ----------------------------------------------------------------------------------

def test_family_in_worker_processes_after_a_solve_in_the_parent(cow_part):
    # Clarabel's thread pool, started in the parent, must not hang forked workers
    y = _centre(cow_part)
    single = kernel(cow_part, y, "biharmonic", scale=0.3, solver="clarabel")
    family = msk.kernels(cow_part, [y, 0], [0.3, 0.5], "biharmonic", solver="clarabel",
                         n_jobs=2, progress=False)
    assert np.abs(family[0][0].values - single.values).max() <= 1e-9
    assert [len(row) for row in family] == [2, 2]


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
def test_a_near_solution_is_polished_to_the_certified_kernel(cow_part, kind):
    from msk import qp
    from msk.certificate import certify_problem
    from msk.kernel import _polish

    exact = kernel(cow_part, 40, kind, scale=0.05, solver="clarabel")
    problem = qp.Problem(L=cow_part.laplacian, w=np.asarray(cow_part.vertex_areas), y=40, t=exact.t,
                         zero_mean=kind == "biharmonic", formulation=exact.formulation)
    # an answer 1e-3 off on its support fails the certificate; the polish recovers the kernel
    rough = exact.values * (1 + 1e-3 * np.random.default_rng(0).standard_normal(len(exact.values)))
    rough[40] = 1.0
    assert not certify_problem(problem, rough).passed
    f, cert, _ = _polish(problem, rough)
    assert cert.passed
    assert np.abs(f - exact.values).max() <= 1e-6
