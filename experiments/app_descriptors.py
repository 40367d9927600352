"""Rule app_descriptors: the multiscale descriptors of one shape for one kind, unnormalised.

One job per (shape, descriptor kind): columns ``i * s + j`` are landmark i at scale j
(``msk.matching.descriptor_times``); the landmarks are those of the shape's pair
(the source's farthest points, the same ids on the target).
"""

import json
import time

import numpy as np

from msk.io import atomic_path
from msk.matching import descriptor_times, descriptors
from msk.repro.workflow import load_saved_mesh, start_log

log = start_log(snakemake)  # noqa: F821
kind = snakemake.wildcards.descriptor  # noqa: F821
mesh = load_saved_mesh(snakemake.input.mesh)  # noqa: F821
landmarks = json.loads(open(snakemake.input.landmarks).read())["landmarks"][  # noqa: F821
    snakemake.params.source]  # noqa: F821
n_scales = snakemake.params.n_scales  # noqa: F821
start = time.perf_counter()
D = descriptors(mesh, landmarks, kind=kind, n_scales=n_scales, normalise=False,
                solver=snakemake.params.solver, n_jobs=snakemake.threads)  # noqa: F821
seconds = time.perf_counter() - start
log.info("%s %s: %d vertices, landmarks %s, %s descriptors in %.1f s", mesh.name, kind,
         mesh.n_vertices, landmarks, D.shape, seconds)
with atomic_path(snakemake.output[0]) as tmp, open(tmp, "wb") as fh:  # noqa: F821
    np.savez(fh, D=D, times=descriptor_times(kind, n_scales), landmarks=np.asarray(landmarks),
             seconds=seconds)
