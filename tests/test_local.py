"""The local solver (solver="auto", msk.local) against Clarabel on the whole mesh."""

import numpy as np
import pytest

import msk
from msk import local, qp
from msk.certificate import certify, gradient
from msk.kernel import kernel, kernels, tmax, tmin
from msk.repro import hard_meshes

CASES = [("prebiharmonic", "nonneg"), ("prebiharmonic", "exact"), ("biharmonic", "exact")]
SCALES = [1 / 256, 1 / 64, 1 / 16, 1 / 4, 1 / 2]


def _centre(mesh):
    return int(np.argmin(np.linalg.norm(mesh.V - mesh.V.mean(axis=0), axis=1)))


@pytest.fixture(scope="module")
def meshes():
    cow = msk.load_mesh("cow")
    part, _ = cow.submesh(np.isin(cow.F, cow.ring([1500], 14)).all(axis=1))
    return {"cow": cow, "sphere3": msk.sphere(3), "patch41": msk.patch(41), "cow-part": part}


def _problem(mesh, y, kind, formulation, scale):
    t = scale * tmax(mesh, y, kind)
    return qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=y, t=t,
                      zero_mean=kind == "biharmonic", formulation=formulation)


def test_gradient_is_the_per_area_derivative_of_the_objective():
    """Central differences of the quadratic f' L W^-1 L f are exact up to rounding."""
    mesh = msk.sphere(1)
    L, w = mesh.laplacian, np.asarray(mesh.vertex_areas)
    f = np.random.default_rng(0).normal(size=mesh.n_vertices)

    def objective(x):
        return float((L @ x) @ ((L @ x) / w))

    h = 1e-3
    steps = h * np.eye(mesh.n_vertices)
    derivative = np.array([objective(f + e) - objective(f - e) for e in steps]) / (2 * h)
    np.testing.assert_allclose(gradient(L, w, f), derivative / w, rtol=1e-8)


@pytest.mark.parametrize("name", ["cow", "sphere3", "patch41", "cow-part"])
@pytest.mark.parametrize("kind,formulation", CASES)
def test_auto_is_the_whole_mesh_kernel(meshes, name, kind, formulation):
    mesh = meshes[name]
    y = _centre(mesh)
    t_max = tmax(mesh, y, kind)
    w = mesh.vertex_areas
    for scale in SCALES:
        if scale * t_max < 1.5 * tmin(mesh, y, kind):
            continue                          # (nearly) infeasible on this mesh
        auto = kernel(mesh, y, kind, scale=scale, formulation=formulation, t_max=t_max)
        whole = kernel(mesh, y, kind, scale=scale, formulation=formulation, t_max=t_max,
                       solver="clarabel")
        assert np.abs(auto.values - whole.values).max() <= 1e-6, (scale, auto.attempts)
        # its certificate is the whole-mesh one, recomputed here from the values alone
        again = certify(mesh.laplacian, w, y, auto.t, auto.values,
                        zero_mean=kind == "biharmonic", formulation=formulation)
        assert again.passed and auto.certificate == again
        if scale <= 1 / 64 and kind == "prebiharmonic":
            assert auto.solver == "local"     # small P_t kernels never need the whole mesh


def test_active_set_fixed_point_is_exact(meshes):
    """A fixed point of the active set is a KKT point to rounding, and its gradient vanishes beyond
    the two-ring of its support (the locality the method relies on)."""
    mesh = meshes["sphere3"]
    problem = _problem(mesh, 0, "prebiharmonic", "nonneg", 1 / 64)
    region, signs, _ = local.start_region(mesh, problem)
    f, _, info = local.active_set(problem, region, signs)
    assert f is not None and info["iterations"] <= 10
    cert = certify(problem.L, problem.w, 0, problem.t, f, zero_mean=False, formulation="nonneg")
    assert cert.worst <= 1e-12 and cert.budget_active
    support = np.flatnonzero(f > 1e-7)
    far = np.setdiff1d(np.arange(mesh.n_vertices), mesh.ring(support, 2))
    assert len(far) > mesh.n_vertices / 2
    g = problem.L @ ((problem.L @ f) / problem.w)
    assert np.all(g[far] == 0.0)


