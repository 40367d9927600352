"""Rule table1_time: every Table 1 method on one mesh, in this one process (one job per mesh).

The mesh is one shape brought to about ``n`` vertices (:func:`msk.repro.timing.resized`): the shape
itself or its midpoint subdivision where that is within 1 % of ``n``, else its isotropic
remeshing (well-shaped triangles at every size, so the series varies the size, not the shape).
On it, for t = t_max/4 ... t_max/256, P_t and B_t by ``solver="auto"``, ``"clarabel"`` and
``"cvxpy:CLARABEL"`` (the whole-mesh QP), and the heat kernel of the unit-area mesh at t = 1/4 ...
1/256 by the matrix exponential and by the spectral sum. The Laplacian, the areas and the
adjacency are built before any timing (the paper does not time the Laplacian either); t_max of
B_t is computed once per centre and timed on its own (method ``tmax``).

Every call runs in a forked child of this process (:func:`msk.repro.timing.timed_call`), timed inside
it, and is killed at the cap (``cap_seconds``): it is then recorded with status ``over cap`` like
the paper's ">600"; the calls that cost at least as much (the same method at the other centres,
the heat kernel by expm at larger t, by the spectral sum at smaller t, the same whole-mesh solver
at the other scales) are not run (status ``skipped``). The whole-mesh solvers run at
``whole_mesh_scales`` and ``slow_centres`` centres, the heat kernel at ``slow_centres`` centres,
``auto`` at all ``centres``. Fast calls (under ``repeat_below_seconds``) are repeated ``repeats``
times.
"""

import time

import numpy as np
import pandas as pd

import msk
from msk.kernel import kernel, tmax, tmin
from msk.repro.timing import resized, timed_call
from msk.repro.workflow import start_log, write_table
from msk.spectral import heat_kernel

KIND_SOLVERS = ["auto", "clarabel", "cvxpy:CLARABEL"]


def kernel_call(mesh, y, kind, scale, solver, t_max):
    def fn():
        k = kernel(mesh, y, kind, scale=scale, solver=solver, t_max=t_max)
        return {"used": k.solver, "attempts": max(1, len(k.attempts)),
                "support_vertices": int(k.support.sum()), "kkt_worst": k.certificate.worst}
    return fn


def heat_call(mesh, y, t, method):
    def fn():
        h = heat_kernel(mesh, y, t, method=method)
        return {"used": method, "n_eigenpairs": h.n_eigenpairs}
    return fn


log = start_log(snakemake)  # noqa: F821
cfg = snakemake.params.cfg  # noqa: F821
shape, target = snakemake.wildcards.shape, int(snakemake.wildcards.n)  # noqa: F821
mesh = resized(msk.load_mesh(shape), target)
mesh.laplacian, mesh.vertex_areas, mesh.adjacency, mesh.edges  # noqa: B018  (built before timing)
n = mesh.n_vertices
centres = [int(c) for c in np.random.default_rng(cfg["seed"]).choice(n, cfg["centres"], replace=False)]
slow_centres = centres[:cfg["slow_centres"]]
cap, repeats, fast = cfg["cap_seconds"], cfg["repeats"], cfg["repeat_below_seconds"]
log.info("%s (asked %d): %d vertices; centres %s; cap %g s", mesh.name, target, n, centres, cap)
# the largest diagonal entry of W^-1 L on the unit-area mesh bounds ||W^-1 L|| within a factor 2:
# the matrix exponential's cost grows with t times it (badly shaped triangles make it large)
stiffness = float((mesh.laplacian.diagonal() * mesh.area / mesh.vertex_areas).max())
common = {"shape": shape, "target_vertices": target, "mesh": mesh.name, "vertices": n,
          "stiffness": stiffness}
rows = []
t_max = {}
for y in centres:
    start = time.perf_counter()
    t_max[y] = tmax(mesh, y, "biharmonic")
    rows.append(common | {"family": "B", "method": "tmax", "scale": np.nan, "centre": y, "repeat": 0,
                          "seconds": time.perf_counter() - start, "status": "ok"})
# warm, untimed: every solver once on a small mesh (imports, first-call set-up), then what the
# first kernel call builds and caches on this mesh, so that every timed child starts alike
small = msk.load_mesh("patch")
for kind in ("prebiharmonic", "biharmonic"):
    for solver in KIND_SOLVERS:
        kernel(small, small.n_vertices // 2, kind, scale=0.05, solver=solver)
    top = t_max[centres[0]] if kind == "biharmonic" else mesh.area
    kernel(mesh, centres[0], kind, t=max(min(cfg["scales"]) * top, 1.01 * tmin(mesh, centres[0], kind)),
           t_max=top)
for method in ("expm", "spectral"):
    heat_kernel(small, small.n_vertices // 2, 0.01, method=method)


def run(family, method, label, order, make):
    """Time ``make(y, scale)`` for each scale in ``order`` at the centres of ``method``; after a
    call over the cap, the rest of ``order`` and the other centres are skipped."""
    ys = centres if method == "auto" else slow_centres
    over = False
    for scale in order:
        for y in ys:
            base = common | {"family": family, "method": method, "scale": scale, "centre": y}
            if over:
                rows.append(base | {"repeat": 0, "seconds": np.nan, "status": "skipped"})
                continue
            for r in range(repeats):
                seconds, info = timed_call(make(y, scale), cap)
                if info is not None and "error" in info:
                    rows.append(base | info | {"repeat": r, "seconds": np.nan, "status": "failed"})
                    log.warning("%s %s %s scale %g y %d failed: %s", mesh.name, label, method, scale, y,
                                info["error"])
                    break
                if seconds is None:
                    over = True
                    rows.append(base | {"repeat": r, "seconds": np.nan, "status": "over cap"})
                    break
                rows.append(base | info | {"repeat": r, "seconds": seconds, "status": "ok"})
                log.info("%s %s %s scale %g y %d: %.3f s", mesh.name, label, method, scale, y, seconds)
                if seconds >= fast:
                    break
            if over:
                log.info("%s %s %s scale %g: over the cap of %g s", mesh.name, label, method, scale, cap)


scales = sorted(cfg["scales"])
for kind, family in (("biharmonic", "B"), ("prebiharmonic", "P")):
    for solver in KIND_SOLVERS:
        # whole-mesh solvers cost about the same at every scale: one over the cap stops them all
        run(family, solver, kind, scales if solver == "auto" else sorted(cfg["whole_mesh_scales"]),
            lambda y, s, kind=kind, solver=solver: kernel_call(
                mesh, y, kind, s, solver, t_max[y] if kind == "biharmonic" else None))
heat_ts = sorted(cfg["heat_t"])
run("heat", "expm", "heat", heat_ts, lambda y, t: heat_call(mesh, y, t, "expm"))          # slower as t grows
run("heat", "spectral", "heat", heat_ts[::-1], lambda y, t: heat_call(mesh, y, t, "spectral"))  # as t shrinks
write_table(pd.DataFrame(rows), snakemake.output[0])  # noqa: F821
