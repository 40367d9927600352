"""A corpus of hard meshes (slivers, caps, tiny vertex areas, decimation, boundaries) and every
method of msk run on each (rule ``hard_mesh`` per mesh, ``hard_meshes`` the table; issue "real
meshes with slivers").

The corpus (:data:`CORPUS`, built by :func:`build`) is made deterministically from data the project
has, with no download beyond what :func:`msk.load_mesh` does:

- needles (:func:`needles`): chosen vertices (fixed ids) of a clean mesh moved along an edge to
  within ``eps`` (relative to the edge length) of a neighbour, the lowest-numbered one: the two
  triangles on that edge get one edge ``eps`` times the others (nearly a half-edge collapse);
- caps (:func:`caps`): a vertex moved onto the segment between two neighbours that share a face
  with it, up to ``delta`` times its height above it: that face gets an angle near 180 degrees;
- tiny vertex areas (:func:`tiny_areas`): the move of :func:`needles` applied to every neighbour of
  one vertex, each to within ``eps`` of that vertex: its star shrinks, its area by ``eps**2``;
- a decimated bunny (quadric decimation leaves slivers), a mesh with boundary (the bunny10k of
  pymeshlab's samples; the cow cut by a plane, unremeshed), the subdivided human (53.5K vertices).

The stiffness of a mesh is ``max_i (W^-1 L)_ii * Area`` (W the vertex areas, L the cotangent
Laplacian): the scale-free size of the largest diagonal entry of ``W^-1 L``, which bounds
``||W^-1 L||`` within a factor 2 and sets how ill-conditioned the kernel problems are (the clean
icosphere: 3.5e3; the cow: 1.2e6; the icosphere with one needle of 1e-9: 2e12).

:func:`method_table` runs one mesh through every method: P_t and B_t at each scale with every
solver ("auto" and :data:`msk.qp.SOLVERS`; whole-mesh solvers only up to a size), t_max of B_t,
the global biharmonic kernel G, the heat kernel by each of :data:`msk.spectral.HEAT_METHODS`, RBF
interpolation with P_t and the correspondence of the mesh with a rigid copy of itself by B_t
descriptors. Each
call runs in a forked child stopped at a cap (:func:`msk.repro.timing.timed_call`), with every
warning it raises caught and counted.
"""

from __future__ import annotations

import logging
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

import msk
from msk import qp, variants
from msk.errors import SolverError
from msk.io import atomic_path
from msk.kernel import kernel, tmax
from msk.mesh import Mesh
from msk.repro.timing import timed_call
from msk.repro.workflow import pipe_table, start_log, write_table
from msk.spectral import HEAT_METHODS, expm_norm, global_biharmonic_kernel, heat_kernel

log = logging.getLogger(__name__)

KINDS = ("prebiharmonic", "biharmonic")
WHOLE_MESH = tuple(qp.SOLVERS)      # every solver but "auto" solves the QP on the whole mesh
COLUMNS = ["mesh", "vertices", "stiffness", "y", "method", "kind", "scale", "solver",
           "solver_used", "status", "kkt_worst", "accuracy", "attempts", "warnings",
           "first_warning", "seconds", "note"]


# ---- the corpus ------------------------------------------------------------------------------

def stiffest_vertex(mesh: Mesh) -> int:
    """The vertex of the largest ``(W^-1 L)_ii``."""
    return int(np.argmax(mesh.laplacian.diagonal() / mesh.vertex_areas))


def _neighbours(mesh: Mesh, v: int) -> np.ndarray:
    A = mesh.adjacency
    return np.sort(A.indices[A.indptr[v]:A.indptr[v + 1]])