def test_working_set_grows_a_region_too_small_within_its_work(meshes):
    """From one ring the cow's B_t at t_max/64 certifies after rounds whose parts add up to more
    than a third of the mesh; with a third as its work the working set stops short of it."""
    mesh = meshes["cow"]
    y = _centre(mesh)
    problem = _problem(mesh, y, "biharmonic", "exact", 1 / 64)
    region = np.zeros(mesh.n_vertices, bool)
    region[mesh.ring([y], 1)] = True
    f, cert, info = local.working_set(mesh, problem, region)
    whole = kernel(mesh, y, "biharmonic", t=problem.t, solver="clarabel")
    assert cert.passed and info["iterations"] >= 2
    assert np.abs(f - whole.values).max() <= 1e-6
    assert whole.support.sum() > 20 * region.sum()
    assert info["part_vertices"] < mesh.n_vertices / 2
    assert info["vertices_solved"] > mesh.n_vertices / 3
    _, cert, short = local.working_set(mesh, problem, region, work=1 / 3)
    assert 1 <= short["iterations"] < info["iterations"]
    assert short["vertices_solved"] <= mesh.n_vertices / 3 and not cert.passed


@pytest.mark.parametrize("unsquared", [True, False])
def test_a_pass_in_units_of_the_amplification_is_solved_again(monkeypatch, unsquared):
    """Next to a cap the active set's answer (Q formed: the conditioning squared) passes only in
    units of its amplification and is 1.6e-5 off an interior-point answer. Its pattern solved
    without squaring L gives the kernel; without that step (local.UNSQUARED off) the working set on
    the part around that support and the start region, tight, gives it in one round."""
    monkeypatch.setattr(local, "UNSQUARED", unsquared)
    mesh = hard_meshes.build("sphere3-cap")
    y = hard_meshes.stiffest_vertex(mesh)
    problem = _problem(mesh, y, "prebiharmonic", "nonneg", 1 / 64)
    region, signs, _ = local.start_region(mesh, problem)
    f, support, _ = local.active_set(problem, region, signs)
    assert certify(problem.L, problem.w, y, problem.t, f, zero_mean=False,
                   formulation="nonneg").amplified
    found = local.solve(mesh, problem)
    reference = qp.solve(problem, "cvxpy:CLARABEL", tight=True).f
    assert np.abs(found.f - reference).max() < 1e-6 < np.abs(f - reference).max()
    if unsquared:
        assert [a["method"] for a in found.attempts] == ["active-set", "unsquared"]
        assert found.method == "active-set"
        np.testing.assert_array_equal(found.f != 0, f != 0)
        return
    assert [a["method"] for a in found.attempts] == ["active-set", "working-set"]
    last = found.attempts[-1]
    assert last["iterations"] == 1 and last["tight"]
    assert last["part_vertices"] == len(mesh.ring(np.flatnonzero(region | support), 2))


@pytest.mark.parametrize("offset, agrees", [(1e-8, True), (1e-3, False)])
def test_working_set_stops_at_an_answer_that_agrees_with_another_solvers(meshes, offset, agrees):
    """From one ring the cow's B_t at t_max/64 misses the certificate in the first round; given a
    second answer within local.AGREEMENT of that round's, the working set stops there, and given
    one further off, it goes on until the certificate passes."""
    mesh = meshes["cow"]
    y = _centre(mesh)
    problem = _problem(mesh, y, "biharmonic", "exact", 1 / 64)
    region = np.zeros(mesh.n_vertices, bool)
    region[mesh.ring([y], 1)] = True
    first = len(mesh.ring(np.flatnonzero(region), 2)) / mesh.n_vertices
    f, cert, _ = local.working_set(mesh, problem, region, work=first)
    assert not cert.passed
    other = f + offset * (np.arange(mesh.n_vertices) % 2)
    g, cert, info = local.working_set(mesh, problem, region, agrees_with=other)
    assert info["agrees"] == agrees and cert.passed != agrees
    assert (info["iterations"] == 1) == agrees
    if agrees:
        np.testing.assert_array_equal(g, f)


@pytest.mark.parametrize("agrees", [True, False])
def test_an_amplified_pass_stands_where_the_working_set_agrees_with_it(monkeypatch, agrees):
    """An active-set answer passed in units of its amplification is kept, with its certificate,
    where the working set's answer on its part fails but agrees with it; otherwise the kernel is
    left to the whole mesh (the working set's failure simulated: on the meshes of the tests its
    tight round certifies; and the unsquared solve turned off, which certifies here, so that the
    working set is reached)."""
    monkeypatch.setattr(local, "UNSQUARED", False)
    mesh = hard_meshes.build("sphere3-cap")
    y = hard_meshes.stiffest_vertex(mesh)
    problem = _problem(mesh, y, "prebiharmonic", "nonneg", 1 / 64)
    region, signs, _ = local.start_region(mesh, problem)
    f, _, _ = local.active_set(problem, region, signs)
    wrong = f.copy()
    wrong[y] = 2.0                                         # a candidate whose certificate fails
    failed = certify(problem.L, problem.w, y, problem.t, wrong, zero_mean=False,
                     formulation="nonneg")
    assert not failed.passed
    given = {}
    def failing(*args, agrees_with, **kwargs):
        given["agrees_with"] = agrees_with
        return wrong, failed, {"method": "working-set", "agrees": agrees, "seconds": 0.0}
    monkeypatch.setattr(local, "working_set", failing)
    found = local.solve(mesh, problem)
    np.testing.assert_array_equal(given["agrees_with"], f)
    assert (found.f is not None) == agrees
    if agrees:
        np.testing.assert_array_equal(found.f, f)
        assert found.method == "active-set" and found.certificate.passed


