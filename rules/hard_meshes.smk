# Hard meshes (issue "real meshes with slivers"): needles, caps, tiny vertex areas, a decimated
# bunny, boundaries, the subdivided human; every method of msk on each, one row per call.

HARD = config["hard_meshes"]

PRODUCTS += [
    f"{RESULTS}/hard_meshes.csv",
    f"{RESULTS}/hard_meshes.md",
]


rule hard_meshes:
    """Every kernel, solver and application on each mesh of the corpus, each call under a cap."""
    input:
        human=human_input(any(m.startswith("human") for m in HARD["meshes"])),
    output:
        csv=f"{RESULTS}/hard_meshes.csv",
        md=f"{RESULTS}/hard_meshes.md",
    params:
        code=CODE["experiments/hard_meshes.py"],
        cfg=HARD,
    threads: 1
    resources:
        mem_mb=4000,
        runtime=240,
    benchmark:
        f"{WORK}/benchmarks/hard_meshes.tsv",
    log:
        f"{LOGS}/hard_meshes.log",
    conda:
        "../envs/msk.yaml"
    script:
        "../experiments/hard_meshes.py"