def needles(mesh: Mesh, vertices, eps: float, *, name: str | None = None) -> Mesh:
    """``mesh`` with each of ``vertices`` moved along the edge to its lowest-numbered neighbour u
    to within ``eps |v u|`` of u (``0 < eps < 1``): the two faces on that edge become needles.

    The vertices should be at least two edges apart. Raises MeshError if a face degenerates.
    """
    if not 0 < eps < 1:
        raise ValueError(f"eps must be in (0, 1), got {eps}")
    V = np.array(mesh.V)
    for v in vertices:
        u = int(_neighbours(mesh, int(v))[0])
        V[v] = V[u] + eps * (V[v] - V[u])
    return Mesh(V, mesh.F, name=name or f"{mesh.name}-needles{len(vertices)}-{eps:g}")


def caps(mesh: Mesh, vertices, delta: float, *, name: str | None = None) -> Mesh:
    """``mesh`` with each vertex v of ``vertices`` moved onto the segment between the other two
    corners a, b of its first face (in the order of ``F``), up to ``delta`` times its height above
    it: that face's angle at v approaches 180 degrees (``0 < delta < 1``)."""
    if not 0 < delta < 1:
        raise ValueError(f"delta must be in (0, 1), got {delta}")
    V = np.array(mesh.V)
    for v in vertices:
        face = mesh.F[np.flatnonzero((mesh.F == v).any(axis=1))[0]]
        a, b = (int(c) for c in face if c != v)
        middle = (V[a] + V[b]) / 2
        V[v] = middle + delta * (V[v] - middle)
    return Mesh(V, mesh.F, name=name or f"{mesh.name}-caps{len(vertices)}-{delta:g}")


def tiny_areas(mesh: Mesh, vertex: int, eps: float, *, name: str | None = None) -> Mesh:
    """``mesh`` with every neighbour a of ``vertex`` v moved along the edge (a, v) to within
    ``eps |a v|`` of v: the star of v shrinks by ``eps``, its vertex area by about ``eps**2``, and
    the faces between the star and the next ring become needles."""
    if not 0 < eps < 1:
        raise ValueError(f"eps must be in (0, 1), got {eps}")
    V = np.array(mesh.V)
    for a in _neighbours(mesh, vertex):
        V[a] = V[vertex] + eps * (V[a] - V[vertex])
    return Mesh(V, mesh.F, name=name or f"{mesh.name}-tiny-area{vertex}-{eps:g}")


def decimated_bunny(n: int, seeds=range(12)) -> Mesh:
    """The 28K bunny decimated to about ``n`` vertices by quadric edge collapse (the first seed of
    ``seeds`` giving a valid mesh): decimation leaves slivers."""
    found = variants.first_valid_decimation(msk.load_mesh("bunny"), n, seeds)
    return Mesh(found.mesh.V, found.mesh.F, name=f"bunny-decimated{n}")


def cow_cut() -> Mesh:
    """The cow cut by the plane z = 0.569 (its lower part), not remeshed: a boundary, and slivers
    where the plane passes near vertices."""
    part = variants.plane_cut(msk.load_mesh("cow"), [0, 0, 1], 0.569, keep="negative").mesh
    return Mesh(part.V, part.F, name="cow-cut")


def subdivided_human(n: int = 50_000) -> Mesh:
    """The human subdivided (midpoint) to at least ``n`` vertices (53,514 for 50,000)."""
    fine = variants.subdivided(msk.load_mesh("human"), n).mesh
    return Mesh(fine.V, fine.F, name=f"human-subdivided{fine.n_vertices}")


def _named(mesh: Mesh, name: str) -> Mesh:
    return Mesh(mesh.V, mesh.F, name=name)


