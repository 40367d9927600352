"""Rule figure9: dense maps from two landmarks drawn as in the paper's Figure 9.

A smooth function f on the source (the sum of its first two principal coordinates, each scaled
to [-1, 1], so that both errors along and across the shape show) is drawn on the target through
each map: target vertex y gets f of the source vertex whose descriptor is nearest to y's. The
true map (vertex identity) gives f itself; the landmarks are the black dots.
"""

import json

import numpy as np

from msk.datasets import DATASETS
from msk.matching import NORMALISE, nearest, normalised_columns
from msk.render import figure_grid, render
from msk.repro.workflow import load_saved_mesh, start_log

log = start_log(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
meshes = {name: load_saved_mesh(path)
          for name, path in zip(p.names, snakemake.input.meshes, strict=True)}  # noqa: F821
landmarks = json.loads(open(snakemake.input.landmarks).read())["landmarks"]  # noqa: F821
descriptors = dict(zip(p.descriptor_keys, snakemake.input.descriptors, strict=True))  # noqa: F821
k = p.landmarks
SHORT = {"biharmonic": "B_t", "heat": "heat", "global-biharmonic": "G"}
images, titles = [], []
for source, target in p.pairs:
    S, T = meshes[source], meshes[target]
    X = S.V - S.V.mean(axis=0)
    axes = np.linalg.eigh(X.T @ X)[1][:, ::-1][:, :2]
    coords = X @ axes
    f = (coords / np.abs(coords).max(axis=0)).sum(axis=1) / 2
    entry = DATASETS.get(source)
    view = {"view": entry.view, "up": entry.up} if entry else {}
    marks = landmarks[source][:k]
    images.append(render(S, f, size=(p.size, p.size), markers=marks, **view))
    titles.append(f"{source} (source)")
    images.append(render(T, f, size=(p.size, p.size), markers=marks, **view))
    titles.append("true map")
    for kind in p.kinds:
        with np.load(descriptors[source, kind]) as a, np.load(descriptors[target, kind]) as b:
            per = len(a["times"])
            Ds, Dt = a["D"][:, :k * per], b["D"][:, :k * per]
        if NORMALISE[kind]:
            Ds, Dt = normalised_columns(S, Ds), normalised_columns(T, Dt)
        back = nearest(Dt, Ds)                  # target vertex -> source vertex
        log.info("%s -> %s %s: %.1f%% of the target vertices exact", source, target, kind,
                 100 * np.mean(back == np.arange(T.n_vertices)))
        images.append(render(T, f[back], size=(p.size, p.size), markers=marks, **view))
        titles.append(SHORT[kind])
figure_grid(images, titles, ncols=2 + len(p.kinds), path=snakemake.output[0])  # noqa: F821
