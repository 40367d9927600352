"""The paper's colour legend: dark red large positive, green zero, dark blue large negative.

Values are divided by their largest absolute value so that zero always sits at the middle (green)
of matplotlib's ``jet``; a kernel scaled to max 1 then spans dark blue (-1) to dark red (+1).
"""

from __future__ import annotations

import numpy as np


def symmetric_unit(values) -> np.ndarray:
    """(n,) values mapped to [0, 1] with 0 -> 0.5 and +-max|values| -> 1 and 0."""
    values = np.asarray(values, dtype=np.float64)
    top = np.max(np.abs(values)) if values.size else 0.0
    if top == 0 or not np.isfinite(top):
        return np.full(values.shape, 0.5)
    return 0.5 + 0.5 * values / top


def paper_colors(values) -> np.ndarray:
    """(n, 3) float RGB in [0, 1] for per-vertex ``values`` in the paper's legend."""
    from matplotlib import colormaps

    return colormaps["jet"](symmetric_unit(values))[:, :3]
