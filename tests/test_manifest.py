"""Per-output provenance (msk.repro.manifest), against a real Snakemake run in a scratch folder."""

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from msk.repro import manifest as mf

SNAKEFILE = '''
rule all:
    input: "out/a.csv", "out/b.csv"

rule a:
    output: "out/a.csv"
    script: "scripts/a.py"

rule b:
    output: "out/b.csv"
    shell: "python scripts/b.py {output}"
'''


@pytest.fixture
def workflow(tmp_path):
    """A scratch repository: msk/ with one module, two scripts that import it (statically: the
    code hash reads the sources; at run time they would find the installed msk), a Snakefile,
    run once."""
    (tmp_path / "msk").mkdir()
    (tmp_path / "msk" / "core.py").write_text("X = 1\n")
    (tmp_path / "scripts").mkdir()
    (tmp_path / "scripts" / "a.py").write_text(
        "if False:\n    import msk.core\nopen(snakemake.output[0], 'w').write('a\\n')\n")
    (tmp_path / "scripts" / "b.py").write_text(
        "import sys\nif False:\n    from msk import core\nopen(sys.argv[1], 'w').write('b\\n')\n")
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    _snakemake(tmp_path)
    return tmp_path


def _snakemake(root, *args):
    exe = Path(sys.executable).with_name("snakemake")
    subprocess.run([str(exe if exe.exists() else shutil.which("snakemake")), *args, "-c1", "--quiet"],
                   cwd=root, check=True, capture_output=True)


def _run(commit, date):
    return {"commit": commit, "uncommitted_changes": False, "date_utc": date,
            "machine": {"host": "h"}, "config": {"k": 1}}


def test_code_hash_is_the_rules_params_code(tmp_path):
    """The manifest's code hash is the one rules/common.smk gives each rule (params: code)."""
    from msk.repro.workflow import code_hashes

    root = Path(__file__).resolve().parents[1]
    script = root / "experiments" / "kernel.py"
    assert mf.code_hash(script, root) == code_hashes([script], root / "msk")[str(script)]


def test_rule_script_reads_script_and_shell_rules(workflow):
    assert mf.rule_script("a", workflow) == (workflow / "scripts" / "a.py").resolve()
    assert mf.rule_script("b", workflow) == (workflow / "scripts" / "b.py").resolve()
    assert mf.rule_script("all", workflow) is None and mf.rule_script("c", workflow) is None


def test_job_records_are_snakemakes(workflow):
    record = mf.job_record("out/a.csv", workflow)
    assert record["rule"] == "a"
    assert abs(mf.written_at(record).timestamp() - time.time()) < 600
    assert mf.job_record("out/none.csv", workflow) is None


def test_a_resumed_run_keeps_the_rows_of_what_it_did_not_redo(workflow):
    products = ["out/a.csv", "out/b.csv"]
    first = mf.manifest(products, None, _run("c1", "2026-01-01T00:00:00+00:00"), workflow)
    assert first.rule.tolist() == ["a", "b"] and (first.commit == "c1").all()
    assert first.code_hash.str.len().eq(64).all()
    time.sleep(1.1)
    _snakemake(workflow, "--forcerun", "b")
    later = pd.Timestamp.now(tz="UTC").isoformat()
    second = mf.manifest(products, first.astype(str), _run("c2", later), workflow)
    assert second.set_index("path").commit.to_dict() == {"out/a.csv": "c1", "out/b.csv": "c2"}


def test_check_names_changed_files_and_code_unless_declared_stale(workflow):
    table = mf.manifest(["out/a.csv", "out/b.csv"], None, _run("c1", "2026-01-01T00:00:00+00:00"),
                        workflow)
    path = workflow / "out" / "manifest.csv"
    table.to_csv(path, index=False)
    assert mf.check(path, workflow) == []
    (workflow / "out" / "a.csv").write_text("edited\n")
    (workflow / "msk" / "core.py").write_text("X = 2\n")
    problems = mf.check(path, workflow)
    assert any("out/a.csv: changed since rule a" in p for p in problems)
    assert sum("whose code has changed" in p for p in problems) == 2
    (workflow / "out" / "STALE.md").write_text("made before the new solver\n")
    assert mf.check(path, workflow) == []


def test_a_file_no_rule_wrote_has_no_code_hash(workflow):
    (workflow / "out" / "c.csv").write_text("by hand\n")
    table = mf.manifest(["out/c.csv"], None, _run("c1", "2026-01-01T00:00:00+00:00"), workflow)
    assert table.rule.tolist() == ["unknown"]
    table.to_csv(workflow / "out" / "manifest.csv", index=False)
    assert mf.check(workflow / "out" / "manifest.csv", workflow) == [
        "out/c.csv: no code hash (rule unknown)"]


def test_job_times_count_each_job_once_with_its_wall_seconds(workflow, capsys):
    """A job that wrote two files (one of them with a name long enough to be split into ``@``
    folders) is one row; its seconds are its sleep and at most the run's wall time."""
    from msk.repro import job_times

    long_name = "out/" + "x" * 200 + ".csv"
    (workflow / "Snakefile").write_text(
        SNAKEFILE + f'\nrule c:\n    output: "out/c.csv", "{long_name}"\n'
        '    shell: "sleep 1.2 && touch {output}"\n')
    began = time.time()
    _snakemake(workflow, "out/c.csv")
    elapsed = time.time() - began
    table = job_times.jobs(workflow, ["out"])
    assert sorted(table.rule) == ["a", "b", "c"]
    c = table.set_index("rule").loc["c"]
    assert c.output == "out/c.csv" and 1.2 <= c.seconds <= elapsed
    folder = workflow / ".snakemake" / "metadata"
    recorded = {job_times.recorded_path(p, folder) for p in folder.rglob("*") if p.is_file()}
    assert recorded == {"out/a.csv", "out/b.csv", "out/c.csv", long_name}
    assert job_times.jobs(workflow, ["elsewhere"]).empty
    summary = job_times.by_rule(table)
    assert summary.seconds.is_monotonic_decreasing and summary.jobs.tolist() == [1, 1, 1]
    assert summary.seconds.sum() == pytest.approx(table.seconds.sum())
    assert job_times.main(["--root", str(workflow), "elsewhere"]) == 1
    assert "no finished jobs recorded" in capsys.readouterr().err
