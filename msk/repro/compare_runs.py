"""Compare two runs of the workflow: are their tables and generated meshes the same, timings aside?

Usage: python -m msk.repro.compare_runs RUN_A RUN_B   (each a run's work folder, e.g. work/smoke of two
clones; its results/ folder is read too). Exit 1 and one line per difference if any.

Compared: every ``.csv`` under the two folders, without the columns that hold times
(:data:`TIMING_COLUMNS`); of Table 1's rows (``table1.csv`` and the per-mesh tables in a ``table1``
folder) only the meshes (which calls finish before the cap is timing), and Table 1's slopes and
claim C11 (time against size) not at all; every ``.npz`` (meshes, variants, kernels, descriptors)
array by array, bytes exact, without stored solve times.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

TIMING_COLUMNS = {"seconds", "cpu_seconds", "time_seconds", "wall_seconds"}
TIMING_TABLES = {"table1_slopes.csv", "bench_solvers.csv", "bench_solvers_summary.csv"}
MESH_COLUMNS = ["shape", "target_vertices", "mesh", "vertices", "stiffness"]


def table(path: Path) -> pd.DataFrame:
    df = pd.read_csv(path, dtype=str, keep_default_na=False)
    if path.name == "table1.csv" or path.parent.name == "table1":
        return df[MESH_COLUMNS].drop_duplicates().reset_index(drop=True)
    if path.name == "claims.csv":
        df = df[df["id"] != "C11"]
    return df.drop(columns=[c for c in df.columns if c in TIMING_COLUMNS])


def arrays(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as data:
        out = {key: data[key] for key in data.files}
    out.pop("seconds", None)                            # stored solve times (descriptors)
    if "meta" in out:                                   # a stored kernel: its solve time aside
        meta = json.loads(str(out["meta"]))
        meta.pop("seconds", None)
        out["meta"] = np.array(json.dumps(meta, sort_keys=True))
    return out


def differences(a: Path, b: Path) -> list[str]:
    found = []
    files = {p.relative_to(a) for p in a.rglob("*") if p.suffix in (".csv", ".npz")}
    files |= {p.relative_to(b) for p in b.rglob("*") if p.suffix in (".csv", ".npz")}
    for rel in sorted(files):
        pa, pb = a / rel, b / rel
        if not (pa.exists() and pb.exists()):
            found.append(f"{rel}: only in {a if pa.exists() else b}")
        elif rel.name in TIMING_TABLES:
            continue
        elif rel.suffix == ".csv":
            ta, tb = table(pa), table(pb)
            if not ta.equals(tb):
                found.append(f"{rel}: tables differ")
        else:
            xa, xb = arrays(pa), arrays(pb)
            keys = [k for k in sorted(set(xa) | set(xb))
                    if k not in xa or k not in xb or xa[k].dtype != xb[k].dtype
                    or xa[k].shape != xb[k].shape or xa[k].tobytes() != xb[k].tobytes()]
            if keys:
                found.append(f"{rel}: arrays differ: {', '.join(keys)}")
    return found


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    a, b = (Path(p) for p in argv)
    for p in (a, b):
        if not p.is_dir():
            print(f"compare_runs: {p} is not a folder", file=sys.stderr)
            return 2
    found = differences(a, b)
    n = sum(1 for p in a.rglob("*") if p.suffix in (".csv", ".npz"))
    for line in found:
        print(line)
    print(f"{n} tables and arrays compared: {len(found)} differ")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
