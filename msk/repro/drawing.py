"""How the workflow's figures name and frame things: the kernels' letters and a data set's view."""

from __future__ import annotations

from msk.datasets import DATASETS

LETTER = {"prebiharmonic": "P", "biharmonic": "B"}


def view_of(name: str) -> dict:
    """The ``view`` and ``up`` keywords of :func:`msk.render.render` for the data set ``name``
    (its entry in :data:`msk.datasets.DATASETS`); empty for a mesh that is no data set."""
    entry = DATASETS.get(name)
    return {"view": entry.view, "up": entry.up} if entry else {}
