"""The certificate on badly shaped meshes: an answer as exact as the mesh allows passes on the first
solve, an answer perturbed beyond the accuracy fails, and no solver warning escapes.

The mesh: an icosphere (642 vertices) with vertex 0 moved to 1e-9 from a neighbour, stiffness
max (W^-1 L)_ii Area 2.4e11 (the clean icosphere: 3.5e3). Before the certificate fitted its
multipliers with each vertex weighted by the size of its gradient's terms, every kernel centred at
the needle was refused although Clarabel and cvxpy's Clarabel agreed on it.
"""

import warnings

import numpy as np
import pytest

import msk
from msk import qp
from msk.certificate import TOLERANCE, certify_problem

SCALES = [1 / 64, 1 / 16, 1 / 4]


@pytest.fixture(scope="module")
def needle():
    sphere = msk.sphere(3)
    V = np.array(sphere.V)
    u = int(sphere.adjacency[0].indices[0])
    V[0] = V[u] + 1e-9 * (V[0] - V[u]) / np.linalg.norm(V[0] - V[u])
    return msk.Mesh(V, sphere.F, name="sphere-needle")


def problem(mesh, y, kind, scale):
    return qp.Problem(L=mesh.laplacian, w=np.asarray(mesh.vertex_areas), y=y,
                      t=scale * msk.tmax(mesh, y, kind), zero_mean=kind == "biharmonic",
                      formulation="exact" if kind == "biharmonic" else "nonneg")


def test_the_needle_mesh_is_badly_conditioned(needle):
    clean = msk.sphere(3)
    k = msk.kernel(needle, 0, "prebiharmonic", scale=0.1, solver="clarabel")
    assert k.certificate.stiffness > 1e9 * msk.kernel(clean, 0, "prebiharmonic", scale=0.1,
                                                      solver="clarabel").certificate.stiffness / 1e2


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
@pytest.mark.parametrize("scale", SCALES)
def test_first_answer_passes_and_agrees_with_a_second_solver(needle, kind, scale):
    k = msk.kernel(needle, 0, kind, scale=scale, solver="clarabel")
    assert k.certificate.passed and len(k.attempts) == 1 and k.solver == "clarabel"
    reference = qp.solve(problem(needle, 0, kind, scale), "cvxpy:CLARABEL", tight=True).f
    assert np.abs(k.values - reference).max() < 1e-6


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
def test_a_kernel_perturbed_beyond_the_accuracy_fails(needle, kind):
    p = problem(needle, 0, kind, 1 / 16)
    f = msk.kernel(needle, 0, kind, scale=1 / 16, solver="clarabel").values
    rng = np.random.default_rng(0)
    support = np.flatnonzero(np.abs(f) > 1e-7)
    support = support[support != 0]
    for size, passes in [(1e-3, False), (1e-10, True)]:
        g = f.copy()
        g[support] *= 1 + size * rng.standard_normal(len(support))
        cert = certify_problem(p, g)
        assert cert.passed == passes, (size, cert.worst)
        if not passes:
            assert cert.worst > TOLERANCE


@pytest.mark.parametrize("kind", ["prebiharmonic", "biharmonic"])
def test_a_perturbed_kernel_fails_on_a_clean_mesh_too(kind):
    mesh = msk.sphere(3)
    p = problem(mesh, 5, kind, 1 / 16)
    f = msk.kernel(mesh, 5, kind, scale=1 / 16, solver="clarabel").values
    g = f.copy()
    g[np.abs(f) > 1e-7] += 1e-4
    g[5] = 1.0
    assert certify_problem(p, f).passed and not certify_problem(p, g).passed


def test_no_solver_warning_escapes(needle):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for kind in ("prebiharmonic", "biharmonic"):
            for solver in ("auto", "cvxpy:CLARABEL"):   # cvxpy's "may be inaccurate" came from here
                try:
                    msk.kernel(needle, 0, kind, scale=1 / 16, solver=solver)
                except msk.SolverError:
                    pass
    assert [str(w.message) for w in caught] == []
