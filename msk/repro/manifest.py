"""Per-output provenance: which rule wrote each table and figure, when, at which commit, with which code.

The rule ``provenance`` writes ``manifest.csv`` beside a run's results: one row per table and figure
(``path``, ``rule``, ``sha256`` of the file, ``code_hash``, ``config_hash``, ``commit``,
``uncommitted_changes``, ``date_utc``, ``host``). ``code_hash`` is :func:`code_hash` of the rule's
script (or the script its shell command runs) and of the ``msk`` modules it imports, the hash the
rule's ``params: code`` carries; ``config_hash`` hashes the run's whole config. A row is written anew only for
a file Snakemake's records say this run wrote (:func:`written_at`); a resumed run keeps the rows of
the outputs it did not redo, so nothing is restamped with a commit that did not make it.

:func:`check` compares a committed manifest with the files and the code now::

    python -m msk.repro.manifest results/manifest.csv

and exits 1 naming every result whose file or code hash differs, unless its folder holds
``STALE.md`` (the results declared stale, with the reason; the reader's page shows it).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import sys
from base64 import urlsafe_b64encode
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

COLUMNS = ["path", "rule", "sha256", "code_hash", "config_hash", "commit", "uncommitted_changes",
           "date_utc", "host"]
STALE = "STALE.md"


def file_hash(path) -> str:
    """sha256 of the bytes of ``path`` (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def code_hash(script, root) -> str:
    """The hash of a rule's ``script`` and of the modules of ``root``/msk it imports
    (:func:`msk.repro.workflow.code_hashes`, the rules' ``params: code``)."""
    from msk.repro.workflow import code_hashes

    return code_hashes([Path(script)], Path(root) / "msk")[str(Path(script))]


def config_hash(config: dict) -> str:
    """sha256 (hex, 16 digits) of the config as sorted JSON."""
    text = json.dumps(config, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def job_record(path, root) -> dict | None:
    """Snakemake's record of the job that last wrote ``path`` (relative to the working directory
    ``root``): its ``.snakemake/metadata`` JSON (record format 6: the path's URL-safe base64 as
    the file name, split at the file system's name limit), or None if there is none."""
    folder = Path(root) / ".snakemake" / "metadata"
    if not folder.is_dir():
        return None
    limit = os.pathconf(folder, "PC_NAME_MAX") or 255
    b64 = urlsafe_b64encode(str(path).encode()).decode()
    parts = [b64[i:i + limit - 1] for i in range(0, len(b64), limit - 1)]
    record = folder.joinpath(*(["@" + p for p in parts[:-1]] + [parts[-1]]))
    try:
        return json.loads(record.read_text())
    except (OSError, ValueError):
        return None


def rule_script(rule: str, root) -> Path | None:
    """The Python script of ``rule`` as the workflow's files write it: its ``script:``, else the
    first ``.py`` of its ``shell:`` command (None for an unknown rule)."""
    root = Path(root)
    for smk in [root / "Snakefile", *sorted((root / "rules").glob("*.smk"))]:
        block = re.search(rf"^rule {re.escape(rule)}:\n((?:[ \t].*\n|\n)*)", smk.read_text(), re.M)
        if block:
            names = re.findall(r"[\w./-]+\.py", block.group(1))
            found = [(folder / n).resolve() for n in names for folder in (smk.parent, root)
                     if (folder / n).is_file()]
            return found[0] if found else None
    return None


def written_at(record: dict | None) -> datetime | None:
    """When the job of ``record`` ended (UTC, to the second, as the manifest's dates), or None."""
    if not record or record.get("endtime") is None:
        return None
    return datetime.fromtimestamp(float(record["endtime"]), UTC).replace(microsecond=0)


def manifest(products, previous: pd.DataFrame | None, run: dict, root) -> pd.DataFrame:
    """The manifest of ``products`` (paths relative to ``root``).

    Parameters
    ----------
    products : the run's tables and figures
    previous : the manifest found beside them before this run (or None)
    run : :func:`msk.repro.workflow.provenance` of this run (commit, date, machine, config)
    root : the repository (the workflow's working directory)

    A product keeps its previous row when its bytes are unchanged and Snakemake has no record of
    writing it since that row's date; otherwise it gets a row of this run (the rule from Snakemake's
    record, "unknown" if there is none; the code hash of that rule's script, :func:`rule_script`).
    """
    old = {} if previous is None else {r.path: r._asdict() for r in previous.itertuples(index=False)}
    rows = []
    for path in sorted(str(p) for p in products):
        sha = file_hash(Path(root) / path)
        record = job_record(path, root)
        ended = written_at(record)
        kept = old.get(path)
        if kept and kept["sha256"] == sha and (
                ended is None or ended <= datetime.fromisoformat(str(kept["date_utc"]))):
            rows.append({k: kept[k] for k in COLUMNS})
            continue
        script = rule_script(record["rule"], root) if record else None
        rows.append({"path": path, "rule": record["rule"] if record else "unknown", "sha256": sha,
                     "code_hash": code_hash(script, root) if script else "",
                     "config_hash": config_hash(run["config"]), "commit": run["commit"],
                     "uncommitted_changes": run["uncommitted_changes"],
                     "date_utc": (ended or datetime.fromisoformat(run["date_utc"])).isoformat(
                         timespec="seconds"),
                     "host": run["machine"]["host"]})
    return pd.DataFrame(rows, columns=COLUMNS)


def check(manifest_path, root=".") -> list[str]:
    """Problems of a committed manifest against the files and code now: a listed file missing or
    changed, a rule unknown, a code hash that the code now does not give. Empty if none, or if the
    manifest's folder declares its results stale (``STALE.md``)."""
    manifest_path, root = Path(manifest_path), Path(root)
    if (manifest_path.parent / STALE).exists():
        return []
    if not manifest_path.exists():
        return [f"{manifest_path}: no manifest (and no {STALE} declaring the results stale)"]
    problems = []
    table = pd.read_csv(manifest_path, dtype=str, keep_default_na=False)
    for row in table.itertuples(index=False):
        path = root / row.path
        if not path.exists():
            problems.append(f"{row.path}: listed in {manifest_path} but missing")
            continue
        if file_hash(path) != row.sha256:
            problems.append(f"{row.path}: changed since rule {row.rule} wrote it at {row.commit[:10]}")
        script = rule_script(row.rule, root)
        if not row.code_hash or script is None:
            problems.append(f"{row.path}: no code hash (rule {row.rule})")
        elif code_hash(script, root) != row.code_hash:
            problems.append(f"{row.path}: made at {row.commit[:10]} by rule {row.rule}, whose code "
                            f"has changed since (code hash {row.code_hash} then, "
                            f"{code_hash(script, root)} now)")
    return problems


def main(argv=None) -> int:
    paths = sys.argv[1:] if argv is None else argv
    problems = [p for path in paths for p in check(path)]
    for line in problems:
        print(line)
    stale = [path for path in paths if (Path(path).parent / STALE).exists()]
    for path in stale:
        print(f"{path}: declared stale ({Path(path).parent / STALE})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
