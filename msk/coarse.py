"""A coarse version of a kernel problem, to predict where the kernel's support lies.

The vertices are grouped into aggregates (a vertex and its neighbours, :func:`aggregates`), and the
problem is restricted to functions constant on each aggregate (the Galerkin coarse problem)::

    L_c = P' L P,   w_c = P' w,   y_c = label[y],   t_c = t

with ``P`` (n, k) the 0/1 matrix of the aggregates. ``L_c`` keeps the constants in its null space
(``P 1 = 1``) and ``w_c`` the total area, so the budget ``t`` means the same area on both. On a
triangle mesh an aggregate holds about ten vertices. The coarse kernel, read back on the fine
vertices (``f_c[label]``), is an approximation of the kernel: its support is the guess
:func:`predicted_support` gives :mod:`msk.local`'s working set, and the coarse kernel itself
(:func:`coarse_kernel`, at budget t) its active set's start, support and signs.
Nothing here needs faces, so it serves any graph Laplacian.
"""

from __future__ import annotations

import dataclasses
import weakref

import numpy as np
import scipy.sparse as sp

from msk import qp
from msk.certificate import SUPPORT_TOL

# the coarse budget over the fine one (measured on the subdivided human: 1.0 leaves 420 vertices of
# P_t's support at t_max/256 outside the predicted region, 1.3 leaves 8, 1.6 none)
WIDER = 1.3
_LABELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def aggregates(adjacency: sp.spmatrix) -> tuple[np.ndarray, int]:
    """Greedy aggregation of a graph: ``(label (n,) int, k)``, vertex i in aggregate label[i].

    In vertex order, a vertex whose neighbours are all free founds an aggregate with them; each
    vertex left over joins the aggregate most of its neighbours are in (its own if it has none).
    Deterministic: the labels depend only on the graph and its vertex numbering.
    """
    A = sp.csr_matrix(adjacency)
    n, indices, indptr = A.shape[0], A.indices, A.indptr
    label = np.full(n, -1)
    k = 0
    for v in range(n):
        if label[v] < 0:
            neighbours = indices[indptr[v]:indptr[v + 1]]
            if np.all(label[neighbours] < 0):
                label[v] = k
                label[neighbours] = k
                k += 1
    for v in np.flatnonzero(label < 0):
        near = label[indices[indptr[v]:indptr[v + 1]]]
        near = near[near >= 0]
        if len(near):
            label[v] = np.bincount(near).argmax()
        else:
            label[v], k = k, k + 1
    return label, k


def coarse_problem(problem: qp.Problem, label: np.ndarray, k: int) -> qp.Problem:
    """The Galerkin coarse problem of ``problem`` on the aggregates ``label`` (k of them)."""
    P = sp.csr_matrix((np.ones(problem.n), (np.arange(problem.n), label)), shape=(problem.n, k))
    return qp.Problem(L=(P.T @ problem.L @ P).tocsc(), w=P.T @ problem.w, y=int(label[problem.y]),
                      t=problem.t, zero_mean=problem.zero_mean, formulation=problem.formulation)


def coarse_kernel(mesh, problem: qp.Problem, wider: float = 1.0) -> np.ndarray | None:
    """(n,) the kernel of the coarse problem at budget ``wider`` t read on the fine vertices
    (``f_c[label]``), or None if the coarse problem has no answer (Clarabel did not report success).

    The aggregates are computed once per mesh and cached with it.
    """
    if mesh not in _LABELS:
        _LABELS[mesh] = aggregates(mesh.adjacency)
    label, k = _LABELS[mesh]
    coarse = coarse_problem(problem, label, k)
    coarse = dataclasses.replace(coarse, t=wider * coarse.t)
    if coarse.t <= (2 if coarse.zero_mean else 1) * coarse.w[coarse.y]:
        return None                     # at or below the coarse t_min: no coarse kernel
    sol = qp.solve(coarse, qp.clarabel_for(coarse.L))
    if sol.status not in ("Solved", "AlmostSolved") or not np.all(np.isfinite(sol.f)):
        return None
    return sol.f[label]


def predicted_support(mesh, problem: qp.Problem) -> np.ndarray | None:
    """(n,) bool: the support of the coarse kernel at budget :data:`WIDER` t on the fine vertices,
    or None if the coarse problem has no answer.

    A wider budget: the coarse kernel's support falls short of the fine one's on the parts of a
    mesh finer than its aggregates, and a region too small costs the working set another round.
    """
    guess = coarse_kernel(mesh, problem, WIDER)
    return None if guess is None else np.abs(guess) > SUPPORT_TOL
