"""Solves with ``Q_BB`` (``Q = L W^-1 L``) on supports ``B`` that drift from a factorised one.

An active set solves ``Q_BB x = b`` once per iteration on a support that changes by a few hundred
vertices at its boundary. :class:`SupportFactor` factorises ``Q_FF`` on one support ``F`` (sparse
Cholesky, CHOLMOD through cholespy) and solves on a nearby ``B`` by the bordered system::

    [ Q_FF  G ] [x_F]   [b_F]      G = [Q_FA  E_R],  H = [Q_AA 0; 0 0]
    [ G'    H ] [ c ] = [b_A; 0]   A = B minus F (added), R = F minus B (removed, x_R = 0)

through its Schur complement ``S = H - G' Q_FF^-1 G``, dense, of the size of the drift ``A + R``.
Each drifting vertex costs one solve with the factor, done in blocks of many right-hand sides
(benchmarks/bench_support_factor.py measures both against a factorisation); once the drift
exceeds :data:`MAX_DRIFT` vertices, or a step needs more new columns than a factorisation is
worth, ``B`` is factorised instead, and also where ``S`` is ill-conditioned (needles: its reciprocal condition
number, once equilibrated, below LAPACK's threshold). One step of iterative refinement against
``Q_BB`` follows every bordered solve. Supports below :data:`CHOLMOD_FROM` vertices are factorised
by QDLDL.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

# What a factorisation of |F| rows costs in columns of solves with it, on the bunny
# (benchmarks/bench_support_factor.py, P_t's supports of 0.5K to 22.6K vertices): about 50 with
# QDLDL at every size (one column at a time), about 2.3 sqrt(|F|) with CHOLMOD's block solves
# (340 at 22.6K). A step that needs more than half of that in new columns factorises instead.
QDLDL_COLUMNS = 50.0
CHOLMOD_COLUMNS = 2.3        # times sqrt(|F|)
# drifting vertices kept before B is factorised afresh (and at most a sixteenth of the factorised
# support): S grows as the square of the drift. As many as msk.local._settle may leave as columns
# (msk.local.ZEROS_SETTLED): on the 28K bunny at t_max/4, B_t's 800 zeros of ADMM at centre 8646
# then cost one factorisation in place of three (benchmarks/bench_splitting.py --scale 1/4)
MAX_DRIFT = 1024
# supports from which CHOLMOD factorises: below, QDLDL factorises faster (0.085 s against 0.11 s
# at 9.5K rows), above CHOLMOD (0.45 s against 0.58 s at 22.6K)
CHOLMOD_FROM = 12000
BLOCK = 128                  # right-hand sides per block solve (memory: |F| x BLOCK doubles)


def cholmod(M: sp.spmatrix):
    """The sparse Cholesky of the positive definite ``M`` (m, m) by CHOLMOD (cholespy): its
    ``solve(b, x)``, which writes ``M^-1 b`` into ``x`` for (m,) or C-contiguous (m, k) ``b``."""
    from cholespy import CholeskySolverD, MatrixType

    C = sp.coo_matrix(M)
    return CholeskySolverD(C.shape[0], C.row.astype(np.int32), C.col.astype(np.int32),
                           C.data.astype(float), MatrixType.COO).solve


class SupportFactor:
    """``Q_BB^-1`` for supports ``B`` of one problem, refactorised only when they drift far.

    Parameters
    ----------
    L : (n, n) sparse Laplacian
    w : (n,) vertex areas (units of area)

    Attributes
    ----------
    work : float, the cost so far in vertices factorised (a factorisation of ``|B|`` rows counts
        ``|B|``, a drifting vertex's column its share of a factorisation, :data:`QDLDL_COLUMNS` and
        :data:`CHOLMOD_COLUMNS`; the few right-hand sides of each step are not counted): counted,
        not timed, so that what depends on it does not depend on the machine's load
    factorisations : int
    """

    def __init__(self, L: sp.spmatrix, w: np.ndarray):
        self._L = sp.csc_matrix(L)
        self._scale = sp.diags(1.0 / np.asarray(w, float))
        self.n = self._L.shape[0]
        self.work, self.factorisations = 0.0, 0
        self._F = None

    def block(self, rows: np.ndarray, cols: np.ndarray) -> sp.csc_matrix:
        """``Q[rows][:, cols]`` (sparse), from the columns of L it needs: nothing of the size of
        the mesh is formed, so that small supports cost little."""
        return (self._L[:, rows].T @ (self._scale @ self._L[:, cols])).tocsc()

    def _apply(self, B: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``Q_BB x`` for (|B|, k) ``x``."""
        LB = self._L[:, B]
        return LB.T @ (self._scale @ (LB @ x))

    def solve(self, B: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``x = Q_BB^-1 b``.

        Parameters
        ----------
        B : (m,) sorted vertex indices of the support (``Q_BB`` positive definite)
        b : (m,) or (m, k) right-hand sides

        Returns
        -------
        x : array of ``b``'s shape

        Raises RuntimeError when ``Q_BB`` (or the Schur complement) is singular.
        """
        b = np.asarray(b, float)
        rhs = b.reshape(len(B), -1)
        if self._F is None or not self._near(B):
            self._factorise(B)
        try:
            x = self._bordered(B, rhs)
            if not np.array_equal(B, self._F):
                x = x + self._bordered(B, rhs - self._apply(B, x))
        except sla.LinAlgWarning:          # S ill-conditioned: solve on B itself
            self._factorise(B)
            x = self._bordered(B, rhs)
        if not np.all(np.isfinite(x)):
            raise RuntimeError("non-finite solution")
        return x.reshape(b.shape)

    def columns(self, F: np.ndarray, C: np.ndarray) -> np.ndarray:
        """``Q_FF^-1 Q_FC``, (|F|, |C|), for sorted vertices ``C`` outside the sorted support
        ``F``: ``F`` is factorised (unless it is the support factorised) and ``C``'s columns are
        kept, so that solves on ``F`` plus some of ``C`` need no new ones."""
        if self._F is None or not np.array_equal(F, self._F) or len(self._drift):
            self._factorise(F)
        return self._add_columns(C)

    def _factorise(self, B: np.ndarray) -> None:
        QBB = self.block(B, B)
        if len(B) >= CHOLMOD_FROM:
            self._solve = cholmod(QBB)
            self._columns = CHOLMOD_COLUMNS * np.sqrt(len(B))
        else:
            import qdldl

            ldl = qdldl.Solver(sp.triu(QBB, format="csc"), upper=True)

            def solve(b, x):
                x[:] = ldl.solve(b) if b.ndim == 1 else np.column_stack(
                    [ldl.solve(np.ascontiguousarray(column)) for column in b.T])
            self._solve = solve
            self._columns = QDLDL_COLUMNS
        self._F = B.copy()
        self._position = np.full(self.n, -1)
        self._position[B] = np.arange(len(B))
        self._drift = np.empty(0, int)        # vertices with a column in G and a row in S
        self._G = sp.csc_matrix((len(B), 0))
        self._S = np.zeros((0, 0))
        self.work += len(B)
        self.factorisations += 1

    def _near(self, B: np.ndarray) -> bool:
        """Whether B is within MAX_DRIFT of the factorised support; adds the new drift's columns."""
        inside = np.zeros(self.n, bool)
        inside[B] = True
        factorised = self._position >= 0
        drift = np.flatnonzero(inside ^ factorised)
        new = np.setdiff1d(drift, self._drift)
        if (len(np.union1d(self._drift, drift)) > min(MAX_DRIFT, len(self._F) / 16)
                or len(new) > self._columns / 2):
            return False
        if len(new):
            self._add_columns(new)
        return True

    def _add_columns(self, new: np.ndarray) -> np.ndarray:
        """Columns of G and rows of S for the vertices ``new``; returns ``Q_FF^-1`` of the new
        columns (|F|, |new|), those of the vertices outside F first."""
        F = self._F
        outside = self._position[new] < 0
        columns = self.block(F, new[outside])
        G_new = sp.hstack([columns, sp.csc_matrix((np.ones((~outside).sum()),
                                                   (self._position[new[~outside]],
                                                    np.arange((~outside).sum()))),
                                                  shape=(len(F), (~outside).sum()))]).tocsc()
        new = np.concatenate([new[outside], new[~outside]])
        Z = self._block_solve(G_new.toarray())
        self.work += len(new) * len(F) / self._columns
        G_all = sp.hstack([self._G, G_new]).tocsc()
        H = np.zeros((len(new), len(self._drift) + len(new)))
        added = np.concatenate([self._drift, new])
        rows_out = self._position[new] < 0
        cols_out = self._position[added] < 0
        if rows_out.any() and cols_out.any():
            H[np.ix_(rows_out, cols_out)] = self.block(new[rows_out], added[cols_out]).toarray()
        S_new = H - (G_all.T @ Z).T
        m = len(self._drift)
        S = np.zeros((m + len(new), m + len(new)))
        S[:m, :m] = self._S
        S[m:, :] = S_new
        S[:m, m:] = S_new[:, :m].T
        self._S, self._G, self._drift = S, G_all, added
        return Z

    def _block_solve(self, rhs: np.ndarray) -> np.ndarray:
        """``Q_FF^-1 rhs`` for (|F|, k) ``rhs``, BLOCK columns at a time."""
        out = np.empty_like(rhs)
        for start in range(0, rhs.shape[1], BLOCK):
            part = np.ascontiguousarray(rhs[:, start:start + BLOCK])
            x = np.zeros_like(part)
            self._solve(part if part.shape[1] > 1 else part[:, 0], x if part.shape[1] > 1
                             else x[:, 0])
            out[:, start:start + BLOCK] = x
        return out

    def _bordered(self, B: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """The bordered system's solution on B for (|B|, k) ``rhs``."""
        F, position = self._F, self._position
        k = rhs.shape[1]
        in_F = position[B] >= 0
        b_F = np.zeros((len(F), k))
        b_F[position[B[in_F]]] = rhs[in_F]
        u = self._block_solve(b_F)
        inside = np.zeros(self.n, bool)
        inside[B] = True
        current = inside[self._drift] != (position[self._drift] >= 0)   # drifting now
        x = np.zeros((len(B), k))
        if current.any():
            idx = np.flatnonzero(current)
            G = self._G[:, idx]
            small = -(G.T @ u)
            added = self._drift[idx]
            is_added = position[added] < 0
            where = np.searchsorted(B, added[is_added])
            small[is_added] += rhs[where]
            S = self._S[np.ix_(idx, idx)]
            diagonal = np.abs(np.diag(S))
            if not np.all(np.isfinite(diagonal) & (diagonal > 0)):
                raise sla.LinAlgWarning("a zero pivot of the Schur complement")
            scale = 1.0 / np.sqrt(diagonal)                  # equilibrated: rcond means rounding
            with warnings.catch_warnings():
                warnings.simplefilter("error", sla.LinAlgWarning)
                c = scale[:, None] * sla.solve(scale[:, None] * S * scale, scale[:, None] * small,
                                               assume_a="sym")
            u = self._block_solve(b_F - G @ c)
            x[where] = c[is_added]
        x[in_F] = u[position[B[in_F]]]
        return x
