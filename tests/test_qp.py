"""The choice of Clarabel's factoriser (msk.qp.clarabel_for) by the fill of the mesh graph's LDL'."""

import numpy as np
import scipy.sparse as sp

from msk import qp


def _path(n: int) -> sp.csr_matrix:
    """The graph Laplacian of a path of ``n`` vertices (tridiagonal)."""
    return sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr")


def _cliques(size: int, count: int) -> sp.csr_matrix:
    """``count`` complete graphs of ``size`` vertices each, as a block-diagonal pattern."""
    block = np.ones((size, size))
    return sp.block_diag([block] * count, format="csr")


def test_elimination_flops_of_a_path_and_of_cliques_are_the_hand_counts():
    # a path eliminates without fill: every column of L holds its diagonal and one below it, the
    # last only its diagonal, so (4 (n - 1) + 1) / n
    n = 50
    assert np.isclose(qp.elimination_flops(_path(n)), (4 * (n - 1) + 1) / n)
    # a clique of k fills its triangle in any order: columns of k, k - 1, ..., 1 entries, so
    # sum j^2 / k = (k + 1) (2 k + 1) / 6 per vertex, the same for any number of cliques
    k = 12
    assert np.isclose(qp.elimination_flops(_cliques(k, 3)), (k + 1) * (2 * k + 1) / 6)


def test_faer_is_chosen_only_for_large_problems_whose_factor_is_dense():
    # cliques of 110: 111 * 221 / 6 = 4088.5 flops per vertex, over FAER_FILL; of 100: 3383.5, under
    assert 111 * 221 / 6 >= qp.FAER_FILL > 101 * 201 / 6
    count = -(-qp.FAER_FROM // 100)
    assert qp.clarabel_for(_cliques(110, count)) == "clarabel-faer"
    assert qp.clarabel_for(_cliques(100, count)) == "clarabel"
    # the same dense factor below FAER_FROM vertices, and a path above it: QDLDL
    assert qp.clarabel_for(_cliques(110, count // 2)) == "clarabel"
    assert qp.clarabel_for(_path(2 * qp.FAER_FROM)) == "clarabel"