# name -> (what it is, builder); fixed vertex ids, each at least two edges from the others
CORPUS: dict[str, tuple[str, Callable[[], Mesh]]] = {
    "sphere2-needle-1e-9": ("icosphere (162 vertices), vertex 0 within 1e-9 of a neighbour",
                            lambda: needles(msk.sphere(2), [0], 1e-9, name="sphere2-needle-1e-9")),
    "sphere3-needle-1e-6": ("icosphere (642 vertices), vertex 0 within 1e-6 of a neighbour",
                            lambda: needles(msk.sphere(3), [0], 1e-6, name="sphere3-needle-1e-6")),
    "sphere3-needle-1e-9": ("icosphere (642 vertices), vertex 0 within 1e-9 of a neighbour",
                            lambda: needles(msk.sphere(3), [0], 1e-9, name="sphere3-needle-1e-9")),
    "sphere3-cap": ("icosphere (642 vertices), vertex 0 at 1e-6 of its height above the opposite "
                    "edge of a face", lambda: caps(msk.sphere(3), [0], 1e-6, name="sphere3-cap")),
    "sphere3-tiny-area": ("icosphere (642 vertices), the star of vertex 0 shrunk by 1e-4",
                          lambda: tiny_areas(msk.sphere(3), 0, 1e-4, name="sphere3-tiny-area")),
    "cow-needles-1e-8": ("cow, vertices 100, 1000, 2000 within 1e-8 of a neighbour",
                         lambda: needles(msk.load_mesh("cow"), [100, 1000, 2000], 1e-8,
                                         name="cow-needles-1e-8")),
    "cow-cap": ("cow, vertex 1000 at 1e-6 of its height above the opposite edge of a face",
                lambda: caps(msk.load_mesh("cow"), [1000], 1e-6, name="cow-cap")),
    "cow-tiny-area": ("cow, the star of vertex 1000 shrunk by 1e-4",
                      lambda: tiny_areas(msk.load_mesh("cow"), 1000, 1e-4, name="cow-tiny-area")),
    "cow-cut": ("cow cut by the plane z = 0.569, unremeshed: a boundary", cow_cut),
    "bunny10k": ("pymeshlab's 10K-face bunny: five boundary loops",
                 lambda: _named(msk.load_mesh("bunny10k"), "bunny10k")),
    "bunny-decimated5000": ("the 28K bunny decimated to 5,000 vertices (quadric, first valid seed)",
                            lambda: decimated_bunny(5000)),
    "human-subdivided50000": ("the human subdivided (midpoint) to 53,514 vertices",
                              subdivided_human),
}


def build(name: str) -> Mesh:
    """The mesh of the corpus called ``name`` (see :data:`CORPUS`); its ``name`` is ``name``."""
    if name not in CORPUS:
        raise ValueError(f"unknown hard mesh {name!r}; known: {', '.join(CORPUS)}")
    return CORPUS[name][1]()


def load(name: str) -> Mesh:
    """The mesh of the corpus called ``name``, else :func:`msk.load_mesh`'s (the benchmarks'
    ``--mesh``)."""
    return build(name) if name in CORPUS else msk.load_mesh(name)


# ---- every method on one mesh ----------------------------------------------------------------

def solver_available(name: str) -> str | None:
    """None if ``name`` ("auto" or one of :data:`msk.qp.SOLVERS`) can run here, else why not.

    A cvxpy solver must be installed, and answer a two-variable problem (an installed MOSEK
    without a licence raises there)."""
    if not name.startswith("cvxpy:"):
        return None
    import cvxpy as cp

    solver = name.split(":", 1)[1]
    if solver not in cp.installed_solvers():
        return f"{name} is not installed"
    x = cp.Variable(2)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cp.Problem(cp.Minimize(cp.sum_squares(x)), [x >= 1]).solve(solver=solver)
    except Exception as exc:  # noqa: BLE001  (a licence error is the solver's own exception)
        return f"{name} does not run: {type(exc).__name__}: {str(exc).splitlines()[0][:120]}"
    return None


