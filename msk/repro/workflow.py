"""Helpers shared by the workflow's scripts (``experiments/``): logging, atomic tables, provenance."""

from __future__ import annotations

import json
import logging
import os
import platform
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd

from msk.io import atomic_path
from msk.mesh import Mesh

PACKAGES = ["msk", "numpy", "scipy", "cvxpy", "clarabel", "osqp", "pymeshlab",
            "fast-simplification", "pandas", "matplotlib", "snakemake", "robust-laplacian"]


def start_log(snakemake) -> logging.Logger:
    """Send this rule's log records and warnings to its ``log:`` file, and compute with one BLAS
    thread: Snakemake sets ``OPENBLAS_NUM_THREADS`` to the rule's threads (meant here for its
    process pool), and BLAS on more threads sums in another order, so a table would change in its
    last bits with the cores the run was given."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    logging.basicConfig(filename=str(snakemake.log[0]), filemode="w", level=logging.INFO,
                        format="%(asctime)s %(levelname)s %(message)s", force=True)
    logging.captureWarnings(True)
    return logging.getLogger(snakemake.rule)


def save_mesh(path, mesh: Mesh) -> None:
    """Store a mesh as ``.npz`` (V, F, name and its Laplacian kind), atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, V=mesh.V, F=mesh.F, name=mesh.name, laplacian=mesh.laplacian_kind)


def load_saved_mesh(path) -> Mesh:
    """The mesh stored by :func:`save_mesh`, carrying the Laplacian kind it was stored with."""
    with np.load(path) as data:
        return Mesh(data["V"], data["F"], name=str(data["name"]), laplacian=saved_laplacian(data))


def saved_laplacian(data) -> str:
    """The Laplacian kind stored in an ``.npz`` mesh; files written before it was stored are cotan."""
    return str(data["laplacian"]) if "laplacian" in data.files else "cotan"


def save_kernel(path, k) -> None:
    """Store a :class:`msk.kernel.Kernel` as ``.npz`` (values and its metadata as JSON), atomically."""
    meta = {"kind": k.kind, "y": k.y, "t": k.t, "scale": k.scale, "t_max": k.t_max,
            "solver": k.solver, "formulation": k.formulation, "seconds": k.seconds,
            "certificate": k.certificate.as_dict(), "support": int(k.support.sum())}
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, values=k.values, meta=json.dumps(meta, default=float))


def load_kernel(path) -> tuple[np.ndarray, dict]:
    """``(values (n,), metadata dict)`` as stored by :func:`save_kernel`."""
    with np.load(path) as data:
        return data["values"], json.loads(str(data["meta"]))


def pipe_table(df, floatfmt: str = ".4g") -> str:
    """``df`` as a Markdown pipe table (no index), each ``|`` in its headers and text cells
    escaped as ``\\|`` so that a cell such as ``|V|`` stays one cell."""
    def escape(value):
        return value.replace("|", r"\|") if isinstance(value, str) else value

    escaped = df.rename(columns=lambda c: escape(str(c)))
    escaped = escaped.apply(lambda col: col if pd.api.types.is_numeric_dtype(col) else col.map(escape))
    return escaped.to_markdown(index=False, floatfmt=floatfmt)


def write_table(df, csv_path, md_path=None, *, floatfmt: str = ".4g") -> None:
    """Write a tidy table as CSV, and as Markdown for the report (:func:`pipe_table`); both
    atomically."""
    with atomic_path(csv_path) as tmp:
        df.to_csv(tmp, index=False)
    if md_path is not None:
        with atomic_path(md_path) as tmp:
            Path(tmp).write_text(pipe_table(df, floatfmt) + "\n")


def save_figure(fig, path, dpi: int = 150) -> None:
    """Save a matplotlib figure as PNG, atomically."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight", facecolor="white")


def provenance(config: dict) -> dict:
    """Commit (and whether the tree had changes), config, date, machine and package versions."""
    def git(*args):
        try:
            return subprocess.run(["git", *args], capture_output=True, text=True,
                                  check=True).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return None

    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    cpu = platform.processor() or platform.machine()
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                   if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {
        "commit": git("rev-parse", "HEAD"),
        # the workflow's own outputs are being rewritten by this very run: they do not count
        "uncommitted_changes": bool(git("status", "--porcelain", "--untracked-files=no", "--", ".",
                                        *(f":!{config[key]}" for key in ("results", "figures")
                                          if key in config))),
        "date_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {"host": platform.node(), "cpu": cpu, "cores": os.cpu_count(),
                    "system": platform.platform(), "python": sys.version.split()[0]},
        "versions": versions,
        "config": config,
    }


def write_json(path, data) -> None:
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(data, indent=2, default=str) + "\n")


def provenance_main(snakemake) -> None:
    """Rule ``provenance``: :func:`provenance` of ``params.config`` to outputs results and figures
    (JSON); the manifest of the inputs (:func:`msk.repro.manifest.manifest`, rows kept from the
    previous run's copy ``params.previous``) to output manifest, and that copy updated."""
    from msk.repro.manifest import manifest

    log = start_log(snakemake)
    record = provenance(dict(snakemake.params.config))
    for path in (snakemake.output.results, snakemake.output.figures):
        write_json(path, record)
    previous = Path(snakemake.params.previous)
    old = pd.read_csv(previous, dtype=str, keep_default_na=False) if previous.exists() else None
    table = manifest(list(snakemake.input), old, record, root=".")
    write_table(table, snakemake.output.manifest)
    write_table(table, previous)
    log.info("commit %s; manifest of %d results", record["commit"], len(table))


# best first: "inconclusive" is a table that cannot tell the verdicts on either side of a threshold
# apart (e.g. C11's slope interval across it), better than a measured failure
VERDICTS = ("reproduced", "reproduced with a difference", "inconclusive", "not reproduced",
            "not measured")


def verdict_regressions(baseline, current, unchecked=()) -> list[str]:
    """The claims whose verdict in ``current`` is worse than in ``baseline``.

    Parameters
    ----------
    baseline, current : DataFrame with columns ``id`` and ``verdict`` (a report's claims.csv);
        verdicts rank as in :data:`VERDICTS`, best first
    unchecked : claim ids left out (e.g. a timing claim that a small run cannot settle)

    Returns
    -------
    list of str, one line per regressed claim (empty if none); a claim missing from ``current``
    counts as "not measured"
    """
    rank = {v: i for i, v in enumerate(VERDICTS)}
    unknown = (set(baseline["verdict"]) | set(current["verdict"])) - rank.keys()
    if unknown:
        raise ValueError(f"unknown verdicts {sorted(unknown)}; expected one of {VERDICTS}")
    now = dict(zip(current["id"], current["verdict"], strict=True))
    return [f"{cid}: {was!r} in the baseline, {now.get(cid, 'not measured')!r} now"
            for cid, was in zip(baseline["id"], baseline["verdict"], strict=True)
            if cid not in unchecked and rank[now.get(cid, "not measured")] > rank[was]]
