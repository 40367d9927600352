"""Solves on drifting supports (msk.factor.SupportFactor) against a direct sparse solve."""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import msk
from msk import factor


def _setup():
    mesh = msk.load_mesh("cow")
    L, w = mesh.laplacian, np.asarray(mesh.vertex_areas)
    Q = (L @ sp.diags(1.0 / w) @ L).tocsc()
    ring = mesh.ring([1500], 10)
    return mesh, L, w, Q, np.sort(ring)


def _direct(Q, B, b):
    return spla.spsolve(Q[B][:, B].tocsc(), b)


def test_drifting_supports_solve_as_a_direct_factorisation():
    """Supports that lose and gain vertices around the factorised one: the bordered solve equals
    SuperLU's solve of Q_BB to 1e-9 of its size, with one factorisation for all of them."""
    mesh, L, w, Q, F = _setup()
    solver = factor.SupportFactor(L, w)
    rng = np.random.default_rng(1)
    outside = np.setdiff1d(mesh.ring(F, 2), F)
    leaving, joining = rng.permutation(F), rng.permutation(outside)
    for step in range(6):
        removed, added = leaving[:step], joining[:step + 1]
        B = np.union1d(np.setdiff1d(F, removed), added)
        b = rng.normal(size=(len(B), 2))
        x = solver.solve(B, b)
        expected = np.column_stack([_direct(Q, B, b[:, j]) for j in range(2)])
        assert np.abs(x - expected).max() < 1e-9 * np.abs(expected).max()
    assert solver.factorisations == 1


def test_a_drift_beyond_the_limit_refactorises():
    """A support that drifts by more than its limit (MAX_DRIFT vertices, a sixteenth of the
    support) is factorised afresh, and solves as before."""
    mesh, L, w, Q, F = _setup()
    solver = factor.SupportFactor(L, w)
    solver.solve(F, np.ones(len(F)))
    far = np.sort(mesh.ring(F, 6))
    assert len(np.setdiff1d(far, F)) > min(factor.MAX_DRIFT, len(F) / 16)
    x = solver.solve(far, np.ones(len(far)))
    assert solver.factorisations == 2
    expected = _direct(Q, far, np.ones(len(far)))
    assert np.abs(x - expected).max() < 1e-9 * np.abs(expected).max()


def test_columns_outside_a_support_serve_its_later_solves():
    """SupportFactor.columns(F, C) is SuperLU's Q_FF^-1 Q_FC to 1e-9 of its size, and solves on F
    plus some of C then need neither a factorisation nor new columns (the work stays)."""
    mesh, L, w, Q, F = _setup()
    solver = factor.SupportFactor(L, w)
    C = np.setdiff1d(mesh.ring(F, 1), F)[:len(F) // 16]          # within the drift kept
    X = solver.columns(F, C)
    expected = _direct(Q, F, Q[F][:, C].toarray())
    assert np.abs(X - expected).max() < 1e-9 * np.abs(expected).max()
    work = solver.work
    B = np.union1d(F, C[::3])
    b = np.random.default_rng(2).normal(size=len(B))
    assert np.abs(solver.solve(B, b) - _direct(Q, B, b)).max() < 1e-9 * np.abs(_direct(Q, B, b)).max()
    assert solver.factorisations == 1 and solver.work == work
