"""Checks of the arguments every kernel function takes: a vertex, a list of vertices, a kind.

Each raises :class:`msk.errors.KernelError` naming the value and the valid range.
"""

from __future__ import annotations

import numpy as np

from msk.errors import KernelError

KINDS = ("prebiharmonic", "biharmonic")


def check_kind(kind: str) -> None:
    """Raise :class:`KernelError` unless ``kind`` is one of :data:`KINDS`."""
    if kind not in KINDS:
        raise KernelError(f"unknown kind {kind!r}; choose one of {', '.join(KINDS)}")


def check_vertex(y, n: int) -> int:
    """``y`` as an int if it is a vertex index in 0..n-1, else :class:`KernelError`."""
    if isinstance(y, bool) or not isinstance(y, int | np.integer) or not 0 <= y < n:
        raise KernelError(f"vertex y = {y!r} is out of range; valid vertices are 0..{n - 1}")
    return int(y)


def check_vertices(mesh, vertices, what: str = "vertex") -> np.ndarray:
    """(k,) int64 vertex ids, checked: a non-empty 1D integer array within 0..n-1 (KernelError)."""
    v = np.asarray(vertices)
    n = mesh.n_vertices
    if v.ndim != 1 or len(v) == 0 or not np.issubdtype(v.dtype, np.integer):
        raise KernelError(f"{what}s must be a non-empty 1D array of vertex indices, got shape "
                          f"{v.shape} and dtype {v.dtype}")
    bad = np.flatnonzero((v < 0) | (v >= n))
    if len(bad):
        raise KernelError(f"{what} {bad[0]} = {v[bad[0]]} is out of range; valid vertices are "
                          f"0..{n - 1}")
    return v.astype(np.int64)