def _caught(fn: Callable[[], dict]) -> Callable[[], dict]:
    """``fn`` with its warnings counted and its exceptions turned into a status (for the child)."""
    def call():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                info = {"status": "ok"} | fn()
            except SolverError as exc:
                message = str(exc)
                info = {"status": f"SolverError: {message}",
                        "attempts": message.count("worst KKT residual")}
            except Exception as exc:  # noqa: BLE001  (recorded in the table, the run goes on)
                kind = type(exc)
                where = "" if kind.__module__.startswith("msk") or kind.__module__ == "builtins" \
                    else f"{kind.__module__}."
                info = {"status": f"error: {where}{kind.__name__}: {exc}"}
        info["warnings"] = len(caught)
        info["first_warning"] = (f"{caught[0].category.__name__}: {caught[0].message}"
                                 if caught else "")
        return info
    return call


def _kernel_info(k) -> dict:
    cert = k.certificate
    return {"solver_used": k.solver, "kkt_worst": float(cert.worst),
            "accuracy": cert.accuracy, "attempts": len(k.attempts),
            "note": f"support {int(k.support.sum())} vertices"
                    + ("" if cert.passed else ", certificate failed")}


def _far_vertices(mesh: Mesh, first: int, k: int) -> list[int]:
    """``first`` and ``k - 1`` more vertices, each the farthest (in space) from those chosen."""
    chosen = [first]
    nearest = np.full(mesh.n_vertices, np.inf)
    for _ in range(k - 1):
        nearest = np.minimum(nearest, np.linalg.norm(mesh.V - mesh.V[chosen[-1]], axis=1))
        nearest[chosen] = -1.0
        chosen.append(int(np.argmax(nearest)))
    return chosen


def centres_of(mesh: Mesh, centres) -> list[int]:
    """The config's centres on ``mesh``: vertex ids, "stiffest" (:func:`stiffest_vertex`)."""
    out = []
    for c in centres:
        y = stiffest_vertex(mesh) if c == "stiffest" else int(c)
        if not 0 <= y < mesh.n_vertices:
            raise ValueError(f"{mesh.name}: centre {c} is not a vertex (0..{mesh.n_vertices - 1})")
        if y not in out:
            out.append(y)
    return out


