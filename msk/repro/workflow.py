"""Helpers shared by the workflow's scripts (``experiments/``): logging, atomic tables, provenance;
the hash of the code a rule runs."""

from __future__ import annotations

import ast
import hashlib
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


def code_hashes(scripts, package) -> dict[str, str]:
    """SHA-256 of each script and of the modules of ``package`` (a folder, e.g. ``msk/``) that it
    imports, directly or through one another, by script as given: a rule's ``params: code``, so that
    a change to the code it runs reruns it (Snakemake's params trigger) and a change elsewhere does not.

    Imports are read from the sources: every ``import`` statement, also inside functions, and the
    packages above each module (their ``__init__.py``); a module imported by a name built at run time
    (``importlib``) is not seen. Each module counts by its path from ``package``'s parent and its bytes.
    """
    package = Path(package).resolve()
    names, digests = {}, {}   # of each file, read once for all scripts
    hashes = {}
    for script in scripts:
        modules, todo = set(), [Path(script).resolve()]
        while todo:
            file = todo.pop()
            if file not in names:
                names[file] = _imported_names(file, package)
            for name in names[file]:
                for depth in range(1, len(name) + 1):       # msk.a.b runs msk, msk.a and msk.a.b
                    module = _module_file(package, name[1:depth])
                    if module is not None and module not in modules:
                        modules.add(module)
                        todo.append(module)
        digest = hashlib.sha256(Path(script).read_bytes())
        for module in sorted(modules):
            if module not in digests:
                digests[module] = hashlib.sha256(module.read_bytes()).digest()
            digest.update(f"{module.relative_to(package.parent).as_posix()}\0".encode() + digests[module])
        hashes[str(script)] = digest.hexdigest()
    return hashes


def _imported_names(file: Path, package: Path) -> tuple[tuple[str, ...], ...]:
    """The dotted names under ``package`` that ``file`` imports (relative imports made absolute)."""
    inside = file.is_relative_to(package)
    here = (package.name, *file.relative_to(package).parent.parts) if inside else ()
    names = []
    for node in ast.walk(ast.parse(file.read_bytes(), filename=str(file))):
        if isinstance(node, ast.Import):
            names += [tuple(alias.name.split(".")) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and (node.level == 0 or inside):
            base = here[:len(here) - node.level + 1] if node.level else ()
            module = base + tuple(node.module.split(".") if node.module else ())
            names += [module] + [module + (alias.name,) for alias in node.names]
    return tuple(name for name in names if name and name[0] == package.name)


def _module_file(package: Path, parts: tuple[str, ...]) -> Path | None:
    """The source of module ``package.<parts>``: ``<parts>.py`` or ``<parts>/__init__.py``, if any."""
    base = package.joinpath(*parts)
    candidates = (base.with_suffix(".py"), base / "__init__.py") if parts else (base / "__init__.py",)
    return next((file for file in candidates if file.is_file()), None)
