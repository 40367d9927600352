"""Where a workflow run's time went: the wall seconds of every job Snakemake recorded, by rule.

Snakemake keeps a record of the job that last wrote each file (``.snakemake/metadata``, read by
:func:`msk.repro.manifest.job_record`), with the job's start and end. A job that wrote several files
is counted once. For the paper-scale run (``make paper``)::

    python -m msk.repro.job_times work/paper results/paper paper_figures/paper -o job_times.csv

prints the rules by total wall seconds (jobs, total, longest job and its first output) and writes
every job as a CSV row.
"""

from __future__ import annotations

import argparse
import json
import sys
from base64 import urlsafe_b64decode
from pathlib import Path

import pandas as pd

from msk.io import atomic_path

JOB_COLUMNS = ["rule", "output", "start", "seconds"]
SAME_START = 1.0       # seconds


def recorded_path(record: Path, folder: Path) -> str:
    """The file a metadata ``record`` (under ``folder``) is about: its name, and the names of the
    ``@`` folders a long name is split into, URL-safe base64."""
    parts = [p.removeprefix("@") for p in record.relative_to(folder).parts]
    return urlsafe_b64decode("".join(parts)).decode()


def jobs(root=".", under=()) -> pd.DataFrame:
    """One row per recorded job of ``root`` that wrote a file under one of the folders ``under``
    (all if empty): ``rule``, ``output`` (its first file, sorted), ``start`` (Unix seconds) and
    ``seconds`` (wall: its last file's time less its start), sorted by start.

    Snakemake stamps each file of a job with the job's hash, the job's start (to a few
    microseconds) and the file's own time; records of one rule and hash that start within
    ``SAME_START`` seconds are one job.
    """
    folder = Path(root) / ".snakemake" / "metadata"
    prefixes = tuple(str(Path(u)) + "/" for u in under)
    records = []
    for record in sorted(p for p in folder.rglob("*") if p.is_file()) if folder.is_dir() else []:
        path = recorded_path(record, folder)
        if prefixes and not path.startswith(prefixes):
            continue
        try:
            meta = json.loads(record.read_text())
            records.append((meta["rule"], meta.get("job_hash"), float(meta["starttime"]),
                            float(meta["endtime"]), path))
        except (OSError, ValueError, KeyError, TypeError):
            continue                           # a record without both times (an incomplete job)
    rows = []
    for rule, job, start, end, path in sorted(records, key=lambda r: (r[0], str(r[1]), r[2])):
        last = rows[-1] if rows else None
        if last and (last["rule"], last["job"]) == (rule, job) and start - last["start"] <= SAME_START:
            last["end"], last["output"] = max(last["end"], end), min(last["output"], path)
        else:
            rows.append({"rule": rule, "job": job, "start": start, "end": end, "output": path})
    table = pd.DataFrame(rows, columns=["rule", "job", "start", "end", "output"])
    table["seconds"] = table.end - table.start
    return table[JOB_COLUMNS].sort_values("start", ignore_index=True)


def by_rule(table: pd.DataFrame) -> pd.DataFrame:
    """:func:`jobs` summed by rule: ``jobs``, ``seconds`` (total), ``longest`` (seconds) and
    ``longest_output``, the largest total first."""
    longest = table.loc[table.groupby("rule").seconds.idxmax(), ["rule", "seconds", "output"]]
    summary = table.groupby("rule").seconds.agg(jobs="size", seconds="sum").reset_index()
    summary = summary.merge(longest.rename(columns={"seconds": "longest", "output": "longest_output"}),
                            on="rule")
    return summary.sort_values(["seconds", "rule"], ascending=[False, True], ignore_index=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m msk.repro.job_times", description=__doc__.split("\n")[0])
    parser.add_argument("under", nargs="*", help="folders whose files' jobs count (default: all)")
    parser.add_argument("--root", default=".", help="the workflow's working directory")
    parser.add_argument("-o", "--output", help="CSV of every job")
    args = parser.parse_args(argv)
    table = jobs(args.root, args.under)
    if table.empty:
        print(f"no finished jobs recorded in {Path(args.root) / '.snakemake' / 'metadata'}"
              + (f" under {', '.join(args.under)}" if args.under else ""), file=sys.stderr)
        return 1
    if args.output:
        with atomic_path(args.output) as tmp:
            table.to_csv(tmp, index=False, float_format="%.1f")
    span = (table.start + table.seconds).max() - table.start.min()
    print(f"{len(table)} jobs, {table.seconds.sum() / 60:.1f} job-minutes in {span / 60:.1f} minutes "
          "from the first start to the last end")
    print(by_rule(table).to_string(index=False, float_format="%.1f"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
