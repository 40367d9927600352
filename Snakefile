# The msk reproduction workflow: meshes -> kernels -> tables and figures -> report.
# Run: snakemake --cores 2 [--configfile config/smoke.yaml | config/paper.yaml]
import glob
import os
import re

from snakemake.utils import min_version, validate

# jobs run side by side on the cores snakemake is given: one BLAS thread each
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

min_version("8.0")

configfile: "config/config.yaml"
report: "report/workflow.rst"
validate(config, "config/schema.yaml")

RESULTS, FIGURES, WORK = config["results"], config["figures"], config["work"]
LOGS = f"{WORK}/logs"
# your own meshes, by path (config key meshes): usable by name in every mesh list of the config
OWN_MESHES = config.get("meshes", {})
CENTRES = {**config["centres"], **{name: own["centre"] for name, own in OWN_MESHES.items()}}

wildcard_constraints:
    kind="prebiharmonic|biharmonic",
    y=r"\d+",
    scale=r"[0-9.e-]+",


include: "rules/common.smk"
include: "rules/downloads.smk"


PRODUCTS = []  # every table (CSV and Markdown) and figure of the run; each rules/*.smk adds its own


include: "rules/kernels.smk"
include: "rules/robustness.smk"
include: "rules/applications.smk"
include: "rules/timing.smk"
include: "rules/hard_meshes.smk"
include: "rules/graphs.smk"
include: "rules/point_clouds.smk"


# These run where snakemake runs, not as cluster jobs: gathering tables, the report and the provenance, each
# seconds long and reading only the other jobs' outputs (and the download: rules/downloads.smk).
localrules:
    all,
    report,
    html_report,
    provenance,
    check_verdicts,
    datasets_table,
    robustness_table,
    table1_gather,


rule all:
    default_target: True
    input:
        PRODUCTS,
        f"{RESULTS}/report.md",
        f"{RESULTS}/index.html",
        f"{RESULTS}/provenance.json",
        f"{FIGURES}/provenance.json",
        [f"{RESULTS}/verdict_check.txt"] if config.get("verdicts_baseline") else [],


rule report:
    """Each claim beside its measurement, with a verdict computed from the tables."""
    input:
        PRODUCTS,
    output:
        claims=report(f"{RESULTS}/claims.csv", caption="report/claims.rst", category="Claims"),
        beyond=f"{RESULTS}/beyond.csv",
        report=f"{RESULTS}/report.md",
    params:
        code=CODE["experiments/report.py"],
        results=lambda wildcards, output: os.path.dirname(output.report),
        figures=figures_dir,
    log:
        f"{LOGS}/report.log",
    conda:
        "envs/msk.yaml"
    script:
        "experiments/report.py"


rule html_report:
    """The reader's page, results/index.html: the claims and their verdicts, then each claim's
    figures (captioned) and tables."""
    input:
        PRODUCTS,
        claims=f"{RESULTS}/claims.csv",
        beyond=f"{RESULTS}/beyond.csv",
        report=f"{RESULTS}/report.md",
        provenance=f"{RESULTS}/provenance.json",
        manifest=f"{RESULTS}/manifest.csv",
        captions=glob.glob(os.path.join(workflow.basedir, "report", "*.rst")),
    output:
        page=f"{RESULTS}/index.html",
    params:
        code=CODE["experiments/html_report.py"],
        results=lambda wildcards, output: os.path.dirname(output.page),
        figures=figures_dir,
        captions=lambda wildcards, input: os.path.dirname(input.captions[0]),
    log:
        f"{LOGS}/html_report.log",
    conda:
        "envs/msk.yaml"
    script:
        "experiments/html_report.py"


rule provenance:
    """Commit, config, date, machine and package versions, beside the outputs; and the manifest,
    each table and figure with the rule, commit and code that wrote it (msk/repro/manifest.py),
    the report's verdicts too."""
    input:
        PRODUCTS,
        rules.report.output,
    output:
        results=f"{RESULTS}/provenance.json",
        figures=f"{FIGURES}/provenance.json",
        manifest=f"{RESULTS}/manifest.csv",
    params:
        code=CODE["experiments/provenance.py"],
        config=config,
        previous=f"{WORK}/manifest.csv",
    log:
        f"{LOGS}/provenance.log",
    conda:
        "envs/msk.yaml"
    script:
        "experiments/provenance.py"


rule check_verdicts:
    """CI: fail if any claim's verdict is worse than in the baseline report (config verdicts_baseline)."""
    input:
        current=f"{RESULTS}/claims.csv",
        baseline=config.get("verdicts_baseline") or [],
    output:
        f"{RESULTS}/verdict_check.txt",
    params:
        code=CODE["experiments/check_verdicts.py"],
        unchecked=config["verdicts_unchecked"],
    log:
        f"{LOGS}/check_verdicts.log",
    conda:
        "envs/msk.yaml"
    script:
        "experiments/check_verdicts.py"
