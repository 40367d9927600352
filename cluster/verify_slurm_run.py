"""Check a snakemake run through the SLURM executor: each of its jobs was a SLURM batch job that completed.

Usage: python cluster/verify_slurm_run.py OUT WALL_SECONDS, where OUT holds the run's snakemake.log (its
console output), jobcomp.log (SLURM's job completion records for the run: one line per finished job) and
slurm_logs/ (the executor plugin's per-job logs). Writes OUT/slurm_check.json and exits 1 on any mismatch.
"""

import json
import re
import sys
from collections import Counter
from pathlib import Path


def parse_run(text: str) -> tuple[dict[str, tuple[str, Path]], Counter, int]:
    """Submitted jobs {SLURM id: (rule, its log)}, local rules and the job total, from snakemake's output."""
    stats = re.search(r"Job stats:\n(?:.*\n){2}((?:\S+\s+\d+\n)+)", text)
    if stats is None:
        raise ValueError("no 'Job stats' table in snakemake's output")
    total = dict(line.split() for line in stats.group(1).splitlines())
    # "Job 3 has been submitted with SLURM jobid 7 (log: .../rule_kernel/<wildcards>/7.log)."
    submitted = {sid: (rule, Path(path)) for sid, path, rule in re.findall(
        r"submitted with SLURM jobid (\d+) \(log: (\S+/rule_([^/\s]+)\S*/\d+\.log)\)", text)}
    local = Counter(re.findall(r"^localrule (\S+):", text, re.M))
    return submitted, local, int(total["total"])


def parse_jobcomp(text: str) -> dict[str, dict[str, str]]:
    """SLURM's jobcomp/filetxt records ``Key=Value ...`` by job id."""
    records = {}
    for line in text.splitlines():
        fields = dict(f.split("=", 1) for f in line.split() if "=" in f)
        if "JobId" in fields:
            records[fields["JobId"]] = fields
    return records


def main(out: Path, wall: float) -> int:
    log = (out / "snakemake.log").read_text()
    submitted, local, total = parse_run(log)
    records = parse_jobcomp((out / "jobcomp.log").read_text())
    problems = []
    if len(submitted) + sum(local.values()) != total:
        problems.append(f"{len(submitted)} submitted + {sum(local.values())} local != {total} jobs")
    for sid, (rule, job_log) in sorted(submitted.items(), key=lambda item: int(item[0])):
        record = records.get(sid)
        if record is None:
            problems.append(f"SLURM job {sid} ({rule}) has no completion record")
        elif record["JobState"] != "COMPLETED" or record.get("ExitCode") != "0:0":
            problems.append(f"SLURM job {sid} ({rule}): {record['JobState']} exit {record.get('ExitCode')}")
        if not job_log.exists():
            problems.append(f"SLURM job {sid} ({rule}) left no log")
    names = {records[sid]["Name"] for sid in submitted if sid in records}
    if len(names) > 1:
        problems.append(f"jobs of one run under several SLURM job names: {sorted(names)}")
    if "steps (100%) done" not in log:
        problems.append("snakemake did not finish every step")
    summary = {
        "wall_seconds": wall,
        "jobs": total,
        "slurm_jobs": len(submitted),
        "slurm_jobs_completed": sum(records.get(sid, {}).get("JobState") == "COMPLETED" for sid in submitted),
        "local_jobs": dict(local),
        "slurm_jobs_by_rule": dict(sorted(Counter(rule for rule, _ in submitted.values()).items())),
        "nodes": sorted({records[sid]["NodeList"] for sid in submitted if sid in records}),
        "problems": problems,
    }
    (out / "slurm_check.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))
    print("slurm-check:", "FAILED" if problems else
          f"OK: {summary['slurm_jobs']} of {total} jobs ran as SLURM batch jobs and completed, "
          f"{sum(local.values())} ran locally; {wall:.0f} s")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1]), float(sys.argv[2])))