def method_table(mesh: Mesh, cfg: dict) -> pd.DataFrame:
    """Every method of msk on ``mesh``, each call in a forked child stopped at the cap.

    Parameters
    ----------
    mesh : Mesh
    cfg : dict
        The config's ``hard_meshes``: ``centres`` (vertex ids or "stiffest"), ``scales`` (t /
        t_max), ``solvers`` ("auto" and names of :data:`msk.qp.SOLVERS`), ``whole_mesh_max_vertices``
        (the whole-mesh solvers are skipped above it), ``heat_t`` (one time on the unit-area
        mesh), ``expm_max_norm`` (the heat kernel by ``expm`` is skipped where ``t ||W^-1 L||_1``,
        :func:`msk.spectral.expm_norm`, is above it: its cost grows in proportion), ``anchors``
        (interpolation), ``n_scales`` (correspondence descriptors), ``cap_seconds``.

    Returns
    -------
    DataFrame with :data:`COLUMNS`, one row per (centre, method, kind, scale, solver): method
    "kernel" (kind P_t or B_t), "tmax" (of B_t), "global_biharmonic", "heat" (solver one of
    :data:`msk.spectral.HEAT_METHODS`, solver_used the one "auto" took, scale = t),
    "interpolate" (P_t at its default scale 1/anchors, the data z),
    "correspondence" (with ``variants.rigid(mesh, seed=0)``, two landmarks: y and the vertex
    farthest from it, B_t descriptors). status is "ok", "SolverError: ..." (msk's), "error:
    ..." (any other exception, named with its module if not msk's or a builtin), "over cap" or
    "skipped: ..." (a solver not usable here; a whole-mesh solver above the size, or after it went
    over the cap for the same kind on this mesh; expm above ``expm_max_norm``); kkt_worst and
    accuracy (``Certificate.accuracy``) for kernels; attempts the solves tried (a SolverError's
    message lists them); warnings the number caught and the first; seconds the call's wall time in
    its child.
    """
    mesh.laplacian, mesh.vertex_areas, mesh.adjacency, mesh.edges  # noqa: B018  (shared by children)
    cap = float(cfg["cap_seconds"])
    common = {"mesh": mesh.name, "vertices": mesh.n_vertices, "stiffness": mesh.quality.stiffness}
    unavailable = {s: solver_available(s) for s in cfg["solvers"]}
    over_cap = {}   # (kind, whole-mesh solver) -> the scale at which it went over the cap
    rows = []
    norm = expm_norm(mesh, cfg["heat_t"])      # of the heat kernel by expm, at every centre

    def run(base: dict, fn: Callable[[], dict]) -> dict:
        seconds, info = timed_call(_caught(fn), cap)
        if info is None:
            info = {"status": f"over cap ({cap:g} s)"}
        elif set(info) == {"error"}:            # the child died outside the call (not caught)
            info = {"status": f"error: {info['error']}"}
        info.pop("cpu_seconds", None)
        row = common | base | {"seconds": seconds} | info
        rows.append(row)
        log.info("%s y=%s %s %s %s %s: %s (%s s)", mesh.name, base.get("y"), base["method"],
                 base.get("kind"), base.get("scale"), base.get("solver"), row["status"][:200],
                 "-" if seconds is None else f"{seconds:.2f}")
        return row

    for y in centres_of(mesh, cfg["centres"]):
        # t_max of B_t: timed cold in a child, then its factorisation made here for the others
        row = run({"y": y, "method": "tmax", "kind": "biharmonic", "solver": "-"},
                  lambda y=y: {"note": f"t_max = {tmax(mesh, y, 'biharmonic'):.6g}"})
        if row["status"] == "ok":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tmax(mesh, y, "biharmonic")
        for kind in KINDS:
            for scale in cfg["scales"]:
                for solver in cfg["solvers"]:
                    base = {"y": y, "method": "kernel", "kind": kind, "scale": scale,
                            "solver": solver}
                    if unavailable[solver]:
                        rows.append(common | base | {"status": f"skipped: {unavailable[solver]}"})
                        continue
                    if solver in WHOLE_MESH and mesh.n_vertices > cfg["whole_mesh_max_vertices"]:
                        rows.append(common | base | {
                            "status": f"skipped: whole-mesh solver above "
                                      f"{cfg['whole_mesh_max_vertices']} vertices"})
                        continue
                    if (kind, solver) in over_cap:
                        rows.append(common | base | {
                            "status": f"skipped: over the cap at scale {over_cap[kind, solver]:g}"})
                        continue
                    row = run(base, lambda y=y, kind=kind, scale=scale, solver=solver:
                              _kernel_info(kernel(mesh, y, kind, scale=scale, solver=solver)))
                    # a whole-mesh solve costs about the same at every scale: one over the cap
                    # stops that solver for this kind on this mesh
                    if row["status"].startswith("over cap") and solver in WHOLE_MESH:
                        over_cap[kind, solver] = scale

        def global_g(y=y):
            G = global_biharmonic_kernel(mesh, y)
            return {"note": f"relative residual of L W^-1 L G = e_y - w/A: {G.residual:.2e}, "
                            f"t_max {G.t_max:.6g}"}
        run({"y": y, "method": "global_biharmonic", "kind": "G", "solver": "-"}, global_g)

        for method in HEAT_METHODS:
            if method == "expm" and norm > cfg["expm_max_norm"]:
                rows.append(common | {"y": y, "method": "heat", "kind": "heat", "scale": cfg["heat_t"],
                                      "solver": method, "status": f"skipped: t ||W^-1 L||_1 = "
                                      f"{norm:.2g} over expm_max_norm {cfg['expm_max_norm']:g}"})
                continue

            def heat(y=y, method=method):
                h = heat_kernel(mesh, y, cfg["heat_t"], method=method)
                finite = bool(np.all(np.isfinite(h.values)))
                return {"solver_used": h.method,
                        "note": f"mass {h.mass:.6g}" + ("" if finite else ", non-finite values")
                                + ("" if h.n_eigenpairs is None else f", {h.n_eigenpairs} eigenpairs")}
            run({"y": y, "method": "heat", "kind": "heat", "scale": cfg["heat_t"],
                 "solver": method}, heat)

        anchors = _far_vertices(mesh, y, cfg["anchors"])

        def interpolation(anchors=anchors):
            found = msk.interpolate(mesh, anchors, mesh.V[anchors, 2], kernel="prebiharmonic",
                                    n_jobs=1, return_details=True)
            return {"solver_used": "auto",
                    "note": f"anchors {anchors}, condition {found.condition:.3g}, "
                            f"max error at the anchors {found.residual:.2e}"}
        run({"y": y, "method": "interpolate", "kind": "prebiharmonic",
             "scale": 1.0 / cfg["anchors"], "solver": "auto"}, interpolation)

        def correspondence(y=y):
            copy = variants.rigid(mesh, seed=0).mesh
            z = _far_vertices(mesh, y, 2)[1]
            found = msk.correspondence(mesh, copy, [(y, y), (z, z)], descriptor="biharmonic",
                                       n_scales=cfg["n_scales"], n_jobs=1)
            right = float(np.mean(found == np.arange(mesh.n_vertices)))
            return {"solver_used": "auto",
                    "note": f"landmarks {y}, {z}; {100 * right:.1f}% of vertices mapped to "
                            "themselves"}
        run({"y": y, "method": "correspondence", "kind": "biharmonic", "solver": "auto"},
            correspondence)
    return pd.DataFrame(rows).reindex(columns=COLUMNS)


