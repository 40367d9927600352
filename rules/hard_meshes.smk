# Hard meshes (issue "real meshes with slivers"): needles, caps, tiny vertex areas, a decimated
# bunny, boundaries, the subdivided human; every method of msk on each: one job per mesh, then one
# table.

HARD = config["hard_meshes"]
# what a mesh's job reads of the config (not the list of meshes: adding one leaves the others be)
HARD_CALLS = {key: value for key, value in HARD.items() if key != "meshes"}

PRODUCTS += [
    f"{RESULTS}/hard_meshes.csv",
    f"{RESULTS}/hard_meshes.md",
]


rule hard_mesh:
    """Every kernel, solver and application on one mesh of the corpus, each call under a cap."""
    input:
        human=lambda wc: human_input(wc.name.startswith("human")),
    output:
        csv=f"{WORK}/hard_meshes/{{name}}.csv",
    wildcard_constraints:
        name="|".join(re.escape(name) for name in HARD["meshes"]),
    params:
        code=CODE["experiments/hard_mesh.py"],
        cfg=HARD_CALLS,
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    benchmark:
        f"{WORK}/benchmarks/hard_mesh/{{name}}.tsv",
    log:
        f"{LOGS}/hard_mesh/{{name}}.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/hard_mesh.py"


rule hard_meshes:
    """The meshes' tables in one, in the config's order (CSV, and Markdown for the report)."""
    input:
        [f"{WORK}/hard_meshes/{name}.csv" for name in HARD["meshes"]],
    output:
        csv=f"{RESULTS}/hard_meshes.csv",
        md=f"{RESULTS}/hard_meshes.md",
    params:
        code=CODE["experiments/hard_meshes.py"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    log:
        f"{LOGS}/hard_meshes.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/hard_meshes.py"