def test_a_stopped_active_set_hands_its_last_support_to_the_working_set(meshes):
    """The region handed on is the start and the last support tried, which stay near the kernel's
    support (the union of all supports tried can cover most of a mesh)."""
    mesh = meshes["cow"]
    y = _centre(mesh)
    problem = _problem(mesh, y, "biharmonic", "exact", 1 / 64)
    region, signs, _ = local.start_region(mesh, problem)
    f, last, info = local.active_set(problem, region, signs, max_iter=3)
    assert f is None and info["converged"] is False and info["support"] == last.sum()
    g, cert, info = local.working_set(mesh, problem, region | last)
    whole = kernel(mesh, y, "biharmonic", t=problem.t, solver="clarabel")
    assert cert.passed and info["part_vertices"] < mesh.n_vertices / 2
    assert np.abs(g - whole.values).max() <= 1e-6


def test_an_uncertified_candidate_is_never_returned(meshes, monkeypatch):
    mesh = meshes["sphere3"]
    problem = _problem(mesh, 0, "biharmonic", "exact", 1 / 16)
    wrong = np.zeros(mesh.n_vertices)
    wrong[0] = 1.0
    empty = np.zeros(mesh.n_vertices, bool)
    monkeypatch.setattr(local, "active_set", lambda *a, **k: (wrong, empty, {"method": "x", "seconds": 0.0}))
    monkeypatch.setattr(local, "working_set", lambda *a, **k: (
        wrong, certify(problem.L, problem.w, 0, problem.t, wrong, zero_mean=True,
                       formulation="exact"), {"method": "y", "seconds": 0.0}))
    assert local.solve(mesh, problem).f is None
    k = kernel(mesh, 0, "biharmonic", t=problem.t)        # falls back to the whole mesh
    assert k.solver == "clarabel" and k.certificate.passed
    assert np.abs(k.values - wrong).max() > 0.1
    # the failed local stages stay in the kernel's attempts, before the whole-mesh solve
    assert [a.get("method", a.get("solver")) for a in k.attempts] == ["x", "y", "clarabel"]


@pytest.fixture(scope="module")
def human():
    return msk.load_mesh("human")


@pytest.mark.parametrize("retry", [True, False])
def test_where_the_rings_miss_the_support_the_coarse_kernel_starts_again(human, monkeypatch, retry):
    """On the 13K human, B_t at t_max/16 at vertex 11380 has a support of 1.5K vertices and an
    area of 9 t, half the ring start's 20 t: the active set fails from the rings, and from the
    coarse kernel's support it gives the whole-mesh kernel; without that retry the local solver
    fails."""
    monkeypatch.setattr(local, "RETRY_FROM_COARSE", retry)
    y = 11380
    t = tmax(human, y, "biharmonic") / 16
    k = kernel(human, y, "biharmonic", t=t)
    starts = [a.get("start") for a in k.attempts if a.get("method") == "active-set"]
    assert k.attempts[0]["start"] == "rings" and k.attempts[0]["worst_residual"] == np.inf
    if retry:
        assert starts == ["rings", "coarse"] and k.solver == "local"
        whole = kernel(human, y, "biharmonic", t=t, solver="clarabel")
        assert np.abs(k.values - whole.values).max() <= 1e-6
        support = np.abs(k.values) > 1e-9
        assert 1000 < support.sum() < 2000 and human.vertex_areas[support].sum() < 10 * t
    else:
        assert starts == ["rings"] and k.solver != "local"