MARKDOWN = ["mesh", "y", "method", "kind", "scale", "solver", "solver_used", "status", "kkt_worst",
            "accuracy", "attempts", "warnings", "seconds"]


def markdown_table(table: pd.DataFrame, width: int = 60) -> pd.DataFrame:
    """The columns of :data:`MARKDOWN`, statuses cut to ``width`` characters (for the report)."""
    out = table.reindex(columns=MARKDOWN).copy()
    out["status"] = [s if len(s) <= width else s[:width - 3] + "..." for s in out.status]
    return out.astype(object).where(out.notna(), "")


def gathered(paths) -> pd.DataFrame:
    """The tables of :func:`method_table` written as CSV at ``paths``, in that order, in one.

    Read back with pandas' round-trip float parser, so that the table's CSV has the bytes of the
    tables' concatenation written directly."""
    return pd.concat([pd.read_csv(path, float_precision="round_trip") for path in paths],
                     ignore_index=True).reindex(columns=COLUMNS)


def hard_mesh_main(snakemake) -> None:
    """Rule ``hard_mesh`` (one job per mesh): wildcard name (of the corpus), params cfg (the
    config's ``hard_meshes``); output csv (:func:`method_table`'s rows)."""
    start_log(snakemake)
    start = time.perf_counter()
    mesh = build(snakemake.wildcards.name)
    log.info("%r: stiffness %.3g, built in %.1f s", mesh, mesh.quality.stiffness,
             time.perf_counter() - start)
    table = method_table(mesh, snakemake.params.cfg)
    write_table(table, snakemake.output.csv)
    log.info("%d calls", len(table))


def hard_meshes_main(snakemake) -> None:
    """Rule ``hard_meshes``: inputs the meshes' tables (rule ``hard_mesh``, in the config's
    order); outputs csv (one row per call), md (:func:`markdown_table`)."""
    start_log(snakemake)
    table = gathered(snakemake.input)
    write_table(table, snakemake.output.csv)
    with atomic_path(snakemake.output.md) as tmp:
        Path(tmp).write_text(pipe_table(markdown_table(table), ".3g") + "\n")
    log.info("%d calls on %d meshes", len(table), table.mesh.nunique())
