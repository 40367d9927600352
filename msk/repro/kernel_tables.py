"""The meshes, the cached kernels and the tables about kernels (rules in ``rules/kernels.smk``):
the data sets, the limits at t_max (C3, C4), the solvers' agreement (C7, C9) and the growth of
the supports with the kernels' values at y, integral and minimum (C1, C2, C15).

Each ``*_main(snakemake)`` is the body of one rule's script: it only unpacks the rule's inputs,
outputs and parameters, calls the functions here, and writes what they return.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd

import msk
from msk import qp
from msk.certificate import certify
from msk.checks import KINDS
from msk.errors import SolverError
from msk.kernel import kernel, kernels, tmax
from msk.mesh import Mesh
from msk.repro.workflow import load_saved_mesh, save_kernel, save_mesh, start_log, write_table
from msk.spectral import global_biharmonic_kernel

log = logging.getLogger(__name__)

# the formulations of solver_agreement: P_t in both forms (C9), B_t in its own
FORMULATIONS = [("prebiharmonic", "nonneg"), ("prebiharmonic", "exact"), ("biharmonic", "exact")]


def prepare_mesh_main(snakemake) -> None:
    """Rule prepare_mesh: load a data set by name, or the file ``params.path`` (one of the config's
    own meshes) under that name, with the run's Laplacian (params: laplacian); validate it, store
    V, F and the Laplacian kind."""
    start_log(snakemake)
    name, path = snakemake.wildcards.name, snakemake.params.path
    mesh = msk.load_mesh(path or name, laplacian=snakemake.params.laplacian)
    if path:
        mesh = Mesh(mesh.V, mesh.F, name=name, laplacian=mesh.laplacian_kind)
    log.info("%r", mesh)
    save_mesh(snakemake.output[0], mesh)


def kernel_main(snakemake) -> None:
    """Rule kernel: one kernel column K_t(., y) on a prepared mesh, cached as ``.npz``."""
    start_log(snakemake)
    w = snakemake.wildcards
    mesh = load_saved_mesh(snakemake.input[0])
    k = kernel(mesh, int(w.y), w.kind, scale=float(w.scale), solver=snakemake.params.solver)
    log.info("%s y=%d scale=%s t=%.6g solver=%s %.2f s support=%d worst KKT residual %.2e",
             k.kind, k.y, w.scale, k.t, k.solver, k.seconds, k.support.sum(), k.certificate.worst)
    save_kernel(snakemake.output[0], k)


def export_mesh_main(snakemake) -> None:
    """Rule export_mesh: the data set ``wildcards.name`` written to ``output[0]`` (PLY)."""
    start_log(snakemake)
    msk.write_ply(snakemake.output[0], msk.load_mesh(snakemake.wildcards.name))


def datasets_table(meshes) -> pd.DataFrame:
    """One row per mesh: :meth:`msk.mesh.Mesh.summary` (sizes, area, mean edge length, topology)."""
    return pd.DataFrame([mesh.summary() for mesh in meshes])


def datasets_table_main(snakemake) -> None:
    """Rule datasets_table."""
    start_log(snakemake)
    table = datasets_table([load_saved_mesh(path) for path in snakemake.input])
    write_table(table, snakemake.output.csv, snakemake.output.md)
    log.info("%d meshes", len(table))


def limits_table(meshes, centres: dict, scales, solver: str) -> pd.DataFrame:
    """The whole-mesh QP at t = scale * t_max against the closed-form limits (C3, C4).

    The solver's raw answer is measured (not the certified path, which would retry or refuse):
    at t = t_max exactly the problem is degenerate and its answer is the point of the measurement.

    Parameters
    ----------
    meshes : sequence of Mesh
    centres : dict
        Mesh name -> the centre y.
    scales : sequence of float
        t / t_max, at or above 1.
    solver : str
        A solver of :func:`msk.qp.solve`.

    Returns
    -------
    DataFrame
        One row per (mesh, kind, scale): the solver's status, max |f - limit| (the limit is 1 for
        P_t, G(., y) / G(y, y) for B_t), its worst KKT residual and whether it is certified,
        seconds.
    """
    rows = []
    for mesh in meshes:
        y = centres[mesh.name]
        limits = {"prebiharmonic": np.ones(mesh.n_vertices),
                  "biharmonic": global_biharmonic_kernel(mesh, y).limit}
        for kind, limit in limits.items():
            formulation = "nonneg" if kind == "prebiharmonic" else "exact"
            for scale in scales:
                t = scale * tmax(mesh, y, kind)
                problem = qp.Problem(mesh.laplacian, mesh.vertex_areas, y, t,
                                     zero_mean=kind == "biharmonic", formulation=formulation)
                sol = qp.solve(problem, solver)
                cert = certify(mesh.laplacian, mesh.vertex_areas, y, t, sol.f,
                               zero_mean=problem.zero_mean, formulation=formulation)
                rows.append({"mesh": mesh.name, "vertices": mesh.n_vertices, "y": y,
                             "kind": kind, "scale": scale, "solver": solver,
                             "status": sol.status,
                             "max_abs_deviation": float(np.abs(sol.f - limit).max()),
                             "kkt_worst": cert.worst, "certified": cert.passed,
                             "seconds": sol.seconds})
                log.info("%s", rows[-1])
    return pd.DataFrame(rows)


def limits_main(snakemake) -> None:
    """Rule limits (C3, C4)."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    table = limits_table([load_saved_mesh(path) for path in snakemake.input],
                         snakemake.params.centres, cfg["scales"], cfg["solver"])
    write_table(table, snakemake.output.csv, snakemake.output.md, floatfmt=".3g")


