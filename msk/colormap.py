"""The paper's colour legend: dark red large positive, green zero, dark blue large negative.

The one definition of the legend: matplotlib's ``jet`` (:data:`COLORMAP`) with zero at its middle
(green). :func:`paper_colors` divides values by their largest absolute value first, so a kernel
scaled to max 1 spans dark blue (-1) to dark red (+1); :func:`legend_colors` reads values on the
fixed legend [-1, 1], smoothly (for rendering).
"""

from __future__ import annotations

import numpy as np

COLORMAP = "jet"    # matplotlib's name of the legend's colour map


def colormap():
    """The legend as a matplotlib ``Colormap``: [0, 1] to RGBA, 0.5 (green) for the value zero."""
    from matplotlib import colormaps

    return colormaps[COLORMAP]


def symmetric_unit(values) -> np.ndarray:
    """(n,) values mapped to [0, 1] with 0 -> 0.5 and +-max|values| -> 1 and 0."""
    values = np.asarray(values, dtype=np.float64)
    top = np.max(np.abs(values)) if values.size else 0.0
    if top == 0 or not np.isfinite(top):
        return np.full(values.shape, 0.5)
    return 0.5 + 0.5 * values / top


def paper_colors(values) -> np.ndarray:
    """(n, 3) float RGB in [0, 1] for per-vertex ``values`` in the paper's legend.

    Examples
    --------
    >>> paper_colors([1.0, 0.0, -1.0]).round(2).tolist()   # dark red, green, dark blue
    [[0.5, 0.0, 0.0], [0.49, 1.0, 0.48], [0.0, 0.0, 0.5]]
    """
    return colormap()(symmetric_unit(values))[:, :3]


def legend_colors(values) -> np.ndarray:
    """(p, 3) RGB of ``values`` (p,) on the fixed legend [-1, 1] (beyond it clipped); NaN stays NaN.

    Linear interpolation between the colour map's 256 samples, so that colours vary smoothly
    across a face; at the samples it equals :func:`paper_colors` of values with max |value| 1.
    """
    values = np.asarray(values, dtype=np.float64)
    grid = np.linspace(0, 1, 256)
    lut = colormap()(grid)[:, :3]
    u = 0.5 + 0.5 * np.clip(values, -1, 1)
    return np.column_stack([np.interp(u, grid, lut[:, c]) for c in range(3)])
