"""msk.repro.compare_runs: two runs' tables and arrays compared, timings aside."""

import json
from pathlib import Path

import numpy as np
import pandas as pd

from msk.repro import compare_runs


def run(folder: Path, *, value=0.5, seconds=1.0, solve=2.0, table1_seconds=3.0,
        status="ok") -> Path:
    (folder / "results").mkdir(parents=True)
    (folder / "table1").mkdir()
    pd.DataFrame({"shape": ["cow"], "target_vertices": [1600], "mesh": ["cow-remeshed1606"],
                  "vertices": [1606], "stiffness": [10.0], "status": [status]}).to_csv(
        folder / "table1" / "cow_1600.csv", index=False)
    np.savez(folder / "descriptors.npz", D=np.array([value]), seconds=np.array([solve]))
    pd.DataFrame({"mesh": ["cow"], "rms": [value], "seconds": [seconds]}).to_csv(
        folder / "results" / "robustness.csv", index=False)
    pd.DataFrame({"shape": ["cow"], "target_vertices": [1600], "mesh": ["cow-remeshed1606"],
                  "vertices": [1606], "stiffness": [10.0], "status": ["ok"],
                  "seconds": [table1_seconds]}).to_csv(folder / "results" / "table1.csv", index=False)
    np.savez(folder / "kernel.npz", values=np.array([1.0, value]),
             meta=json.dumps({"t": 0.1, "seconds": solve}))
    return folder


def test_equal_runs_apart_from_timings(tmp_path):
    a = run(tmp_path / "a")
    b = run(tmp_path / "b", seconds=9.0, solve=7.0, table1_seconds=8.0, status="over cap")
    assert compare_runs.differences(a, b) == []


def test_a_changed_value_is_found_in_table_and_array(tmp_path):
    a = run(tmp_path / "a")
    b = run(tmp_path / "b", value=0.5000001)
    assert compare_runs.differences(a, b) == ["descriptors.npz: arrays differ: D",
                                              "kernel.npz: arrays differ: values",
                                              "results/robustness.csv: tables differ"]


def test_a_file_in_one_run_only_is_found(tmp_path):
    a = run(tmp_path / "a")
    b = run(tmp_path / "b")
    (b / "results" / "table1.csv").unlink()
    assert compare_runs.differences(a, b) == [f"results/table1.csv: only in {a}"]
