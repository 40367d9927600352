"""msk.repro.workflow: the CI check that claim verdicts do not regress, a rule's BLAS threads, the
hash of the code a rule runs, own meshes."""

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from msk.repro.workflow import code_hashes, start_log, verdict_regressions

REPO = Path(__file__).parents[1]


def claims(**verdicts):
    return pd.DataFrame({"id": list(verdicts), "verdict": list(verdicts.values())})


def test_worse_verdicts_are_reported_and_equal_or_better_ones_are_not():
    baseline = claims(C1="reproduced", C2="reproduced with a difference", C3="not reproduced",
                      C4="reproduced")
    current = claims(C1="reproduced with a difference", C2="reproduced", C3="not reproduced",
                     C4="reproduced")
    found = verdict_regressions(baseline, current)
    assert len(found) == 1 and found[0].startswith("C1:")


def test_inconclusive_is_worse_than_any_reproduced_and_better_than_not_reproduced():
    baseline = claims(C1="reproduced with a difference", C2="not reproduced", C3="inconclusive",
                      C4="inconclusive")
    current = claims(C1="inconclusive", C2="inconclusive", C3="not reproduced", C4="reproduced")
    assert [line[:3] for line in verdict_regressions(baseline, current)] == ["C1:", "C3:"]


def test_a_claim_missing_from_the_run_counts_as_not_measured():
    found = verdict_regressions(claims(C5="not reproduced", C6="not measured"), claims())
    assert found == ["C5: 'not reproduced' in the baseline, 'not measured' now"]


def test_an_unchecked_claim_may_get_worse():
    baseline = claims(C10="reproduced", C11="reproduced")
    current = claims(C10="not reproduced", C11="not reproduced")
    assert [line[:4] for line in verdict_regressions(baseline, current, unchecked=["C11"])] == ["C10:"]


def test_an_unknown_verdict_is_an_error_naming_it():
    with pytest.raises(ValueError, match="'passed'"):
        verdict_regressions(claims(C1="passed"), claims(C1="reproduced"))


def test_a_rule_computes_with_one_blas_thread(tmp_path):
    """Snakemake exports the rule's threads as OPENBLAS_NUM_THREADS; start_log brings BLAS back to
    one thread, so that a table does not change in its last bits with the cores given."""
    from types import SimpleNamespace

    from threadpoolctl import threadpool_info, threadpool_limits

    threadpool_limits(2)
    start_log(SimpleNamespace(log=[tmp_path / "rule.log"], rule="a_rule"))
    blas = [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]
    assert blas and all(n == 1 for n in blas)


def test_an_own_mesh_is_prepared_from_its_file_under_its_name(tmp_path):
    """Rule prepare_mesh on a config's own mesh (config key meshes): the file read in file order,
    stored under the config's name, with the run's Laplacian."""
    from types import SimpleNamespace

    import msk
    from msk.repro.kernel_tables import prepare_mesh_main
    from msk.repro.workflow import load_saved_mesh

    cow = msk.load_mesh("cow")
    msk.write_ply(tmp_path / "scan.ply", cow)
    prepare_mesh_main(SimpleNamespace(
        wildcards=SimpleNamespace(name="scan"), log=[tmp_path / "rule.log"], rule="prepare_mesh",
        params=SimpleNamespace(path=str(tmp_path / "scan.ply"), laplacian="intrinsic-delaunay"),
        output=[tmp_path / "scan.npz"]))
    mesh = load_saved_mesh(tmp_path / "scan.npz")
    assert mesh.name == "scan" and mesh.laplacian_kind == "intrinsic-delaunay"
    assert np.array_equal(mesh.F, cow.F) and np.abs(mesh.V - cow.V).max() < 1e-6   # PLY is float32


def test_the_schema_asks_an_own_mesh_for_its_path_and_centre():
    import jsonschema
    import yaml

    schema = yaml.safe_load(open("config/schema.yaml"))
    config = yaml.safe_load(open("config/config.yaml"))
    jsonschema.validate(config | {"meshes": {"scan": {"path": "scan.ply", "centre": 3}}}, schema)
    with pytest.raises(jsonschema.ValidationError, match="'centre' is a required property"):
        jsonschema.validate(config | {"meshes": {"scan": {"path": "scan.ply"}}}, schema)


