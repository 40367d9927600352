# The msk reproduction workflow: meshes -> kernels -> tables and figures -> report.
# Run: snakemake --cores 2 [--configfile config/smoke.yaml | config/paper.yaml]
from snakemake.utils import min_version, validate

min_version("8.0")

configfile: "config/config.yaml"
validate(config, "config/schema.yaml")

RESULTS, FIGURES, WORK = config["results"], config["figures"], config["work"]
LOGS = f"{WORK}/logs"


rule all:
    input:
        f"{RESULTS}/datasets.csv",
        f"{FIGURES}/gallery.png",
        f"{RESULTS}/provenance.json",
        f"{FIGURES}/provenance.json",


rule prepare_mesh:
    """Load a data set by name, validate it and store its arrays and summary."""
    output:
        f"{WORK}/meshes/{{name}}.npz",
    log:
        f"{LOGS}/prepare_mesh/{{name}}.log",
    script:
        "experiments/prepare_mesh.py"


rule datasets_table:
    """One row per mesh: sizes, area, topology."""
    input:
        expand(f"{WORK}/meshes/{{name}}.npz", name=config["gallery"]),
    output:
        csv=f"{RESULTS}/datasets.csv",
        md=f"{RESULTS}/datasets.md",
    log:
        f"{LOGS}/datasets_table.log",
    script:
        "experiments/datasets_table.py"


rule gallery:
    """Every data set, shaded, in one figure."""
    input:
        expand(f"{WORK}/meshes/{{name}}.npz", name=config["gallery"]),
    output:
        report(f"{FIGURES}/gallery.png", caption="report/gallery.rst", category="Data sets"),
    params:
        size=config["render"]["size"],
    log:
        f"{LOGS}/gallery.log",
    script:
        "experiments/gallery.py"


rule provenance:
    """Commit, config, date, machine and package versions, beside the outputs."""
    input:
        f"{RESULTS}/datasets.csv",
        f"{FIGURES}/gallery.png",
    output:
        results=f"{RESULTS}/provenance.json",
        figures=f"{FIGURES}/provenance.json",
    params:
        config=config,
    log:
        f"{LOGS}/provenance.log",
    script:
        "experiments/provenance.py"
