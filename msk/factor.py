"""Solves with ``Q_BB`` (``Q = L W^-1 L``) on supports ``B`` that drift from a factorised one.

An active set solves ``Q_BB x = b`` once per iteration on a support that changes by a few hundred
vertices at its boundary. :class:`SupportFactor` factorises ``Q_FF`` on one support ``F`` (sparse
Cholesky, CHOLMOD through cholespy) and solves on a nearby ``B`` by the bordered system::

    [ Q_FF  G ] [x_F]   [b_F]      G = [Q_FA  E_R],  H = [Q_AA 0; 0 0]
    [ G'    H ] [ c ] = [b_A; 0]   A = B minus F (added), R = F minus B (removed, x_R = 0)

through its Schur complement ``S = H - G' Q_FF^-1 G``, dense, of the size of the drift ``A + R``.
Each drifting vertex costs one solve with the factor, done in blocks of many right-hand sides (on
the 28K bunny a block solve costs 1.3 ms per column against 0.46 s for a factorisation,
benchmarks/bench_large_support.py); once the drift exceeds :data:`MAX_DRIFT` vertices ``B`` is
factorised instead, and also where ``S`` is ill-conditioned (needles: its reciprocal condition
number, once equilibrated, below LAPACK's threshold). One step of iterative refinement against
``Q_BB`` follows every solve.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

# drifting vertices kept before B is factorised afresh: a factorisation costs about 350 columns of
# block solves, and S grows as the square of the drift
MAX_DRIFT = 600
BLOCK = 128                  # right-hand sides per block solve (memory: |F| x BLOCK doubles)
COLUMN_COST = 1.0 / 350      # a block-solve column in units of a factorisation of the same size


class SupportFactor:
    """``Q_BB^-1`` for supports ``B`` of one problem, refactorised only when they drift far.

    Parameters
    ----------
    L : (n, n) sparse Laplacian
    w : (n,) vertex areas (units of area)

    Attributes
    ----------
    work : float, the cost so far in vertices factorised (a factorisation of ``|B|`` rows counts
        ``|B|``, a column of block solves :data:`COLUMN_COST` of the factor's rows): counted, not
        timed, so that what depends on it does not depend on the machine's load
    factorisations : int
    """

    def __init__(self, L: sp.spmatrix, w: np.ndarray):
        L = sp.csc_matrix(L)
        self.Q = (L.T @ sp.diags(1.0 / np.asarray(w, float)) @ L).tocsc()
        self.n = L.shape[0]
        self.work, self.factorisations = 0.0, 0
        self._F = None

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
        QBB = self.Q[B][:, B]
        try:
            x = self._bordered(B, rhs)
            x = x + self._bordered(B, rhs - QBB @ x)
        except sla.LinAlgWarning:          # S ill-conditioned: solve on B itself
            self._factorise(B)
            x = self._bordered(B, rhs)
            x = x + self._bordered(B, rhs - QBB @ x)
        if not np.all(np.isfinite(x)):
            raise RuntimeError("non-finite solution")
        return x.reshape(b.shape)

    def _factorise(self, B: np.ndarray) -> None:
        from cholespy import CholeskySolverD, MatrixType

        QBB = sp.coo_matrix(self.Q[B][:, B])
        self._chol = CholeskySolverD(len(B), QBB.row.astype(np.int32), QBB.col.astype(np.int32),
                                     QBB.data.astype(float), MatrixType.COO)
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
        if len(np.union1d(self._drift, drift)) > MAX_DRIFT:
            return False
        if len(new):
            self._add_columns(new)
        return True

    def _add_columns(self, new: np.ndarray) -> None:
        """Columns of G and rows of S for the vertices ``new``."""
        F = self._F
        outside = self._position[new] < 0
        columns = self.Q[F][:, new[outside]]
        G_new = sp.hstack([columns, sp.csc_matrix((np.ones((~outside).sum()),
                                                   (self._position[new[~outside]],
                                                    np.arange((~outside).sum()))),
                                                  shape=(len(F), (~outside).sum()))]).tocsc()
        new = np.concatenate([new[outside], new[~outside]])
        Z = self._block_solve(G_new.toarray())
        G_all = sp.hstack([self._G, G_new]).tocsc()
        H = np.zeros((len(new), len(self._drift) + len(new)))
        added = np.concatenate([self._drift, new])
        rows_out = self._position[new] < 0
        cols_out = self._position[added] < 0
        if rows_out.any() and cols_out.any():
            H[np.ix_(rows_out, cols_out)] = self.Q[new[rows_out]][:, added[cols_out]].toarray()
        S_new = H - (G_all.T @ Z).T
        m = len(self._drift)
        S = np.zeros((m + len(new), m + len(new)))
        S[:m, :m] = self._S
        S[m:, :] = S_new
        S[:m, m:] = S_new[:, :m].T
        self._S, self._G, self._drift = S, G_all, added

    def _block_solve(self, rhs: np.ndarray) -> np.ndarray:
        """``Q_FF^-1 rhs`` for (|F|, k) ``rhs``, BLOCK columns at a time."""
        out = np.empty_like(rhs)
        for start in range(0, rhs.shape[1], BLOCK):
            part = np.ascontiguousarray(rhs[:, start:start + BLOCK])
            x = np.zeros_like(part)
            self._chol.solve(part if part.shape[1] > 1 else part[:, 0], x if part.shape[1] > 1
                             else x[:, 0])
            out[:, start:start + BLOCK] = x
        self.work += rhs.shape[1] * COLUMN_COST * len(self._F)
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
            scale = 1.0 / np.sqrt(np.abs(np.diag(S)))         # equilibrated: rcond means rounding
            with warnings.catch_warnings():
                warnings.simplefilter("error", sla.LinAlgWarning)
                c = scale[:, None] * sla.solve(scale[:, None] * S * scale, scale[:, None] * small,
                                               assume_a="sym")
            u = self._block_solve(b_F - G @ c)
            x[where] = c[is_added]
        x[in_F] = u[position[B[in_F]]]
        return x