def solver_agreement_table(mesh: Mesh, y: int, scales, solvers) -> pd.DataFrame:
    """Every solver on the same kernels against Clarabel's (C7), P_t in both forms (C9).

    Parameters
    ----------
    mesh : Mesh
    y : int
    scales : sequence of float
        t / t_max.
    solvers : sequence of str
        Solvers of :func:`msk.kernel.kernel`.

    Returns
    -------
    DataFrame
        One row per (kind, formulation, scale, solver): the solver that certified the kernel
        ("none" if every attempt failed), the attempts, max |K - K_clarabel|, the minimum value,
        the worst KKT residual, the seconds of all attempts.
    """
    rows = []
    for kind, formulation in FORMULATIONS:
        for scale in scales:
            reference = kernel(mesh, y, kind, scale=scale, solver="clarabel",
                               formulation=formulation)
            for solver in solvers:
                try:
                    k = kernel(mesh, y, kind, scale=scale, solver=solver, formulation=formulation)
                except SolverError as exc:
                    log.warning("%s", exc)
                    rows.append({"kind": kind, "formulation": formulation, "scale": scale,
                                 "solver": solver, "certified_by": "none"})
                    continue
                rows.append({"mesh": mesh.name, "y": y, "kind": kind, "formulation": formulation,
                             "scale": scale, "solver": solver, "certified_by": k.solver,
                             "attempts": len(k.attempts),
                             "max_abs_diff_vs_clarabel": float(np.abs(k.values
                                                                      - reference.values).max()),
                             "min_value": float(k.values.min()), "kkt_worst": k.certificate.worst,
                             "seconds": sum(a["seconds"] for a in k.attempts)})
                log.info("%s", rows[-1])
    return pd.DataFrame(rows)


def solver_agreement_main(snakemake) -> None:
    """Rule solver_agreement (C7, C9)."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    mesh = load_saved_mesh(snakemake.input[0])
    table = solver_agreement_table(mesh, snakemake.params.centres[mesh.name], cfg["scales"],
                                   cfg["solvers"])
    write_table(table, snakemake.output.csv, snakemake.output.md, floatfmt=".3g")


def support_growth_table(mesh: Mesh, y: int, base_scales, eps: float, solver: str,
                         kinds=KINDS) -> pd.DataFrame:
    """Supports over a grid of scales, and their growth from t to t (1 + eps) (C1, C2, C15).

    C2 says supp(P_{t+eps}) is inside the two-ring of supp(P_t) for small enough eps: each scale
    of the grid is paired with the scale (1 + eps) times larger.

    Parameters
    ----------
    mesh : Mesh
    y : int
    base_scales : sequence of float
        t / t_max, ascending, the ratio of two neighbours above 1 + eps.
    eps : float
    solver : str
    kinds : sequence of "prebiharmonic", "biharmonic"

    Returns
    -------
    DataFrame
        One row per (kind, base scale): t, the support (``Kernel.support``: vertices and fraction
        of the area), the vertices of the support at t (1 + eps) outside the two-ring of the
        support at t, the vertices of the support at t not in it at t (1 + eps), the solver, the
        worst KKT residual of the two kernels, and their values against C15 (the larger
        |f_y - 1|, the larger |w' f| / sum w |f|, 0 for P_t; the smaller min f).
    """
    base = np.asarray(base_scales, dtype=np.float64)
    scales = np.sort(np.concatenate([base, base * (1 + eps)]))
    rows = []
    for kind in kinds:
        family = kernels(mesh, [y], scales, kind, solver=solver, progress=False)[0]
        for k, bigger in zip(family[0::2], family[1::2]):
            support, grown = np.flatnonzero(k.support), np.flatnonzero(bigger.support)
            rows.append({"mesh": mesh.name, "y": y, "kind": kind, "scale": k.scale, "t": k.t,
                         "eps": eps, "support_vertices": len(support),
                         "support_area_fraction": float(mesh.vertex_areas[support].sum()
                                                        / mesh.area),
                         "outside_two_ring": len(np.setdiff1d(grown, mesh.ring(support, 2))),
                         "lost_vertices": len(np.setdiff1d(support, grown)),
                         "solver": k.solver,
                         "kkt_worst": max(k.certificate.worst, bigger.certificate.worst),
                         "center_residual": max(k.certificate.center, bigger.certificate.center),
                         "integral_residual": max(k.certificate.integral, bigger.certificate.integral),
                         "min_value": float(min(k.values.min(), bigger.values.min()))})
        log.info("%s done", kind)
    return pd.DataFrame(rows)


def support_growth_main(snakemake) -> None:
    """Rule support_growth (C1, C2): the grid of the config, geometric from ``smallest`` to ``largest``."""
    start_log(snakemake)
    cfg = snakemake.params.cfg
    mesh = load_saved_mesh(snakemake.input[0])
    base = np.geomspace(cfg["smallest"], cfg["largest"], cfg["steps"])
    table = support_growth_table(mesh, snakemake.params.centres[mesh.name], base, cfg["eps"],
                                 snakemake.params.solver)
    write_table(table, snakemake.output.csv)