def write_tree(root):
    """A package ``pkg`` and a script that imports some of it (one import inside a function, one
    relative), a module nothing imports and a file outside the package."""
    files = {"script.py": "from pkg.a import f\n", "pkg/__init__.py": "", "notes.txt": "",
             "pkg/a.py": "def f():\n    from pkg import b\n", "pkg/b.py": "from .sub import d\n",
             "pkg/sub/__init__.py": "", "pkg/sub/d.py": "X = 1\n", "pkg/c.py": "Y = 2\n"}
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)


def test_the_code_hash_follows_the_imported_modules_only(tmp_path):
    write_tree(tmp_path)
    def digest():
        return code_hashes([tmp_path / "script.py"], tmp_path / "pkg")[str(tmp_path / "script.py")]
    first = digest()
    assert len(first) == 64 and digest() == first
    for name in ("pkg/c.py", "notes.txt"):   # imported by nothing, outside the package
        (tmp_path / name).write_text("changed = True\n")
        assert digest() == first, name
    for name in ("pkg/sub/d.py", "pkg/__init__.py", "pkg/sub/__init__.py", "script.py"):
        before = digest()
        (tmp_path / name).write_text((tmp_path / name).read_text() + "# edited\n")
        assert digest() != before, name


def test_the_code_hash_is_the_same_for_a_copy_elsewhere(tmp_path):
    write_tree(tmp_path / "a")
    write_tree(tmp_path / "b" / "deeper")
    hashes = [code_hashes([root / "script.py"], root / "pkg")[str(root / "script.py")]
              for root in (tmp_path / "a", tmp_path / "b" / "deeper")]
    assert hashes[0] == hashes[1]


def test_the_kernel_rule_reruns_for_the_solver_and_not_for_the_report(tmp_path):
    shutil.copytree(REPO / "msk", tmp_path / "msk", ignore=shutil.ignore_patterns("__pycache__"))
    script = shutil.copy(REPO / "experiments" / "kernel.py", tmp_path)
    def digest():
        return code_hashes([script], tmp_path / "msk")[script]
    first = digest()
    with open(tmp_path / "msk" / "repro" / "report.py", "a") as fh:
        fh.write("# edited\n")
    assert digest() == first
    with open(tmp_path / "msk" / "local.py", "a") as fh:
        fh.write("# edited\n")
    assert digest() != first


def test_every_rule_that_runs_a_script_has_its_code_hash_and_resources():
    """A rule whose script changes must rerun (params code) and say what it needs (resources);
    the rules added after the mechanism (point clouds, graphs, export_mesh) lacked both."""
    import re

    local = set(re.findall(r"\w+", re.search(r"^localrules:\n((?:[ \t].*\n)*)",
                                               (REPO / "Snakefile").read_text(), re.M).group(1)))
    missing = []
    for smk in [REPO / "Snakefile", *sorted((REPO / "rules").glob("*.smk"))]:
        for name, body in re.findall(r"^rule (\w+):\n((?:[ \t].*\n|\n)*)", smk.read_text(), re.M):
            script = re.search(r"script:\s*\n\s*\"\.*/?(?:\.\./)?(experiments/\w+\.py)\"", body)
            if script and f'code=CODE["{script.group(1)}"]' not in body:
                missing.append(f"{name}: no params code")
            if script and name not in local and "resources:" not in body:
                missing.append(f"{name}: no resources")
    assert missing == []


def test_the_manifest_lists_every_table_and_figure_the_run_writes():
    """The provenance rule's inputs (the manifest's rows) against the outputs of every job of the
    smoke run's plan in its results and figures folders: a table or figure a rule writes there
    without it would carry no commit or code hash (the Markdown tables, the report's verdicts and
    five other CSV tables did until they were added)."""
    import re
    import subprocess
    import sys

    plan = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--forceall", "--nolock",
                           "--configfile", "config/smoke.yaml"], cwd=REPO, capture_output=True,
                          text=True, check=True).stdout
    jobs = re.findall(r"^(?:local)?rule (\w+):\n((?:    .*\n)*)", plan, re.M)
    def files(body, field):
        found = re.search(rf"^    {field}: (.*)$", body, re.M)
        return set(found.group(1).split(", ")) if found else set()
    listed = set().union(*(files(body, "input") for name, body in jobs if name == "provenance"))
    own = set().union(*(files(body, "output") for name, body in jobs
                        if name in ("provenance", "html_report", "check_verdicts")))
    written = {path for _, body in jobs for path in files(body, "output")
               if path.startswith(("work/smoke/results/", "work/smoke/paper_figures/"))}
    assert listed and sorted(written - own - listed) == []