@pytest.mark.parametrize("unsquared", [True, False])
def test_an_amplified_pass_is_solved_again_unsquared(human, monkeypatch, unsquared):
    """On the 13K human (stiffness 3.2K per vertex) B_t at 0.9 t_max at vertex 11381 covers the
    whole mesh: the active set from the limit converges, but its answer passes only in units of
    its amplification. Solved again on its pattern without squaring L it stands, within 1e-6 of
    whole-mesh Clarabel (which passes only so too); without that, auto falls to the whole mesh."""
    monkeypatch.setattr(local, "UNSQUARED", unsquared)
    y = 11381
    t = 0.9 * tmax(human, y, "biharmonic")
    k = kernel(human, y, "biharmonic", t=t)
    limit = [a for a in k.attempts if a.get("start") == "limit"]
    assert len(limit) == 1 and limit[0]["worst_residual"] <= 1e-5
    whole = kernel(human, y, "biharmonic", t=t, solver="clarabel")
    assert whole.certificate.amplified
    if unsquared:
        assert k.solver == "local" and k.attempts[-1]["method"] == "unsquared"
        assert np.abs(k.values - whole.values).max() <= 1e-6
    else:
        assert k.solver != "local" and "unsquared" not in [a.get("method") for a in k.attempts]


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
def test_family_is_warm_started_and_equals_independent_solves(meshes, kind):
    mesh = meshes["cow-part"]
    y = _centre(mesh)
    scales = [0.2, 0.01, 1.05, 0.05, 0.02]         # unsorted: results come back in this order
    family = kernels(mesh, [y], scales, kind, n_jobs=1, progress=False)[0]
    assert [k.scale for k in family] == pytest.approx(scales)
    assert all(k.certificate.passed for k in family)
    assert family[2].solver == "limit"
    if kind == "prebiharmonic":
        assert family[1].solver == "local"
    for scale, k in zip(scales, family, strict=True):
        if scale < 1:
            whole = kernel(mesh, y, kind, scale=scale, solver="clarabel")
            assert np.abs(k.values - whole.values).max() <= 1e-6


def test_family_pool_over_centres(meshes):
    mesh = meshes["sphere3"]
    ys, scales = [0, 100, 400], [0.02, 0.1]
    pooled = kernels(mesh, ys, scales, "prebiharmonic", n_jobs=2, progress=False)
    serial = kernels(mesh, ys, scales, "prebiharmonic", n_jobs=1, progress=False)
    for row_p, row_s, y in zip(pooled, serial, ys, strict=True):
        for a, b in zip(row_p, row_s, strict=True):
            assert a.y == y and np.array_equal(a.values, b.values)


@pytest.mark.parametrize("scale", [0.75, 0.9])
def test_biharmonic_near_its_limit_starts_from_the_limit(meshes, scale):
    """B_t whose support is most of the mesh: the active set with sign flips from the support and
    signs of G/G(y,y) certifies, and equals whole-mesh Clarabel (an independent solve) to 1e-6."""
    mesh = meshes["cow"]
    y = _centre(mesh)
    K = kernel(mesh, y, "biharmonic", scale=scale)
    assert K.solver == "local" and K.attempts[0]["start"] == "limit"
    reference = kernel(mesh, y, "biharmonic", scale=scale, solver="clarabel").values
    assert np.abs(K.values - reference).max() <= 1e-6


def test_flips_keep_the_support_where_removals_cycle(meshes):
    """From the limit's signs at 0.9 t_max the removal rule alone does not reach a fixed point in
    the iterations that the damped flips need."""
    mesh = meshes["cow"]
    y = _centre(mesh)
    problem = _problem(mesh, y, "biharmonic", "exact", 0.9)
    limit = msk.global_biharmonic_kernel(mesh, y).limit
    region = np.abs(limit) > 0
    signs = np.sign(limit)
    f, _, info = local.active_set(problem, region, signs, flips=local.LIMIT_FLIPS,
                                  damping=local.LIMIT_DAMPING, patience=local.LIMIT_PATIENCE)
    assert f is not None and certify(problem.L, problem.w, y, problem.t, f, zero_mean=True,
                                     formulation="exact").passed
    g, _, _ = local.active_set(problem, region, signs, flips=0, patience=8,
                               max_iter=info["iterations"])
    assert g is None


def test_strongest_keeps_the_highest_scores():
    """Damping keeps ceil(fraction * count) of the chosen vertices, at least MIN_CHANGES, those of
    highest score, and never a vertex not chosen."""
    n = 100
    chosen = np.zeros(n, bool)
    chosen[::2] = True                                   # 50 vertices
    score = np.arange(n, dtype=float)
    kept = local._strongest(chosen, score, 0.25)         # ceil(12.5) = 13 of them
    assert kept.sum() == 13 and not (kept & ~chosen).any()
    assert np.array_equal(np.flatnonzero(kept), np.arange(74, 100, 2))
    few = local._strongest(chosen, score, 0.01)          # at least MIN_CHANGES
    assert few.sum() == local.MIN_CHANGES
    assert np.array_equal(local._strongest(chosen, score, 1.0), chosen)
