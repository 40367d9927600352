"""The SLURM run check (cluster/verify_slurm_run.py) on a run's output written out by hand."""

import importlib.util
import json
from pathlib import Path

spec = importlib.util.spec_from_file_location(
    "verify_slurm_run", Path(__file__).parents[1] / "cluster" / "verify_slurm_run.py")
verify = importlib.util.module_from_spec(spec)
spec.loader.exec_module(verify)

STATS = """Job stats:
job             count
------------  -------
prepare_mesh        2
kernel              1
all                 1
total               4

"""


def submission(job, sid, rule, wildcards, out):
    folder = out / "slurm_logs" / f"rule_{rule}" / wildcards
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{sid}.log").write_text("")
    return f"Job {job} has been submitted with SLURM jobid {sid} (log: {folder}/{sid}.log).\n"


def record(sid, state="COMPLETED", exit_code="0:0"):
    return (f"JobId={sid} UserId=root(0) GroupId=root(0) Name=run-1 JobState={state} Partition=main "
            f"NodeList=vm NodeCnt=1 DerivedExitCode=0:0 ExitCode={exit_code} \n")


def write_run(out, records, finished=True):
    log = STATS + submission(1, 7, "prepare_mesh", "cow", out)
    log += submission(2, 8, "prepare_mesh", "patch", out)
    log += submission(3, 9, "kernel", "patch_biharmonic_840_0.1", out) + "localrule all:\n"
    log += "4 of 4 steps (100%) done\n" if finished else "3 of 4 steps (75%) done\n"
    (out / "snakemake.log").write_text(log)
    (out / "jobcomp.log").write_text("".join(records))


def test_a_complete_run_passes(tmp_path):
    write_run(tmp_path, [record(7), record(8), record(9)])
    assert verify.main(tmp_path, 12.0) == 0
    summary = json.loads((tmp_path / "slurm_check.json").read_text())
    assert summary["jobs"] == 4 and summary["slurm_jobs"] == 3 and summary["local_jobs"] == {"all": 1}
    assert summary["slurm_jobs_by_rule"] == {"kernel": 1, "prepare_mesh": 2}
    assert summary["nodes"] == ["vm"] and summary["problems"] == []


def test_a_missing_failed_or_unfinished_job_fails(tmp_path):
    write_run(tmp_path, [record(7), record(9, "FAILED", "1:0")], finished=False)
    assert verify.main(tmp_path, 12.0) == 1
    problems = json.loads((tmp_path / "slurm_check.json").read_text())["problems"]
    assert problems == ["SLURM job 8 (prepare_mesh) has no completion record",
                        "SLURM job 9 (kernel): FAILED exit 1:0",
                        "snakemake did not finish every step"]
